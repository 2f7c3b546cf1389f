#include "calibration/held_out.hpp"

#include "calibration/trend_statistics.hpp"

#include <cmath>

namespace granseg::calibration {

double profile_rms_difference(const double* a, const double* b, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(n));
}

HeldOutTarget held_out_target(const continuum::Grid& grid, const std::vector<double>& times,
                              const std::vector<double>& dem_c, std::size_t from) {
  const std::size_t n = grid.size();
  HeldOutTarget t;
  t.cells = n;
  t.times.assign(times.begin() + static_cast<std::ptrdiff_t>(from), times.end());
  t.dem_c.assign(dem_c.begin() + static_cast<std::ptrdiff_t>(from * n), dem_c.end());
  const auto row = [&](std::size_t k) { return t.dem_c.data() + k * n; };
  double persistence = 0.0;
  std::vector<double> SI;
  for (std::size_t k = 0; k < t.times.size(); ++k) {
    SI.push_back(continuum::segregation_index(grid, row(k)).SI);
    if (k == 0) continue;
    const double p = profile_rms_difference(row(0), row(k), n);
    persistence += p * p;
  }
  t.persistence_rms = std::sqrt(persistence / static_cast<double>(t.times.size() - 1));
  t.dSI_dem = trend_change(t.times, SI);
  return t;
}

HeldOutScores held_out_scores(const HeldOutTarget& target, const continuum::ContinuumResult& forecast) {
  const std::size_t n = target.cells;
  double forecast_sq = 0.0;
  for (std::size_t k = 1; k < target.times.size(); ++k) {
    const double e = profile_rms_difference(forecast.profile(k), target.dem_c.data() + k * n, n);
    forecast_sq += e * e;
  }
  HeldOutScores s;
  s.persistence_rms = target.persistence_rms;
  s.forecast_rms = std::sqrt(forecast_sq / static_cast<double>(target.times.size() - 1));
  s.skill = s.persistence_rms > 0 ? 1 - s.forecast_rms / s.persistence_rms : 0.0;
  s.dSI_dem = target.dSI_dem;
  s.dSI_model = trend_change(target.times, forecast.SI);
  s.dSI_error = s.dSI_dem != 0 ? std::abs(s.dSI_model - s.dSI_dem) / std::abs(s.dSI_dem) : 0.0;
  return s;
}

}  // namespace granseg::calibration
