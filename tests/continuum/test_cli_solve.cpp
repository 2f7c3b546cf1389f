// The continuum commands end to end through the real executable: `granseg solve` writes the
// documented HDF5 layout with physically sane contents, `--list-terms` shows the whole registry,
// `granseg sweep` builds the grid / list it documents and gives the same numbers as `solve` and
// for any thread count, and the plot script makes its PNGs or fails clearly.
#include "common/h5file.hpp"
#include "continuum/terms.hpp"
#include "tests/continuum/test_cli_harness.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace granseg::test {
namespace {

using nlohmann::json;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

TEST(CliSolve, WritesTheDocumentedLayoutUnderTheCaseName) {
  ScratchDir dir("solve_layout");
  dir.write_json("case.json", example_case("quick"));
  const CliRun run = run_granseg({"solve", "case.json"}, dir.path());
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(run.out.find("final SI"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("steps"), std::string::npos) << run.out;
  ASSERT_EQ(dir.entries(), (std::vector<std::string>{"case.json", "quick.h5"}));

  const H5File file = H5File::open_read((dir / "quick.h5").string());
  const std::vector<double> z = file.read_doubles("/observables/profiles/z");
  const std::vector<double> times = file.read_doubles("/observables/profiles/c/time");
  std::vector<std::size_t> dims;
  const std::vector<double> c = file.read_doubles("/observables/profiles/c/value", &dims);
  const json quick = example_case("quick");
  const std::size_t cells = quick["continuum"]["grid"]["cells"].get<std::size_t>();
  ASSERT_EQ(z.size(), cells);
  ASSERT_EQ(dims, (std::vector<std::size_t>{times.size(), cells}));
  // Record 0 is the initial state; then the requested count of output times, ending at t_end.
  ASSERT_EQ(times.size(), quick["continuum"]["time"]["outputs"].get<std::size_t>() + 1);
  EXPECT_EQ(times.front(), 0.0);
  EXPECT_EQ(times.back(), quick["continuum"]["time"]["t_end"].get<double>());

  const double H = quick["continuum"]["H"].get<double>();
  const double h = H / static_cast<double>(cells);
  for (std::size_t k = 0; k < times.size(); ++k) {
    double mass = 0.0;
    for (std::size_t i = 0; i < cells; ++i) {
      const double value = c[k * cells + i];
      ASSERT_TRUE(value >= 0.0 && value <= 1.0) << "record " << k << " cell " << i << ": " << value;
      mass += value * h;
    }
    EXPECT_NEAR(mass, 0.5 * H, 1e-15 * H) << "record " << k;  // round-off of a 50-term sum (2e-16 H measured)
  }

  for (const char* name : {"SI", "COM_L", "COM_S"}) {
    const std::string base = std::string("/observables/scalars/") + name;
    EXPECT_EQ(file.read_doubles(base + "/time"), times) << name;
    EXPECT_EQ(file.read_doubles(base + "/value").size(), times.size()) << name;
  }
  const std::vector<double> SI = file.read_doubles("/observables/scalars/SI/value");
  EXPECT_NEAR(SI.front(), -1.0, 1e-15) << "inverse start: all large below all small";
  // S > 0 drives the large particles up, to a logistic of width ell = A dbar^2 / S between
  // 0.42 (dbar = 1) and 0.945 (dbar = 1.5), whose SI = 1 - 4 pi^2 ell^2 / (3 H^2) lies in
  // [0.981, 0.996] (0.9902 measured).
  EXPECT_GT(SI.back(), 1.0 - 4.0 * M_PI * M_PI * 0.945 * 0.945 / (3.0 * H * H));
  EXPECT_LT(SI.back(), 1.0 - 4.0 * M_PI * M_PI * 0.42 * 0.42 / (3.0 * H * H));

  const json stored = json::parse(file.read_string("/parameters/case"));
  EXPECT_EQ(stored["name"], "quick");
  EXPECT_EQ(stored["continuum"]["d_S"], 1.0) << "defaults are written into the resolved case";
  EXPECT_TRUE(file.exists("/provenance/json"));
  EXPECT_TRUE(file.exists("/h5md"));
}

// With a fixed mixture diameter both the finite-volume steady state and the steady solver are
// exact for the logistic, and the transient at t = 1e9 sits on its steady state, so they agree
// to round-off (1e-15 measured; with dbar(c) they are two discretisations of one ODE and differ
// by O(h^2)).
TEST(CliSolve, SteadyModeWritesOneRecordEqualToTheLongTransient) {
  ScratchDir dir("solve_steady");
  json doc = example_case("quick");
  doc["continuum"]["diffusion"]["d_mean"] = 1.25;
  doc["continuum"]["mode"] = "steady";
  dir.write_json("steady.json", doc);
  doc["continuum"]["mode"] = "transient";
  doc["continuum"]["time"] = {{"t_end", 1e9}, {"outputs", 5}};
  doc["continuum"]["solver"] = {{"rtol", 1e-10}, {"atol", 1e-14}};
  dir.write_json("transient.json", doc);
  ASSERT_EQ(run_granseg({"solve", "steady.json", "-o", "steady.h5"}, dir.path()).exit_status, 0);
  ASSERT_EQ(run_granseg({"solve", "transient.json", "-o", "transient.h5"}, dir.path()).exit_status, 0);

  const H5File steady = H5File::open_read((dir / "steady.h5").string());
  const H5File transient = H5File::open_read((dir / "transient.h5").string());
  std::vector<std::size_t> dims;
  const std::vector<double> c_steady = steady.read_doubles("/observables/profiles/c/value", &dims);
  ASSERT_EQ(dims.size(), 2u);
  EXPECT_EQ(dims[0], 1u);
  const std::vector<double> c_transient = transient.read_doubles("/observables/profiles/c/value", &dims);
  const std::size_t cells = dims[1];
  ASSERT_EQ(c_steady.size(), cells);
  double worst = 0.0;
  for (std::size_t i = 0; i < cells; ++i) {
    worst = std::max(worst, std::fabs(c_steady[i] - c_transient[(dims[0] - 1) * cells + i]));
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(CliSolve, ListTermsShowsEveryRegistryEntryAndParameter) {
  ScratchDir dir("list_terms");
  const CliRun run = run_granseg({"solve", "--list-terms"}, dir.path());
  ASSERT_EQ(run.exit_status, 0) << run.err;
  for (const auto& term : continuum::segregation_terms()) {
    EXPECT_NE(run.out.find(std::string("  ") + term.name + ":"), std::string::npos) << term.name;
    for (const auto& p : term.parameters) EXPECT_NE(run.out.find(std::string(p.name) + " ("), std::string::npos);
  }
  for (const auto& term : continuum::diffusion_terms()) {
    EXPECT_NE(run.out.find(std::string("  ") + term.name + ":"), std::string::npos) << term.name;
    for (const auto& p : term.parameters) EXPECT_NE(run.out.find(std::string(p.name) + " ("), std::string::npos);
  }
  EXPECT_TRUE(dir.entries().empty());
}

TEST(CliSweep, GridIsTheCartesianProductFirstSetSlowest) {
  ScratchDir dir("sweep_grid");
  json doc = example_case("quick");
  doc["continuum"]["mode"] = "steady";
  dir.write_json("case.json", doc);
  const CliRun run = run_granseg({"sweep", "case.json", "--set", "/continuum/segregation/0/S=0.05:0.2:4", "--set",
                                  "/continuum/diffusion/A=0.03,0.05", "-o", "grid.h5", "--threads", "2"},
                                 dir.path());
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const H5File file = H5File::open_read((dir / "grid.h5").string());
  std::vector<std::size_t> dims;
  const std::vector<double> values = file.read_doubles("/sweep/parameters/values", &dims);
  ASSERT_EQ(dims, (std::vector<std::size_t>{8, 2}));
  const std::vector<double> S = {0.05, 0.1, 0.15, 0.2};
  const std::vector<double> A = {0.03, 0.05};
  for (std::size_t i = 0; i < 4; ++i) {
    for (std::size_t j = 0; j < 2; ++j) {
      EXPECT_NEAR(values[(i * 2 + j) * 2 + 0], S[i], 1e-16);  // a few ulps of the linear steps
      EXPECT_EQ(values[(i * 2 + j) * 2 + 1], A[j]);
    }
  }
  EXPECT_EQ(lines_of(file.read_string("/sweep/parameters/names")),
            (std::vector<std::string>{"/continuum/segregation/0/S", "/continuum/diffusion/A"}));
  // Stronger segregation against the same diffusion separates more.
  const std::vector<double> SI = file.read_doubles("/sweep/final_SI");
  ASSERT_EQ(SI.size(), 8u);
  for (std::size_t i = 1; i < 4; ++i) EXPECT_GT(SI[i * 2], SI[(i - 1) * 2]);
}

TEST(CliSweep, ListZipsAndAPointEqualsSolveOfThatCase) {
  ScratchDir dir("sweep_list");
  json doc = example_case("quick");
  dir.write_json("case.json", doc);
  const CliRun run =
      run_granseg({"sweep", "case.json", "--list", "--profiles", "--set", "/continuum/segregation/0/S=0.08,0.12,0.16",
                   "--set", "/continuum/d_S=1,0.9,1.1", "-o", "list.h5"},
                  dir.path());
  ASSERT_EQ(run.exit_status, 0) << run.err;
  doc["continuum"]["segregation"][0]["S"] = 0.12;
  doc["continuum"]["d_S"] = 0.9;  // not in the quick case: a defaulted key the sweep may set
  dir.write_json("point1.json", doc);
  ASSERT_EQ(run_granseg({"solve", "point1.json", "-o", "point1.h5"}, dir.path()).exit_status, 0);

  const H5File sweep = H5File::open_read((dir / "list.h5").string());
  const H5File single = H5File::open_read((dir / "point1.h5").string());
  std::vector<std::size_t> dims;
  sweep.read_doubles("/sweep/parameters/values", &dims);
  EXPECT_EQ(dims, (std::vector<std::size_t>{3, 2}));
  const std::vector<double> profiles = sweep.read_doubles("/sweep/profiles/value", &dims);
  const std::vector<double> single_c = single.read_doubles("/observables/profiles/c/value");
  const std::size_t cells = dims[1];
  ASSERT_EQ(dims[0], 3u);
  for (std::size_t i = 0; i < cells; ++i) {
    EXPECT_EQ(profiles[cells + i], single_c[single_c.size() - cells + i]) << "cell " << i;
  }
  const std::vector<double> single_SI = single.read_doubles("/observables/scalars/SI/value");
  EXPECT_EQ(sweep.read_doubles("/sweep/final_SI")[1], single_SI.back());
}

TEST(CliSweep, SameNumbersForOneAndTwoThreads) {
  ScratchDir dir("sweep_threads");
  dir.write_json("case.json", example_case("quick"));
  const std::vector<std::string> sets = {"--set", "/continuum/segregation/0/S=log:0.02:0.2:6"};
  for (const char* threads : {"1", "2"}) {
    std::vector<std::string> args = {"sweep",     "case.json", "-o", std::string("t") + threads + ".h5",
                                     "--threads", threads};
    args.insert(args.end(), sets.begin(), sets.end());
    ASSERT_EQ(run_granseg(args, dir.path()).exit_status, 0);
  }
  const H5File one = H5File::open_read((dir / "t1.h5").string());
  const H5File two = H5File::open_read((dir / "t2.h5").string());
  for (const char* name : {"/sweep/final_SI", "/sweep/t95", "/sweep/stop_time", "/sweep/parameters/values"}) {
    EXPECT_EQ(one.read_doubles(name), two.read_doubles(name)) << name;
  }
  EXPECT_EQ(one.read_ints("/sweep/steps"), two.read_ints("/sweep/steps"));
  const std::vector<double> S = one.read_doubles("/sweep/parameters/values");
  EXPECT_NEAR(S.front(), 0.02, 1e-17);
  EXPECT_EQ(S.back(), 0.2);
  EXPECT_NEAR(S[3] / S[2], std::pow(10.0, 0.2), 2e-15) << "log spacing: equal ratios";  // a few ulps (4e-16 measured)
}

TEST(CliPlot, SolveWithPlotWritesThreePngs) {
  ScratchDir dir("plot");
  dir.write_json("case.json", example_case("quick"));
  const CliRun run = run_granseg({"solve", "case.json", "-o", "run.h5", "--plot"}, dir.path());
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(dir.entries(),
            (std::vector<std::string>{"case.json", "run.h5", "run_map.png", "run_profile.png", "run_si.png"}));
}

TEST(CliPlot, ScriptRejectsAFileThatIsNotAContinuumOutput) {
  ScratchDir dir("plot_bad");
  dir.write_text("junk.h5", "not hdf5 at all");
  const std::string script = std::string(GRANSEG_SOURCE_DIR) + "/scripts/plot_continuum.py";
  const std::string command =
      "cd '" + dir.path().string() + "' && /usr/bin/python3 '" + script + "' junk.h5 2> err.txt > /dev/null";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream err(dir / "err.txt");
  const std::string message((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("junk.h5: not an HDF5 file"), std::string::npos) << message;
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"err.txt", "junk.h5"}));
}

}  // namespace
}  // namespace granseg::test
