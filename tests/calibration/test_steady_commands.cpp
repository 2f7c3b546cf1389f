// The steady-state commands through the real executable, on the shared tiny run's closure and
// DEM file: `solve` and `sweep` with --closure (the fitted law, diffusion, kinematics and
// mixture, with the case overriding only what it may), their bad inputs (exit 2, the pointer and
// both files named, no output), and `compare --steady` refusing a DEM run that is not steady.
#include "common/h5file.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;
using testing::run_granseg;

class SteadyCommands : public granseg::testing::TempFolderTest {
 protected:
  void SetUp() override {
    TempFolderTest::SetUp();
    tiny = testing::tiny_run();
    ASSERT_TRUE(tiny.ok()) << tiny.run.err;
    closure = (tiny.report / "closure.json").string();
  }
  void write(const std::string& name, const Json& j) { std::ofstream(dir / name) << j.dump(2); }
  testing::TinyRun tiny;
  std::string closure;
};

Json steady_case(const Json& continuum) {
  return {{"schema", 1}, {"name", "with_closure"}, {"seed", 1}, {"continuum", continuum}};
}

TEST_F(SteadyCommands, SolveWithAClosureRunsTheClosuresLawOnTheCasesGrid) {
  write("case.json", steady_case({{"mode", "steady"}, {"grid", {{"cells", 30}}}}));
  const auto run = run_granseg(dir, "solve case.json --closure " + testing::shell_quote(closure) + " -o out.h5");
  ASSERT_EQ(run.status, 0) << run.err;
  // The same physics written out by hand from the closure's runnable block: bit-identical.
  std::ifstream in(closure);
  const Json c = Json::parse(in);
  const Json& block = c["fits"]["continuum"];
  Json explicit_block = {{"mode", "steady"}, {"grid", {{"cells", 30}}}};
  for (const char* key : {"H", "d_S", "R", "kinematics", "segregation", "diffusion", "factors"})
    if (block.contains(key)) explicit_block[key] = block[key];
  const Json& table = block["initial"];
  double area = 0.0;
  for (std::size_t i = 1; i < table["z"].size(); ++i)
    area += 0.5 * (table["value"][i].get<double>() + table["value"][i - 1].get<double>()) *
            (table["z"][i].get<double>() - table["z"][i - 1].get<double>());
  explicit_block["c_mean"] = area / (table["z"].back().get<double>() - table["z"].front().get<double>());
  write("explicit.json", steady_case(explicit_block));
  const auto direct = run_granseg(dir, "solve explicit.json -o direct.h5");
  ASSERT_EQ(direct.status, 0) << direct.err;
  const H5File a = H5File::open_read((dir / "out.h5").string()), b = H5File::open_read((dir / "direct.h5").string());
  EXPECT_EQ(a.read_doubles("/observables/profiles/c/value"), b.read_doubles("/observables/profiles/c/value"));
  EXPECT_EQ(a.read_doubles("/observables/profiles/c/value").size(), 30u);
  // The resolved case names the closure it ran.
  const Json resolved = Json::parse(a.read_string("/parameters/case"));
  ASSERT_TRUE(resolved.contains("closure")) << resolved.dump();
  EXPECT_EQ(resolved["closure"]["path"], closure);
  EXPECT_EQ(resolved["closure"]["data_hash"], c["data_hash"]);
}

TEST_F(SteadyCommands, SweepWithAClosureVariesWhatTheCaseMay) {
  write("case.json", steady_case({{"mode", "steady"}, {"grid", {{"cells", 30}}}, {"c_mean", 0.5}}));
  const auto run = run_granseg(dir, "sweep case.json --closure " + testing::shell_quote(closure) +
                                        " --set /continuum/c_mean=0.3,0.5,0.7 -o sweep.h5");
  ASSERT_EQ(run.status, 0) << run.err;
  const H5File f = H5File::open_read((dir / "sweep.h5").string());
  const std::vector<double> si = f.read_doubles("/sweep/final_SI");
  ASSERT_EQ(si.size(), 3u);
  EXPECT_NE(si[0], si[2]);  // composition changes the steady profile
}

TEST_F(SteadyCommands, AClosureThatDoesNotFitTheCaseIsRefused) {
  struct Bad {
    Json continuum;
    std::string needle;
  };
  const std::vector<Bad> cases = {
      {{{"segregation", Json::array({{{"term", "shear_rate"}, {"S", 0.1}}})}}, "/continuum/segregation"},
      {{{"diffusion", {{"term", "shear_rate"}, {"A", 0.04}}}}, "/continuum/diffusion"},
      {{{"R", 2.0}}, "/continuum/R"},
  };
  for (const Bad& bad : cases) {
    write("bad.json", steady_case(bad.continuum));
    for (const std::string command : {"solve", "sweep"}) {
      const std::string args = command + " bad.json --closure " + testing::shell_quote(closure) + " -o bad.h5" +
                               (command == "sweep" ? " --set /continuum/c_mean=0.4,0.5" : "");
      const auto run = run_granseg(dir, args);
      EXPECT_EQ(run.status, 2) << command << " " << bad.needle << ": " << run.err;
      EXPECT_NE(run.err.find(bad.needle), std::string::npos) << run.err;
      EXPECT_NE(run.err.find("closure.json"), std::string::npos) << run.err;
      EXPECT_FALSE(fs::exists(dir / "bad.h5"));
    }
  }
  // A file that is not a closure.
  std::ofstream(dir / "broken.json") << "{\"kind\": \"granseg.closure\"}";
  write("ok.json", steady_case({{"mode", "steady"}}));
  const auto run = run_granseg(dir, "solve ok.json --closure broken.json -o out.h5");
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_NE(run.err.find("broken.json"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "out.h5"));
}

TEST_F(SteadyCommands, CompareSteadyRefusesARunThatIsNotSteady) {
  // The tiny run shears an inverse start for 30 d only: SI is still rising.
  write("case.json",
        {{"schema", 1}, {"name", "tiny"}, {"seed", 7}, {"report", {{"fit_fraction", 0.5}, {"cells", 40}}}});
  const auto run =
      run_granseg(dir, "compare case.json " + testing::shell_quote(closure) + " " +
                           testing::shell_quote((tiny.report / "dem.h5").string()) + " --steady -o cmp.h5");
  EXPECT_EQ(run.status, 2) << run.out << run.err;
  EXPECT_NE(run.err.find("has not reached steady state"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "cmp.h5"));
}

// A tiny mixed R = 2 bed that reaches its plateau and is judged steady at about 370 d (measured;
// the R = 1.5 tiny bed still rises at 120 d), through the whole `granseg run`: every steady
// output of the report exists and holds numbers.
TEST_F(SteadyCommands, RunOnASteadyBedMakesTheSteadyComparisonItsHeadline) {
  write("case.json", Json::parse(R"({"schema": 1, "name": "tiny_steady", "seed": 3,
    "dem": {"box": {"length_x": 8, "width": 5},
            "mixture": {"size_ratio": 2, "mass_ratio": 1, "total_mass": 220, "start": "mixed"},
            "contact": {"stiffness": 10000, "dt_fraction": 0.02},
            "settle": {"min_time": 1, "max_time": 2},
            "run": {"shear_displacement": 600, "until_steady": true, "steady_check": 10}, "threads": 1,
            "output": {"profiles": {"interval": 0.25}, "scalars": {"interval": 0.125},
                       "width_profiles": {"interval": 0}, "snapshots": {"interval": 5},
                       "displacements": {"sample_interval": 0.125, "lags": [1, 2, 4], "interval": 2.5},
                       "checkpoint": {"interval": 0}}},
    "report": {"fit_fraction": 0.3, "cells": 30}})"));
  const auto run = run_granseg(dir, "run case.json -o report");
  ASSERT_EQ(run.status, 0) << run.err;
  const fs::path report = dir / "report";
  const std::string md = testing::read_text(report / "report.md");
  EXPECT_NE(md.find("## Steady state"), std::string::npos);
  EXPECT_NE(md.find("**steady over dx = "), std::string::npos) << md.substr(0, 1500);
  EXPECT_LT(md.find("## Steady state"), md.find("## Transient comparison"));  // the headline comes first
  EXPECT_EQ(md.find("goal"), std::string::npos);                              // results, not project goals
  EXPECT_TRUE(fs::is_regular_file(report / "steady.png"));
  const Json summary = Json::parse(testing::read_text(report / "summary.json"));
  ASSERT_TRUE(summary["steady"].contains("comparison")) << summary["steady"].dump();
  const Json& laws = summary["steady"]["comparison"]["laws"];
  ASSERT_FALSE(laws.empty());
  // The headline rows: the preferred law and the law average, each with both bands' scores.
  const std::string preferred = summary["preferred"].get<std::string>();
  EXPECT_NE(md.find("| **" + preferred + "** (preferred) |"), std::string::npos) << md.substr(0, 3000);
  EXPECT_NE(md.find("| **law_average** |"), std::string::npos) << md.substr(0, 3000);
  EXPECT_NE(md.find("| whole band coverage | whole band half-width |"), std::string::npos);
  const Json& average = summary["steady"]["comparison"]["law_average"];
  // dx95 too: the average's is read on its members' transients run on to 20 times the DEM's length,
  // as each law's own is, so a relaxation slower than the DEM run still gives one.
  for (const char* key : {"rms", "coverage", "total_coverage", "total_band_mean_half_width", "dx95"})
    EXPECT_TRUE(average[key].is_number()) << "law_average " << key << ": " << average.dump();
  const H5File cmp = H5File::open_read((report / "comparison.h5").string());
  for (const auto& [name, law] : laws.items()) {
    for (const char* key : {"rms", "SI", "SI_band", "coverage", "band_mean_half_width"})
      EXPECT_TRUE(law[key].is_number()) << name << " " << key;
    const std::vector<double> band = cmp.read_doubles("/comparison/steady/laws/" + name + "/band");
    EXPECT_EQ(band.size(), 30u);
    for (double b : band) EXPECT_TRUE(std::isfinite(b) && b >= 0.0) << name;
  }
  // The DEM file carries the run's verdict, and the comparison uses its window.
  const H5File dem = H5File::open_read((report / "dem.h5").string());
  EXPECT_EQ(dem.read_ints("/steady/steady").at(0), 1);
  EXPECT_DOUBLE_EQ(cmp.read_doubles("/comparison/steady/dem/window_start").at(0),
                   dem.read_doubles("/steady/window_start").at(0));
}

}  // namespace
}  // namespace granseg::calibration
