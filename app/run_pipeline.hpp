#pragma once
// The app-side pieces of `granseg run`: the case's report settings, the DEM stage, and the
// report text. The pipeline itself is library code: calibration/dem_profiles.hpp (DEM output ->
// bed data), calibration/bed_calibration.hpp (fits, candidates, closure file),
// calibration/comparison.hpp (predictions vs DEM, comparison.h5); app/cmd_run.cpp strings them
// together and times them. `granseg calibrate` and `granseg compare` read the same report block.
#include "calibration/bed_calibration.hpp"
#include "calibration/comparison.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/steady_comparison.hpp"
#include "common/json_input.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace granseg::app::pipeline {

// The case's "report" block (all keys have defaults): the calibration and comparison settings,
// and how the plots are made.
struct RunSettings {
  calibration::BedCalibrationSettings calibration;
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script;       // empty: scripts/plot_report.py of the source tree
  // `granseg run`: DEM realisations with seeds seed, seed + 1, ... (dem.h5, dem_2.h5, ...),
  // calibrated and compared on their ensemble mean (calibration/bed_ensemble.hpp). calibrate and
  // compare accept the key and ignore it: they take the files they are given.
  long realisations = 1;
};
RunSettings parse_run_settings(const JsonReader& report);
// The report block of a case (an absent block reads as {}), with its resolved form.
RunSettings read_report_block(const Json& report_block, const std::string& pointer, Json& resolved);

// ---- stage 1: DEM ----
struct DemStageReport {
  dem::SettleReport settle;
  std::int64_t particle_steps = 0;
  std::size_t flowing = 0;
  double end_time = 0.0;
  int threads = 1;
};
// Builds, settles and shears the scene, writing the DEM output (profiles of every field the
// calibration needs, scalars, displacement sums, snapshots) to `target` atomically. Progress
// lines go to stderr. When `stop` becomes true the DEM stops at its next chunk and this throws
// RunError("interrupted ...").
DemStageReport run_dem_stage(const dem::SceneConfig& scene, dem::DemOutputConfig output, const Json& resolved_case,
                             std::uint64_t seed, const std::filesystem::path& target,
                             const std::atomic<bool>* stop = nullptr);

// ---- report ----
struct StageTime {
  std::string stage;
  double seconds = 0.0;
};
// The steady-state part of a run: the DEM's own verdict, and the comparison when it is steady.
struct SteadyReport {
  calibration::DemSteadyState dem;
  std::optional<calibration::SteadyComparison> comparison;
  std::string not_compared;  // why there is no comparison (the DEM's verdict), when there is none
};

std::string report_markdown(const std::string& case_name, const DemStageReport& dem, const calibration::BedData& bed,
                            const calibration::Calibration& cal, const calibration::Comparison& cmp,
                            const SteadyReport& steady, const std::vector<StageTime>& times,
                            const std::vector<std::string>& plots);
Json summary_json(const calibration::BedData& bed, const calibration::Calibration& cal,
                  const calibration::Comparison& cmp, const SteadyReport& steady, const std::vector<StageTime>& times);

}  // namespace granseg::app::pipeline
