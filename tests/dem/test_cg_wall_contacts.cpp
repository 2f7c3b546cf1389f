// Contacts of grains with the flat side walls in Frame::contacts: the record carries the force
// the engine applied (same law, same stored wall spring, the wall's own friction) and a branch
// to the contact point on the wall; coarse-graining counts such a contact once for its grain and
// puts its boundary term into the stress.
#include "common/errors.hpp"
#include "dem/coarse_grain.hpp"
#include "engine_test_scenes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace granseg::dem {
namespace {

using testing::free_space_config;

SceneConfig walled_config() {
  SceneConfig config = free_space_config();
  config.side_walls = true;
  return config;
}

std::vector<const ContactRecord*> wall_records(const Frame& frame) {
  std::vector<const ContactRecord*> out;
  for (const ContactRecord& c : frame.contacts)
    if (is_side_wall(c.j)) out.push_back(&c);
  return out;
}

double magnitude(Vec3 v) { return std::sqrt(norm2(v)); }

void expect_close(Vec3 a, Vec3 b, double scale, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, 1e-12 * scale) << what;
  EXPECT_NEAR(a.y, b.y, 1e-12 * scale) << what;
  EXPECT_NEAR(a.z, b.z, 1e-12 * scale) << what;
}

TEST(CgWallContacts, RecordIsTheWallForceTheEngineApplied) {
  const SceneConfig config = walled_config();
  const double r = 0.5, width = config.box.width;
  // Grain 0 presses on y = 0 and slides (fast tangential motion); grain 1 presses on y = W and
  // sticks (slow tangential motion, spinning). No gravity, nothing else touches them, so the
  // engine's force on each is its wall force.
  Simulation sim = Simulation::from_grains(
      config, {{Species::small, r, {5.0, r - 2e-4, 4.0}, {3.0, 0.0, -2.0}, {0.4, 0.0, -0.7}},
               {Species::small, r, {12.0, width - r + 0.008, 6.0}, {1e-3, 0.1, 2e-3}, {2e-3, 0.0, 1e-3}}});
  Frame frame;
  sim.fill_frame(frame, true);
  const auto walls = wall_records(frame);
  ASSERT_EQ(walls.size(), 2u);
  ASSERT_EQ(frame.contacts.size(), 2u);  // and no pair contact

  const auto& s = sim.state();
  double low = 0.0, high = 0.0;
  for (const ContactRecord* c : walls) {
    std::size_t k = 0;
    while (s.id[k] != c->i) ++k;
    const Vec3 recorded{c->fx, c->fy, c->fz};
    const double scale = magnitude(s.force[k]);
    ASSERT_GT(scale, 0.0);
    expect_close(recorded, s.force[k], scale, "grain " + std::to_string(c->i));
    const bool at_low = s.position[k].y < 0.5 * width;
    EXPECT_EQ(c->j, at_low ? side_wall_y0 : side_wall_yW);
    EXPECT_EQ(c->bx, 0.0);
    EXPECT_EQ(c->bz, 0.0);
    EXPECT_DOUBLE_EQ(c->by, at_low ? -s.position[k].y : width - s.position[k].y);  // to the wall plane
    EXPECT_GT(at_low ? c->fy : -c->fy, 0.0);                                       // the wall pushes the grain back
    const double tangential = std::hypot(c->fx, c->fz);
    const double coulomb = config.walls.wall_friction * std::abs(c->fy);
    if (c->i == 0) {
      EXPECT_NEAR(tangential, coulomb, 1e-9 * coulomb);  // sliding: exactly mu_pw f_n
    } else {
      EXPECT_LT(tangential, 0.5 * coulomb) << "should stick";
    }
    EXPECT_GT(tangential, 0.0);
    (at_low ? low : high) -= c->fy;
  }
  EXPECT_NEAR(low, sim.wall_forces().side_low_y, 1e-12 * std::abs(low));
  EXPECT_NEAR(high, sim.wall_forces().side_high_y, 1e-12 * std::abs(high));

  // Without side walls (or without asking for contacts) there is no wall record.
  sim.fill_frame(frame, false);
  EXPECT_TRUE(frame.contacts.empty());
}

TEST(CgWallContacts, RecordUsesTheStoredSpringWithoutChangingIt) {
  // A grain sliding along the wall for a while builds up its wall spring; filling frames must
  // not advance it: two fills give the same records, and the run goes on as without them.
  const SceneConfig config = walled_config();
  const double r = 0.5;
  const std::vector<Grain> grains{{Species::small, r, {5.0, r - 0.005, 4.0}, {0.01, -0.05, 0.0}, {}}};
  Simulation a = Simulation::from_grains(config, grains), b = Simulation::from_grains(config, grains);
  a.step(10);
  b.step(10);
  Frame f1, f2;
  a.fill_frame(f1, true);
  a.fill_frame(f2, true);
  ASSERT_EQ(wall_records(f1).size(), 1u);
  EXPECT_EQ(f1.contacts[0].fx, f2.contacts[0].fx);
  EXPECT_EQ(f1.contacts[0].fy, f2.contacts[0].fy);
  a.step(10);
  b.step(10);
  EXPECT_EQ(a.state().velocity[0].x, b.state().velocity[0].x);
  EXPECT_EQ(a.state().force[0].y, b.state().force[0].y);
  // The full-step velocities differ from those of the last evaluation by half a kick only.
  a.fill_frame(f1, true);
  ASSERT_EQ(wall_records(f1).size(), 1u);
  const Vec3 recorded{f1.contacts[0].fx, f1.contacts[0].fy, f1.contacts[0].fz};
  EXPECT_NEAR(recorded.y, a.state().force[0].y, 0.05 * std::abs(a.state().force[0].y));
}

TEST(CgWallContacts, GrainOnOneWallAndOneGrainHasTwoContacts) {
  const SceneConfig config = walled_config();
  const double r = 0.5;
  // Grain 0 touches the wall y = 0 and grain 1; grain 1 touches only grain 0.
  Simulation sim = Simulation::from_grains(
      config, {{Species::small, r, {5.0, r - 0.004, 4.0}, {}, {}}, {Species::small, r, {5.0, 1.485, 4.0}, {}, {}}});
  Frame frame;
  sim.fill_frame(frame, true);
  ASSERT_EQ(frame.contacts.size(), 2u);
  ASSERT_EQ(wall_records(frame).size(), 1u);

  // A narrow kernel along y: the bins at each grain's centre see that grain alone. The grid
  // reaches beyond the walls so that no kernel weight of a branch end is lost.
  const CgSettings settings{&cg_kernel_table().front(), 0.3};
  const CgGrid grid = CgGrid::with_spacing(-1.0, frame.cell.width + 1.0, 0.005);
  CgFieldSet fields;
  fields.set(static_cast<std::size_t>(CgField::Z_S));
  fields.set(static_cast<std::size_t>(CgField::p));
  const auto profile = coarse_grain_profile(frame, CgAxis::y, grid, settings, fields, std::make_pair(3.0, 5.0));
  auto bin_at = [&](double y) { return static_cast<std::size_t>(std::floor((y - grid.lo) / grid.spacing())); };
  EXPECT_NEAR(profile[CgField::Z_S][bin_at(frame.y[0])], 2.0, 1e-12);
  EXPECT_NEAR(profile[CgField::Z_S][bin_at(frame.y[1])], 1.0, 1e-12);

  // The stress integrates to the virial of every contact, the wall's boundary term included
  // (grains at rest: no kinetic part). Without the wall record it would miss f_y y_0.
  double virial = 0.0;
  for (const ContactRecord& c : frame.contacts) virial += -(c.fx * c.bx + c.fy * c.by + c.fz * c.bz);
  const double wall_term = -(wall_records(frame)[0]->fy * wall_records(frame)[0]->by);
  ASSERT_GT(wall_term, 0.1 * virial);
  const double area = frame.cell.length_x * 2.0;
  const auto& p = profile[CgField::p];
  const double integral = 3.0 * area * grid.spacing() * std::accumulate(p.begin(), p.end(), 0.0);
  EXPECT_NEAR(integral / virial, 1.0, 1e-6);
}

TEST(CgWallContacts, PartnerThatIsNeitherParticleNorWallIsRefused) {
  const SceneConfig config = walled_config();
  Simulation sim = Simulation::from_grains(config, {{Species::small, 0.5, {5.0, 0.49, 4.0}, {}, {}}});
  Frame frame;
  sim.fill_frame(frame, true);
  ASSERT_EQ(frame.contacts.size(), 1u);
  CgFieldSet fields;
  fields.set(static_cast<std::size_t>(CgField::Z_S));
  const CgGrid grid = CgGrid::with_spacing(0.0, 10.0, 0.5);
  EXPECT_NO_THROW(coarse_grain_profile(frame, CgAxis::z, grid, CgSettings{}, fields));
  for (std::int32_t bad : {-3, 1}) {
    Frame broken = frame;
    broken.contacts[0].j = bad;
    EXPECT_THROW(coarse_grain_profile(broken, CgAxis::z, grid, CgSettings{}, fields), RunError) << bad;
  }
}

}  // namespace
}  // namespace granseg::dem
