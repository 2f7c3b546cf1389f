// The LAMMPS export in Debian's lmp (installed by the test command's set-up): the exported deck
// runs, and a head-on collision of every pair type with the exported coefficients gives
// granseg's collision time and restitution.
#include "dem/lammps_export.hpp"
#include "dem/scene_config.hpp"
#include "tests/dem/lammps_test_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

namespace {

using namespace granseg::dem;
using granseg::dem::lammps_test::built_scene;
using granseg::dem::lammps_test::small_config;
namespace fs = std::filesystem;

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

// Each collision's contact time (between the gap's sign changes, interpolated linearly in the
// thermo rows) and restitution (final over initial approach speed) from the thermo columns
// v_gap<c>, v_speed<c>; `complete` when the pair ends apart and separating.
std::vector<LammpsCollision> collisions_from_thermo(const std::string& log, const std::vector<std::string>& names) {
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

  return collisions_from_thermo(log, names);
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
