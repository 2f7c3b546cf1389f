#include "calibration/realisation_spread.hpp"

#include "calibration/held_out.hpp"
#include "calibration/jackknife.hpp"
#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "continuum/output.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace granseg::calibration {

void add_realisation_spread(const BedData& bed, const std::vector<PredictionCandidate>& laws, Comparison& cmp) {
  const std::size_t members = bed.member_c.size();
  cmp.realisations = std::max<std::size_t>(members, 1);
  if (members < 3) return;
  const std::size_t records = bed.records(), nb = bed.bins(), from = cmp.fit_records - 1;
  for (const auto& m : bed.member_c)
    if (m.size() != records * nb)
      throw RunError(bed.source + ": a realisation's C_L does not match the ensemble's records");
  const continuum::Grid grid = continuum::make_grid(laws.front().spec.grid, laws.front().spec.H);
  const std::size_t n = grid.size();

  // Leave-one-out values [law][member] of each law's scores, [member] of the DEM's dSI.
  const std::size_t L = laws.size();
  std::vector<std::vector<double>> skill(L), dSI_model(L), dSI_error(L);
  std::vector<double> dSI_dem;
  BedData others = bed;
  others.member_c.clear();
  for (std::size_t j = 0; j < members; ++j) {
    others.c = leave_one_out_c(bed, j);
    std::vector<double> dem_c;
    dem_c.reserve(records * n);
    for (std::size_t k = 0; k < records; ++k) {
      const std::vector<double> row = bed_profile_on_cells(others, k, grid.centres);
      dem_c.insert(dem_c.end(), row.begin(), row.end());
    }
    const HeldOutTarget target = held_out_target(grid, bed.times, dem_c, from);
    dSI_dem.push_back(target.dSI_dem);
    for (std::size_t l = 0; l < L; ++l) {
      const continuum::ContinuumResult forecast = predict(laws[l].spec, others, from, records - 1);
      if (forecast.records() != records - from)
        throw RunError("continuum run of '" + laws[l].name + "' without realisation " + std::to_string(j + 1) +
                       " stopped before the last DEM time");
      continuum::check_finite(forecast);
      const HeldOutScores s = held_out_scores(target, forecast);
      skill[l].push_back(s.skill);
      dSI_model[l].push_back(s.dSI_model);
      dSI_error[l].push_back(s.dSI_error);
    }
  }
  const double dSI_dem_se = jackknife_standard_error(dSI_dem);
  for (std::size_t l = 0; l < L; ++l) {
    LawComparison& law = cmp.laws[l];
    law.skill_se = jackknife_standard_error(skill[l]);
    law.dSI_dem_se = dSI_dem_se;
    law.dSI_model_se = jackknife_standard_error(dSI_model[l]);
    law.dSI_error_se = jackknife_standard_error(dSI_error[l]);
  }
}

}  // namespace granseg::calibration
