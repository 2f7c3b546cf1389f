// Binary collisions through the whole engine (neighbour list, kernels, velocity Verlet):
// restitution and duration of normal impacts, and the frictional regimes of oblique impacts.
#include "engine_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace granseg::dem {
namespace {

using testing::free_space_config;
using testing::kinetic_energy;

struct NormalImpact {
  double restitution = 0.0;
  double duration = 0.0;
};

// Head-on impact along x; overlap crossings interpolated linearly between steps.
NormalImpact head_on(Species a, double ra, Species b, double rb, double speed) {
  const Vec3 centre{10.0, 5.0, 5.0};
  const double gap = 0.01;
  std::vector<Grain> grains = {{a, ra, {centre.x - ra - gap, centre.y, centre.z}, {0.5 * speed, 0, 0}, {}},
                               {b, rb, {centre.x + rb + gap, centre.y, centre.z}, {-0.5 * speed, 0, 0}, {}}};
  Simulation sim = Simulation::from_grains(free_space_config(), grains);
  auto overlap = [&] {
    const auto& s = sim.state();
    return s.radius[0] + s.radius[1] - std::sqrt(norm2(s.position[0] - s.position[1]));
  };
  auto index_of = [&](std::int64_t id) {
    const auto& s = sim.state();
    return s.id[0] == id ? 0 : 1;
  };
  const double v_before = sim.state().velocity[index_of(1)].x - sim.state().velocity[index_of(0)].x;
  double t_in = -1.0, t_out = -1.0;
  double previous = overlap();
  for (int k = 0; k < 200000 && t_out < 0.0; ++k) {
    sim.step(1);
    const double now = overlap();
    const double t = sim.time();
    if (previous <= 0.0 && now > 0.0) t_in = t - sim.dt() * now / (now - previous);
    if (previous > 0.0 && now <= 0.0) t_out = t - sim.dt() * now / (now - previous);
    previous = now;
  }
  EXPECT_GT(t_out, 0.0) << "the pair never separated";
  sim.step(5);
  const double v_after = sim.state().velocity[index_of(1)].x - sim.state().velocity[index_of(0)].x;
  return {-v_after / v_before, t_out - t_in};
}

TEST(EngineCollisions, NormalRestitutionAndDurationForEveryPairType) {
  const SceneConfig config = free_space_config();
  const ContactConstants k = derive_contact_constants(config);
  const double r_large = 0.5 * large_diameter(config);
  struct Case {
    const char* name;
    Species a;
    double ra;
    Species b;
    double rb;
  };
  for (const Case& c : {Case{"SS", Species::small, 0.5, Species::small, 0.47},
                        Case{"SL", Species::small, 0.53, Species::large, r_large},
                        Case{"LL", Species::large, r_large * 1.05, Species::large, r_large * 0.95}}) {
    for (double speed : {0.3, 2.0}) {
      const NormalImpact impact = head_on(c.a, c.ra, c.b, c.rb, speed);
      SCOPED_TRACE(std::string(c.name) + " at speed " + std::to_string(speed));
      EXPECT_NEAR(impact.restitution, config.contact.restitution, 0.005 * config.contact.restitution);
      EXPECT_NEAR(impact.duration, k.collision_time, 0.01 * k.collision_time);
    }
  }
}

}  // namespace
}  // namespace granseg::dem
