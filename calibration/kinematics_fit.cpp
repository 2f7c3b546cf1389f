#include "calibration/kinematics_fit.hpp"

#include "common/errors.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::calibration {

namespace {

void check_profile(const std::vector<double>& z, const std::vector<double>& f, const char* name, bool required) {
  if (f.empty() && !required) return;
  if (f.size() != z.size())
    throw InputError(std::string("kinematic profile ") + name + ": " + std::to_string(f.size()) + " values for " +
                     std::to_string(z.size()) + " bins");
  for (std::size_t k = 0; k < f.size(); ++k)
    if (!std::isfinite(f[k]))
      throw InputError(std::string("kinematic profile ") + name + ": value at z = " + std::to_string(z[k]) +
                       " is not finite");
}

}  // namespace

std::vector<double> smoothed_derivative(const std::vector<double>& z, const std::vector<double>& f,
                                        std::size_t half_width) {
  const std::size_t n = z.size();
  std::vector<double> slope(n, 0.0);
  if (n < 2) return slope;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t h = std::max<std::size_t>(half_width, 1);
    const std::size_t first = i >= h ? i - h : 0;
    const std::size_t hi = std::min(n - 1, i + h);
    double sz = 0, sf = 0, m = 0;
    for (std::size_t k = first; k <= hi; ++k) {
      sz += z[k];
      sf += f[k];
      m += 1;
    }
    const double zm = sz / m, fm = sf / m;
    double szz = 0, szf = 0;
    for (std::size_t k = first; k <= hi; ++k) {
      szz += (z[k] - zm) * (z[k] - zm);
      szf += (z[k] - zm) * (f[k] - fm);
    }
    slope[i] = szz > 0 ? szf / szz : 0.0;
  }
  return slope;
}

FitResult fit_exponential_velocity(const std::vector<double>& z, const std::vector<double>& vx, bool with_floor,
                                   double velocity_cutoff) {
  double vmax = 0.0;
  for (double v : vx) vmax = std::max(vmax, std::abs(v));
  std::vector<double> zs, vs;
  for (std::size_t k = 0; k < z.size(); ++k)
    if (vx[k] > velocity_cutoff * vmax) {
      zs.push_back(z[k]);
      vs.push_back(vx[k]);
    }
  const std::string model = with_floor ? "v_x = v_slip exp(-z/lambda) + v_floor" : "v_x = v_slip exp(-z/lambda)";
  std::vector<std::string> names{"v_slip", "lambda"};
  std::vector<std::string> units{"sqrt(g d_S)", "d_S"};
  if (with_floor) {
    names.push_back("v_floor");
    units.push_back("sqrt(g d_S)");
  }
  // Start from the log-linear fit, which needs no start of its own.
  std::vector<double> X, y;
  for (std::size_t k = 0; k < zs.size(); ++k) {
    X.push_back(1.0);
    X.push_back(zs[k]);
    y.push_back(std::log(vs[k]));
  }
  std::vector<double> b0{vmax > 0 ? vmax : 1.0, 3.0};
  if (zs.size() >= 3) {
    const FitResult loglin = linear_fit(X, y, {}, {"ln_v", "slope"}, {"", ""}, "ln v = ln_v + slope z");
    if (std::isfinite(loglin.value("slope")) && loglin.value("slope") < 0) {
      b0[0] = std::exp(loglin.value("ln_v"));
      b0[1] = -1.0 / loglin.value("slope");
    }
  }
  if (with_floor) b0.push_back(0.0);
  double mean = 0.0;
  for (double v : vs) mean += v;
  mean /= std::max<std::size_t>(vs.size(), 1);
  NonlinearOptions options;
  for (double v : vs) options.total_sum_of_squares += (v - mean) * (v - mean);
  options.may_vanish = {"v_floor"};
  const auto residual = [&](const std::vector<double>& b, std::vector<double>& r) {
    for (std::size_t k = 0; k < zs.size(); ++k)
      r[k] = vs[k] - (b[0] * std::exp(-zs[k] / b[1]) + (with_floor ? b[2] : 0.0));
  };
  FitResult fit = nonlinear_fit(residual, zs.size(), b0, names, units, model, options);
  if (fit.identifiable && !(fit.value("lambda") > 0)) {
    fit.identifiable = false;
    fit.reason = "velocity does not decay with height (lambda <= 0)";
  }
  return fit;
}

FitResult fit_temperature_power_law(const std::vector<double>& gdot, const std::vector<double>& T, double cutoff) {
  double gmax = 0.0;
  for (double g : gdot) gmax = std::max(gmax, g);
  std::vector<double> X, y;
  for (std::size_t k = 0; k < gdot.size() && k < T.size(); ++k)
    if (gdot[k] > 0 && gdot[k] > cutoff * gmax && T[k] > 0) {
      X.push_back(1.0);
      X.push_back(std::log(gdot[k]));
      y.push_back(std::log(T[k]));
    }
  FitOptions options;
  options.may_vanish = {"ln_a"};
  FitResult loglog = linear_fit(X, y, {}, {"ln_a", "n"}, {"", "1"}, "T = a gdot^n", options);
  // Report a rather than ln a; its error by the delta method.
  FitResult fit = loglog;
  const double a = std::exp(loglog.value("ln_a"));
  fit.parameters[0] = {"a", "g d_S (per (sqrt(g/d_S))^n)", a, a * loglog.error("ln_a")};
  fit.covariance[0] *= a * a;
  fit.covariance[1] *= a;
  fit.covariance[2] *= a;
  return fit;
}

KinematicsFit fit_kinematics(const KinematicProfiles& profiles, const KinematicsFitSettings& settings) {
  const auto& z = profiles.z;
  if (z.size() < 2) throw InputError("kinematic profiles: need at least 2 bins, got " + std::to_string(z.size()));
  for (std::size_t k = 1; k < z.size(); ++k)
    if (!(z[k] > z[k - 1])) throw InputError("kinematic profiles: bin centres z must increase");
  check_profile(z, profiles.vx, "v_x", true);
  check_profile(z, profiles.T, "T", false);
  check_profile(z, profiles.p, "p", false);
  check_profile(z, profiles.phi, "phi", false);
  check_profile(z, profiles.shear_rate, "shear_rate", false);

  KinematicsFit out;
  out.velocity = fit_exponential_velocity(z, profiles.vx, false, settings.velocity_cutoff);
  out.velocity_floor = fit_exponential_velocity(z, profiles.vx, true, settings.velocity_cutoff);
  out.floor_preferred = out.velocity_floor.identifiable && out.velocity_floor.aic < out.velocity.aic;

  // The shear rate is -dv_x/dz (v_x falls with height): smoothed slope, floored so that the
  // creep zone keeps a small positive rate instead of noise of either sign.
  const double spacing = (z.back() - z.front()) / static_cast<double>(z.size() - 1);
  const auto half_width = static_cast<std::size_t>(std::max(1.0, std::round(settings.smoothing_half_length / spacing)));
  const std::vector<double> slope = smoothed_derivative(z, profiles.vx, half_width);
  out.shear_rate_measured = {z, {}};
  double gmax = 0.0;
  for (double s : slope) {
    out.shear_rate_measured.value.push_back(-s);
    gmax = std::max(gmax, -s);
  }
  if (!(gmax > 0)) throw InputError("kinematic profiles: v_x does not decrease with height anywhere (no shear)");
  out.shear_rate = {z, {}};
  for (double g : out.shear_rate_measured.value)
    out.shear_rate.value.push_back(std::max(g, settings.shear_rate_floor_fraction * gmax));

  if (!profiles.T.empty()) {
    out.temperature = {z, profiles.T};
    out.temperature_law =
        fit_temperature_power_law(out.shear_rate_measured.value, profiles.T, settings.power_law_cutoff);
  }
  if (!profiles.p.empty()) out.pressure = {z, profiles.p};
  if (!profiles.phi.empty()) out.solid_fraction = {z, profiles.phi};
  return out;
}

}  // namespace granseg::calibration
