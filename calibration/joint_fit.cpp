#include "calibration/joint_fit.hpp"

#include "calibration/segregation_laws.hpp"
#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

namespace granseg::calibration {

namespace {

// A model's parameters: the velocity-scale parameters first (s; or one S per R; or s and b),
// then the law's other parameters, shared by every mixture.
struct Parameterisation {
  JointModel model = JointModel::s_ln_R;
  const SegregationLaw* law = nullptr;
  std::vector<std::string> names, units;
  std::vector<ParameterDomain> domains;
  std::vector<double> start;   // natural variables
  std::vector<double> ratios;  // S_per_R: the R of each S, in order
  std::size_t scale_count = 0;

  // The law's values for a mixture at (R, M); none where the model has no S for this R.
  std::optional<std::vector<double>> values(double R, double M, const std::vector<double>& g) const {
    std::vector<double> v(law->parameters.size());
    switch (model) {
      case JointModel::s_ln_R:
        v[0] = g[0] * std::log(R);
        break;
      case JointModel::s_ln_R_M:
        v[0] = g[0] * std::log(R) * std::pow(M, g[1]);
        break;
      case JointModel::S_per_R: {
        const auto it = std::find_if(ratios.begin(), ratios.end(), [&](double r) { return same_ratio(r, R); });
        if (it == ratios.end()) return std::nullopt;
        v[0] = g[static_cast<std::size_t>(it - ratios.begin())];
        break;
      }
    }
    for (std::size_t k = 1; k < v.size(); ++k) v[k] = g[scale_count + k - 1];
    return v;
  }
  void add(const std::string& name, const std::string& unit, ParameterDomain domain, double value) {
    names.push_back(name);
    units.push_back(unit);
    domains.push_back(domain);
    start.push_back(value);
  }
};

double mean_of(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

// Start values: the mixtures' own values (their inverse fits, else the published defaults)
// averaged, the scale as S / ln R where the model has s, per R for S_per_R; b starts at 0.
Parameterisation parameterise(const std::vector<JointMixture>& mixtures, JointModel model) {
  Parameterisation par;
  par.model = model;
  par.law = &find_segregation_law(mixtures.front().law, "law");
  const SegregationLaw& law = *par.law;
  std::vector<std::vector<double>> starts;
  for (const auto& m : mixtures) starts.push_back(m.start ? *m.start : law_start(law, m.base.d_S, m.R));
  const LawParameter& scale = law.parameters[0];
  if (model == JointModel::S_per_R) {
    for (const auto& m : mixtures)
      if (std::none_of(par.ratios.begin(), par.ratios.end(), [&](double r) { return same_ratio(r, m.R); }))
        par.ratios.push_back(m.R);
    std::sort(par.ratios.begin(), par.ratios.end());
    for (double R : par.ratios) {
      std::vector<double> at_R;
      for (std::size_t i = 0; i < mixtures.size(); ++i)
        if (same_ratio(mixtures[i].R, R)) at_R.push_back(starts[i][0]);
      par.add(std::string(scale.name) + "(R=" + format_number(R, 6) + ")", scale.unit, scale.domain, mean_of(at_R));
    }
  } else {
    std::vector<double> per_log_ratio;
    for (std::size_t i = 0; i < mixtures.size(); ++i) per_log_ratio.push_back(starts[i][0] / std::log(mixtures[i].R));
    par.add("s", scale.unit, scale.domain, mean_of(per_log_ratio));
    if (model == JointModel::s_ln_R_M) par.add("b", "1", ParameterDomain::any, 0.0);
  }
  par.scale_count = par.names.size();
  for (std::size_t k = 1; k < law.parameters.size(); ++k) {
    std::vector<double> column;
    for (const auto& s : starts) column.push_back(s[k]);
    par.add(law.parameters[k].name, law.parameters[k].unit, law.parameters[k].domain, mean_of(column));
  }
  return par;
}

std::size_t residual_count(const std::vector<JointMixture>& mixtures) {
  std::size_t n = 0;
  for (const auto& m : mixtures) n += (m.window_records() - 1) * m.observed.bins();
  return n;
}

// Every mixture's fit-window residuals (prediction minus DEM, records 1..), mixture after mixture;
// each mixture's RSS into `rss` when given.
void joint_residuals(const std::vector<JointMixture>& mixtures, const Parameterisation& par,
                     const std::vector<double>& g, std::vector<double>& r, std::vector<double>* rss = nullptr) {
  std::size_t offset = 0;
  if (rss) rss->assign(mixtures.size(), 0.0);
  for (std::size_t j = 0; j < mixtures.size(); ++j) {
    const JointMixture& m = mixtures[j];
    const std::vector<double> values = *par.values(m.R, m.mass_ratio, g);
    const std::size_t last = m.window_records() - 1;
    const std::size_t bins = m.observed.bins();
    const std::vector<double> predicted = predict_observed(par.law->continuum_case(m.base, values), m.observed, last);
    for (std::size_t i = bins; i < (last + 1) * bins; ++i) {
      r[offset] = predicted[i] - m.observed.c[i];
      if (rss) (*rss)[j] += r[offset] * r[offset];
      ++offset;
    }
  }
}

// The least-squares fit of a parameterisation from `start` (natural variables); values and
// errors in the natural variables.
FitResult fit_parameterised(const std::vector<JointMixture>& mixtures, const Parameterisation& par,
                            const std::vector<double>& start, const JointFitSettings& settings) {
  const std::size_t p = par.names.size();
  const std::size_t n = residual_count(mixtures);
  std::vector<double> theta0(p);
  for (std::size_t k = 0; k < p; ++k) theta0[k] = to_theta(par.domains[k], start[k]);
  const auto natural = [&](const std::vector<double>& theta) {
    std::vector<double> g(p);
    for (std::size_t k = 0; k < p; ++k) g[k] = to_natural(par.domains[k], theta[k]);
    return g;
  };
  const auto residual = [&](const std::vector<double>& theta, std::vector<double>& r) {
    joint_residuals(mixtures, par, natural(theta), r);
  };
  NonlinearOptions options = settings.solver;
  // As in the inverse fit: difference steps well above the continuum's rtol noise.
  double rtol = 0.0;
  for (const auto& m : mixtures) rtol = std::max(rtol, m.base.solver.rtol);
  const double noise_step = 30.0 * std::sqrt(rtol);
  options.fd_step = std::max(options.fd_step, noise_step);
  options.jacobian_step = std::max(options.jacobian_step, noise_step);
  // Thousands of residuals from several mixtures make the standard errors small against the
  // noise of whole runs at rtol, and the driver then stops a few tenths of an error short of the
  // optimum (0.11-0.23 on the suite's three tiny mixtures; restarts stop at the same point). Half
  // an error is accepted: the values then stand within their own error of the optimum.
  options.converged_step = std::max(options.converged_step, 0.5);
  if (par.model == JointModel::s_ln_R_M) options.may_vanish.push_back("b");  // no composition effect is a result
  double mean = 0.0;
  for (const auto& m : mixtures)
    for (std::size_t i = m.observed.bins(); i < m.window_records() * m.observed.bins(); ++i)
      mean += m.observed.c[i] / static_cast<double>(n);
  options.total_sum_of_squares = 0.0;
  for (const auto& m : mixtures)
    for (std::size_t i = m.observed.bins(); i < m.window_records() * m.observed.bins(); ++i)
      options.total_sum_of_squares += (m.observed.c[i] - mean) * (m.observed.c[i] - mean);
  FitOptions judge = options;  // relative errors judged in the natural variables below
  options.max_relative_error = std::numeric_limits<double>::infinity();
  const std::string model = std::string("joint fit of ") + par.law->name + " across " +
                            std::to_string(mixtures.size()) + " mixtures: " + joint_model_formula(par.model);
  FitResult fit = nonlinear_fit(residual, n, theta0, par.names, par.units, model, options);
  std::vector<double> dv(p);
  for (std::size_t k = 0; k < p; ++k) {
    const double theta = fit.parameters[k].value;
    dv[k] = natural_derivative(par.domains[k], theta);
    fit.parameters[k].value = to_natural(par.domains[k], theta);
    fit.parameters[k].standard_error *= dv[k];
  }
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) fit.covariance[a * p + b] *= dv[a] * dv[b];
  if (fit.identifiable) judge_identifiability(fit, 1.0, judge);
  return fit;
}

bool usable(const FitResult& fit) { return joint_fit_usable(fit); }

std::vector<double> fitted_values(const FitResult& fit) {
  std::vector<double> g;
  for (const auto& p : fit.parameters) g.push_back(p.value);
  return g;
}

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// The C_L RMS of mixture m over its fit window at out.values (predicted false, with the reason,
// when the run fails).
void score_prediction(const SegregationLaw& law, const JointMixture& m, HeldOutMixture& out) {
  const std::size_t last = m.window_records() - 1;
  const std::size_t bins = m.observed.bins();
  try {
    const auto predicted = predict_observed(law.continuum_case(m.base, out.values), m.observed, last);
    double rss = 0.0;
    for (std::size_t i = bins; i < (last + 1) * bins; ++i)
      rss += (predicted[i] - m.observed.c[i]) * (predicted[i] - m.observed.c[i]);
    out.rms = std::sqrt(rss / static_cast<double>(last * bins));
    out.predicted = std::isfinite(out.rms);
    if (!out.predicted) out.reason = "the prediction is not finite";
  } catch (const RunError& e) {
    out.reason = std::string("the prediction failed: ") + e.what();
  }
}

struct TrainedPredictions {
  FitResult fit;
  std::vector<HeldOutMixture> predictions;
};

// The model fitted on `train` alone (from `from`'s values where the parameter names match), then
// every mixture of `test` predicted from its own first profile. A test mixture the model has no S
// for is reported as "no <trained> mixture at R = ..."; no fit runs when no test mixture can be
// predicted.
TrainedPredictions fit_and_predict(const std::vector<JointMixture>& train, const std::vector<JointMixture>& test,
                                   JointModel model, const FitResult* from, const JointFitSettings& settings,
                                   const std::string& trained) {
  const Parameterisation par = parameterise(train, model);
  std::vector<double> start = par.start;
  if (from)
    for (std::size_t k = 0; k < par.names.size(); ++k)
      for (const auto& fp : from->parameters)
        if (fp.name == par.names[k] && std::isfinite(fp.value)) start[k] = fp.value;
  TrainedPredictions out;
  bool any = false;
  for (const auto& m : test) {
    out.predictions.push_back({});
    out.predictions.back().mixture = m.name;
    if (par.values(m.R, m.mass_ratio, start))
      any = true;
    else
      out.predictions.back().reason = "no " + trained + " mixture at R = " + format_number(m.R, 6);
  }
  if (!any) return out;
  out.fit = fit_parameterised(train, par, start, settings);
  const std::vector<double> g = fitted_values(out.fit);
  for (std::size_t j = 0; j < test.size(); ++j) {
    HeldOutMixture& h = out.predictions[j];
    if (!h.reason.empty()) continue;
    if (!usable(out.fit)) {
      h.reason = "the fit on the " + trained + " mixtures is not identifiable: " + out.fit.reason;
      continue;
    }
    h.values = *par.values(test[j].R, test[j].mass_ratio, g);
    score_prediction(*par.law, test[j], h);
  }
  return out;
}

// sqrt(mean rms^2) over the predicted mixtures, and their count.
std::pair<double, std::size_t> pooled_rms(const std::vector<HeldOutMixture>& predictions) {
  double sum = 0.0;
  std::size_t count = 0;
  for (const auto& h : predictions)
    if (h.predicted) {
      ++count;
      sum += h.rms * h.rms;
    }
  return {count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0, count};
}

Json predictions_json(const std::string& law_name, const std::vector<HeldOutMixture>& predictions) {
  const SegregationLaw& law = find_segregation_law(law_name, "law");
  Json out = Json::array();
  for (const auto& h : predictions) {
    Json entry = {{"name", h.mixture}, {"predicted", h.predicted}};
    if (h.predicted) {
      entry["rms"] = h.rms;
      Json values = Json::object();
      for (std::size_t k = 0; k < law.parameters.size(); ++k) values[law.parameters[k].name] = h.values[k];
      entry["values"] = values;
    } else {
      entry["reason"] = h.reason;
    }
    out.push_back(entry);
  }
  return out;
}

}  // namespace

// Whether a fit's values can be scored (held out, transferred, compared by AIC): identifiable, or
// stopped short of the optimum with finite values. The errors of a joint fit treat its tens of
// thousands of residuals as independent, while C_L(z, t) is correlated over z and t, so they are
// far too small: on the paper's six mixtures the driver stops 0.55-2.2 of them short, a 0.4-1.2 %
// change of s, far inside the 20-50 % by which one case's S varies between realisations
// (bed_calibration.hpp). Scoring the values where the driver stopped measures what is reported;
// the fit's status stays in its quality block.
bool joint_fit_usable(const FitResult& fit) {
  if (fit.identifiable) return true;
  if (!fit.stopped_short || !std::isfinite(fit.rss)) return false;
  for (const auto& p : fit.parameters)
    if (!std::isfinite(p.value) || !std::isfinite(p.standard_error)) return false;
  return true;
}

const std::vector<JointModel>& joint_models() {
  static const std::vector<JointModel> models = {JointModel::s_ln_R, JointModel::S_per_R, JointModel::s_ln_R_M};
  return models;
}

const char* joint_model_name(JointModel model) {
  switch (model) {
    case JointModel::s_ln_R:
      return "s_ln_R";
    case JointModel::S_per_R:
      return "S_per_R";
    case JointModel::s_ln_R_M:
      return "s_ln_R_M";
  }
  return "?";
}

const char* joint_model_formula(JointModel model) {
  switch (model) {
    case JointModel::s_ln_R:
      return "S = s ln R, the other parameters shared";
    case JointModel::S_per_R:
      return "one S per R, the other parameters shared";
    case JointModel::s_ln_R_M:
      return "S = s ln R M^b, the other parameters shared";
  }
  return "?";
}

JointFit fit_joint(const std::vector<JointMixture>& mixtures, JointModel model, const JointFitSettings& settings) {
  check_poolable(mixtures);
  const Parameterisation par = parameterise(mixtures, model);
  JointFit out;
  out.model = model;
  out.law = par.law->name;
  out.fit = fit_parameterised(mixtures, par, par.start, settings);
  const std::vector<double> g = fitted_values(out.fit);
  for (const auto& m : mixtures) {
    out.mixtures.push_back(m.name);
    out.mixture_values.push_back(*par.values(m.R, m.mass_ratio, g));
  }
  out.rms = std::numeric_limits<double>::quiet_NaN();  // written as null unless the fit ran
  if (all_finite(g)) {
    try {
      std::vector<double> r(residual_count(mixtures)), rss;
      joint_residuals(mixtures, par, g, r, &rss);
      for (std::size_t j = 0; j < mixtures.size(); ++j) {
        const auto& m = mixtures[j];
        out.mixture_rms.push_back(
            std::sqrt(rss[j] / static_cast<double>((m.window_records() - 1) * m.observed.bins())));
      }
      out.rms = std::sqrt(out.fit.rss / static_cast<double>(r.size()));
    } catch (const RunError& e) {
      out.fit.identifiable = false;
      out.fit.stopped_short = false;
      out.fit.reason = std::string("the run at the fitted values failed: ") + e.what();
      out.mixture_rms.clear();
    }
  }
  if (!usable(out.fit) || !settings.held_out) return out;
  for (std::size_t j = 0; j < mixtures.size(); ++j) {
    std::vector<JointMixture> others;
    for (std::size_t i = 0; i < mixtures.size(); ++i)
      if (i != j) others.push_back(mixtures[i]);
    auto trained = fit_and_predict(others, {mixtures[j]}, model, &out.fit, settings, "other");
    out.held_out.push_back(std::move(trained.predictions.front()));
  }
  std::tie(out.held_out_rms, out.held_out_count) = pooled_rms(out.held_out);
  return out;
}

std::vector<JointFit> fit_joint_models(const std::vector<JointMixture>& mixtures, const JointFitSettings& settings) {
  check_poolable(mixtures);
  std::vector<JointFit> fits;
  for (JointModel model : joint_models()) fits.push_back(fit_joint(mixtures, model, settings));
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : fits)
    if (usable(f.fit)) best = std::min(best, f.fit.aic);
  for (auto& f : fits)
    f.delta_aic = usable(f.fit) && std::isfinite(best) ? f.fit.aic - best : std::numeric_limits<double>::infinity();
  return fits;
}

Json JointFit::to_json() const {
  const SegregationLaw& l = find_segregation_law(law, "law");
  Json per_mixture = Json::array();
  for (std::size_t j = 0; j < mixtures.size(); ++j) {
    Json values = Json::object();
    for (std::size_t k = 0; k < l.parameters.size(); ++k)
      values[l.parameters[k].name] = finite_or_null(mixture_values[j][k]);
    Json entry = {{"name", mixtures[j]}, {"values", values}};
    if (j < mixture_rms.size()) entry["rms"] = finite_or_null(mixture_rms[j]);
    per_mixture.push_back(entry);
  }
  Json out = {{"model", joint_model_name(model)},
              {"formula", joint_model_formula(model)},
              {"law", law},
              {"fit", fit.to_json()},
              {"rms", finite_or_null(rms)},
              {"delta_aic", finite_or_null(delta_aic)},
              {"mixtures", per_mixture}};
  if (!held_out.empty())
    out["held_out"] = {{"count", held_out_count},
                       {"rms", held_out_count > 0 ? Json(held_out_rms) : Json(nullptr)},
                       {"mixtures", predictions_json(law, held_out)}};
  return out;
}

JointTransfer transfer_joint(const std::vector<JointMixture>& train, const std::vector<JointMixture>& test,
                             JointModel model, const JointFitSettings& settings) {
  if (train.empty() || test.empty())
    throw InputError("joint transfer: need training and predicted mixtures, got " + std::to_string(train.size()) +
                     " and " + std::to_string(test.size()));
  std::vector<JointMixture> all = train;
  all.insert(all.end(), test.begin(), test.end());
  check_poolable(all);
  JointTransfer out;
  out.model = model;
  out.law = train.front().law;
  for (const auto& m : train) out.train.push_back(m.name);
  auto trained = fit_and_predict(train, test, model, nullptr, settings, "training");
  out.fit = std::move(trained.fit);
  out.predictions = std::move(trained.predictions);
  std::tie(out.rms, out.count) = pooled_rms(out.predictions);
  return out;
}

Json JointTransfer::to_json() const {
  Json out = {{"model", joint_model_name(model)},
              {"formula", joint_model_formula(model)},
              {"law", law},
              {"train", train},
              {"count", count},
              {"rms", count > 0 ? Json(rms) : Json(nullptr)},
              {"mixtures", predictions_json(law, predictions)}};
  if (!fit.parameters.empty()) out["fit"] = fit.to_json();
  return out;
}

}  // namespace granseg::calibration
