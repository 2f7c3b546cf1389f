#include "calibration/realisation_spread.hpp"

#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "continuum/output.hpp"

#include <cmath>

namespace granseg::calibration {

double jackknife_standard_error(const std::vector<double>& leave_one_out) {
  const double N = static_cast<double>(leave_one_out.size());
  if (leave_one_out.size() < 2) return std::nan("");
  double mean = 0.0;
  for (double v : leave_one_out) mean += v;
  mean /= N;
  double ss = 0.0;
  for (double v : leave_one_out) ss += (v - mean) * (v - mean);
  return std::sqrt((N - 1.0) / N * ss);
}

void add_realisation_spread(const BedData& bed, const std::vector<PredictionLaw>& laws, Comparison& cmp) {
  const std::size_t members = bed.member_c.size();
  cmp.realisations = std::max<std::size_t>(members, 1);
  if (members < 3) return;
  const std::size_t records = bed.records(), nb = bed.bins(), from = cmp.fit_records - 1;
  for (const auto& m : bed.member_c)
    if (m.size() != records * nb) throw RunError(bed.source + ": a realisation's C_L does not match the ensemble's records");
  const continuum::Grid grid = continuum::make_grid(laws.front().spec.grid, laws.front().spec.H);
  const std::size_t n = grid.size();

  // Leave-one-out values [law][member] of each score.
  const std::size_t L = laws.size();
  std::vector<std::vector<double>> skill(L), dSI_dem(L), dSI_model(L), dSI_error(L);
  BedData others = bed;
  others.member_c.clear();
  const double rest = static_cast<double>(members - 1);
  for (std::size_t j = 0; j < members; ++j) {
    for (std::size_t v = 0; v < records * nb; ++v) {
      double sum = 0.0;
      for (std::size_t m = 0; m < members; ++m)
        if (m != j) sum += bed.member_c[m][v];
      others.c[v] = sum / rest;
    }
    std::vector<double> dem_c;
    dem_c.reserve(records * n);
    for (std::size_t k = 0; k < records; ++k) {
      const std::vector<double> row = bed_profile_on_cells(others, k, grid.centres);
      dem_c.insert(dem_c.end(), row.begin(), row.end());
    }
    for (std::size_t l = 0; l < L; ++l) {
      const continuum::ContinuumResult forecast = predict(laws[l].spec, others, from, records - 1);
      if (forecast.records() != records - from)
        throw RunError("continuum run of '" + laws[l].name + "' without realisation " + std::to_string(j + 1) +
                       " stopped before the last DEM time");
      continuum::check_finite(forecast);
      const HeldOutScores s = held_out_scores(grid, bed.times, dem_c, from, forecast);
      skill[l].push_back(s.skill);
      dSI_dem[l].push_back(s.dSI_dem);
      dSI_model[l].push_back(s.dSI_model);
      dSI_error[l].push_back(s.dSI_error);
    }
  }
  for (std::size_t l = 0; l < L; ++l) {
    LawComparison& law = cmp.laws[l];
    law.skill_se = jackknife_standard_error(skill[l]);
    law.dSI_dem_se = jackknife_standard_error(dSI_dem[l]);
    law.dSI_model_se = jackknife_standard_error(dSI_model[l]);
    law.dSI_error_se = jackknife_standard_error(dSI_error[l]);
  }
}

}  // namespace granseg::calibration
