// The analytic tridiagonal Jacobian against central finite differences of the right-hand side,
// for every segregation and diffusion term of the registry, with and without the factors.
#include "case_helpers.hpp"
#include "continuum/model.hpp"
#include "continuum/terms.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::continuum {
namespace {

using testing::rich_case;

TermSpec default_term(const std::vector<ParameterInfo>& parameters, double d_S, double R, double required) {
  TermSpec term;
  for (const auto& p : parameters) term.parameters.push_back(p.default_value ? p.default_value(d_S, R) : required);
  return term;
}

// Max over entries of |analytic - finite difference| / max(|analytic| of the row, tiny).
// With eps = 1e-6 the central difference is exact to O(eps^2) = 1e-12 and loses
// eps_machine |rhs| / eps ~ 1e-10 of the row to round-off: 0.8-2.9e-10 measured, so
// jacobian_tolerance is a few times that.
constexpr double jacobian_tolerance = 1e-9;

double jacobian_mismatch(const ContinuumCase& spec, std::uint32_t seed) {
  const DiscreteModel model(spec);
  const std::size_t n = model.size();
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> uniform(0.02, 0.98);
  std::vector<double> c(n);
  for (auto& x : c) x = uniform(random);
  std::vector<double> lower(n), diag(n), upper(n), plus(n), minus(n);
  model.jacobian(c.data(), lower.data(), diag.data(), upper.data());
  double worst = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const double eps = 1e-6;
    std::vector<double> cp = c, cm = c;
    cp[j] += eps;
    cm[j] -= eps;
    model.rhs(cp.data(), plus.data());
    model.rhs(cm.data(), minus.data());
    for (std::size_t i = (j > 0 ? j - 1 : 0); i <= std::min(n - 1, j + 1); ++i) {
      const double fd = (plus[i] - minus[i]) / (2 * eps);
      const double analytic = i == j ? diag[i] : (i + 1 == j ? upper[i] : lower[i]);
      const double scale = std::max({std::fabs(diag[i]), std::fabs(lower[i]), std::fabs(upper[i]), 1e-300});
      worst = std::max(worst, std::fabs(analytic - fd) / scale);
    }
  }
  return worst;
}

TEST(Jacobian, MatchesFiniteDifferencesForEverySegregationTerm) {
  for (const auto& info : segregation_terms()) {
    for (int variant = 0; variant < 4; ++variant) {
      ContinuumCase spec = rich_case();
      spec.segregation = {default_term(info.parameters, spec.d_S, spec.R, 0.05)};
      spec.segregation[0].name = info.name;
      if (variant & 1) spec.d_mean.reset();  // concentration-weighted dbar
      if (variant & 2) spec.factors.asymmetry_alpha = 0.6;
      if (variant == 3) spec.factors.pressure_reference = 4.0;
      EXPECT_LT(jacobian_mismatch(spec, 7u + variant), jacobian_tolerance) << info.name << " variant " << variant;
    }
  }
}

TEST(Jacobian, MatchesFiniteDifferencesForEveryDiffusionTerm) {
  for (const auto& info : diffusion_terms()) {
    for (int variant = 0; variant < 2; ++variant) {
      ContinuumCase spec = rich_case();
      spec.diffusion = default_term(info.parameters, spec.d_S, spec.R, 0.3);
      spec.diffusion.name = info.name;
      spec.segregation.push_back({"kinematic", {0.1, 0.2}});
      if (variant) {
        spec.d_mean.reset();
        spec.factors.asymmetry_alpha = 0.3;
      }
      EXPECT_LT(jacobian_mismatch(spec, 11u + variant), jacobian_tolerance) << info.name << " variant " << variant;
    }
  }
}

// The exponentially fitted coefficients switch to the upwind limit at large cell Peclet number;
// the Jacobian must stay right on both sides and at D = 0.
TEST(Jacobian, MatchesAtHighPecletAndWithoutDiffusion) {
  for (const double S : {1.0, 30.0, 3000.0}) {
    ContinuumCase spec = rich_case();
    spec.segregation[0].parameters = {S};
    spec.d_mean.reset();
    spec.factors.asymmetry_alpha = 0.5;
    EXPECT_LT(jacobian_mismatch(spec, 3u), jacobian_tolerance) << "S = " << S;
  }
  ContinuumCase spec = rich_case();
  spec.kinematics.temperature = TemperatureSpec{TemperatureSpec::Kind::table, 1, 1, {{0, 25}, {0, 0}}};
  spec.diffusion = {"temperature", {0.5}};
  spec.factors.asymmetry_alpha = 0.5;
  EXPECT_LT(jacobian_mismatch(spec, 5u), jacobian_tolerance) << "D = 0";
}

}  // namespace
}  // namespace granseg::continuum
