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
      if (c[i - 1] < level && c[i] >= level) return r.z[i - 1] + (level - c[i - 1]) / (c[i] - c[i - 1]) * (r.z[i] - r.z[i - 1]);
    }
  } else {
    for (std::size_t i = n - 1; i > 0; --i) {
      if (c[i] > level && c[i - 1] <= level) return r.z[i - 1] + (level - c[i - 1]) / (c[i] - c[i - 1]) * (r.z[i] - r.z[i - 1]);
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
    EXPECT_NEAR(crossing(r, k, 0.5 * c_mean, true), bottom, 0.01 * bottom) << "t = " << t;
    EXPECT_NEAR(crossing(r, k, 0.5 * (1.0 + c_mean), false), top, 0.01 * (H - top)) << "t = " << t;
  }
}

TEST(Transport, MassIsConservedAndBoundsHeld) {
  for (const double c_mean : {0.05, 0.5, 0.9}) {
    ContinuumCase spec = testing::anchor_case(200);
    spec.c_mean = c_mean;
    spec.d_mean.reset();
    spec.factors.asymmetry_alpha = 0.4;
    const ContinuumResult r = solve(spec);
    testing::expect_mass_and_bounds(r, 1e-12, 1e-14);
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
  EXPECT_NEAR(r.SI.front(), -1.0, 1e-12);  // large on the bottom half: COM_L = H/4, COM_S = 3H/4
  EXPECT_GT(r.SI.back(), 0.3);
  EXPECT_NEAR(r.COM_L.front(), 6.25, 1e-12);
}

}  // namespace
}  // namespace granseg::continuum
