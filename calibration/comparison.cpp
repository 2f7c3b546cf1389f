#include "calibration/comparison.hpp"

#include "calibration/held_out.hpp"
#include "calibration/profile_peak.hpp"
#include "calibration/realisation_spread.hpp"
#include "calibration/trend_statistics.hpp"
#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "continuum/output.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::calibration {

std::vector<std::pair<const char*, double>> scalar_scores(const LawComparison& law) {
  return {{"rms_last", law.rms_last},
          {"si_rms", law.si_rms},
          {"si_max", law.si_max},
          {"heldout_rms", law.heldout_rms},
          {"heldout_rms_free_run", law.heldout_rms_free},
          {"persistence_rms", law.persistence_rms},
          {"skill", law.skill},
          {"skill_free_run", law.skill_free},
          {"dSI_dem", law.dSI_dem},
          {"dSI_model", law.dSI_model},
          {"dSI_relative_error", law.dSI_error},
          {"dSI_dem_endpoints", law.dSI_dem_endpoints},
          {"dSI_model_endpoints", law.dSI_model_endpoints},
          {"aic_fit_window", law.aic},
          {"skill_standard_error", law.skill_se},
          {"dSI_dem_standard_error", law.dSI_dem_se},
          {"dSI_model_standard_error", law.dSI_model_se},
          {"dSI_relative_error_standard_error", law.dSI_error_se}};
}

Comparison compare_predictions(const BedData& bed, const std::vector<PredictionCandidate>& laws,
                               std::size_t fit_records) {
  Comparison cmp;
  const std::size_t records = bed.records();
  if (laws.empty()) throw RunError("no candidate law to compare");
  if (fit_records < 2 || fit_records + 1 > records)
    throw InputError(bed.source + ": the fit window holds " + std::to_string(fit_records) + " of " +
                     std::to_string(records) + " records; the comparison needs at least 2 in it and 1 after it");
  cmp.fit_records = fit_records;
  cmp.fit_end_time = bed.times[fit_records - 1];
  cmp.drift = kinematic_drift(bed, fit_records);
  const std::size_t from = fit_records - 1;
  const continuum::Grid grid = continuum::make_grid(laws.front().spec.grid, laws.front().spec.H);
  const std::size_t n = grid.size();
  cmp.z = grid.centres;
  for (std::size_t k = 0; k < records; ++k) {
    const auto row = bed_profile_on_cells(bed, k, grid.centres);
    cmp.dem_c.insert(cmp.dem_c.end(), row.begin(), row.end());
    cmp.dem_SI.push_back(continuum::segregation_index(grid, row.data()).SI);
  }
  const auto dem_row = [&](std::size_t k) { return cmp.dem_c.data() + k * n; };
  cmp.dem_bottom_peak =
      has_bottom_peak(cmp.z, std::vector<double>(dem_row(records - 1), dem_row(records - 1) + n), laws.front().spec.H);

  // The floor over the held-out records only (the fit-end record is where every forecast starts).
  cmp.noise_floor_rms =
      records - from >= 3 ? straight_line_residual_rms(bed.times, cmp.dem_c, n, from + 1, records - 1) : 0.0;
  const double held = static_cast<double>(records - 1 - from);
  const HeldOutTarget target = held_out_target(grid, bed.times, cmp.dem_c, from);

  for (const auto& candidate : laws) {
    if (candidate.spec.grid.cells != laws.front().spec.grid.cells || candidate.spec.H != laws.front().spec.H)
      throw RunError("law '" + candidate.name + "' is not on the grid of '" + laws.front().name + "'");
    LawComparison law;
    law.name = candidate.name;
    law.aic = candidate.aic;
    const continuum::ContinuumResult free = predict(candidate.spec, bed, 0, records - 1);
    const continuum::ContinuumResult forecast = predict(candidate.spec, bed, from, records - 1);
    if (free.records() != records || forecast.records() != records - from)
      throw RunError("continuum run of '" + candidate.name + "' stopped before the last DEM time");
    continuum::check_finite(free);
    continuum::check_finite(forecast);
    double si2 = 0.0, held_free_sq = 0.0;
    for (std::size_t k = 0; k < records; ++k) {
      law.c.insert(law.c.end(), free.profile(k), free.profile(k) + n);
      law.rms.push_back(profile_rms_difference(free.profile(k), dem_row(k), n));
      law.SI.push_back(free.SI[k]);
      const double dsi = free.SI[k] - cmp.dem_SI[k];
      si2 += dsi * dsi;
      law.si_max = std::max(law.si_max, std::abs(dsi));
      if (k > from) held_free_sq += law.rms.back() * law.rms.back();
    }
    const HeldOutScores scores = held_out_scores(target, forecast);
    law.rms_last = law.rms.back();
    law.si_rms = std::sqrt(si2 / static_cast<double>(records));
    law.heldout_rms = scores.forecast_rms;
    law.heldout_rms_free = std::sqrt(held_free_sq / held);
    law.persistence_rms = scores.persistence_rms;
    law.skill = scores.skill;
    law.skill_free = scores.persistence_rms > 0 ? 1 - law.heldout_rms_free / scores.persistence_rms : 0.0;
    law.dSI_dem = scores.dSI_dem;
    law.dSI_model = scores.dSI_model;
    law.dSI_dem_endpoints = cmp.dem_SI.back() - cmp.dem_SI[from];
    law.dSI_model_endpoints = forecast.SI.back() - forecast.SI.front();
    law.dSI_error = scores.dSI_error;
    law.bottom_peak = has_bottom_peak(cmp.z, free.final_profile(), candidate.spec.H);
    cmp.laws.push_back(std::move(law));
  }
  const double persistence = cmp.laws.front().persistence_rms;
  cmp.skill_ceiling = persistence > 0 ? 1 - cmp.noise_floor_rms / persistence : 0.0;
  add_realisation_spread(bed, laws, cmp);
  return cmp;
}

}  // namespace granseg::calibration
