// Physics invariants of transient runs: Rankine-Hugoniot fronts without diffusion, exact mass,
// bounds, early stop, and determinism.
#include "case_helpers.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace granseg::continuum {
namespace {

// q uniform (gdot = floor), no diffusion (D = B dbar sqrt(T) with T = 0), mixed start.
ContinuumCase pure_segregation_case(long cells, double c_mean) {
  ContinuumCase spec = testing::anchor_case(cells);
  spec.kinematics.shear_rate = ShearRateSpec{ShearRateSpec::Kind::exponential, 0.0, 1.0, 1.0, {}};
  spec.kinematics.temperature = TemperatureSpec{TemperatureSpec::Kind::table, 1, 1, {{0, 25}, {0, 0}}};
  spec.diffusion = {"temperature", {1.0}};
  spec.c_mean = c_mean;
  spec.initial.kind = InitialSpec::Kind::mixed;
  return spec;
}

// Height where c crosses `level` going up from `start`, linearly interpolated between centres.
double crossing(const ContinuumResult& r, std::size_t record, double level, bool rising_from_bottom) {
  const double* c = r.profile(record);
  const std::size_t n = r.cells();
  if (rising_from_bottom) {
    for (std::size_t i = 1; i < n; ++i) {
      if (c[i - 1] < level && c[i] >= level)
        return r.z[i - 1] + (level - c[i - 1]) / (c[i] - c[i - 1]) * (r.z[i] - r.z[i - 1]);
    }
  } else {
    for (std::size_t i = n - 1; i > 0; --i) {
      if (c[i] > level && c[i - 1] <= level)
        return r.z[i - 1] + (level - c[i - 1]) / (c[i] - c[i - 1]) * (r.z[i] - r.z[i - 1]);
    }
  }
  return -1.0;
}

TEST(Transport, FrontsFollowRankineHugoniotWithoutDiffusion) {
  const double q = 0.1, H = 25.0, c_mean = 0.4;  // S = 0.1, gdot = 1
  ContinuumCase spec = pure_segregation_case(500, c_mean);
  spec.time.t_end = 0.8 * H / q;
  spec.time.outputs = {0.3 * H / q, 0.6 * H / q, spec.time.t_end};
  spec.solver.rtol = 1e-7;
  spec.solver.atol = 1e-10;
  const ContinuumResult r = solve(spec);
  for (std::size_t k = 1; k < r.records(); ++k) {
    const double t = r.times[k];
    // Pure small below a front rising at q (1 - c_mean) t, pure large above one falling at q c_mean t.
    const double bottom = q * (1.0 - c_mean) * t, top = H - q * c_mean * t;
    // A captured shock travels at the right speed with a fixed profile a few cells wide, whose
    // mid-level sits within a cell of the exact front: 0.12 h and 0.08 h measured at every time.
    const double h = H / 500.0;
    EXPECT_NEAR(crossing(r, k, 0.5 * c_mean, true), bottom, 0.5 * h) << "t = " << t;
    EXPECT_NEAR(crossing(r, k, 0.5 * (1.0 + c_mean), false), top, 0.5 * h) << "t = " << t;
  }
}

TEST(Transport, MassIsConservedAndBoundsHeld) {
  for (const double c_mean : {0.05, 0.5, 0.9}) {
    ContinuumCase spec = testing::anchor_case(200);
    spec.c_mean = c_mean;
    spec.d_mean.reset();
    spec.factors.asymmetry_alpha = 0.4;
    const ContinuumResult r = solve(spec);
    // Mass to round-off of a 200-term sum (1e-15 measured); the projection keeps every value
    // in [0, 1] exactly.
    testing::expect_mass_and_bounds(r, 1e-14, 0.0);
  }
}

TEST(Transport, StopsEarlyWhenTheRateFallsBelowTheTolerance) {
  ContinuumCase spec = testing::anchor_case(100);
  spec.time.stop_tolerance = 1e-9;
  const ContinuumResult r = solve(spec);
  ASSERT_TRUE(r.stopped_early);
  EXPECT_LT(r.stop_time, spec.time.t_end);
  EXPECT_GT(r.stop_time, 0.0);
  // Records after the stop hold the final state.
  const std::vector<double> last = r.final_profile();
  for (std::size_t k = 0; k < r.records(); ++k) {
    if (r.times[k] < r.stop_time) continue;
    for (std::size_t i = 0; i < r.cells(); ++i) EXPECT_EQ(r.profile(k)[i], last[i]);
  }
}

TEST(Transport, SameCaseGivesIdenticalNumbersAndReusedMemoryChangesNothing) {
  const ContinuumCase spec = testing::anchor_case(120);
  const ContinuumResult first = solve(spec);
  TransientSolver solver;
  solver.run(testing::anchor_case(60));
  const ContinuumResult again = solver.run(spec);
  const ContinuumResult third = solver.run(spec);
  EXPECT_EQ(first.profiles, again.profiles);
  EXPECT_EQ(first.profiles, third.profiles);
  EXPECT_EQ(first.SI, third.SI);
}

TEST(Transport, SegregationIndexGoesFromInverseToNormal) {
  const ContinuumResult r = solve(testing::anchor_case(100));
  EXPECT_NEAR(r.SI.front(), -1.0, 1e-15);  // large on the bottom half: COM_L = H/4, COM_S = 3H/4
  EXPECT_NEAR(r.COM_L.front(), 6.25, 1e-14);
  // The end state is the logistic of width ell = A dbar^2 / S: SI = 1 - 4 pi^2 ell^2 / (3 H^2)
  // = 0.99093 in the continuum, less h^2 / (3 H^2) from the midpoint centres of mass on the
  // grid. The run ends on it to round-off (see test_steady_states.cpp).
  const double ell = 0.042 * 1.25 * 1.25 / 0.1, H = 25.0, h = H / 100.0;
  double large = 0, small = 0, z_large = 0, z_small = 0;
  for (std::size_t i = 0; i < r.cells(); ++i) {
    const double c = testing::logistic_profile(r.z[i], H, 0.5, ell);
    large += c, small += 1 - c;
    z_large += c * r.z[i], z_small += (1 - c) * r.z[i];
  }
  const double SI = 2.0 * (z_large / large - z_small / small) / H;
  EXPECT_NEAR(SI, 1.0 - 4.0 * M_PI * M_PI * ell * ell / (3.0 * H * H) - h * h / (3.0 * H * H), 1e-6);
  EXPECT_NEAR(r.SI.back(), SI, 1e-13);
}

}  // namespace
}  // namespace granseg::continuum
