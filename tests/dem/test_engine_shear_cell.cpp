// A short smoke run of the whole shear cell (small, soft box): settle under the load, then shear
// from the inverse start, and check the qualitative physics of the seed paper.
#include "engine_test_scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace granseg::dem {
namespace {

double segregation_index(const Simulation& sim) {
  const auto& s = sim.state();
  double mass_l = 0.0, mass_s = 0.0, com_l = 0.0, com_s = 0.0;
  for (std::size_t i = 0; i < s.n_flowing; ++i) {
    if (s.species[i] == Species::large) {
      mass_l += s.mass[i];
      com_l += s.mass[i] * s.position[i].z;
    } else {
      mass_s += s.mass[i];
      com_s += s.mass[i] * s.position[i].z;
    }
  }
  return 2.0 * (com_l / mass_l - com_s / mass_s) / sim.lid().z;
}

TEST(EngineShearCell, VelocityDecaysLidCarriesTheLoadAndInverseStartRemixes) {
  const SceneConfig config =
      testing::config_from(Json{{"box", {{"length_x", 8.0}, {"width", 6.0}}},
                                {"mixture", {{"size_ratio", 1.5}, {"total_mass", 400.0}, {"start", "inverse"}}},
                                {"contact", {{"stiffness", 1e3}, {"dt_fraction", 0.02}}},
                                {"settle", {{"max_time", 15.0}, {"min_time", 3.0}, {"speed_tolerance", 0.05}}},
                                {"threads", 1}});
  Simulation sim(config, 3);
  const SettleReport settled = sim.settle();
  EXPECT_TRUE(settled.converged) << "max speed " << settled.max_speed << " after " << settled.time;
  const double si_start = segregation_index(sim);
  EXPECT_LT(si_start, -0.5);

  const double height = sim.lid().z;
  double v_bins[3] = {0, 0, 0};
  double n_bins[3] = {0, 0, 0};
  double lid_force = 0.0;
  int samples = 0;
  const double end = 40.0;  // the paper's denser wall lattice grips less: at 25, SI rose by 0.046-0.081 over 6 seeds
  while (sim.time() < end) {
    sim.step(20);
    lid_force += sim.lid().contact_force;
    ++samples;
    if (sim.time() < 0.4 * end) continue;
    const auto& s = sim.state();
    for (std::size_t i = 0; i < s.n_flowing; ++i) {
      const int bin = std::clamp(static_cast<int>(3.0 * s.position[i].z / height), 0, 2);
      v_bins[bin] += s.velocity[i].x;
      n_bins[bin] += 1.0;
    }
  }
  for (int b = 0; b < 3; ++b) v_bins[b] /= n_bins[b];
  EXPECT_GT(v_bins[0], v_bins[1]);
  EXPECT_GT(v_bins[1], v_bins[2]);
  EXPECT_GT(v_bins[0], 0.1 * config.walls.velocity);
  EXPECT_NEAR(lid_force / samples, sim.lid().load, 0.02 * sim.lid().load);
  EXPECT_GT(segregation_index(sim), si_start + 0.05);
  std::printf("settled in %.1f; SI %.3f -> %.3f; v_x by thirds %.3f %.3f %.3f; lid force/load %.4f\n", settled.time,
              si_start, segregation_index(sim), v_bins[0], v_bins[1], v_bins[2], lid_force / samples / sim.lid().load);
}

}  // namespace
}  // namespace granseg::dem
