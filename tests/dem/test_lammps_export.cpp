// The LAMMPS export: coefficients per type pair are granseg's contact constants for the nominal
// masses, the deck holds every fix the scene needs with the scene's numbers, the data file is the
// scene, and in Debian's lmp (installed by the test command's set-up) the deck runs and a head-on
// collision of every pair type gives granseg's collision time and restitution.
#include "common/errors.hpp"
#include "dem/lammps_export.hpp"
#include "dem/scene_builder.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

namespace {

using namespace granseg::dem;
namespace fs = std::filesystem;
using granseg::Json;

SceneConfig small_config(double size_ratio = 1.5, double restitution = 0.7) {
  Json dem = {{"box", {{"length_x", 8.0}, {"width", 6.0}}},
              {"mixture", {{"size_ratio", size_ratio}, {"mass_ratio", 1.0}, {"total_mass", 320.0}}},
              {"contact", {{"stiffness", 1e3}, {"restitution", restitution}, {"dt_fraction", 0.02}}}};
  Json resolved = Json::object();
  return parse_scene_config(granseg::JsonReader(dem, "/dem", resolved));
}

// A scene straight from the builder (the fill before settling), as the export sees it.
LammpsScene built_scene(const SceneConfig& config, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  ParticleState state;
  LidState lid;
  build_scene(config, rng, state, lid);
  LammpsScene scene;
  scene.config = config;
  scene.constants = derive_contact_constants(config);
  scene.lid_mass = lid.mass;
  scene.lid_load = lid.load;
  scene.case_name = "export-test";
  Frame& f = scene.frame;
  f.cell = {config.box.length_x, config.box.width, 0.0, lid.z, config.walls.velocity};
  f.resize(state.size());
  for (std::size_t i = 0; i < state.size(); ++i) {
    f.id[i] = state.id[i];
    f.species[i] = state.species[i];
    f.radius[i] = state.radius[i];
    f.mass[i] = state.mass[i];
    f.x[i] = std::fmod(state.position[i].x + config.box.length_x, config.box.length_x);
    f.y[i] = state.position[i].y;
    f.z[i] = state.position[i].z;
    f.vx[i] = state.velocity[i].x;
    f.vy[i] = state.velocity[i].y;
    f.vz[i] = state.velocity[i].z;
  }
  return scene;
}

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

// Debian's lmp: scripts/install-deps.sh installs the package lammps for the test command, so a
// missing lmp is a failure of the set-up, not a reason to skip.
bool lmp_installed() { return std::system("command -v lmp > /dev/null 2>&1") == 0; }
constexpr const char* lmp_missing = "lmp not found: scripts/install-deps.sh installs Debian's package lammps";

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Runs `lmp -in deck` in `folder`; the screen output (the whole text LAMMPS printed).
std::string run_lmp(const fs::path& folder, const std::string& deck_name, const std::string& arguments, int& status) {
  const std::string command = "cd '" + folder.string() + "' && lmp -in " + deck_name + " " + arguments +
                              " -log none -screen screen.txt > /dev/null 2>&1";
  status = std::system(command.c_str());
  return read_text(folder / "screen.txt");
}

// The numeric rows of the thermo table whose header line starts with `header`.
std::vector<std::vector<double>> thermo_rows(const std::string& log, const std::string& header) {
  std::istringstream in(log);
  std::string line;
  std::vector<std::vector<double>> rows;
  bool in_table = false;
  std::size_t columns = 0;
  while (std::getline(in, line)) {
    if (line.find(header) != std::string::npos) {
      in_table = true;
      std::istringstream w(line);
      columns = 0;
      for (std::string word; w >> word;) ++columns;
      continue;
    }
    if (line.rfind("Loop time", 0) == 0) in_table = false;
    if (!in_table) continue;
    std::istringstream w(line);
    std::vector<double> row;
    for (double v; w >> v;) row.push_back(v);
    if (row.size() == columns) rows.push_back(row);
  }
  return rows;
}

// The last thermo row (step time lid_z ke atoms) of the exported deck's screen log.
std::vector<double> last_thermo_row(const std::string& log) {
  const auto rows = thermo_rows(log, "Step Time v_lid_z");
  return rows.empty() ? std::vector<double>{} : rows.back();
}

// ---- Binary collisions in LAMMPS with the exported coefficients ----
//
// Every grain pair type (small-small, small-large, large-large, and each grain against a frozen
// wall sphere) and each grain type against the side wall collide head on, once, in one LAMMPS
// run: no gravity, approach speed 1, each collision far from the others. The deck takes the
// export's pair_style, pair_coeff and fix wall/gran lines verbatim. From LAMMPS's own thermo
// output (gap and normal relative velocity of each collision at every step): the contact time
// is the time between the gap's two zero crossings (linear interpolation between steps) and
// the restitution the rebound speed over the approach speed. Both must be granseg's t_c and the
// case's e_n, for every nominal pair.
struct LammpsCollision {
  std::string name;
  double contact_time = 0.0;
  double restitution = 0.0;
  bool complete = false;  // the gap closed, opened again, and the spheres separate
};

std::string num17(double v) {
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

std::vector<LammpsCollision> lammps_binary_collisions(const LammpsScene& scene, const fs::path& folder,
                                                      double steps_per_contact, std::string& log) {
  const std::string deck = lammps_input_deck(scene, {});
  const SceneConfig& config = scene.config;
  const double d_small = small_diameter(), d_large = large_diameter(config), d_wall = config.walls.sphere_diameter;
  const double width = config.box.width;
  const double dt = scene.constants.collision_time / steps_per_contact;
  const double gap0 = 20.0 * dt;                  // reached in 20 steps at the approach speed 1
  const double density = 6.0 / std::numbers::pi;  // sphere_mass(d) = d^3

  struct Atom {
    int type;
    double diameter, x, y, z, vx, vy;
    bool frozen;
  };
  std::vector<Atom> atoms;
  std::vector<std::string> names, gaps, speeds;
  // Pairs along x at heights 3 apart, in the middle of the width (away from the side walls).
  const struct {
    const char* name;
    int ti, tj;
    double di, dj;
  } pairs[] = {{"small-small", 1, 1, d_small, d_small},
               {"small-large", 1, 2, d_small, d_large},
               {"large-large", 2, 2, d_large, d_large},
               {"small-wall sphere", 1, 3, d_small, d_wall},
               {"large-wall sphere", 2, 3, d_large, d_wall}};
  double z = 2.0;
  for (const auto& p : pairs) {
    const bool frozen = p.tj == 3;
    const std::size_t a = atoms.size() + 1, b = atoms.size() + 2;  // LAMMPS ids
    const double radsum = 0.5 * (p.di + p.dj);
    atoms.push_back({p.ti, p.di, 10.0, 0.5 * width, z, frozen ? 1.0 : 0.5, 0.0, false});
    atoms.push_back({p.tj, p.dj, 10.0 + radsum + gap0, 0.5 * width, z, frozen ? 0.0 : -0.5, 0.0, frozen});
    names.push_back(p.name);
    gaps.push_back("x[" + std::to_string(b) + "]-x[" + std::to_string(a) + "]-" + num17(radsum));
    speeds.push_back("vx[" + std::to_string(b) + "]-vx[" + std::to_string(a) + "]");
    z += 1.5 + std::max(p.di, p.dj);
  }
  // One grain of each type moving onto the side wall y = 0.
  for (const auto& [name, type, d] : {std::tuple{"small-side wall", 1, d_small}, {"large-side wall", 2, d_large}}) {
    const std::size_t a = atoms.size() + 1;
    atoms.push_back({type, d, 30.0, 0.5 * d + gap0, z, 0.0, -1.0, false});
    names.push_back(name);
    gaps.push_back("y[" + std::to_string(a) + "]-" + num17(0.5 * d));
    speeds.push_back("vy[" + std::to_string(a) + "]");
    z += 1.5 + d;
  }

  std::string in =
      "units lj\natom_style sphere\ndimension 3\nboundary p f p\natom_modify map array\n"
      "comm_modify vel yes\n";
  in += "region box block 0 40 0 " + num17(width) + " 0 " + num17(z + 2.0) + " units box\ncreate_box 3 box\n";
  std::string frozen_ids;
  for (std::size_t k = 0; k < atoms.size(); ++k) {
    const Atom& a = atoms[k];
    const std::string id = std::to_string(k + 1);
    in += "create_atoms " + std::to_string(a.type) + " single " + num17(a.x) + " " + num17(a.y) + " " + num17(a.z) +
          " units box\n";
    in += "set atom " + id + " diameter " + num17(a.diameter) + " density " + num17(density) + "\n";
    if (a.frozen) frozen_ids += " " + id;
  }
  in += "group frozen id" + frozen_ids + "\n";
  in += "group mobile subtract all frozen\n";
  in += "group small type 1\ngroup large type 2\n";
  for (std::size_t k = 0; k < atoms.size(); ++k) {
    const std::string id = std::to_string(k + 1);
    in += "group one_" + id + " id " + id + "\n";
    in += "velocity one_" + id + " set " + num17(atoms[k].vx) + " " + num17(atoms[k].vy) + " 0 units box\n";
  }
  in += "neighbor 0.3 bin\nneigh_modify delay 0 every 1 check yes\n";
  // The export's interaction lines, verbatim.
  std::istringstream deck_lines(deck);
  int coefficient_lines = 0;
  for (std::string line; std::getline(deck_lines, line);) {
    if (line.rfind("pair_style", 0) == 0 || line.rfind("pair_coeff", 0) == 0 || line.rfind("fix side_walls_", 0) == 0) {
      in += line + "\n";
      ++coefficient_lines;
    }
  }
  if (coefficient_lines != 1 + 6 + 2) ADD_FAILURE() << "the deck's interaction lines changed:\n" << deck;
  in += "fix frozen frozen freeze\nfix move mobile nve/sphere\n";
  in += "timestep " + num17(dt) + "\n";
  std::string columns;
  for (std::size_t c = 0; c < names.size(); ++c) {
    in += "variable gap" + std::to_string(c) + " equal " + gaps[c] + "\n";
    in += "variable speed" + std::to_string(c) + " equal " + speeds[c] + "\n";
    columns += " v_gap" + std::to_string(c) + " v_speed" + std::to_string(c);
  }
  in += "thermo_style custom step time" + columns + "\n";
  in += "thermo_modify format float %.17g norm no lost error\nthermo 1\n";
  in += "run " + std::to_string(static_cast<long>(steps_per_contact + 200)) + "\n";

  fs::create_directories(folder);
  std::ofstream(folder / "in.collisions") << in;
  int status = 0;
  log = run_lmp(folder, "in.collisions", "", status);
  if (status != 0) ADD_FAILURE() << "lmp failed:\n" << log << "\ndeck:\n" << in;

  const auto rows = thermo_rows(log, "Step Time v_gap0");
  std::vector<LammpsCollision> out;
  for (std::size_t c = 0; c < names.size(); ++c) {
    LammpsCollision r;
    r.name = names[c];
    const std::size_t g = 2 + 2 * c, v = g + 1;
    double t_in = -1.0, t_out = -1.0;
    for (std::size_t k = 1; k < rows.size(); ++k) {
      const double g0 = rows[k - 1][g], g1 = rows[k][g];
      const double t = rows[k - 1][1] + (rows[k][1] - rows[k - 1][1]) * g0 / (g0 - g1);
      if (t_in < 0.0 && g0 > 0.0 && g1 <= 0.0)
        t_in = t;
      else if (t_in >= 0.0 && t_out < 0.0 && g0 <= 0.0 && g1 > 0.0)
        t_out = t;
    }
    if (!rows.empty() && t_in >= 0.0 && t_out > t_in) {
      r.complete = rows.back()[g] > 0.0 && rows.back()[v] > 0.0;
      r.contact_time = t_out - t_in;
      r.restitution = rows.back()[v] / -rows.front()[v];
    }
    out.push_back(r);
  }
  return out;
}

TEST(LammpsExport, BinaryCollisionsInLammpsHaveGransegsCollisionTimeAndRestitution) {
  ASSERT_TRUE(lmp_installed()) << lmp_missing;
  // dt = t_c / 2000: LAMMPS's velocity Verlet evaluates the damping with the half-step velocity,
  // an error of order eta_n dt (1 + e) / (2 e) in e_n, 4e-4 at e_n = 0.7; the contact time's
  // errors, (omega dt)^2 / 24 and the interpolated crossings, are far smaller.
  const double steps_per_contact = 2000.0, tolerance = 1e-3;
  for (const auto& [R, e] : {std::pair{1.5, 0.7}, std::pair{2.0, 0.9}}) {
    const SceneConfig config = small_config(R, e);
    const LammpsScene scene = built_scene(config);
    const fs::path folder =
        fs::temp_directory_path() / ("granseg_test_lammps_collisions_" + std::to_string(::getpid()));
    fs::remove_all(folder);
    std::string log;
    const auto collisions = lammps_binary_collisions(scene, folder, steps_per_contact, log);
    ASSERT_EQ(collisions.size(), 7u);
    for (const auto& c : collisions) {
      ASSERT_TRUE(c.complete) << c.name << " (R " << R << "): no complete collision in\n" << log;
      EXPECT_NEAR(c.contact_time / scene.constants.collision_time, 1.0, tolerance) << c.name << ", R " << R;
      EXPECT_NEAR(c.restitution / e, 1.0, tolerance) << c.name << ", R " << R;
    }
    fs::remove_all(folder);
  }
}

TEST(LammpsExport, DeckRunsInDebiansLammps) {
  ASSERT_TRUE(lmp_installed()) << lmp_missing;
  const fs::path folder = fs::temp_directory_path() / "granseg_test_lammps_export_run";
  fs::remove_all(folder);
  const LammpsScene scene = built_scene(small_config());
  LammpsExportOptions options;
  options.thermo_every = 100;
  export_lammps(scene, folder, options);
  int status = 0;
  const std::string log = run_lmp(folder, "in.granseg", "-var steps 400", status);
  ASSERT_EQ(status, 0) << log;
  EXPECT_EQ(log.find("ERROR"), std::string::npos) << log;
  const auto row = last_thermo_row(log);
  ASSERT_EQ(row.size(), 5u) << log;
  EXPECT_EQ(row[0], 400.0);
  EXPECT_EQ(row[4], static_cast<double>(scene.frame.size())) << "atoms lost";
  // From rest, the lid falls under its load (a = -load/M = -g while it touches nothing).
  const double t = 400.0 * scene.constants.dt;
  EXPECT_NEAR(row[1], t, 1e-4 * t);
  const double expected_drop = 0.5 * scene.lid_load / scene.lid_mass * t * t;
  EXPECT_NEAR(scene.frame.cell.z_top - row[2], expected_drop, 1e-6 + 1e-3 * expected_drop);
  fs::remove_all(folder);
}

}  // namespace

namespace {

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
