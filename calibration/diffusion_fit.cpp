#include "calibration/diffusion_fit.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::calibration {

namespace {

// Moments of the displacements of one (bin, lag, species).
struct Moments {
  double count = 0, sum = 0, sum2 = 0, tau = 0;
  void add(double dz, double t) {
    count += 1;
    sum += dz;
    sum2 += dz * dz;
    tau += t;
  }
  double mean() const { return sum / count; }
  double variance() const { return count > 1 ? (sum2 - sum * sum / count) / (count - 1) : 0.0; }
};

void check_settings(const std::vector<dem::Frame>& frames, const DiffusionSettings& s) {
  if (frames.size() < 2) throw InputError("diffusion: need at least 2 frames, got " + std::to_string(frames.size()));
  if (!(s.z_hi > s.z_lo)) throw InputError("diffusion: z range must have z_hi > z_lo");
  if (s.bins < 1) throw InputError("diffusion: need at least 1 bin");
  if (s.lags.empty()) throw InputError("diffusion: no lag given");
  if (s.intercept && s.lags.size() < 3)
    throw InputError("diffusion: fitting var = 2 D tau + b needs at least 3 lags, got " +
                     std::to_string(s.lags.size()));
  for (std::size_t k = 0; k < s.lags.size(); ++k) {
    if (s.lags[k] < 1 || s.lags[k] >= frames.size())
      throw InputError("diffusion: lag " + std::to_string(s.lags[k]) + " frames is outside [1, " +
                       std::to_string(frames.size() - 1) + "]");
    if (k > 0 && s.lags[k] <= s.lags[k - 1]) throw InputError("diffusion: lags must increase");
  }
  check_frame_series(frames, "diffusion");
}

}  // namespace

void check_frame_series(std::span<const dem::Frame> frames, const std::string& what) {
  for (std::size_t k = 1; k < frames.size(); ++k) {
    if (frames[k].id != frames[0].id)
      throw InputError(what + ": frame " + std::to_string(k) + " (t = " + format_number(frames[k].time) +
                       ") holds other particles than frame 0");
    if (!(frames[k].time > frames[k - 1].time))
      throw InputError(what + ": frame times must increase (frame " + std::to_string(k) + ")");
  }
}

namespace {

constexpr std::size_t jackknife_groups = 10;

FitOptions options_for_bins() {
  FitOptions options;
  options.may_vanish = {"b"};
  return options;
}

// The drift-free variance of the displacements of one bin and lag: each species about its own
// mean, because the species drift apart when they segregate. Moments of all groups but `skip`.
// Without drift removal: the raw mean square of the displacements.
struct PooledWindow {
  double count = 0, variance = 0, tau = 0;
};

PooledWindow pool(const std::vector<Moments>& m, std::size_t cell, std::size_t cells, std::size_t skip,
                  bool remove_drift) {
  Moments s, L;
  for (std::size_t g = 0; g < jackknife_groups; ++g) {
    if (g == skip) continue;
    const Moments& a = m[(g * cells + cell) * 2];
    const Moments& b = m[(g * cells + cell) * 2 + 1];
    s.count += a.count, s.sum += a.sum, s.sum2 += a.sum2, s.tau += a.tau;
    L.count += b.count, L.sum += b.sum, L.sum2 += b.sum2, L.tau += b.tau;
  }
  PooledWindow w;
  w.count = s.count + L.count;
  if (w.count <= 0) return w;
  w.tau = (s.tau + L.tau) / w.count;
  if (!remove_drift) {
    w.variance = (s.sum2 + L.sum2) / w.count;
    return w;
  }
  const double dof = std::max(1.0, w.count - (s.count > 1) - (L.count > 1));
  w.variance =
      ((s.count > 1 ? (s.count - 1) * s.variance() : 0.0) + (L.count > 1 ? (L.count - 1) * L.variance() : 0.0)) / dof;
  return w;
}

// var = 2 D tau (+ b) over the lags of one bin. A sample variance scatters by 2 var^2 / (n - 1)
// for Gaussian displacements and var grows like tau, so the weights come from the model, not
// from the noisy var itself (which would bias D low).
FitResult fit_bin(const std::vector<PooledWindow>& windows, const DiffusionSettings& settings) {
  std::vector<double> X, y, w;
  for (const auto& win : windows) {
    if (win.count < 2) continue;
    X.push_back(2.0 * win.tau);
    if (settings.intercept) X.push_back(1.0);
    y.push_back(win.variance);
    w.push_back((win.count - 1) / (2.0 * win.tau * win.tau));
  }
  std::vector<std::string> names{"D"}, units{"d_S^2 sqrt(g/d_S)"};
  if (settings.intercept) {
    names.push_back("b");
    units.push_back("d_S^2");
  }
  return linear_fit(X, y, w, names, units, settings.intercept ? "var(dz) = 2 D tau + b" : "var(dz) = 2 D tau",
                    options_for_bins());
}

}  // namespace

DiffusionProfile measure_diffusion(const std::vector<dem::Frame>& frames, const DiffusionSettings& settings) {
  check_settings(frames, settings);
  const std::size_t nb = settings.bins, nl = settings.lags.size(), cells = nb * nl;
  const double width = (settings.z_hi - settings.z_lo) / static_cast<double>(nb);
  // [jackknife group][bin][lag][species 0 small, 1 large]; particles are grouped by index, so
  // the error of D covers the correlation between overlapping windows and between lags.
  std::vector<Moments> m(jackknife_groups * cells * 2);
  std::vector<double> drift_sum(nb * 2, 0.0), drift_tau(nb * 2, 0.0);
  const auto& first = frames.front();
  for (std::size_t l = 0; l < nl; ++l) {
    const std::size_t lag = settings.lags[l];
    const std::size_t origins = frames.size() - lag;
    const std::size_t stride =
        settings.max_origins > 0 && origins > settings.max_origins ? origins / settings.max_origins : 1;
    for (std::size_t k = 0; k + lag < frames.size(); k += stride) {
      const auto& a = frames[k];
      const auto& b = frames[k + lag];
      const double tau = b.time - a.time;
      for (std::size_t i = 0; i < first.size(); ++i) {
        if (a.species[i] == dem::Species::wall) continue;
        const double u = (a.z[i] - settings.z_lo) / width;
        if (u < 0 || u >= static_cast<double>(nb)) continue;
        const auto bin = static_cast<std::size_t>(u);
        const std::size_t sp = a.species[i] == dem::Species::large ? 1 : 0;
        const std::size_t g = i % jackknife_groups;
        m[(g * cells + bin * nl + l) * 2 + sp].add(b.z[i] - a.z[i], tau);
        if (l == nl - 1) {
          drift_sum[bin * 2 + sp] += b.z[i] - a.z[i];
          drift_tau[bin * 2 + sp] += tau;
        }
      }
    }
  }

  DiffusionProfile out;
  out.z.resize(nb);
  out.D.assign(nb, 0.0);
  out.D_error.assign(nb, 0.0);
  out.drift_L.assign(nb, 0.0);
  out.drift_S.assign(nb, 0.0);
  out.identifiable.assign(nb, false);
  out.samples.assign(nb, 0);
  out.fits.resize(nb);
  for (std::size_t bin = 0; bin < nb; ++bin) {
    out.z[bin] = settings.z_lo + (static_cast<double>(bin) + 0.5) * width;
    if (drift_tau[bin * 2] > 0) out.drift_S[bin] = drift_sum[bin * 2] / drift_tau[bin * 2];
    if (drift_tau[bin * 2 + 1] > 0) out.drift_L[bin] = drift_sum[bin * 2 + 1] / drift_tau[bin * 2 + 1];
    std::vector<PooledWindow> all(nl);
    bool enough = true;
    for (std::size_t l = 0; l < nl; ++l) {
      all[l] = pool(m, bin * nl + l, cells, jackknife_groups, settings.remove_drift);
      out.samples[bin] += static_cast<std::size_t>(all[l].count);
      enough = enough && all[l].count >= static_cast<double>(settings.min_samples);
    }
    FitResult fit = fit_bin(all, settings);
    if (!enough) {
      fit.identifiable = false;
      fit.reason = "too few samples: fewer than " + std::to_string(settings.min_samples) + " displacements at some lag";
    }
    if (fit.identifiable) {
      // Delete-one-group jackknife of D.
      std::vector<double> D_g(jackknife_groups);
      double mean = 0;
      for (std::size_t g = 0; g < jackknife_groups; ++g) {
        std::vector<PooledWindow> part(nl);
        for (std::size_t l = 0; l < nl; ++l) part[l] = pool(m, bin * nl + l, cells, g, settings.remove_drift);
        D_g[g] = fit_bin(part, settings).value("D");
        mean += D_g[g] / jackknife_groups;
      }
      double ss = 0;
      for (double d : D_g) ss += (d - mean) * (d - mean);
      const double G = static_cast<double>(jackknife_groups);
      const double se = std::sqrt((G - 1.0) / G * ss);
      const double scale = fit.error("D") > 0 ? se / fit.error("D") : 0.0;
      const std::size_t p = fit.size();
      for (std::size_t a = 0; a < p; ++a) {
        fit.covariance[a * p] *= scale;
        fit.covariance[a] *= scale;
      }
      fit.parameters[0].standard_error = se;
      judge_identifiability(fit, 1.0, options_for_bins());
    }
    if (fit.identifiable && !(fit.value("D") > 0)) {
      fit.identifiable = false;
      fit.reason = "mean-square displacement does not grow with the lag";
    }
    if (fit.identifiable) {
      out.D[bin] = fit.value("D");
      out.D_error[bin] = fit.error("D");
      out.identifiable[bin] = true;
    }
    out.fits[bin] = std::move(fit);
  }
  return out;
}

namespace {

// D on the columns' linear combination over the identifiable bins where the first column (the
// law's regressor) is positive, weighted by 1 / D_error^2.
FitResult fit_columns(const DiffusionProfile& profile, const std::vector<std::vector<double>>& columns,
                      const std::vector<std::string>& names, const std::vector<std::string>& units,
                      const std::string& model) {
  std::vector<double> X, y, w;
  for (std::size_t k = 0; k < profile.z.size(); ++k) {
    if (!profile.identifiable[k] || !(columns.front()[k] > 0) || !(profile.D_error[k] > 0)) continue;
    for (const auto& column : columns) X.push_back(column[k]);
    y.push_back(profile.D[k]);
    w.push_back(1.0 / (profile.D_error[k] * profile.D_error[k]));
  }
  return linear_fit(X, y, w, names, units, model);
}

FitResult fit_proportional(const DiffusionProfile& profile, const std::vector<double>& regressor,
                           const std::string& name, const std::string& unit, const std::string& model) {
  return fit_columns(profile, {regressor}, {name}, {unit}, model);
}

// D = K x (1 - beta c), linear in (K, E = K beta): D = K x - E x c. The fit of (K, E) is mapped
// to (K, beta) with the delta method; beta must lie in the term's range [0, 0.95] (a D that rises
// with c, or one that would vanish in a large-grain layer, is not this law).
FitResult fit_with_composition(const DiffusionProfile& profile, const std::vector<double>& regressor,
                               const std::vector<double>& c, const std::string& name, const std::string& model) {
  std::vector<double> minus_xc(regressor.size());
  for (std::size_t k = 0; k < regressor.size(); ++k) minus_xc[k] = -regressor[k] * c[k];
  FitResult fit = fit_columns(profile, {regressor, minus_xc}, {name, "K_beta"}, {"1", "1"}, model);
  if (fit.size() != 2) return fit;
  // The fit judged E = K beta; its reason speaks of beta.
  for (auto at = fit.reason.find("K_beta"); at != std::string::npos; at = fit.reason.find("K_beta"))
    fit.reason.replace(at, 6, "beta");
  const double K = fit.parameters[0].value, E = fit.parameters[1].value;
  if (!(K > 0)) {
    fit.identifiable = false;
    if (fit.reason.empty()) fit.reason = "the coefficient at c = 0 is not positive";
  }
  const double beta = K != 0.0 ? E / K : 0.0;
  // Jacobian of (K, beta) by (K, E).
  const double J[2][2] = {{1.0, 0.0}, {K != 0.0 ? -E / (K * K) : 0.0, K != 0.0 ? 1.0 / K : 0.0}};
  const std::vector<double> C = fit.covariance;
  std::vector<double> mapped(4, 0.0);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) mapped[a * 2 + b] += J[a][i] * C[i * 2 + j] * J[b][j];
  fit.covariance = mapped;
  fit.parameters[1] = {"beta", "1", beta, std::sqrt(std::max(mapped[3], 0.0))};
  if (fit.identifiable && !(beta >= 0.0 && beta <= 0.95)) {
    fit.identifiable = false;
    fit.reason = "beta = " + std::to_string(beta) + " is outside [0, 0.95]";
  }
  return fit;
}

}  // namespace

double corrected_aic(const FitResult& fit) {
  const double n = static_cast<double>(fit.n), k = static_cast<double>(fit.size());
  return n - k - 1.0 > 0.0 ? fit.aic + 2.0 * k * (k + 1.0) / (n - k - 1.0) : HUGE_VAL;
}

std::vector<std::pair<std::string, const FitResult*>> DiffusionLawFits::all() const {
  return {{"shear_rate", &shear_rate},
          {"temperature", &temperature},
          {"shear_rate_composition", &shear_rate_composition},
          {"temperature_composition", &temperature_composition}};
}

const FitResult& DiffusionLawFits::of(const std::string& law) const {
  for (const auto& [name, fit] : all())
    if (name == law) return *fit;
  throw RunError("diffusion laws: no fit named '" + law + "'");
}

nlohmann::json DiffusionLawFits::to_json() const {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, fit] : all()) out["diffusion_" + name] = fit->to_json();
  return out;
}

DiffusionLawFits fit_diffusion_laws(const DiffusionProfile& profile, const std::vector<double>& gdot,
                                    const std::vector<double>& T, const std::vector<double>& dbar,
                                    const std::vector<double>& c, bool with_composition) {
  const std::size_t n = profile.z.size();
  if (gdot.size() != n || dbar.size() != n || c.size() != n || (!T.empty() && T.size() != n))
    throw InputError("diffusion laws: gdot, T, dbar and c must have one value per diffusion bin (" + std::to_string(n) +
                     ")");
  DiffusionLawFits out;
  std::vector<double> x_shear(n), x_temp(n);
  for (std::size_t k = 0; k < n; ++k) {
    x_shear[k] = gdot[k] * dbar[k] * dbar[k];
    x_temp[k] = T.empty() ? 0.0 : dbar[k] * std::sqrt(std::max(T[k], 0.0));
  }
  out.shear_rate = fit_proportional(profile, x_shear, "A", "1", "D = A gdot dbar^2");
  out.shear_rate_composition = fit_with_composition(profile, x_shear, c, "A", "D = A gdot dbar^2 (1 - beta c)");
  if (!T.empty()) {
    out.temperature = fit_proportional(profile, x_temp, "B", "1", "D = B dbar sqrt(T)");
    out.temperature_composition = fit_with_composition(profile, x_temp, c, "B", "D = B dbar sqrt(T) (1 - beta c)");
  } else {
    out.temperature.model = "D = B dbar sqrt(T)";
    out.temperature_composition.model = "D = B dbar sqrt(T) (1 - beta c)";
    out.temperature.reason = out.temperature_composition.reason = "no temperature profile";
  }
  // By the small-sample AIC: a profile has 6-10 bins, where the plain AIC's penalty of 2 per
  // parameter lets beta fit the scatter of a D that does not depend on c.
  double best = HUGE_VAL;
  for (const auto& [name, fit] : out.all()) {
    const double criterion = corrected_aic(*fit);
    const bool eligible = with_composition || fit->size() == 1;
    if (eligible && fit->identifiable && criterion < best) {
      best = criterion;
      out.preferred = name;
    }
  }
  return out;
}

}  // namespace granseg::calibration
