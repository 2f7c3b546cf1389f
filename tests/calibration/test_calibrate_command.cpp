// `granseg calibrate` through the real executable: a LAMMPS dump in, a valid closure file out;
// bad input gives exit 2, one message naming the file and line, and no closure file.
#include "temp_folder_test.hpp"
#include "calibration/closure_file.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;

int run(const std::string& args, const fs::path& dir, std::string& err) {
  const std::string cmd = "cd '" + dir.string() + "' && '" + std::string(GRANSEG_BINARY) + "' " + args +
                          " > out.txt 2> err.txt";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(dir / "err.txt");
  std::stringstream s;
  s << in.rdbuf();
  err = s.str();
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// Walls at z = 0 and 12, 1000 flowing spheres with v_x = 2 exp(-z/3), random vertical walks.
void write_dumps(const fs::path& dir, std::size_t steps) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  struct P { int type; double r, x, y, z; };
  std::vector<P> parts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 5; ++j) {
      parts.push_back({3, 0.5, i + 0.5, j + 0.5, 0.0});
      parts.push_back({3, 0.5, i + 0.5, j + 0.5, 12.0});
    }
  for (int k = 0; k < 1000; ++k)
    parts.push_back({k % 2 ? 2 : 1, k % 2 ? 0.75 : 0.5, 10 * u(rng), 5 * u(rng), 1 + 10 * u(rng)});
  for (std::size_t s = 0; s < steps; ++s) {
    std::ofstream f(dir / ("run." + std::to_string(s * 100) + ".dump"));
    f << "ITEM: TIMESTEP\n" << s * 100 << "\nITEM: NUMBER OF ATOMS\n" << parts.size()
      << "\nITEM: BOX BOUNDS pp ff fm\n0 10\n0 5\n-1 13\nITEM: ATOMS id type x y z vx vy vz radius\n";
    for (std::size_t n = 0; n < parts.size(); ++n) {
      const P& p = parts[n];
      const double vx = p.type == 3 ? (p.z < 6 ? 2.0 : 0.0) : 2 * std::exp(-p.z / 3) + 0.01 * g(rng);
      f << n + 1 << ' ' << p.type << ' ' << p.x << ' ' << p.y << ' ' << p.z << ' ' << vx << " 0 "
        << (p.type == 3 ? 0.0 : 0.02 * g(rng)) << ' ' << p.r << '\n';
    }
    for (auto& p : parts)
      if (p.type != 3) p.z = std::clamp(p.z + std::sqrt(0.02) * g(rng), 1.0, 11.0);
  }
}

class CalibrateCommand : public testing::TempFolderTest {
 protected:
  CalibrateCommand() : TempFolderTest("granseg_calibrate_command_") {}
  void SetUp() override {
    TempFolderTest::SetUp();
    write_dumps(dir, 10);
  }
};

TEST_F(CalibrateCommand, WritesAClosureThatValidates) {
  std::string err;
  ASSERT_EQ(run("calibrate 'run.*.dump' --types small=1,large=2,wall=3 --timestep 0.01 -o closure.json", dir, err), 0)
      << err;
  const Json closure = read_closure_file((dir / "closure.json").string());
  EXPECT_NEAR(closure["fits"]["velocity"]["parameters"]["lambda"]["value"].get<double>(), 3.0, 0.3);
  EXPECT_EQ(closure["settings"]["types"], "small=1,large=2,wall=3");
}

TEST_F(CalibrateCommand, AMalformedDumpNamesFileAndLineAndLeavesNoClosure) {
  {
    std::ofstream f(dir / "run.5000.dump");
    f << "ITEM: TIMESTEP\n5000\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp ff fm\n0 10\n0 5\n-1 13\n"
         "ITEM: ATOMS id type x y z vx vy vz\n1 1 0 0 2 0 0 0\n";
  }
  std::string err;
  EXPECT_EQ(run("calibrate 'run.*.dump' --types small=1,large=2,wall=3 -o closure.json", dir, err), 2);
  EXPECT_NE(err.find("run.5000.dump:9: missing column \"radius\""), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "closure.json"));
  EXPECT_EQ(run("calibrate run.0.dump --types small=1,large=2 -o closure.json", dir, err), 2);
  EXPECT_NE(err.find("run.0.dump:10: atom type 3 has no mapping"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "closure.json"));
}

}  // namespace
}  // namespace granseg::calibration
