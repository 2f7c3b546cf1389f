// The stress matrix: extreme cell Peclet numbers, cell counts, creep floor 0, extreme mean
// concentrations, discontinuous starts and very long runs. Every run must either finish with
// mass and bounds held or stop with a clear RunError; never NaN, never hang (each run bounded).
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
  spec.solver.max_steps = 20000;
  spec.solver.max_wall_seconds = 3.0;
  return spec;
}

TEST(StressMatrix, EveryRunFinishesWithMassAndBoundsOrFailsClearly) {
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
    try {
      const ContinuumResult r = solve(spec);
      EXPECT_NO_THROW(check_finite(r)) << label;
      testing::expect_mass_and_bounds(r, 1e-12, 1e-14, label);
      std::printf("%s: %ld steps, %.1f ms\n", label.c_str(), r.stats.steps, 1e3 * r.stats.wall_seconds);
    } catch (const RunError& e) {
      const std::string message = e.what();
      std::printf("%s: RunError: %s\n", label.c_str(), message.c_str());
      EXPECT_FALSE(message.empty());
    }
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
        EXPECT_NEAR(m / spec.H, c_mean, 1e-12 * std::max(1.0, 1.0 / c_mean) * c_mean + 1e-14) << peclet << " " << c_mean;
      }
    }
  }
}

}  // namespace
}  // namespace granseg::continuum
