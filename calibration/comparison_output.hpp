#pragma once
// comparison.h5, the file a comparison of candidates against the DEM is written to.
#include "calibration/comparison.hpp"
#include "calibration/dem_profiles.hpp"
#include "common/json_input.hpp"

#include <cstdint>
#include <string>

namespace granseg::calibration {

// comparison.h5: /comparison/{z,time,dx,fit_end_time,dem/{c,SI}} and, per law,
// /comparison/candidates/<law>/{c,SI,rms} and its scores (rms_last, si_rms, si_max, heldout_rms,
// heldout_rms_free_run, persistence_rms, skill, skill_free_run, dSI_dem, dSI_model,
// dSI_relative_error, dSI_dem_endpoints, dSI_model_endpoints, bottom_peak, aic when known, and
// for an ensemble skill_standard_error, dSI_dem_standard_error, dSI_model_standard_error,
// dSI_relative_error_standard_error), /comparison/dem/realisations,
// /comparison/dem/kinematic_drift/{shear_rate,velocity,temperature,solid_fraction} (those known), and
// /comparison/dem/{heldout_noise_floor_rms,skill_ceiling}. Stamped with the resolved case, seed and
// provenance; `sources` (when not empty) goes to /comparison/sources as JSON text. The caller
// makes it atomic (a temporary path).
void write_comparison_h5(const std::string& path, const BedData& bed, const Comparison& cmp,
                         const std::string& preferred, const Json& resolved_case, std::uint64_t seed,
                         const Json& sources = Json::object());

}  // namespace granseg::calibration
