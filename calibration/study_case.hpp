#pragma once
// The mixtures of a study (`granseg study`): the paper's cases, each turned into the short
// calibration run the study can afford, and the check that they can be held side by side.
//
// A paper case runs its mixture for 2.5e5 d from an inverse start. The study instead runs each
// mixture for `calibration_shear` d from a mixed start (so that segregation happens where the
// shear is, and the fit sees both signs of the flux), optionally at a lower stiffness (the
// README's stiffness table shows the kinematics unchanged between k_n/(P d) = 1e4 and 1e5), with
// output intervals set for that length. What the study changed is listed, key by key, in
// `substitutions`, and written beside the run (study_case.json), so the run records it.
//
// Mixtures can be held side by side only when their scenes differ in the mixture alone (size
// ratio and mass ratio): the same box, walls, contact law, load and mass. Anything else is refused
// with one InputError naming both cases and the first key that differs (check_study_poolable).
#include "common/json_input.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace granseg::calibration {

struct StudySettings {
  // d_S of shear of each calibration run: a length that keeps every paper mixture within issue
  // 14's 10 minutes on 2 quiet cores (R = 1.5, M = 1/3, the slowest, took 6 min 45 s; bench/study).
  double calibration_shear = 250.0;
  double stiffness = 0.0;           // > 0: k_n/(P d) of the calibration runs; 0: the case's own
  double prediction_shear = 2.5e5;  // d_S: how far the predicted transient runs (the paper's runs)
};

struct StudyMixture {
  std::string origin;                      // the case file
  std::string name;                        // the case's name: the mixture's folder in the study
  double size_ratio = 0;                   // R = d_L / d_S
  double mass_ratio = 0;                   // M = M_L / M_S
  Json paper_case;                         // as given
  Json calibration_case;                   // what the study runs
  std::vector<std::string> substitutions;  // "/dem/run/shear_displacement: 250000 -> 400", ...
  std::string dem_file;                    // the DEM file used instead of the run (empty: the study ran it)
};

// The study's version of the case document `paper_case` (read from `origin`). InputError for a
// case without a dem block, or a setting out of range.
StudyMixture study_mixture(const Json& paper_case, const std::string& origin, const StudySettings& settings);

// InputError unless every mixture's scene equals the first's outside /dem/mixture/size_ratio and
// /dem/mixture/mass_ratio (and the run, output and start the study sets itself), and no two
// mixtures share a name or the same (R, M).
void check_study_poolable(const std::vector<StudyMixture>& mixtures);

// {"paper_case", "calibration_case", "substitutions"[, "dem_file"]}: the record written beside each run.
Json study_record(const StudyMixture& mixture);

// InputError unless `dem_path` is a granseg DEM file whose stored dem block equals `resolved_dem`
// (the calibration case's dem block as the pipeline resolved it; `origin` names that case) on
// every key but /run, /output, /threads and /stability, which leave the physics unchanged. The
// message names the first key that differs. Returns the file's seed.
std::uint64_t check_study_dem_file(const std::string& dem_path, const Json& resolved_dem, const std::string& origin);

}  // namespace granseg::calibration
