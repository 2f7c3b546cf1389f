// Oblique frictional impacts against the analytic solution of the model. While the normal force
// is repulsive, the pair is a damped oscillator; after it turns tensile (t*), friction is off.
// With gamma_t / gamma_n = 2/7 (and k_t / k_n = 2/7) the tangential oscillator of a sticking
// contact is identical to the normal one, so its velocity at t* scales exactly like the normal.
#include "dem/contact_laws.hpp"
#include "engine_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace granseg::dem {
namespace {

using testing::free_space_config;
using testing::kinetic_energy;

// |d delta/dt| at t* over the impact speed: the rebound of the repulsive phase alone.
double repulsive_rebound(const ContactConstants& k) {
  const double beta = 0.5 * k.gamma;
  const double omega = std::sqrt(k.kappa - beta * beta);
  const double phase = std::numbers::pi - std::atan(2.0 * beta * omega / (k.kappa - 2.0 * beta * beta));
  const double t_star = phase / omega;
  return -std::exp(-beta * t_star) * (std::cos(phase) - beta / omega * std::sin(phase));
}

struct WallImpact {
  Vec3 v_before, v_after;
  double spin_after = 0.0;  // r omega_z, the rolling part of the contact velocity along x
  double energy_before = 0.0, energy_after = 0.0;
};

// A small sphere hitting the side wall y = 0 with velocity (vt, -vn, 0).
WallImpact hit_wall(double vt, double vn, const Json& contact) {
  SceneConfig config = free_space_config(contact);
  config.side_walls = true;
  const double r = 0.5;
  Simulation sim = Simulation::from_grains(config, {{Species::small, r, {10.0, r + 1e-3, 5.0}, {vt, -vn, 0.0}, {}}});
  WallImpact out;
  out.v_before = sim.state().velocity[0];
  out.energy_before = kinetic_energy(sim);
  while (sim.state().position[0].y <= r + 2e-3) sim.step(1);
  out.v_after = sim.state().velocity[0];
  out.spin_after = r * sim.state().omega[0].z;
  out.energy_after = kinetic_energy(sim);
  return out;
}

TEST(EngineFriction, KernelNeverExceedsTheCoulombLimit) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 20000; ++k) {
    Vec3 n{u(rng), u(rng), u(rng)};
    n = (1.0 / std::sqrt(norm2(n))) * n;
    Vec3 shear{u(rng), u(rng), u(rng)};
    const double fn = 2.0 * u(rng);
    const double mu = 0.5 * (1.0 + u(rng));
    const Vec3 ft = tangential_linear_history(3.0, 0.7, mu, fn, n, {u(rng), u(rng), u(rng)}, 0.01, shear);
    ASSERT_LE(std::sqrt(norm2(ft)), mu * std::max(fn, 0.0) * (1.0 + 1e-12) + 1e-300);
    ASSERT_NEAR(dot(ft, n), 0.0, 1e-12);
    ASSERT_NEAR(dot(shear, n), 0.0, 1e-12);
  }
}

TEST(EngineFriction, SlidingImpactOnTheWallTransfersMuTimesTheRepulsiveImpulse) {
  const Json contact = Json::object();
  const SceneConfig config = free_space_config(contact);
  const ContactConstants k = derive_contact_constants(config);
  const double mu = config.walls.wall_friction;
  const double vn = 1.0;
  const double j_plus = vn * (1.0 + repulsive_rebound(k));  // per unit mass
  const double vt = 3.0 * 3.5 * mu * j_plus;                // never reaches sticking
  const WallImpact hit = hit_wall(vt, vn, contact);
  EXPECT_NEAR(hit.v_after.y, config.contact.restitution * vn, 0.005 * vn);
  EXPECT_NEAR(vt - hit.v_after.x, mu * j_plus, 0.01 * mu * j_plus);
  EXPECT_NEAR(-hit.spin_after, 2.5 * mu * j_plus, 0.01 * 2.5 * mu * j_plus);
  // The tangential impulse never exceeds mu times the (repulsive) normal impulse.
  EXPECT_LE(vt - hit.v_after.x, mu * j_plus * 1.005);
  EXPECT_LT(hit.energy_after, hit.energy_before);
}

TEST(EngineFriction, StickingImpactOnTheWallReversesTheContactVelocity) {
  const Json contact = {{"tangential_damping_ratio", 2.0 / 7.0}};
  const SceneConfig config = free_space_config(contact);
  const ContactConstants k = derive_contact_constants(config);
  const double vn = 1.0, vt = 0.3;  // (2/7) vt / vn far below mu_pw: sticks throughout
  const WallImpact hit = hit_wall(vt, vn, contact);
  const double u_after = hit.v_after.x + hit.spin_after;
  EXPECT_NEAR(u_after, -repulsive_rebound(k) * vt, 0.01 * vt);
  EXPECT_NEAR(hit.v_after.y, config.contact.restitution * vn, 0.005 * vn);
}

// Two spheres, the second at rest, hit at impact parameter b (0 = head on, ~1 = grazing).
TEST(EngineFriction, NoEnergyGainAtAnyAngleAndImpulseBounded) {
  for (const Json& contact : {Json::object(), Json{{"tangential_damping_ratio", 0.0}}}) {
    const SceneConfig config = free_space_config(contact);
    const ContactConstants k = derive_contact_constants(config);
    const double mu = config.contact.friction;
    for (int a = 0; a < 19; ++a) {
      const double b = std::sin(0.5 * std::numbers::pi * a / 19.0);
      const double ra = 0.5, rb = 0.55;
      const double sep = (ra + rb) * 1.001;
      const double speed = 1.5;
      std::vector<Grain> grains = {{Species::small,
                                    ra,
                                    {10.0 - std::sqrt(1.0 - b * b) * sep, 5.0 - b * (ra + rb), 5.0},
                                    {speed, 0, 0},
                                    {0, 0, 0.7}},
                                   {Species::small, rb, {10.0, 5.0, 5.0}, {}, {0.2, 0, 0}}};
      Simulation sim = Simulation::from_grains(config, grains);
      const double e0 = kinetic_energy(sim);
      auto state_of = [&](std::int64_t id) { return sim.state().id[0] == id ? 0 : 1; };
      const Vec3 n0 = (1.0 / (ra + rb)) * Vec3{grains[1].position.x - grains[0].position.x + 0.0,
                                               grains[1].position.y - grains[0].position.y, 0.0};
      const Vec3 v0 = grains[1].velocity;
      sim.step(static_cast<std::int64_t>(3.0 * k.collision_time / sim.dt()) + 40);
      const auto& s = sim.state();
      ASSERT_GT(norm2(s.position[0] - s.position[1]), (ra + rb) * (ra + rb)) << "still in contact";
      const double e1 = kinetic_energy(sim);
      EXPECT_LE(e1, e0 * (1.0 + 1e-12)) << "impact parameter " << b;
      // Impulse on the sphere at rest, split along the initial line of centres.
      const int j = state_of(1);
      const Vec3 impulse = s.mass[j] * (s.velocity[j] - v0);
      const double jn = dot(impulse, n0);
      const double jt = std::sqrt(std::max(0.0, norm2(impulse) - jn * jn));
      const double meff = 1.0 / (s.inv_mass[0] + s.inv_mass[1]);
      const double vn = speed * dot(Vec3{1, 0, 0}, n0);
      const double j_plus = meff * vn * (1.0 + repulsive_rebound(k));
      // The line of centres turns during a grazing contact; 2 % covers that projection error.
      EXPECT_LE(jt, mu * j_plus * 1.02 + 1e-9) << "impact parameter " << b;
    }
  }
}

}  // namespace
}  // namespace granseg::dem
