// Exact steady states (docs/model.md, section 5): the logistic for constant q/D, reached by the
// steady solver directly and by the transient solver; the implicit solution with dbar(c).
#include "case_helpers.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace granseg::continuum {
namespace {

using testing::anchor_case;
using testing::logistic_profile;

constexpr double anchor_ell = 0.042 * 1.25 * 1.25 / 0.1;

double max_abs_error(const ContinuumResult& r, const std::vector<double>& c, double ell, double H, double c_mean) {
  double worst = 0.0;
  for (std::size_t i = 0; i < r.cells(); ++i)
    worst = std::max(worst, std::fabs(c[i] - logistic_profile(r.z[i], H, c_mean, ell)));
  return worst;
}

double rms_error(const ContinuumResult& r, const std::vector<double>& c, double ell, double H, double c_mean) {
  double sum = 0.0;
  for (std::size_t i = 0; i < r.cells(); ++i) {
    const double e = c[i] - logistic_profile(r.z[i], H, c_mean, ell);
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(r.cells()));
}

TEST(SteadyState, SteadyModeIsTheExactLogisticAt200Cells) {
  ContinuumCase spec = anchor_case(200);
  spec.mode = ContinuumCase::Mode::steady;
  const ContinuumResult r = solve(spec);
  ASSERT_TRUE(r.steady);
  // Exact up to round-off of the logit integration (1.6e-15 measured).
  EXPECT_LT(max_abs_error(r, r.final_profile(), anchor_ell, 25.0, 0.5), 1e-14);
}

// On a stretched grid the midpoint mass sum h_i c_i differs from the integral at O(h^2), so the
// discrete steady state is the logistic shifted to that mass: logit(c) exactly linear with slope
// 1/ell, and the mass exact.
TEST(SteadyState, SteadyModeLogisticOffCentreOnAStretchedGrid) {
  ContinuumCase spec = anchor_case(200);
  spec.mode = ContinuumCase::Mode::steady;
  spec.c_mean = 0.3;
  spec.grid.kind = GridSpec::Kind::stretched;
  spec.grid.ratio = 1.01;
  const ContinuumResult r = solve(spec);
  const std::vector<double> c = r.final_profile();
  double worst_slope = 0.0, mass = 0.0;
  for (std::size_t i = 0; i < r.cells(); ++i) {
    mass += r.widths[i] * c[i];
    if (i == 0) continue;
    // Only where both logits are resolved in double precision.
    if (std::min({c[i], 1 - c[i], c[i - 1], 1 - c[i - 1]}) < 1e-6) continue;
    const double slope = (std::log(c[i] / (1 - c[i])) - std::log(c[i - 1] / (1 - c[i - 1]))) / (r.z[i] - r.z[i - 1]);
    worst_slope = std::max(worst_slope, std::fabs(slope * anchor_ell - 1.0));
  }
  // Round-off of logits of c down to 1e-6 (eps / 1e-6 over dz = 0.1): 2e-11 measured.
  EXPECT_LT(worst_slope, 1e-10);
  // The mass root to round-off of a 200-term sum (N eps c_mean H = 2e-13; exact measured).
  EXPECT_NEAR(mass, 0.3 * 25.0, 1e-13);
}

// The fitted flux makes the logistic the exact discrete steady state, and at t = 1e8 (1e5 decay
// times) the run sits on it: what is left is round-off (8e-17 RMS measured), not the 1e-6 of a
// second-order scheme on this grid.
TEST(SteadyState, TransientReachesTheExactLogistic) {
  const ContinuumCase spec = anchor_case(400);
  const ContinuumResult r = solve(spec);
  const double rms = rms_error(r, r.final_profile(), anchor_ell, 25.0, 0.5);
  EXPECT_LT(rms, 1e-15);
  std::printf("transient 400 cells: rms %.3g, steps %ld, %.3f ms\n", rms, r.stats.steps, 1e3 * r.stats.wall_seconds);
}

// d_S^2 ln c - d_L^2 ln(1-c) - (d_L - d_S)^2 c = (S/A) z + K for q = S gdot, D = A gdot dbar(c)^2.
double implicit_invariant(double c, double dS, double dL) {
  return dS * dS * std::log(c) - dL * dL * std::log1p(-c) - (dL - dS) * (dL - dS) * c;
}

// c = 1 / (1 + e^-u) for the u where invariant(u) = target, by 200 bisections in u (the
// invariant increases with u): round-off exact.
template <class Invariant>
double invert_in_logit(const Invariant& invariant, double target) {
  double lo = -745.0, hi = 745.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (invariant(mid) < target)
      lo = mid;
    else
      hi = mid;
  }
  return 1.0 / (1.0 + std::exp(-0.5 * (lo + hi)));
}

// The constant K of an exact profile c(z, K) (increasing in K) that holds the solver's own
// finite-volume mass sum h_i c_i = mass, by 200 bisections.
template <class Profile>
double mass_constant(const ContinuumResult& r, double mass, const Profile& profile) {
  double lo = -300.0, hi = 300.0;
  for (int k = 0; k < 200; ++k) {
    const double K = 0.5 * (lo + hi);
    double sum = 0.0;
    for (std::size_t i = 0; i < r.cells(); ++i) sum += r.widths[i] * profile(r.z[i], K);
    if (sum < mass)
      lo = K;
    else
      hi = K;
  }
  return 0.5 * (lo + hi);
}

// The largest |c - exact| of the result's first profile.
template <class Profile>
double max_gap(const ContinuumResult& r, double K, const Profile& profile) {
  double worst = 0.0;
  for (std::size_t i = 0; i < r.cells(); ++i) worst = std::max(worst, std::fabs(r.profile(0)[i] - profile(r.z[i], K)));
  return worst;
}

// Solves the implicit relation for c at height z and constant K.
double implicit_profile(double z, double K, double S_over_A, double dS, double dL) {
  return invert_in_logit([&](double u) { return implicit_invariant(1.0 / (1.0 + std::exp(-u)), dS, dL); },
                         S_over_A * z + K);
}

TEST(SteadyState, ImplicitExactSolutionWithConcentrationWeightedDiameter) {
  ContinuumCase spec = anchor_case(200);
  spec.mode = ContinuumCase::Mode::steady;
  spec.d_mean.reset();
  spec.R = 2.0;
  spec.c_mean = 0.4;
  spec.segregation[0].parameters = {0.3};
  const ContinuumResult r = solve(spec);
  const double S_over_A = 0.3 / 0.042, dS = 1.0, dL = 2.0;
  const auto exact = [&](double z, double K) { return implicit_profile(z, K, S_over_A, dS, dL); };
  const double worst = max_gap(r, mass_constant(r, 0.4 * 25.0, exact), exact);
  // Both sides are round-off exact (bisections to 200 halvings): 2.9e-13 measured.
  EXPECT_LT(worst, 1e-12);
  std::printf("implicit dbar(c): max error %.3g, %.3f ms\n", worst, 1e3 * r.stats.wall_seconds);
}

// D = A gdot d^2 (1 - beta c) at fixed d with q = S gdot: du/dz = (S / (A d^2)) / (1 - beta c),
// whose integral is u - beta ln(1 + e^u) = (S / (A d^2)) z + K (the left side increases with u
// for beta < 1).
double composition_profile(double z, double K, double slope, double beta) {
  const auto invariant = [&](double u) {
    return u - beta * (u > 0 ? u + std::log1p(std::exp(-u)) : std::log1p(std::exp(u)));
  };
  return invert_in_logit(invariant, slope * z + K);
}

ContinuumCase composition_case(long cells) {
  ContinuumCase spec = anchor_case(cells);
  spec.diffusion = {"shear_rate_composition", {0.042, 0.7}};
  return spec;
}

TEST(SteadyState, ExactSolutionWithCompositionDependentDiffusion) {
  ContinuumCase spec = composition_case(200);
  spec.mode = ContinuumCase::Mode::steady;
  const ContinuumResult r = solve(spec);
  const double slope = 0.1 / (0.042 * 1.25 * 1.25), beta = 0.7;
  const auto exact = [&](double z, double K) { return composition_profile(z, K, slope, beta); };
  const double worst = max_gap(r, mass_constant(r, 0.5 * 25.0, exact), exact);
  // The shooting path's RK4 with |du| <= 0.02 a step on this smooth rate: 2e-13 measured, the
  // bisections' round-off (the O(du^4) truncation is below it). Without the composition factor c
  // moves by about 0.1.
  EXPECT_LT(worst, 1e-11);
  std::printf("composition diffusion: max error %.3g\n", worst);
}

// The finite-volume state the transient run settles on is the steady solve's profile to the
// grid's second-order error: the face concentration of 1 - beta c is the mean of two cells.
TEST(SteadyState, TransientReachesTheCompositionSteadyState) {
  ContinuumCase spec = composition_case(400);
  const ContinuumResult transient = solve(spec);
  spec.mode = ContinuumCase::Mode::steady;
  const ContinuumResult steady = solve(spec);
  double worst = 0.0;
  for (std::size_t i = 0; i < steady.cells(); ++i)
    worst = std::max(worst, std::fabs(transient.final_profile()[i] - steady.profile(0)[i]));
  // h = 0.0625 and the logit's curvature through 1 - beta c: (h^2 / 8) |d2 c / dz2| ~ 1e-4.
  EXPECT_LT(worst, 3e-4);
  std::printf("composition diffusion, transient against steady: max %.3g\n", worst);
}

}  // namespace
}  // namespace granseg::continuum

namespace granseg::continuum {
namespace {

// The kinematic (Jing) term with a heavy overburden: q < 0 at the faces where the pressure head
// exceeds lambda/kappa, and the steady profile has large particles gathering at the bottom there
// (c decreasing upwards), while they still rise higher up where the head is smaller.
TEST(SteadyState, KinematicTermGivesInverseSegregationNearTheBottom) {
  ContinuumCase spec = testing::anchor_case(200);
  spec.mode = ContinuumCase::Mode::steady;
  spec.segregation = {{"kinematic", {0.1, 0.3}}};
  spec.kinematics.shear_rate = ShearRateSpec{ShearRateSpec::Kind::exponential, 0.5, 3.0, 0.0, {}};
  spec.kinematics.solid_fraction = SolidFractionSpec{};
  spec.kinematics.pressure = PressureSpec{};
  spec.kinematics.pressure->load = 0.0;
  // l_p = (H - z) without load: q < 0 where H - z > lambda / kappa = 10, i.e. below z = 15.
  const DiscreteModel model(spec);
  const auto& faces = model.grid().faces;
  for (std::size_t f = 0; f < model.segregation_scale().size(); ++f) {
    const double z = faces[f + 1], head = (spec.H - z);
    if (std::fabs(head - 10.0) < 0.2) continue;
    EXPECT_EQ(model.segregation_scale()[f]<0.0, head> 10.0) << "z = " << z;
  }
  const ContinuumResult r = solve(spec);
  const std::vector<double> c = r.final_profile();
  // Below z = 15 the profile falls with height; above it rises.
  EXPECT_GT(c[8], c[40]);     // z ~ 1 vs z ~ 5
  EXPECT_LT(c[150], c[190]);  // z ~ 19 vs z ~ 24
}

}  // namespace
}  // namespace granseg::continuum
