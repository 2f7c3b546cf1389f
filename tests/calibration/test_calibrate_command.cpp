// `granseg calibrate` through the real executable: a LAMMPS dump in, a valid closure file out;
// bad input gives exit 2, one message naming the file and line, and no closure file.
#include "calibration/closure_file.hpp"
#include "calibration/segregation_laws.hpp"
#include "tests/common/temp_folder_test.hpp"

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

int run(const std::string& args, const fs::path& dir, std::string& err, std::string* out = nullptr) {
  const std::string cmd =
      "cd '" + dir.string() + "' && '" + std::string(GRANSEG_BINARY) + "' " + args + " > out.txt 2> err.txt";
  const int raw = std::system(cmd.c_str());
  const auto read = [&](const char* name) {
    std::ifstream in(dir / name);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  err = read("err.txt");
  if (out) *out = read("out.txt");
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// Equal numbers of spheres of d = 1 and 1.5: the large volume fraction is 1.5^3 / (1 + 1.5^3).
constexpr double large_share = 3.375 / 4.375;
constexpr double mean_dbar = large_share * 1.5 + (1.0 - large_share);

// Two synthetic flows between walls at z = 0 and 12, 1000 flowing spheres, one frame per 100
// steps (--timestep 0.01: one time unit).
//  - exponential: v_x = 2 exp(-z/3), D = 0.01, walks clamped to [1, 11] (the kinematics tests);
//  - couette: v_x = 0.2 (12 - z), so gdot = 0.2 everywhere (the closure's shear-rate table,
//    carried flat to the walls, is then right at every diffusion bin), D = known_A gdot dbar^2,
//    and a species drift of +-0.03 per frame (large up). Walkers start in [2, 10] and walk
//    freely: no wall is within reach (4 sqrt(2 D 9) = 1.8 d), so no bin's spread is cut off.
constexpr double known_A = 0.03;
constexpr double couette_gdot = 0.2;
enum class Flow { exponential, couette };

void write_dumps(const fs::path& dir, std::size_t steps, Flow flow = Flow::exponential,
                 const std::string& prefix = "run") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const bool couette = flow == Flow::couette;
  const auto v_x = [&](double z) { return couette ? couette_gdot * (12.0 - z) : 2 * std::exp(-z / 3); };
  const double D = couette ? known_A * couette_gdot * mean_dbar * mean_dbar : 0.01;
  const double drift = couette ? 0.03 : 0.0;
  struct P {
    int type;
    double r, x, y, z;
  };
  std::vector<P> parts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 5; ++j) {
      parts.push_back({3, 0.5, i + 0.5, j + 0.5, 0.0});
      parts.push_back({3, 0.5, i + 0.5, j + 0.5, 12.0});
    }
  for (int k = 0; k < 1000; ++k)
    parts.push_back(
        {k % 2 ? 2 : 1, k % 2 ? 0.75 : 0.5, 10 * u(rng), 5 * u(rng), couette ? 2 + 8 * u(rng) : 1 + 10 * u(rng)});
  for (std::size_t s = 0; s < steps; ++s) {
    std::ofstream f(dir / (prefix + "." + std::to_string(s * 100) + ".dump"));
    if (couette) f.precision(10);
    f << "ITEM: TIMESTEP\n"
      << s * 100 << "\nITEM: NUMBER OF ATOMS\n"
      << parts.size() << "\nITEM: BOX BOUNDS pp ff fm\n0 10\n0 5\n-1 13\nITEM: ATOMS id type x y z vx vy vz radius\n";
    for (std::size_t n = 0; n < parts.size(); ++n) {
      const P& p = parts[n];
      const double vx = p.type == 3 ? (p.z < 6 ? v_x(0.0) : 0.0) : v_x(p.z) + 0.01 * g(rng);
      f << n + 1 << ' ' << p.type << ' ' << p.x << ' ' << p.y << ' ' << p.z << ' ' << vx << " 0 "
        << (p.type == 3 ? 0.0 : 0.02 * g(rng)) << ' ' << p.r << '\n';
    }
    for (auto& p : parts) {
      if (p.type == 3) continue;
      p.z += (p.type == 2 ? drift : -drift) + std::sqrt(2 * D) * g(rng);
      if (!couette) p.z = std::clamp(p.z, 1.0, 11.0);
    }
  }
}

class CalibrateCommand : public granseg::testing::TempFolderTest {
 protected:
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

// The diffusion law of the closure from displacements with a known D and a species drift: the
// drift must be removed (read as diffusion it would add (v tau)^2 = 0.0144 d^2 to the 4-frame
// mean square of 2 D tau = 0.09 d^2, i.e. about 10 % to A), and A must come back within three
// of its standard errors.
TEST_F(CalibrateCommand, TheDiffusionLawRecoversTheKnownCoefficient) {
  write_dumps(dir, 10, Flow::couette, "couette");
  std::string err;
  ASSERT_EQ(run("calibrate 'couette.*.dump' --types small=1,large=2,wall=3 --timestep 0.01 -o closure.json", dir, err),
            0)
      << err;
  const Json closure = read_closure_file((dir / "closure.json").string());
  ASSERT_EQ(closure["diffusion"]["law"], "shear_rate");
  const Json& A = closure["diffusion"]["parameters"]["A"];
  EXPECT_NEAR(A["value"].get<double>(), known_A, 3 * A["standard_error"].get<double>());
  EXPECT_LT(A["standard_error"].get<double>(), 0.05 * known_A);  // 0.0298 +- 0.0011 measured
}

TEST_F(CalibrateCommand, ListLawsPrintsEveryCandidateAndWritesNothing) {
  std::string err, out;
  ASSERT_EQ(run("calibrate --list-laws", dir, err, &out), 0) << err;
  for (const std::string& name : segregation_law_names())
    EXPECT_NE(out.find(name), std::string::npos) << name << " missing from\n" << out;
  EXPECT_EQ(out, list_segregation_laws());
  EXPECT_FALSE(fs::exists(dir / "closure.json"));
}

// --bin-width is the coarse-graining grid of the local method: 0.25 on the 12 d cell gives 48 bins, so the
// kinematic tables have their nodes 0.25 apart (between the end points carried to 0 and H).
TEST_F(CalibrateCommand, BinWidthSetsTheCoarseGrainingGrid) {
  std::string err;
  ASSERT_EQ(run("calibrate 'run.*.dump' --types small=1,large=2,wall=3 --timestep 0.01 --method local --bin-width 0.25 "
                "-o closure.json",
                dir, err),
            0)
      << err;
  const Json closure = read_closure_file((dir / "closure.json").string());
  EXPECT_EQ(closure["settings"]["bin_width"], 0.25);
  const auto z = closure["kinematics"]["shear_rate"]["z"].get<std::vector<double>>();
  ASSERT_GT(z.size(), 10u);
  EXPECT_EQ(z.front(), 0.0);
  EXPECT_EQ(z.back(), 12.0);
  for (std::size_t k = 2; k + 1 < z.size(); ++k) EXPECT_NEAR(z[k] - z[k - 1], 0.25, 1e-12) << "node " << k;
  EXPECT_EQ(run("calibrate 'run.*.dump' --types small=1,large=2,wall=3 --bin-width 0 -o closure2.json", dir, err), 2);
  EXPECT_NE(err.find("--bin-width must be > 0"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "closure2.json"));
}

// --R is the size ratio of the mixture: it is stored, and the diffusion law D = A gdot dbar^2
// reads dbar = d_S (c R + 1 - c), so the same displacements give A smaller by dbar(1.5)^2 /
// dbar(2)^2 = 0.61 at the data's large volume fraction c = 0.77.
TEST_F(CalibrateCommand, TheSizeRatioEntersTheMixtureDiameter) {
  write_dumps(dir, 10, Flow::couette, "couette");
  std::string err;
  const std::string base = "calibrate 'couette.*.dump' --types small=1,large=2,wall=3 --timestep 0.01 --method local ";
  ASSERT_EQ(run(base + "-o r15.json", dir, err), 0) << err;
  ASSERT_EQ(run(base + "--R 2 -o r2.json", dir, err), 0) << err;
  const Json r15 = read_closure_file((dir / "r15.json").string());
  const Json r2 = read_closure_file((dir / "r2.json").string());
  EXPECT_EQ(r15["mixture"]["R"], 1.5);
  EXPECT_EQ(r2["mixture"]["R"], 2.0);
  EXPECT_EQ(r2["settings"]["R"], 2.0);
  const auto A = [](const Json& c) {
    return c["fits"]["diffusion_shear_rate"]["parameters"]["A"]["value"].get<double>();
  };
  const double d15 = large_share * 1.5 + 1 - large_share, d2 = large_share * 2 + 1 - large_share;
  // The bins' own c scatter by about 0.04 about the mean (a 2 d kernel holds ~170 spheres) and
  // the ratio moves by -0.25 per unit c: 0.01 per bin, about 0.004 over the six bins' weighted
  // mean (0.608 measured against 0.612).
  EXPECT_NEAR(A(r2) / A(r15), d15 * d15 / (d2 * d2), 3 * 0.004);
  EXPECT_EQ(run(base + "--R 0.5 -o bad.json", dir, err), 2);
  EXPECT_NE(err.find("--R must be >= 1"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
}

// --wall-velocity is the bottom wall's speed U of the dumps' scene: it goes into the closure's
// settings with the other reading options (the dumps do not say it).
TEST_F(CalibrateCommand, TheWallVelocityIsRecorded) {
  std::string err;
  const std::string base = "calibrate 'run.*.dump' --types small=1,large=2,wall=3 --timestep 0.01 ";
  ASSERT_EQ(run(base + "--wall-velocity 2 -o closure.json", dir, err), 0) << err;
  EXPECT_EQ(read_closure_file((dir / "closure.json").string())["settings"]["wall_velocity"], 2.0);
  EXPECT_EQ(run(base + "--wall-velocity nan -o bad.json", dir, err), 2);
  EXPECT_NE(err.find("--wall-velocity"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
}

}  // namespace
}  // namespace granseg::calibration
