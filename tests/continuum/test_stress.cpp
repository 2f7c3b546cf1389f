// The stress matrix: extreme cell Peclet numbers, cell counts, creep floor 0, extreme mean
// concentrations, discontinuous starts and very long runs. Every point must reach its t_end within
// the default step budget (SolverSpec::max_steps) with mass and bounds held and nothing non-finite;
// a RunError is a failure. The wall-clock limit is only a guard against a hang.
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "continuum/output.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace granseg::continuum {
namespace {

struct StressPoint {
  long cells;
  double peclet;  // cell Peclet number q h / D at the bottom
  double c_mean;
  double floor;
  InitialSpec::Kind initial;
  double t_end;
};

ContinuumCase stress_case(const StressPoint& p) {
  ContinuumCase spec = testing::anchor_case(p.cells);
  const double h = spec.H / static_cast<double>(p.cells);
  // q/D = S / (A dbar^2): choose S for the requested cell Peclet number.
  spec.segregation[0].parameters = {p.peclet * 0.042 * 1.25 * 1.25 / h};
  spec.kinematics.shear_rate->floor = p.floor;
  spec.c_mean = p.c_mean;
  spec.initial.kind = p.initial;
  spec.time.t_end = p.t_end;
  spec.time.outputs = output_times(p.t_end, 8, true, p.t_end * 1e-9);
  spec.solver.rtol = 1e-6;
  spec.solver.atol = 1e-12;
  // The default step budget (max_steps is not set). The most expensive point (1000 cells at cell
  // Peclet number 100 from a mixed start) takes about 24,000 steps, 1-2 s of CPU: at a high cell
  // Peclet number each front advances cell by cell, and BDF resolves every cell's transition
  // (max_order 2 or 3, setup_frequency 1 or a looser atol were tried: order 5 with the defaults
  // takes the fewest steps). The wall clock is a hang guard only, far above what any point needs
  // on a machine shared by several builds.
  spec.solver.max_wall_seconds = 120.0;
  return spec;
}

TEST(StressMatrix, EveryPointReachesTEndWithMassAndBounds) {
  const std::vector<StressPoint> points = {
      {10, 1e-3, 0.5, 1e-3, InitialSpec::Kind::inverse, 1e8},
      {10, 1e4, 0.5, 1e-3, InitialSpec::Kind::inverse, 1e9},
      {200, 1e-3, 1e-3, 1e-3, InitialSpec::Kind::inverse, 1e9},
      {200, 1e4, 0.999, 0.0, InitialSpec::Kind::inverse, 1e9},
      {200, 1.0, 0.999, 0.0, InitialSpec::Kind::normal, 1e9},
      {200, 30.0, 1e-3, 0.0, InitialSpec::Kind::inverse, 1e9},
      {1000, 3.0, 0.5, 0.0, InitialSpec::Kind::inverse, 1e9},
      {1000, 1e2, 0.5, 1e-3, InitialSpec::Kind::mixed, 1e6},
      {10000, 0.1, 0.5, 1e-3, InitialSpec::Kind::inverse, 1e8},
      {10000, 1e3, 1e-3, 1e-3, InitialSpec::Kind::normal, 1e9},
  };
  for (const auto& p : points) {
    const ContinuumCase spec = stress_case(p);
    const std::string label = "cells " + std::to_string(p.cells) + " Pe " + std::to_string(p.peclet) + " c_mean " +
                              std::to_string(p.c_mean) + " floor " + std::to_string(p.floor);
    ContinuumResult r;
    try {
      r = solve(spec);
    } catch (const RunError& e) {
      ADD_FAILURE() << label << ": " << e.what();
      continue;
    }
    EXPECT_NO_THROW(check_finite(r)) << label;
    ASSERT_EQ(r.records(), spec.time.outputs.size() + 1) << label;
    EXPECT_EQ(r.times.back(), p.t_end) << label;
    EXPECT_EQ(r.stop_time, p.t_end) << label;  // the integrator itself got there, not only the record
    testing::expect_mass_and_bounds(r, 1e-12, 1e-14, label);
    std::printf("%s: %ld steps, %.1f ms\n", label.c_str(), r.stats.steps, 1e3 * r.stats.wall_seconds);
  }
}

TEST(StressMatrix, StepLimitAndWallClockEndInARunError) {
  ContinuumCase spec = testing::anchor_case(200);
  spec.solver.max_steps = 20;
  try {
    solve(spec);
    FAIL();
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("/continuum/solver/max_steps = 20"), std::string::npos) << e.what();
  }
  spec = testing::anchor_case(20000);
  spec.solver.max_wall_seconds = 0.05;
  try {
    solve(spec);
    FAIL();
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("max_wall_seconds"), std::string::npos) << e.what();
  }
}

TEST(StressMatrix, SteadyModeSurvivesExtremes) {
  for (const double peclet : {1e-3, 1.0, 1e4}) {
    for (const double c_mean : {1e-3, 0.5, 0.999}) {
      for (const double floor : {0.0, 1e-3}) {
        StressPoint p{200, peclet, c_mean, floor, InitialSpec::Kind::inverse, 1.0};
        ContinuumCase spec = stress_case(p);
        spec.mode = ContinuumCase::Mode::steady;
        const ContinuumResult r = solve(spec);
        double m = 0.0;
        for (std::size_t i = 0; i < r.cells(); ++i) {
          const double c = r.profile(0)[i];
          ASSERT_TRUE(c >= 0.0 && c <= 1.0) << peclet << " " << c_mean;
          m += r.widths[i] * c;
        }
        EXPECT_NEAR(m / spec.H, c_mean, 1e-12 * std::max(1.0, 1.0 / c_mean) * c_mean + 1e-14)
            << peclet << " " << c_mean;
      }
    }
  }
}

}  // namespace
}  // namespace granseg::continuum
