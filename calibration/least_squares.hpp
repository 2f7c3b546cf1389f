#pragma once
// The one fitting core every calibration fit uses: weighted linear least squares (Eigen, via a
// rank-revealing QR) and nonlinear least squares (GSL multifit_nlinear, Levenberg-Marquardt with
// finite-difference Jacobians). Both return a FitResult: values, standard errors from
// (J^T W J)^-1 s^2, covariance, R^2, AIC, n, and an `identifiable` verdict with its reason. A fit
// the data cannot determine (too few samples, a flat residual, errors as large as the values,
// non-finite numbers) says so instead of returning numbers that look fine.
#include <nlohmann/json.hpp>

#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace granseg::calibration {

struct FittedParameter {
  std::string name;
  std::string unit;
  double value = 0.0;
  double standard_error = 0.0;
  // Delete-one jackknife error over the realisations of an ensemble (bed_calibration.hpp); NaN,
  // and not written, when unknown.
  double realisation_error = std::numeric_limits<double>::quiet_NaN();
};

struct FitResult {
  std::string model;  // e.g. "v_x = v_slip exp(-z/lambda)"
  std::vector<FittedParameter> parameters;
  std::vector<double> covariance;  // [p][p] row-major
  std::size_t n = 0;               // data points
  double rss = 0.0;                // weighted residual sum of squares
  double r_squared = 0.0;
  double aic = 0.0;  // n ln(rss/n) + 2p
  bool identifiable = false;
  std::string reason;  // why not identifiable (empty when it is)
  // Not identifiable only because the driver stopped short of the optimum (the last Gauss-Newton
  // step exceeds converged_step errors); values, errors and rss are those where it stopped.
  bool stopped_short = false;

  std::size_t size() const { return parameters.size(); }
  const FittedParameter& operator[](const std::string& name) const;
  double value(const std::string& name) const { return (*this)[name].value; }
  double error(const std::string& name) const { return (*this)[name].standard_error; }
  nlohmann::json to_json() const;
};

struct FitOptions {
  // A parameter whose standard error exceeds this multiple of |value| is "not determined".
  double max_relative_error = 1.0;
  // Reciprocal condition number of the (weighted) Jacobian below which the residual is "flat"
  // in some direction.
  double min_reciprocal_condition = 1e-10;
  // Parameters whose relative error is not judged (allowed to be consistent with zero).
  std::vector<std::string> may_vanish;
};

// y ~ X b with weights w (1/sigma^2; empty = all 1). X is n x p row-major.
FitResult linear_fit(const std::vector<double>& X, const std::vector<double>& y, const std::vector<double>& w,
                     const std::vector<std::string>& names, const std::vector<std::string>& units,
                     const std::string& model, const FitOptions& options = {});

// A residual function fills r (size n) at parameters b (size p); it may throw RunError, which the
// fit reports as a failed evaluation. Residuals must already be weighted (r_i = (y_i - f_i)/sigma_i).
using ResidualFunction = std::function<void(const std::vector<double>& b, std::vector<double>& r)>;

// The residual and its Jacobian J_ik = dr_i/db_k (n x p, row-major) at b, for models that know
// their derivatives (the inverse fit's CVODES sensitivities). May throw RunError like the residual.
using ResidualJacobianFunction =
    std::function<void(const std::vector<double>& b, std::vector<double>& r, std::vector<double>& J)>;

struct NonlinearOptions : FitOptions {
  std::size_t max_iterations = 200;
  double x_tolerance = 1e-8;
  double g_tolerance = 1e-10;
  double f_tolerance = 1e-12;
  // Relative step of the finite-difference Jacobian (GSL's default is sqrt(eps)).
  double fd_step = 1.4901161193847656e-08;
  // Step of the central-difference Jacobian at the optimum (for the covariance), relative to
  // max(|b|, 1). A model with solver noise (an ODE run at rtol) needs both steps well above it.
  double jacobian_step = 1.5e-6;
  // The fit has converged when the Gauss-Newton step left at its end is below this many standard
  // errors along every parameter (a tenth: finite-difference noise of an exact model).
  double converged_step = 0.1;
  // Total sum of squares of the data for R^2 (0: R^2 not reported, stays 0).
  double total_sum_of_squares = 0.0;
};

// Levenberg-Marquardt from b0. n is the residual count.
FitResult nonlinear_fit(const ResidualFunction& residual, std::size_t n, const std::vector<double>& b0,
                        const std::vector<std::string>& names, const std::vector<std::string>& units,
                        const std::string& model, const NonlinearOptions& options = {});
// The same fit with the model's own Jacobian: Levenberg-Marquardt's steps and the covariance at
// the optimum use `jacobian` instead of differences of `residual` (fd_step and jacobian_step are
// then unused). The residual alone still serves the trial points.
FitResult nonlinear_fit(const ResidualFunction& residual, const ResidualJacobianFunction& jacobian, std::size_t n,
                        const std::vector<double>& b0, const std::vector<std::string>& names,
                        const std::vector<std::string>& units, const std::string& model,
                        const NonlinearOptions& options = {});

// The verdict shared by both fits (exposed for tests): fills identifiable and reason.
void judge_identifiability(FitResult& fit, double reciprocal_condition, const FitOptions& options);

// Akaike's criterion for a least-squares fit of n points with p parameters.
double akaike(double rss, std::size_t n, std::size_t p);

}  // namespace granseg::calibration
