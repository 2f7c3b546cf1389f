#include "calibration/steady_band.hpp"

#include "calibration/bed_calibration.hpp"
#include "calibration/kinematics_fit.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace granseg::calibration {

WeightedSpread weighted_spread(const std::vector<std::vector<double>>& profiles, const std::vector<double>& weights) {
  if (profiles.empty() || profiles.size() != weights.size())
    throw std::invalid_argument("weighted_spread: one weight per profile, at least one profile");
  double total = 0.0;
  for (double w : weights) {
    if (!(w >= 0.0) || !std::isfinite(w))
      throw std::invalid_argument("weighted_spread: a weight is negative or not finite");
    total += w;
  }
  if (!(total > 0.0)) throw std::invalid_argument("weighted_spread: all weights are zero");
  const std::size_t n = profiles.front().size();
  WeightedSpread out{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  for (std::size_t j = 0; j < profiles.size(); ++j) {
    if (profiles[j].size() != n) throw std::invalid_argument("weighted_spread: profiles of different lengths");
    for (std::size_t i = 0; i < n; ++i) out.mean[i] += weights[j] / total * profiles[j][i];
  }
  for (std::size_t j = 0; j < profiles.size(); ++j)
    for (std::size_t i = 0; i < n; ++i) {
      const double d = profiles[j][i] - out.mean[i];
      out.sd[i] += weights[j] / total * d * d;
    }
  for (double& s : out.sd) s = std::sqrt(s);
  return out;
}

std::vector<double> combined_band(const std::vector<double>& parameter_band, const std::vector<double>& law_sd,
                                  const std::vector<double>& drift) {
  const std::size_t n = std::max({parameter_band.size(), law_sd.size(), drift.size()});
  for (const auto* part : {&parameter_band, &law_sd, &drift})
    if (!part->empty() && part->size() != n) throw std::invalid_argument("combined_band: parts of different lengths");
  const auto at = [](const std::vector<double>& v, std::size_t i) { return v.empty() ? 0.0 : v[i]; };
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double p = at(parameter_band, i), l = 2.0 * at(law_sd, i), d = at(drift, i);
    out[i] = std::sqrt(p * p + l * l + d * d);
  }
  return out;
}

double band_coverage(const std::vector<double>& model, const std::vector<double>& dem,
                     const std::vector<double>& band) {
  if (model.size() != dem.size() || band.size() != dem.size() || dem.empty())
    throw std::invalid_argument("band_coverage: model, DEM and band of different lengths");
  std::size_t inside = 0;
  for (std::size_t i = 0; i < dem.size(); ++i)
    if (std::fabs(model[i] - dem[i]) <= band[i]) ++inside;
  return static_cast<double>(inside) / static_cast<double>(dem.size());
}

std::optional<continuum::KinematicsSpec> steady_window_kinematics(const DemSteadyState& dem, double H,
                                                                  const continuum::KinematicsSpec& fit) {
  const auto mean_of = [&](const char* name) -> const std::vector<double>* {
    for (const SteadyField& f : dem.fields)
      if (f.name == name && f.mean.size() == dem.z.size()) return &f.mean;
    return nullptr;
  };
  const auto *vx = mean_of("vx"), *T = mean_of("T"), *p = mean_of("p"), *phi = mean_of("phi");
  const auto* gdot = mean_of("shear_rate");
  if (!vx || !T || !p || !phi || !gdot || !fit.shear_rate || !fit.temperature || !fit.pressure || !fit.solid_fraction ||
      dem.z.size() < 3)
    return std::nullopt;
  // The same steps as the calibration's base case (bed_calibration.cpp): the smoothed, floored
  // shear rate of the velocity profile, and T, p, phi as measured.
  KinematicProfiles kp{dem.z, *vx, *T, *p, *phi, *gdot};
  const KinematicsFit k = fit_kinematics(kp);
  continuum::KinematicsSpec out = fit;
  out.shear_rate->kind = continuum::ShearRateSpec::Kind::table;
  out.shear_rate->table = bed_table(dem.z, k.shear_rate.value, H, 0.0, 1e300);
  out.temperature->kind = continuum::TemperatureSpec::Kind::table;
  out.temperature->table = bed_table(dem.z, *T, H, 0.0, 1e300);
  out.pressure->kind = continuum::PressureSpec::Kind::table;
  out.pressure->table = bed_table(dem.z, *p, H, 0.0, 1e300);
  out.solid_fraction->kind = continuum::SolidFractionSpec::Kind::table;
  out.solid_fraction->table = bed_table(dem.z, *phi, H, 0.05, 0.95);
  return out;
}

}  // namespace granseg::calibration
