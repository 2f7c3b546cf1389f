// The LAMMPS export's files: coefficients per type pair are granseg's contact constants for the
// nominal masses, the deck holds every fix the scene needs with the scene's numbers, and the data
// file is the scene (running them in Debian's lmp: test_lammps_run.cpp).
#include "common/errors.hpp"
#include "dem/lammps_export.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"
#include "tests/dem/lammps_test_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using namespace granseg::dem;
using granseg::dem::lammps_test::built_scene;
using granseg::dem::lammps_test::small_config;
namespace fs = std::filesystem;

std::vector<std::vector<std::string>> lines_starting(const std::string& text, const std::string& command) {
  std::vector<std::vector<std::string>> found;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    if (!w.empty() && w[0] == command) found.push_back(w);
  }
  return found;
}

std::vector<std::string> fix_named(const std::string& deck, const std::string& style) {
  for (const auto& w : lines_starting(deck, "fix")) {
    if (w.size() > 3 && w[3] == style) return w;
  }
  return {};
}

// Expands "a:b c" id lists of a `group NAME id ...` line.
std::set<long> group_ids(const std::string& deck, const std::string& name) {
  std::set<long> ids;
  for (const auto& w : lines_starting(deck, "group")) {
    if (w.size() < 3 || w[1] != name || w[2] != "id") continue;
    for (std::size_t k = 3; k < w.size(); ++k) {
      const auto colon = w[k].find(':');
      const long lo = std::stol(w[k].substr(0, colon));
      const long hi = colon == std::string::npos ? lo : std::stol(w[k].substr(colon + 1));
      for (long id = lo; id <= hi; ++id) ids.insert(id);
    }
  }
  return ids;
}

double collision_time_of(const std::vector<std::string>& w, std::size_t hooke_at, double meff) {
  return lammps_collision_time(std::stod(w[hooke_at + 1]), std::stod(w[hooke_at + 2]), meff);
}

TEST(LammpsExport, EveryNominalPairHasTheSameCollisionTimeAndRestitution) {
  for (double R : {1.5, 2.0}) {
    for (double e : {0.7, 0.95}) {
      const SceneConfig config = small_config(R, e);
      const ContactConstants k = derive_contact_constants(config);
      const auto pairs = lammps_pair_coefficients(config, k);
      ASSERT_EQ(pairs.size(), 6u);
      std::set<std::pair<int, int>> seen;
      // The nominal masses d^3 (rho = 6/pi): small 1, large R^3, a frozen wall sphere infinite.
      const double m_large = R * R * R;
      const std::map<std::pair<int, int>, double> nominal_meff = {{{1, 1}, 0.5},
                                                                  {{1, 2}, m_large / (1.0 + m_large)},
                                                                  {{2, 2}, 0.5 * m_large},
                                                                  {{1, 3}, 1.0},
                                                                  {{2, 3}, m_large}};
      // granseg's own linear spring-dashpot per unit effective mass: t_c = pi / sqrt(kappa - gamma^2/4).
      EXPECT_NEAR(k.collision_time, std::numbers::pi / std::sqrt(k.kappa - 0.25 * k.gamma * k.gamma),
                  1e-12 * k.collision_time);
      EXPECT_NEAR(std::exp(-0.5 * k.gamma * k.collision_time), e, 1e-12);
      for (const auto& c : pairs) {
        seen.insert({c.type_i, c.type_j});
        const double meff = c.nominal_effective_mass();
        if (nominal_meff.count({c.type_i, c.type_j})) {
          // LAMMPS's hooke k_n and mass_velocity eta_n0 are granseg's kappa m_eff and gamma.
          const double m = nominal_meff.at({c.type_i, c.type_j});
          EXPECT_NEAR(meff, m, 1e-12 * m) << c.type_i << "-" << c.type_j;
          EXPECT_NEAR(c.kn / m, k.kappa, 1e-12 * k.kappa) << c.type_i << "-" << c.type_j;
          EXPECT_EQ(c.eta_n0, k.gamma) << c.type_i << "-" << c.type_j;
        }
        EXPECT_NEAR(lammps_collision_time(c.kn, c.eta_n0, meff) / k.collision_time, 1.0, 1e-12)
            << "R " << R << " pair " << c.type_i << "-" << c.type_j;
        EXPECT_NEAR(lammps_restitution(c.kn, c.eta_n0, meff), e, 1e-12);
        EXPECT_DOUBLE_EQ(c.kt / c.kn, config.contact.stiffness_ratio);
        EXPECT_DOUBLE_EQ(c.x_gamma_t, config.contact.tangential_damping_ratio);
        EXPECT_EQ(c.mu, config.contact.friction);
      }
      EXPECT_EQ(seen.size(), 6u) << "a type pair is missing or doubled";
      const auto ll = pairs[2];
      const auto ss = pairs[0];
      EXPECT_NEAR(ll.kn / ss.kn, R * R * R, 1e-9) << "stiffness must scale with the effective mass";
      for (Species s : {Species::small, Species::large}) {
        const auto c = lammps_side_wall_coefficients(config, k, s);
        EXPECT_NEAR(lammps_collision_time(c.kn, c.eta_n0, c.nominal_effective_mass()) / k.collision_time, 1.0, 1e-12);
        EXPECT_EQ(c.mu, config.walls.wall_friction);
      }
    }
  }
}

TEST(LammpsExport, DeckHoldsEveryFixWithTheScenesNumbers) {
  const SceneConfig config = small_config();
  const LammpsScene scene = built_scene(config);
  const std::string deck = lammps_input_deck(scene, {});
  const ContactConstants& k = scene.constants;

  EXPECT_EQ(lines_starting(deck, "pair_style").at(0).at(1), "granular");
  EXPECT_EQ(lines_starting(deck, "boundary").at(0), (std::vector<std::string>{"boundary", "p", "f", "fm"}));
  EXPECT_EQ(lines_starting(deck, "atom_style").at(0).at(1), "sphere");
  EXPECT_EQ(lines_starting(deck, "read_data").at(0).at(1), "data.granseg");
  EXPECT_EQ(std::stod(lines_starting(deck, "timestep").at(0).at(1)), k.dt);

  // pair_coeff lines: the six type pairs, each giving t_c for its nominal masses.
  const std::map<std::pair<int, int>, double> nominal_meff = {{{1, 1}, 0.5},
                                                              {{1, 2}, 27.0 / 8.0 / (1.0 + 27.0 / 8.0)},
                                                              {{2, 2}, 27.0 / 16.0},
                                                              {{1, 3}, 1.0},
                                                              {{2, 3}, 27.0 / 8.0}};
  const auto coeffs = lines_starting(deck, "pair_coeff");
  ASSERT_EQ(coeffs.size(), 6u);
  for (const auto& w : coeffs) {
    ASSERT_GE(w.size(), 13u);
    EXPECT_EQ(w[3], "hooke");
    EXPECT_EQ(w[6], "tangential");
    EXPECT_EQ(w[7], "linear_history");
    EXPECT_EQ(w[11], "damping");
    EXPECT_EQ(w[12], "mass_velocity");
    const auto key = std::pair{std::stoi(w[1]), std::stoi(w[2])};
    if (key == std::pair{3, 3}) continue;
    ASSERT_TRUE(nominal_meff.count(key)) << w[1] << " " << w[2];
    EXPECT_NEAR(collision_time_of(w, 3, nominal_meff.at(key)) / k.collision_time, 1.0, 1e-12);
    EXPECT_EQ(std::stod(w[10]), config.contact.friction);
  }
  const auto exclude = lines_starting(deck, "neigh_modify").at(0);
  EXPECT_NE(std::find(exclude.begin(), exclude.end(), "exclude"), exclude.end());

  // Side walls: one fix wall/gran per grain type, planes at y = 0 and W, mu_pw.
  int walls = 0;
  for (const auto& w : lines_starting(deck, "fix")) {
    if (w.size() < 4 || w[3] != "wall/gran") continue;
    ++walls;
    ASSERT_EQ(w.size(), 18u);
    EXPECT_EQ(w[4], "granular");
    EXPECT_EQ(w[5], "hooke");
    EXPECT_EQ(w[14], "mass_velocity");
    EXPECT_EQ(w[15], "yplane");
    EXPECT_EQ(std::stod(w[16]), 0.0);
    EXPECT_EQ(std::stod(w[17]), config.box.width);
    EXPECT_EQ(std::stod(w[12]), config.walls.wall_friction);
    const double mass = w[2] == "large" ? 27.0 / 8.0 : 1.0;
    EXPECT_NEAR(collision_time_of(w, 5, mass) / k.collision_time, 1.0, 1e-12) << w[2];
  }
  EXPECT_EQ(walls, 2);

  const auto freeze = fix_named(deck, "freeze");
  ASSERT_FALSE(freeze.empty());
  EXPECT_EQ(freeze[2], "bottom");
  const auto move = fix_named(deck, "move");
  ASSERT_EQ(move.size(), 8u);
  EXPECT_EQ(move[2], "bottom");
  EXPECT_EQ(move[4], "linear");
  EXPECT_EQ(std::stod(move[5]), config.walls.velocity);
  EXPECT_EQ(std::stod(move[6]), 0.0);
  EXPECT_EQ(std::stod(move[7]), 0.0);
  const auto rigid = fix_named(deck, "rigid");
  EXPECT_EQ(rigid, (std::vector<std::string>{"fix", "lid", "lid", "rigid", "single", "force", "*", "off", "off", "on",
                                             "torque", "*", "off", "off", "off"}));
  const auto gravity = fix_named(deck, "gravity");
  ASSERT_FALSE(gravity.empty());
  EXPECT_EQ(gravity[2], "grains");
  EXPECT_EQ(fix_named(deck, "nve/sphere").at(2), "grains");

  // The lid is pressed by exactly the grains' weight, spread over its spheres.
  const std::set<long> bottom = group_ids(deck, "bottom");
  const std::set<long> lid = group_ids(deck, "lid");
  const auto load = fix_named(deck, "addforce");
  ASSERT_EQ(load.size(), 7u);
  EXPECT_EQ(load[2], "lid");
  EXPECT_NEAR(-std::stod(load[6]) * static_cast<double>(lid.size()), scene.lid_load, 1e-9 * scene.lid_load);

  // The groups are exactly the scene's wall spheres (LAMMPS id = granseg id + 1).
  std::set<long> expected_bottom, expected_lid;
  for (std::size_t i = 0; i < scene.frame.size(); ++i) {
    if (scene.frame.species[i] != Species::wall) continue;
    (is_bottom_wall_sphere(scene.frame, i) ? expected_bottom : expected_lid).insert(scene.frame.id[i] + 1);
  }
  EXPECT_EQ(bottom, expected_bottom);
  EXPECT_EQ(lid, expected_lid);
  EXPECT_FALSE(bottom.empty());
  EXPECT_EQ(bottom.size(), lid.size());

  EXPECT_NE(deck.find("# What LAMMPS cannot match"), std::string::npos);
  EXPECT_NE(deck.find("polydispersity"), std::string::npos);
}

TEST(LammpsExport, DataFileIsTheScene) {
  const SceneConfig config = small_config();
  const LammpsScene scene = built_scene(config);
  const std::string data = lammps_data_file(scene, {});
  std::istringstream in(data);
  std::string line;
  long atoms = -1, types = -1;
  double box[3][2] = {};
  std::map<long, std::vector<double>> rows;
  std::string section;
  while (std::getline(in, line)) {
    std::istringstream w(line);
    std::vector<std::string> words;
    for (std::string word; w >> word;) words.push_back(word);
    if (words.empty()) continue;
    if (words.size() == 2 && words[1] == "atoms")
      atoms = std::stol(words[0]);
    else if (words.size() == 3 && words[1] == "atom" && words[2] == "types")
      types = std::stol(words[0]);
    else if (words.size() == 4 && words[2].size() == 3 && words[2].substr(1) == "lo") {
      const int axis = words[2][0] - 'x';
      box[axis][0] = std::stod(words[0]);
      box[axis][1] = std::stod(words[1]);
    } else if (words[0] == "Atoms" || words[0] == "Velocities")
      section = words[0];
    else if (section == "Atoms") {
      ASSERT_EQ(words.size(), 7u) << line;
      std::vector<double> v;
      for (const auto& word : words) v.push_back(std::stod(word));
      rows[std::stol(words[0])] = v;
    }
  }
  const Frame& f = scene.frame;
  EXPECT_EQ(atoms, static_cast<long>(f.size()));
  EXPECT_EQ(types, 3);
  EXPECT_EQ(box[0][0], 0.0);
  EXPECT_EQ(box[0][1], config.box.length_x);
  EXPECT_EQ(box[1][0], 0.0);
  EXPECT_EQ(box[1][1], config.box.width);
  ASSERT_EQ(rows.size(), f.size());
  double lid_mass = 0.0;
  std::map<int, int> type_count;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto& r = rows.at(f.id[i] + 1);
    const int type = static_cast<int>(r[1]);
    ++type_count[type];
    EXPECT_EQ(type, f.species[i] == Species::small ? 1 : (f.species[i] == Species::large ? 2 : 3));
    EXPECT_EQ(r[2], 2.0 * f.radius[i]);
    EXPECT_EQ(r[4], f.x[i]);
    EXPECT_EQ(r[5], f.y[i]);
    EXPECT_EQ(r[6], f.z[i]);
    const double mass = r[3] * std::numbers::pi / 6.0 * r[2] * r[2] * r[2];
    if (f.species[i] != Species::wall) {
      EXPECT_NEAR(mass, f.mass[i], 1e-12 * f.mass[i]);
    }
    if (f.species[i] == Species::wall && !is_bottom_wall_sphere(f, i)) lid_mass += mass;
    EXPECT_GE(r[4], box[0][0]);
    EXPECT_LT(r[4], box[0][1]);
    EXPECT_GE(r[5] - 0.5 * r[2], box[1][0] - 1e-12);
    EXPECT_LE(r[5] + 0.5 * r[2], box[1][1] + 1e-12);
    EXPECT_GT(r[6] - 0.5 * r[2], box[2][0]);
    EXPECT_LT(r[6] + 0.5 * r[2], box[2][1]);
  }
  EXPECT_NEAR(lid_mass, scene.lid_mass, 1e-9 * scene.lid_mass);
  EXPECT_GT(type_count[1], 0);
  EXPECT_GT(type_count[2], 0);
}

TEST(LammpsExport, ExportWritesBothFilesAndRefusesASceneWithoutLid) {
  const fs::path folder = fs::temp_directory_path() / "granseg_test_lammps_export_files";
  fs::remove_all(folder);
  LammpsScene scene = built_scene(small_config());
  const auto result = export_lammps(scene, folder / "deck", {});
  EXPECT_TRUE(fs::exists(result.input));
  EXPECT_TRUE(fs::exists(result.data));
  EXPECT_EQ(result.atoms, static_cast<std::int64_t>(scene.frame.size()));

  // Without lid spheres nothing is written at all.
  LammpsScene broken = scene;
  for (std::size_t i = 0; i < broken.frame.size(); ++i) {
    if (broken.frame.species[i] == Species::wall) broken.frame.z[i] = broken.frame.cell.z_bottom;
  }
  EXPECT_THROW(export_lammps(broken, folder / "broken", {}), granseg::RunError);
  EXPECT_FALSE(fs::exists(folder / "broken" / "in.granseg"));
  EXPECT_FALSE(fs::exists(folder / "broken" / "data.granseg"));
  fs::remove_all(folder);
}

TEST(LammpsExport, SceneOfASimulationKeepsItsWallsAndLid) {
  const SceneConfig config = small_config();
  const Simulation sim(config, 11);
  const LammpsScene scene = lammps_scene_of(sim);
  ASSERT_EQ(scene.frame.size(), sim.state().size());
  std::size_t bottom = 0, lid = 0, grains = 0;
  for (std::size_t i = 0; i < scene.frame.size(); ++i) {
    if (scene.frame.species[i] != Species::wall)
      ++grains;
    else if (is_bottom_wall_sphere(scene.frame, i))
      ++bottom;
    else
      ++lid;
  }
  EXPECT_EQ(grains, sim.state().n_flowing);
  EXPECT_EQ(bottom, sim.state().n_bottom);
  EXPECT_EQ(lid, sim.state().n_top);
  EXPECT_EQ(scene.lid_mass, sim.lid().mass);
  EXPECT_EQ(scene.lid_load, sim.lid().load);
  EXPECT_EQ(scene.constants.dt, sim.dt());
  const std::string deck = lammps_input_deck(scene, {});
  EXPECT_EQ(group_ids(deck, "bottom").size(), sim.state().n_bottom);
  EXPECT_EQ(group_ids(deck, "lid").size(), sim.state().n_top);
}

}  // namespace
