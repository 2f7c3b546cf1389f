#pragma once
// A closure file turned back into runnable predictions for a DEM data set: the base continuum
// case (the closure's kinematic tables, its diffusion, H, R, d_S) and, for every candidate law the
// file stores, that law's terms with its values. This is what `granseg compare` runs.
//
// Where the pieces come from, in order of preference:
//  - fits/continuum (written by `granseg run` and `granseg calibrate` on a granseg DEM file): the
//    runnable block of the preferred law, so the diffusion actually used (including the published
//    A when the MSD fit failed) is taken over unchanged; else the closure's own kinematics and
//    diffusion blocks (closure_continuum_terms, e.g. a closure fitted from LAMMPS dumps);
//  - the candidates: fits/candidates (inverse fits; `values_used` when present, which are what the
//    run predicted with), else fits/local_segregation (local regressions), else the closure's
//    segregation law alone. A candidate without finite values is skipped with its reason.
// Grid cells and solver tolerances come from the case's report settings.
//
// Mismatches are InputErrors naming the closure key: a closure fitted for another R or d_S, for a
// wall speed U other than the DEM's (when the closure records it), or for a bed height more
// than 10 % off the DEM's.
#include "calibration/bed_calibration.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/prediction.hpp"
#include "common/json_input.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

// The largest relative difference between the closure's H and the DEM bed's H that compare
// accepts: two runs of one scene settle to slightly different heights, another scene does not.
constexpr double closure_height_tolerance = 0.1;

struct ClosurePredictions {
  std::string preferred;                        // the closure's segregation law
  std::vector<PredictionCandidate> candidates;  // in the order of segregation_law_names() (or settings.candidates)
  std::vector<std::string> skipped;             // "law: reason"
  std::string candidates_from;                  // "fits/candidates", "fits/local_segregation" or "segregation"
};

// `closure` must already be validated (read_closure_file); `origin` names it in messages.
ClosurePredictions predictions_from_closure(const Json& closure, const std::string& origin, const BedData& bed,
                                            const BedCalibrationSettings& settings);

}  // namespace granseg::calibration
