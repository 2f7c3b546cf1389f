#include "calibration/inverse_fit.hpp"

#include "common/errors.hpp"
#include "common/linear_interpolation.hpp"
#include "continuum/model.hpp"
#include "continuum/solver.hpp"
#include "continuum/terms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace granseg::calibration {

namespace {

// The continuum run from observed record 0, on the observed z at the observed times of records
// [0, last]. With perturbations it also fills `derivatives` ([k][last + 1][bins]): the CVODES
// sensitivities, interpolated like the profiles (linear interpolation commutes with d/dx).
std::vector<double> predict_with(continuum::TransientSolver& solver, const continuum::ContinuumCase& base,
                                 const ObservedProfiles& data, std::size_t last, long* steps = nullptr,
                                 const std::vector<continuum::ClosurePerturbation>& perturbations = {},
                                 std::vector<double>* derivatives = nullptr) {
  if (last >= data.records() || last < 1) throw InputError("prediction: record range outside the observed records");
  continuum::ContinuumCase spec = base;
  const continuum::Grid grid = continuum::make_grid(spec.grid, spec.H);
  std::vector<double> c0(grid.size());
  double mass = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    c0[i] = std::clamp(interpolate_clamped_by_fraction(data.z, data.row(0), grid.centres[i]), 0.0, 1.0);
    mass += grid.widths[i] * c0[i];
  }
  spec.initial.kind = continuum::InitialSpec::Kind::cells;
  spec.initial.cells = c0;
  spec.c_mean = std::clamp(mass / spec.H, 1e-9, 1.0 - 1e-9);
  spec.mode = continuum::ContinuumCase::Mode::transient;
  spec.time.outputs.clear();
  for (std::size_t k = 1; k <= last; ++k) spec.time.outputs.push_back(data.times[k] - data.times[0]);
  spec.time.t_end = spec.time.outputs.back();
  spec.time.stop_tolerance = 0.0;
  const continuum::ContinuumResult result = solver.run(spec, c0, perturbations);
  if (steps) *steps = result.stats.steps;
  const std::size_t bins = data.bins();
  std::vector<double> out((last + 1) * bins);
  for (std::size_t k = 0; k <= last; ++k)
    for (std::size_t b = 0; b < bins; ++b)
      out[k * bins + b] = interpolate_clamped_by_fraction(result.z, result.profile(k), data.z[b]);
  if (derivatives) {
    derivatives->assign(perturbations.size() * (last + 1) * bins, 0.0);
    for (std::size_t j = 0; j < perturbations.size(); ++j)
      for (std::size_t k = 0; k <= last; ++k)
        for (std::size_t b = 0; b < bins; ++b)
          (*derivatives)[(j * (last + 1) + k) * bins + b] =
              interpolate_clamped_by_fraction(result.z, result.sensitivity(j, k), data.z[b]);
  }
  return out;
}

// Parameter k of the law at values v, nudged both ways, as a perturbation in the fit variable
// theta_k: the continuum then returns dc/dtheta_k. The nudge stays inside the parameter's domain;
// its size (1e-4 of the value) does not matter where the closures are linear in the parameter,
// and gives a relative error of about 1e-8 where they are not (LawParameter::linear false).
// None where v does not move with theta (a logit saturated at 0 or 1): that column of the
// Jacobian is 0.
std::optional<continuum::ClosurePerturbation> perturbation_in_theta(const continuum::ContinuumCase& base,
                                                                    const SegregationLaw& law,
                                                                    const std::vector<double>& v, std::size_t k,
                                                                    double theta) {
  const ParameterDomain domain = law.parameters[k].domain;
  const double dv_dtheta = natural_derivative(domain, theta);
  double h = domain == ParameterDomain::unit_interval ? 1e-4 * std::min(v[k], 1.0 - v[k]) : 1e-4 * std::abs(v[k]);
  if (domain == ParameterDomain::any && !(h > 0.0)) h = 1e-6;
  if (!(h > 0.0) || !(dv_dtheta > 0.0)) return std::nullopt;
  std::vector<double> up = v, down = v;
  up[k] += h;
  down[k] -= h;
  return continuum::ClosurePerturbation{law.continuum_case(base, up), law.continuum_case(base, down),
                                        2.0 * h / dv_dtheta};
}

}  // namespace

void check_observed(const ObservedProfiles& data, double H) {
  if (data.records() < 2)
    throw InputError("observed C_L(z,t): need at least 2 records, got " + std::to_string(data.records()));
  if (data.bins() < 2) throw InputError("observed C_L(z,t): need at least 2 bins, got " + std::to_string(data.bins()));
  if (data.c.size() != data.records() * data.bins())
    throw InputError("observed C_L(z,t): " + std::to_string(data.c.size()) + " values for " +
                     std::to_string(data.records()) + " records x " + std::to_string(data.bins()) + " bins");
  for (std::size_t k = 1; k < data.records(); ++k)
    if (!(data.times[k] > data.times[k - 1]))
      throw InputError("observed C_L(z,t): times must increase (record " + std::to_string(k) + ")");
  for (std::size_t b = 0; b < data.bins(); ++b) {
    if (!(data.z[b] >= 0.0 && data.z[b] <= H))
      throw InputError("observed C_L(z,t): bin centre z = " + std::to_string(data.z[b]) + " outside [0, H]");
    if (b > 0 && !(data.z[b] > data.z[b - 1])) throw InputError("observed C_L(z,t): bin centres must increase");
  }
  for (std::size_t i = 0; i < data.c.size(); ++i)
    if (!(data.c[i] >= 0.0 && data.c[i] <= 1.0))
      throw InputError("observed C_L(z,t): value " + std::to_string(data.c[i]) + " at record " +
                       std::to_string(i / data.bins()) + ", bin " + std::to_string(i % data.bins()) +
                       " outside [0, 1]");
}

std::vector<double> predict_observed(const continuum::ContinuumCase& spec, const ObservedProfiles& data,
                                     std::size_t last) {
  continuum::TransientSolver solver;
  return predict_with(solver, spec, data, last);
}

InverseFit fit_inverse(const continuum::ContinuumCase& base, const ObservedProfiles& data, const SegregationLaw& law,
                       const InverseFitSettings& settings) {
  check_observed(data, base.H);
  const std::size_t records = settings.fit_records == 0 ? data.records() : settings.fit_records;
  if (records < 2 || records > data.records())
    throw InputError("inverse fit: the fit window needs 2.." + std::to_string(data.records()) + " records, got " +
                     std::to_string(records));
  const std::size_t bins = data.bins();
  const std::size_t n = (records - 1) * bins;
  const std::size_t p = law.parameters.size();
  std::vector<double> start = settings.start ? *settings.start : law_start(law, base.d_S, base.R);
  if (start.size() != p) throw InputError(std::string("inverse fit of ") + law.name + ": wrong number of start values");
  std::vector<double> theta0(p);
  std::vector<std::string> names, units;
  for (std::size_t k = 0; k < p; ++k) {
    theta0[k] = to_theta(law.parameters[k].domain, start[k]);
    names.emplace_back(law.parameters[k].name);
    units.emplace_back(law.parameters[k].unit);
  }
  const auto natural = [&](const std::vector<double>& theta) {
    std::vector<double> v(p);
    for (std::size_t k = 0; k < p; ++k) v[k] = to_natural(law.parameters[k].domain, theta[k]);
    return v;
  };

  continuum::TransientSolver solver;
  // A trial point of the fit can land where the solve crawls: a trial alpha of the asymmetric
  // shear-rate law on the default case used up all 200000 steps before t = 5e-5, and the fit
  // took 160 s. Trials get a budget of 50 times the steps of the start point (at least 2000), so
  // such a trial fails in a fraction of a second and the fit treats it as a failed evaluation.
  continuum::ContinuumCase budgeted = base;
  long start_steps = 0;
  try {
    predict_with(solver, law.continuum_case(base, natural(theta0)), data, records - 1, &start_steps);
    budgeted.solver.max_steps = std::min(base.solver.max_steps, std::max(2000L, 50 * start_steps));
  } catch (const RunError&) {
    // the start point itself fails: the fit reports it through its first evaluation
  }
  // A trial run that fails under the budget says so, with the budget.
  const auto budgeted_run = [&](const continuum::ContinuumCase& spec,
                                const std::vector<continuum::ClosurePerturbation>& perturbations,
                                std::vector<double>* derivatives) {
    try {
      return predict_with(solver, spec, data, records - 1, nullptr, perturbations, derivatives);
    } catch (const RunError& e) {
      if (budgeted.solver.max_steps == base.solver.max_steps) throw;
      throw RunError(std::string(e.what()) + " (inverse-fit trials run with " +
                     std::to_string(budgeted.solver.max_steps) + " steps at most: 50 x the " +
                     std::to_string(start_steps) + " of the start point, at least 2000)");
    }
  };
  const auto residual = [&](const std::vector<double>& theta, std::vector<double>& r) {
    const std::vector<double> predicted = budgeted_run(law.continuum_case(budgeted, natural(theta)), {}, nullptr);
    for (std::size_t i = 0; i < n; ++i) r[i] = predicted[bins + i] - data.c[bins + i];
  };
  // The same prediction with its CVODES sensitivities: J_ik = d r_i / d theta_k.
  const auto residual_and_jacobian = [&](const std::vector<double>& theta, std::vector<double>& r,
                                         std::vector<double>& J) {
    const std::vector<double> v = natural(theta);
    const continuum::ContinuumCase spec = law.continuum_case(budgeted, v);
    std::vector<continuum::ClosurePerturbation> perturbations;
    std::vector<std::size_t> column;  // the Jacobian column of each perturbation
    for (std::size_t k = 0; k < p; ++k) {
      if (auto perturbation = perturbation_in_theta(budgeted, law, v, k, theta[k])) {
        perturbations.push_back(std::move(*perturbation));
        column.push_back(k);
      }
    }
    std::vector<double> derivatives;
    const std::vector<double> predicted = budgeted_run(spec, perturbations, &derivatives);
    r.resize(n);
    J.assign(n * p, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      r[i] = predicted[bins + i] - data.c[bins + i];
      for (std::size_t j = 0; j < column.size(); ++j) J[i * p + column[j]] = derivatives[j * records * bins + bins + i];
    }
  };
  NonlinearOptions options = settings.solver;
  // (Finite differences only.) The continuum is accurate to about rtol: finite-difference steps
  // must stand well above that noise, or the Jacobian is noise and the fit stalls where it started.
  const double noise_step = 30.0 * std::sqrt(base.solver.rtol);
  options.fd_step = std::max(options.fd_step, noise_step);
  options.jacobian_step = std::max(options.jacobian_step, noise_step);
  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) mean += data.c[bins + i] / static_cast<double>(n);
  options.total_sum_of_squares = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    options.total_sum_of_squares += (data.c[bins + i] - mean) * (data.c[bins + i] - mean);
  // Relative errors are judged in the natural variables below, not in ln or logit.
  FitOptions judge = options;
  options.max_relative_error = std::numeric_limits<double>::infinity();
  const std::string model = std::string("inverse fit of ") + law.name + " to C_L(z,t)";
  FitResult fit = settings.gradients == InverseFitSettings::Gradients::sensitivities
                      ? nonlinear_fit(residual, residual_and_jacobian, n, theta0, names, units, model, options)
                      : nonlinear_fit(residual, n, theta0, names, units, model, options);

  std::vector<double> dv(p);
  for (std::size_t k = 0; k < p; ++k) {
    const double theta = fit.parameters[k].value;
    dv[k] = natural_derivative(law.parameters[k].domain, theta);
    fit.parameters[k].value = to_natural(law.parameters[k].domain, theta);
    fit.parameters[k].standard_error *= dv[k];
  }
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) fit.covariance[a * p + b] *= dv[a] * dv[b];
  if (fit.identifiable) judge_identifiability(fit, 1.0, judge);

  InverseFit out;
  out.law = law.name;
  for (const auto& par : fit.parameters) out.values.push_back(par.value);
  out.rms = std::isfinite(fit.rss) ? std::sqrt(fit.rss / static_cast<double>(n)) : fit.rss;
  out.fit = std::move(fit);
  return out;
}

}  // namespace granseg::calibration
