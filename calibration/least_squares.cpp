#include "calibration/least_squares.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <sstream>

namespace granseg::calibration {

namespace {

using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Vector = Eigen::VectorXd;

std::string format(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

// Covariance (J^T J)^-1 s^2 from the weighted Jacobian, through the SVD so that a rank-deficient
// J yields a finite matrix and a tiny reciprocal condition instead of garbage.
void fill_covariance(FitResult& fit, const Matrix& J, double& reciprocal_condition) {
  const std::size_t p = fit.parameters.size();
  fit.covariance.assign(p * p, 0.0);
  if (J.rows() == 0 || p == 0) {
    reciprocal_condition = 0.0;
    return;
  }
  Eigen::JacobiSVD<Matrix> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Vector& s = svd.singularValues();
  const double smax = s.size() ? s(0) : 0.0;
  const double smin = s.size() ? s(s.size() - 1) : 0.0;
  reciprocal_condition = smax > 0.0 ? smin / smax : 0.0;
  const double dof = static_cast<double>(fit.n) - static_cast<double>(p);
  const double s2 = dof > 0 ? fit.rss / dof : std::numeric_limits<double>::infinity();
  const Matrix& V = svd.matrixV();
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) {
      double sum = 0.0;
      for (Eigen::Index k = 0; k < s.size(); ++k)
        if (s(k) > smax * 1e-14)
          sum += V(a, k) * V(b, k) / (s(k) * s(k));
        else
          sum = std::numeric_limits<double>::infinity();
      fit.covariance[a * p + b] = sum * s2;
    }
  for (std::size_t a = 0; a < p; ++a) fit.parameters[a].standard_error = std::sqrt(fit.covariance[a * p + a]);
}

std::vector<FittedParameter> named(const std::vector<std::string>& names, const std::vector<std::string>& units) {
  if (units.size() != names.size()) throw std::invalid_argument("fit: names and units differ in length");
  std::vector<FittedParameter> out(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) {
    out[k].name = names[k];
    out[k].unit = units[k];
  }
  return out;
}

struct GslCall {
  const ResidualFunction* residual;
  std::size_t p;
  std::vector<double> b;
  std::vector<double> r;
  std::string failure;
  const ResidualJacobianFunction* jacobian = nullptr;
  std::vector<double> J;  // n x p row-major
};

int gsl_residual(const gsl_vector* x, void* data, gsl_vector* f) {
  auto& call = *static_cast<GslCall*>(data);
  try {
    for (std::size_t k = 0; k < call.p; ++k) call.b[k] = gsl_vector_get(x, k);
    (*call.residual)(call.b, call.r);
    for (std::size_t i = 0; i < call.r.size(); ++i) {
      if (!std::isfinite(call.r[i])) return GSL_EBADFUNC;
      gsl_vector_set(f, i, call.r[i]);
    }
    return GSL_SUCCESS;
  } catch (const std::exception& e) {
    call.failure = e.what();
    return GSL_EBADFUNC;
  }
}

int gsl_jacobian(const gsl_vector* x, void* data, gsl_matrix* J) {
  auto& call = *static_cast<GslCall*>(data);
  try {
    for (std::size_t k = 0; k < call.p; ++k) call.b[k] = gsl_vector_get(x, k);
    (*call.jacobian)(call.b, call.r, call.J);
    const std::size_t n = call.r.size();
    if (call.J.size() != n * call.p) throw RunError("the model's Jacobian has the wrong size");
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < call.p; ++k) {
        const double v = call.J[i * call.p + k];
        if (!std::isfinite(v)) return GSL_EBADFUNC;
        gsl_matrix_set(J, i, k, v);
      }
    return GSL_SUCCESS;
  } catch (const std::exception& e) {
    call.failure = e.what();
    return GSL_EBADFUNC;
  }
}

}  // namespace

const FittedParameter& FitResult::operator[](const std::string& name) const {
  for (const auto& p : parameters)
    if (p.name == name) return p;
  throw std::out_of_range("fit \"" + model + "\" has no parameter \"" + name + "\"");
}

nlohmann::json FitResult::to_json() const {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : parameters) {
    params[p.name] = {{"value", p.value}, {"standard_error", p.standard_error}, {"unit", p.unit}};
    if (std::isfinite(p.realisation_error)) params[p.name]["realisation_standard_error"] = p.realisation_error;
  }
  nlohmann::json names = nlohmann::json::array();
  for (const auto& p : parameters) names.push_back(p.name);
  nlohmann::json cov = nlohmann::json::array();
  for (std::size_t a = 0; a < size(); ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t b = 0; b < size(); ++b) row.push_back(finite_or_null(covariance[a * size() + b]));
    cov.push_back(row);
  }
  if (!identifiable)
    for (auto& [key, entry] : params.items()) {
      entry["value"] = finite_or_null(entry["value"].get<double>());
      entry["standard_error"] = finite_or_null(entry["standard_error"].get<double>());
    }
  return {{"model", model},
          {"parameters", params},
          {"parameter_order", names},
          {"covariance", cov},
          {"quality",
           {{"n", n},
            {"rss", finite_or_null(rss)},
            {"r_squared", finite_or_null(r_squared)},
            {"aic", finite_or_null(aic)},
            {"identifiable", identifiable},
            {"reason", reason}}}};
}

double akaike(double rss, std::size_t n, std::size_t p) {
  const double nn = static_cast<double>(n);
  // A perfect fit has rss = 0; the floor keeps the criterion finite and still ranks it first.
  return nn * std::log(std::max(rss, 1e-300) / nn) + 2.0 * static_cast<double>(p);
}

void judge_identifiability(FitResult& fit, double reciprocal_condition, const FitOptions& options) {
  fit.identifiable = false;
  const std::size_t p = fit.parameters.size();
  if (fit.n <= p) {
    fit.reason = "too few samples: " + std::to_string(fit.n) + " data points for " + std::to_string(p) + " parameters";
    return;
  }
  for (const auto& par : fit.parameters)
    if (!std::isfinite(par.value)) {
      fit.reason = "parameter " + par.name + " is not finite";
      return;
    }
  if (!(reciprocal_condition >= options.min_reciprocal_condition)) {
    fit.reason = "flat residual: the data do not constrain every parameter (reciprocal condition " +
                 format(reciprocal_condition) + ")";
    return;
  }
  for (const auto& par : fit.parameters) {
    if (!std::isfinite(par.standard_error)) {
      fit.reason = "standard error of " + par.name + " is not finite";
      return;
    }
    bool may_vanish = false;
    for (const auto& name : options.may_vanish) may_vanish = may_vanish || name == par.name;
    if (!may_vanish && par.standard_error > options.max_relative_error * std::abs(par.value)) {
      fit.reason = "huge error: " + par.name + " = " + format(par.value) + " +- " + format(par.standard_error) +
                   " is not determined by the data";
      return;
    }
  }
  fit.identifiable = true;
  fit.reason.clear();
}

FitResult linear_fit(const std::vector<double>& X, const std::vector<double>& y, const std::vector<double>& w,
                     const std::vector<std::string>& names, const std::vector<std::string>& units,
                     const std::string& model, const FitOptions& options) {
  const std::size_t p = names.size();
  const std::size_t n = y.size();
  if (X.size() != n * p) throw std::invalid_argument("linear_fit: X is not n x p");
  if (!w.empty() && w.size() != n) throw std::invalid_argument("linear_fit: weights differ in length");
  FitResult fit;
  fit.model = model;
  fit.parameters = named(names, units);
  fit.n = n;
  if (n == 0 || p == 0) {
    judge_identifiability(fit, 0.0, options);
    return fit;
  }
  Matrix A(n, p);
  Vector b(n);
  double wsum = 0.0, wy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    const double sw = std::sqrt(wi);
    for (std::size_t k = 0; k < p; ++k) A(i, k) = sw * X[i * p + k];
    b(i) = sw * y[i];
    wsum += wi;
    wy += wi * y[i];
  }
  const Eigen::ColPivHouseholderQR<Matrix> qr(A);
  const Vector beta = qr.solve(b);
  for (std::size_t k = 0; k < p; ++k) fit.parameters[k].value = beta(k);
  const Vector r = b - A * beta;
  fit.rss = r.squaredNorm();
  const double ymean = wsum > 0 ? wy / wsum : 0.0;
  double tss = 0.0;
  for (std::size_t i = 0; i < n; ++i) tss += (w.empty() ? 1.0 : w[i]) * (y[i] - ymean) * (y[i] - ymean);
  fit.r_squared = tss > 0 ? 1.0 - fit.rss / tss : 0.0;
  fit.aic = akaike(fit.rss, n, p);
  double rcond = 0.0;
  fill_covariance(fit, A, rcond);
  judge_identifiability(fit, rcond, options);
  return fit;
}

FitResult nonlinear_fit(const ResidualFunction& residual, std::size_t n, const std::vector<double>& b0,
                        const std::vector<std::string>& names, const std::vector<std::string>& units,
                        const std::string& model, const NonlinearOptions& options) {
  return nonlinear_fit(residual, ResidualJacobianFunction(), n, b0, names, units, model, options);
}

FitResult nonlinear_fit(const ResidualFunction& residual, const ResidualJacobianFunction& jacobian, std::size_t n,
                        const std::vector<double>& b0, const std::vector<std::string>& names,
                        const std::vector<std::string>& units, const std::string& model,
                        const NonlinearOptions& options) {
  const std::size_t p = b0.size();
  if (names.size() != p) throw std::invalid_argument("nonlinear_fit: names and start differ in length");
  FitResult fit;
  fit.model = model;
  fit.parameters = named(names, units);
  fit.n = n;
  for (std::size_t k = 0; k < p; ++k) fit.parameters[k].value = b0[k];
  if (n <= p) {
    judge_identifiability(fit, 0.0, options);
    return fit;
  }

  GslCall call{&residual, p, b0, std::vector<double>(n), {}, jacobian ? &jacobian : nullptr, {}};
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = gsl_residual;
  fdf.df = jacobian ? gsl_jacobian : nullptr;  // nullptr: finite differences
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = p;
  fdf.params = &call;
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  params.trs = gsl_multifit_nlinear_trs_lm;
  params.h_df = options.fd_step;
  // Central differences: with a noisy model (fd_step well above the noise) the forward
  // difference's O(h) error bends the step in a correlated valley and the driver stalls.
  params.fdtype = GSL_MULTIFIT_NLINEAR_CTRDIFF;
  gsl_multifit_nlinear_workspace* work = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p);
  if (!work) throw RunError("nonlinear_fit: gsl_multifit_nlinear_alloc failed");
  gsl_vector* x = gsl_vector_alloc(p);
  for (std::size_t k = 0; k < p; ++k) gsl_vector_set(x, k, b0[k]);
  gsl_error_handler_t* previous = gsl_set_error_handler_off();
  int status = gsl_multifit_nlinear_init(x, &fdf, work);
  int info = 0;
  if (status == GSL_SUCCESS)
    status = gsl_multifit_nlinear_driver(options.max_iterations, options.x_tolerance, options.g_tolerance,
                                         options.f_tolerance, nullptr, nullptr, &info, work);
  gsl_set_error_handler(previous);
  std::vector<double> best(p);
  const gsl_vector* pos = gsl_multifit_nlinear_position(work);
  for (std::size_t k = 0; k < p; ++k) best[k] = gsl_vector_get(pos, k);
  gsl_vector_free(x);
  gsl_multifit_nlinear_free(work);

  for (std::size_t k = 0; k < p; ++k) fit.parameters[k].value = best[k];
  // A trust-region step that cannot evaluate the model is rejected; if that is all the fit
  // ever did, the failure is the answer.
  const bool stuck_on_failure = status == GSL_ENOPROG && !call.failure.empty();
  if ((status != GSL_SUCCESS && status != GSL_EMAXITER && status != GSL_ENOPROG) || stuck_on_failure) {
    fit.identifiable = false;
    fit.reason = call.failure.empty() ? std::string("fit failed: ") + gsl_strerror(status)
                                      : "model evaluation failed: " + call.failure;
    fit.rss = std::numeric_limits<double>::quiet_NaN();
    fit.covariance.assign(p * p, std::numeric_limits<double>::quiet_NaN());
    return fit;
  }

  // Residual and Jacobian at the optimum for the covariance: the model's own, or central differences.
  std::vector<double> r(n), rp(n), rm(n);
  Matrix J(n, p);
  try {
    if (jacobian) {
      std::vector<double> Jrows;
      jacobian(best, r, Jrows);
      if (r.size() != n || Jrows.size() != n * p) throw RunError("the model's Jacobian has the wrong size");
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < p; ++k) J(i, k) = Jrows[i * p + k];
    } else {
      residual(best, r);
      for (std::size_t k = 0; k < p; ++k) {
        const double h = options.jacobian_step * std::max(std::abs(best[k]), 1.0);
        auto bp = best, bm = best;
        bp[k] += h;
        bm[k] -= h;
        residual(bp, rp);
        residual(bm, rm);
        for (std::size_t i = 0; i < n; ++i) J(i, k) = (rp[i] - rm[i]) / (2.0 * h);
      }
    }
  } catch (const std::exception& e) {
    fit.identifiable = false;
    fit.reason = std::string("model evaluation failed next to the optimum: ") + e.what();
    fit.rss = std::numeric_limits<double>::quiet_NaN();
    fit.covariance.assign(p * p, std::numeric_limits<double>::quiet_NaN());
    return fit;
  }
  fit.rss = 0.0;
  for (double v : r) fit.rss += v * v;
  fit.r_squared = options.total_sum_of_squares > 0 ? 1.0 - fit.rss / options.total_sum_of_squares : 0.0;
  fit.aic = akaike(fit.rss, n, p);
  double rcond = 0.0;
  fill_covariance(fit, J, rcond);
  // At a least-squares optimum the Gauss-Newton step J^+ r vanishes; a driver that stopped
  // because trial steps kept failing (or stalled in a narrow valley) is not there. The step in
  // standard errors says how far: a tenth of one is finite-difference noise, more is a stop short.
  {
    const Vector step = J.colPivHouseholderQr().solve(Eigen::Map<const Vector>(r.data(), n));
    for (std::size_t k = 0; k < p; ++k) {
      const double se = fit.parameters[k].standard_error;
      if (std::isfinite(se) && se > 0 && std::abs(step(k)) > options.converged_step * se) {
        fit.identifiable = false;
        fit.stopped_short = true;
        fit.reason = "not converged: the optimum lies " + format(std::abs(step(k)) / se) +
                     " standard errors away along " + fit.parameters[k].name +
                     (call.failure.empty() ? std::string()
                                           : " (model evaluation failed at trial parameters: " + call.failure + ")");
        return fit;
      }
    }
  }
  judge_identifiability(fit, rcond, options);
  if (fit.identifiable && status == GSL_EMAXITER) {
    fit.identifiable = false;
    fit.reason = "no convergence in " + std::to_string(options.max_iterations) + " iterations";
  }
  return fit;
}

}  // namespace granseg::calibration
