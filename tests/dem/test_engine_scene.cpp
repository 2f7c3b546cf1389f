// The assembled scene: fill without overlap, conservation, determinism, resume, bad inputs.
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "dem/scene_builder.hpp"
#include "engine_test_scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <vector>

namespace granseg::dem {
namespace {

using testing::config_from;

// A small, soft cell that settles and shears in seconds.
Json small_cell(const char* start = "inverse", int threads = 1) {
  return Json{{"box", {{"length_x", 8.0}, {"width", 6.0}}},
              {"mixture", {{"size_ratio", 1.5}, {"total_mass", 400.0}, {"start", start}}},
              {"contact", {{"stiffness", 1e3}, {"dt_fraction", 0.02}}},
              {"settle", {{"max_time", 12.0}, {"min_time", 2.0}}},
              {"threads", threads}};
}

void expect_no_overlap(const ParticleState& s, double width) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (i < s.n_flowing) {
      ASSERT_GE(s.position[i].y, s.radius[i]) << "grain " << s.id[i] << " in the wall y = 0";
      ASSERT_LE(s.position[i].y, width - s.radius[i]) << "grain " << s.id[i] << " in the wall y = W";
    }
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      if (i >= s.n_flowing && j >= s.n_flowing) continue;
      Vec3 d = s.position[i] - s.position[j];
      const double length = 8.0;
      d.x -= length * std::round(d.x / length);
      const double radsum = s.radius[i] + s.radius[j];
      ASSERT_GE(norm2(d), radsum * radsum) << "spheres " << s.id[i] << " and " << s.id[j] << " overlap";
    }
  }
}

// The large grains' share of the mass in each quarter of the grains' mass, from the bottom up.
std::vector<double> large_share_by_quarter(const ParticleState& s) {
  std::vector<std::size_t> order(s.n_flowing);
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return s.position[a].z < s.position[b].z; });
  double total = 0.0;
  for (std::size_t i : order) total += s.mass[i];
  std::vector<double> large(4, 0.0), all(4, 0.0);
  double below = 0.0;
  for (std::size_t i : order) {
    const auto q = std::min<std::size_t>(3, static_cast<std::size_t>(4.0 * (below + 0.5 * s.mass[i]) / total));
    all[q] += s.mass[i];
    if (s.species[i] == Species::large) large[q] += s.mass[i];
    below += s.mass[i];
  }
  for (std::size_t q = 0; q < 4; ++q) large[q] /= all[q];
  return large;
}

TEST(EngineScene, FillHasNoOverlapAndFollowsTheStartPattern) {
  for (const char* start : {"inverse", "normal", "mixed"}) {
    const SceneConfig config = config_from(small_cell(start));
    const Simulation sim(config, 11);
    const auto& s = sim.state();
    expect_no_overlap(s, config.box.width);
    double top_large = -1e9, bottom_large = 1e9, top_small = -1e9, bottom_small = 1e9;
    double mass = 0.0;
    for (std::size_t i = 0; i < s.n_flowing; ++i) {
      mass += s.mass[i];
      double& top = s.species[i] == Species::large ? top_large : top_small;
      double& bottom = s.species[i] == Species::large ? bottom_large : bottom_small;
      top = std::max(top, s.position[i].z);
      bottom = std::min(bottom, s.position[i].z);
    }
    EXPECT_NEAR(mass, config.mixture.total_mass, 2.0);
    if (std::strcmp(start, "inverse") == 0) {
      EXPECT_LT(top_large, bottom_small);
    }
    if (std::strcmp(start, "normal") == 0) {
      EXPECT_LT(top_small, bottom_large);
    }
    if (std::strcmp(start, "mixed") == 0) {
      // Every quarter of the bed (by mass, bottom to top) holds the mean large-grain share: the
      // fill interleaves the species to within about one grain (a large grain is 0.017 of a
      // quarter's share here), where a sorted fill puts 0 or 1 in each quarter.
      const std::vector<double> shares = large_share_by_quarter(s);
      for (std::size_t q = 0; q < shares.size(); ++q)
        EXPECT_NEAR(shares[q], config.mixture.mass_ratio / (1.0 + config.mixture.mass_ratio), 0.1) << "quarter " << q;
    }
    EXPECT_GT(sim.lid().z, std::max(top_large, top_small));
  }
}

TEST(EngineScene, MomentumIsConservedInAPeriodicBoxWithoutWalls) {
  for (int threads : {1, 2}) {
    SceneConfig config = testing::free_space_config({{"stiffness", 100.0}});
    config.threads = threads;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Grain> grains;
    for (int ix = 0; ix < 15; ++ix)
      for (int iy = 0; iy < 4; ++iy)
        for (int iz = 0; iz < 4; ++iz) {
          const bool large = (ix + iy + iz) % 3 == 0;
          const double r = large ? 0.72 : 0.5;
          grains.push_back({large ? Species::large : Species::small,
                            r,
                            {ix * 1.3 + 0.6, iy * 1.6 + 3.0, iz * 1.6 + 3.0},
                            {u(rng), u(rng), u(rng)},
                            {u(rng), u(rng), u(rng)}});
        }
    Simulation sim = Simulation::from_grains(config, grains);
    auto momentum = [&] {
      Vec3 p{};
      for (std::size_t i = 0; i < sim.state().n_flowing; ++i) p += sim.state().mass[i] * sim.state().velocity[i];
      return p;
    };
    const Vec3 p0 = momentum();
    const double e0 = testing::kinetic_energy(sim);
    sim.step(3000);
    const Vec3 p1 = momentum();
    EXPECT_GT(sim.neighbours().build_count(), 1);
    EXPECT_NEAR(p1.x, p0.x, 1e-9);
    EXPECT_NEAR(p1.y, p0.y, 1e-9);
    EXPECT_NEAR(p1.z, p0.z, 1e-9);
    EXPECT_LT(testing::kinetic_energy(sim), 0.9 * e0);  // inelastic collisions happened
  }
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

void expect_identical(const Simulation& a, const Simulation& b) {
  EXPECT_EQ(a.step_count(), b.step_count());
  EXPECT_EQ(a.state().id, b.state().id);
  EXPECT_TRUE(same_bits(a.state().position, b.state().position));
  EXPECT_TRUE(same_bits(a.state().velocity, b.state().velocity));
  EXPECT_TRUE(same_bits(a.state().omega, b.state().omega));
  EXPECT_TRUE(same_bits(a.neighbours().shear, b.neighbours().shear));
  EXPECT_EQ(std::memcmp(&a.lid().z, &b.lid().z, sizeof(double)), 0);
}

TEST(EngineScene, RepeatedSeedIsBitIdenticalAtOneAndTwoThreads) {
  for (int threads : {1, 2}) {
    SceneConfig config = config_from(small_cell("mixed", threads));
    config.settle.max_time = 0.3;
    config.settle.min_time = 0.3;
    Simulation a(config, 21), b(config, 21);
    a.settle();
    b.settle();
    a.step(800);
    b.step(800);
    expect_identical(a, b);
  }
  SceneConfig config = config_from(small_cell("mixed"));
  Simulation c(config, 21), d(config, 22);
  EXPECT_FALSE(same_bits(c.state().position, d.state().position)) << "the seed is not used";
}

TEST(EngineScene, ResumedRunMatchesTheUninterruptedOneBitForBit) {
  for (int threads : {1, 2}) {
    SceneConfig config = config_from(small_cell("inverse", threads));
    config.settle.max_time = 0.3;
    config.settle.min_time = 0.3;
    const auto path =
        std::filesystem::temp_directory_path() / ("granseg_engine_resume_" + std::to_string(threads) + ".h5");
    Simulation a(config, 4);
    a.settle();
    a.step(700);
    a.save_checkpoint(path.string(), Json{{"test", "resume"}});
    a.step(1300);  // crosses several neighbour-list rebuilds and a spatial sort
    Simulation b = Simulation::resume(path.string(), config);
    b.step(1300);
    expect_identical(a, b);
    EXPECT_GT(a.neighbours().build_count(), 3);
    std::filesystem::remove(path);
  }
}

// The threads split the grains into shares whose force buffers overlap in a band (the previous
// share's pairs reach into the next one's grains), and the reduction reads each buffer only
// where a pair pass can have written it. A wrong band would drop forces: from one state, the
// thread counts 1, 2 and 3 must give the same motion up to the rounding of the sum order.
TEST(EngineScene, ThreadCountsAgreeUpToRoundingFromOneState) {
  SceneConfig config = config_from(small_cell("mixed", 1));
  config.settle.max_time = 0.5;
  config.settle.min_time = 0.5;
  const auto path = std::filesystem::temp_directory_path() / "granseg_engine_thread_counts.h5";
  Simulation a(config, 9);
  a.settle();
  a.step(300);
  a.save_checkpoint(path.string(), Json{{"test", "thread counts"}});
  std::vector<Simulation> runs;
  for (int threads : {1, 2, 3}) {
    SceneConfig c = config;
    c.threads = threads;
    runs.push_back(Simulation::resume(path.string(), c));
    runs.back().step(20);
  }
  std::filesystem::remove(path);
  const ParticleState& ref = runs[0].state();
  double v_scale = 0.0;
  for (std::size_t i = 0; i < ref.n_flowing; ++i) v_scale = std::max(v_scale, std::sqrt(norm2(ref.velocity[i])));
  ASSERT_GT(v_scale, 0.0);
  for (std::size_t r = 1; r < runs.size(); ++r) {
    const Simulation& run = runs[r];
    const auto& list = run.neighbours();
    for (std::size_t t = 0; t + 1 < list.thread_reach.size(); ++t)
      EXPECT_GT(list.thread_reach[t], list.thread_begin[t + 1]) << "no band between shares " << t << " and " << t + 1;
    ASSERT_EQ(run.state().id, ref.id);
    double worst = 0.0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      worst = std::max(worst, std::sqrt(norm2(run.state().velocity[i] - ref.velocity[i])));
      worst = std::max(worst, std::sqrt(norm2(run.state().omega[i] - ref.omega[i])));
    }
    EXPECT_LT(worst, 1e-10 * v_scale) << (r + 1) << " threads";
    EXPECT_NEAR(run.lid().z, runs[0].lid().z, 1e-12);
  }
}

TEST(EngineScene, InstabilityNamesTheStepAndParticle) {
  SceneConfig config = testing::free_space_config({{"dt_fraction", 0.2}});
  // A head-on impact far too fast for the stiffness: the overlap would reach v / omega_n = 37 %
  // of a diameter, past /dem/stability/overlap_abort (25 %).
  Simulation sim = Simulation::from_grains(
      config, {{Species::small, 0.5, {9.4, 5, 5}, {1200.0, 0, 0}, {}}, {Species::small, 0.5, {10.5, 5, 5}, {}, {}}});
  try {
    sim.step(100);
    FAIL() << "no instability reported";
  } catch (const RunError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("step"), std::string::npos) << message;
    EXPECT_NE(message.find("particle"), std::string::npos) << message;
    EXPECT_NE(message.find("dt_fraction"), std::string::npos) << message;
  }
}

// Largest clearance in the plane of the lattice centres: over a fine grid of points with y in
// [y_low, y_high], the distance to the nearest wall sphere surface or side wall. A grain
// narrower than twice this could pass. Independent of lattice_hole_radius, which searches one
// period of an unbounded lattice.
double widest_gap_in_wall(const ParticleState& s, double length, double width, double y_low, double y_high) {
  std::vector<Vec3> sites(s.position.begin() + static_cast<std::ptrdiff_t>(s.bottom_begin()),
                          s.position.begin() + static_cast<std::ptrdiff_t>(s.top_begin()));
  const double r_w = s.radius[s.bottom_begin()];
  double widest = 0.0;
  const int nx = 400, ny = 225;
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy <= ny; ++iy) {
      const Vec3 p{length * ix / nx, y_low + (y_high - y_low) * iy / ny, 0.0};
      double gap = std::min(p.y, width - p.y);
      for (const Vec3& c : sites) {
        double dx = p.x - c.x;
        dx -= length * std::round(dx / length);
        gap = std::min(gap, std::hypot(dx, p.y - c.y) - r_w);
      }
      widest = std::max(widest, gap);
    }
  return widest;
}

TEST(EngineScene, PaperWallsHave171SpheresAndNoGrainPassesThem) {
  // The seed paper's cell (defaults): 171 spheres of diameter 1 per rough wall on 20 x 11.25.
  const SceneConfig config = config_from(Json{{"mixture", {{"total_mass", 1500.0}}}});
  const WallLattice lattice = wall_lattice(config);
  EXPECT_EQ(lattice.per_row, 9);
  EXPECT_EQ(lattice.rows, 19);
  const Simulation sim(config, 1);
  const auto& s = sim.state();
  EXPECT_EQ(s.n_bottom, 171u);
  EXPECT_EQ(s.n_top, 171u);
  const double smallest_radius = 0.5 * (1.0 - config.mixture.polydispersity);
  EXPECT_LT(lattice_hole_radius(lattice, 0.5), smallest_radius);
  const double width = config.box.width;
  const double gap = widest_gap_in_wall(s, config.box.length_x, width, 0.0, width);
  EXPECT_LT(gap, smallest_radius) << "a grain of diameter " << 2.0 * gap << " passes the bottom";
  // Away from the side walls the two hole measures agree (to the grid's resolution); next to a
  // side wall the gap is wider (0.30 here) but still far too narrow for a grain.
  const double inner_gap = widest_gap_in_wall(s, config.box.length_x, width, 2.0, width - 2.0);
  EXPECT_NEAR(inner_gap, lattice_hole_radius(lattice, 0.5), 0.02);
  for (std::size_t i = s.bottom_begin(); i < s.top_begin(); ++i)
    for (std::size_t j = i + 1; j < s.top_begin(); ++j) {
      Vec3 d = s.position[i] - s.position[j];
      d.x -= config.box.length_x * std::round(d.x / config.box.length_x);
      ASSERT_GE(std::sqrt(norm2(d)), 1.0) << "wall spheres " << i << " and " << j << " overlap";
    }
}

TEST(EngineScene, CaseFilesUseThePapersWallLattice) {
  // parse_scene_config refuses a lattice a grain could pass; the counts are checked here.
  const std::filesystem::path cases = std::filesystem::path(GRANSEG_SOURCE_DIR) / "cases";
  int paper_cases = 0;
  for (const auto& entry : std::filesystem::directory_iterator(cases / "paper")) {
    CaseDocument doc = CaseDocument::load(entry.path().string());
    const WallLattice lattice = wall_lattice(parse_scene_config(doc.block("dem")));
    EXPECT_EQ(lattice.sites.size(), 171u) << entry.path();
    ++paper_cases;
  }
  EXPECT_EQ(paper_cases, 6);
  // The default case has half the paper's length, and the same lattice spacings.
  CaseDocument doc = CaseDocument::load((cases / "default.json").string());
  const WallLattice lattice = wall_lattice(parse_scene_config(doc.block("dem")));
  EXPECT_EQ(lattice.sites.size(), 95u);
  EXPECT_GE(lattice_nearest_distance(lattice), 1.0);
}

TEST(EngineScene, ExplicitLatticeCountsOverrideTheSpacings) {
  const SceneConfig config = config_from(Json{
      {"box", {{"length_x", 10.0}}}, {"mixture", {{"total_mass", 1000.0}}}, {"walls", {{"per_row", 5}, {"rows", 19}}}});
  const WallLattice lattice = wall_lattice(config);
  EXPECT_EQ(lattice.sites.size(), 95u);
  EXPECT_DOUBLE_EQ(lattice.spacing_x, 2.0);
  EXPECT_DOUBLE_EQ(lattice.spacing_y, 10.25 / 18.0);
  EXPECT_GE(lattice_nearest_distance(lattice), 1.0);
}

void expect_input_error(const Json& dem, const std::string& pointer) {
  try {
    config_from(dem);
    FAIL() << "accepted " << dem.dump();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(pointer), std::string::npos) << e.what();
  }
}

// The normal and damping keys have one value each: a case naming another is refused with the
// key and the one law, and the defaults still appear in the resolved case (stored outputs keep
// reading as before).
TEST(EngineScene, NormalAndDampingLawsAreFixed) {
  expect_input_error({{"contact", {{"normal", "hertz"}}}},
                     "/dem/contact/normal: granseg has one normal law, \"hooke\", got \"hertz\"");
  expect_input_error({{"contact", {{"damping", "none"}}}}, "/dem/contact/damping: granseg has one damping law");
  Json resolved;
  const Json dem = {{"contact", {{"normal", "hooke"}, {"damping", "viscoelastic"}}}};
  const JsonReader reader(dem, "/dem", resolved);
  parse_scene_config(reader);
  reader.finish();
  EXPECT_EQ(resolved["contact"]["normal"], "hooke");
  EXPECT_EQ(resolved["contact"]["damping"], "viscoelastic");
  EXPECT_EQ(resolved["contact"]["tangential"], "linear_history");
}

TEST(EngineScene, BadSceneInputsNameTheirKey) {
  expect_input_error({{"mixture", {{"size_ratio", 0.8}}}}, "/dem/mixture/size_ratio");
  expect_input_error({{"contact", {{"restitution", 0.0}}}}, "/dem/contact/restitution");
  expect_input_error({{"contact", {{"restitution", 1.2}}}}, "/dem/contact/restitution");
  expect_input_error({{"contact", {{"friction", -0.1}}}}, "/dem/contact/friction");
  expect_input_error({{"walls", {{"wall_friction", -0.1}}}}, "/dem/walls/wall_friction");
  expect_input_error({{"contact", {{"dt_fraction", 1.5}}}}, "/dem/contact/dt_fraction");
  expect_input_error({{"contact", {{"tangential", "linear_histroy"}}}}, "linear_history");
  expect_input_error({{"box", {{"length_x", 2.0}}}}, "/dem/box/length_x");
  expect_input_error({{"box", {{"max_fill_height", 20.0}}}}, "/dem/mixture/total_mass");
  expect_input_error({{"mixture", {{"total_mass", 20.0}}}}, "/dem/mixture/total_mass");
  expect_input_error({{"walls", {{"lattice_spacing", 4.0}}}}, "/dem/walls");      // holes too wide
  expect_input_error({{"walls", {{"per_row", 7}, {"rows", 12}}}}, "/dem/walls");  // holes too wide
  expect_input_error({{"walls", {{"per_row", 21}}}}, "/dem/walls");               // spheres overlap
  expect_input_error({{"walls", {{"rows", 25}}}}, "/dem/walls");                  // spheres overlap
  expect_input_error({{"walls", {{"per_row", 9}, {"lattice_spacing", 2.0}}}}, "/dem/walls/per_row");
  expect_input_error({{"walls", {{"rows", 1}}}}, "/dem/walls/rows");
  expect_input_error({{"mixture", {{"start", "sorted"}}}}, "/dem/mixture/start");
  expect_input_error({{"contact", {{"stiffnes", 1e4}}}}, "stiffness");
  expect_input_error({{"run", {{"time", 10.0}, {"shear_displacement", 5.0}}}}, "/dem/run");
}

}  // namespace
}  // namespace granseg::dem
