// End-to-end smoke run of `granseg run` (the real executable) on a tiny DEM scene: a small box,
// soft contacts, a short shear. It checks that the chain DEM -> calibrate -> continuum -> compare
// -> report runs and leaves a complete report folder, and that bad input leaves none. Accuracy is
// the benchmark's business (bench/pipeline/accuracy.sh), not this test's. The run itself is
// shared with the calibrate and compare tests (tiny_run_cache.hpp).
#include "calibration/closure_file.hpp"
#include "common/json_input.hpp"
#include "continuum/case.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace granseg {
namespace {

namespace fs = std::filesystem;
using calibration::testing::CliResult;
using calibration::testing::run_granseg;
using calibration::testing::tiny_case;

class RunSmoke : public granseg::testing::TempFolderTest {
 protected:
  void write_case(const Json& c) { std::ofstream(dir / "case.json") << c.dump(2); }
};

TEST_F(RunSmoke, TinySceneGivesACompleteReport) {
  const auto tiny = calibration::testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  const fs::path report = tiny.report;
  for (const char* name : {"dem.h5", "closure.json", "continuum.h5", "comparison.h5", "report.md", "summary.json",
                           "cl_maps.png", "si.png", "final_profiles.png", "kinematics.png", "fits.png"}) {
    ASSERT_TRUE(fs::is_regular_file(report / name)) << name;
    EXPECT_GT(fs::file_size(report / name), 0u) << name;
  }
  for (const auto& entry : fs::directory_iterator(tiny.folder))
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();

  // The closure file passes the calibration library's validator, names the preferred law with
  // every parameter's value, error and unit, and its continuum block is a valid continuum case.
  const Json closure = calibration::read_closure_file((report / "closure.json").string());
  EXPECT_FALSE(closure["data_hash"].get<std::string>().empty());
  for (const auto& [name, p] : closure["segregation"]["parameters"].items())
    EXPECT_TRUE(p.contains("value") && p.contains("standard_error") && p.contains("unit")) << name;
  ASSERT_TRUE(closure["fits"]["candidates"].contains(closure["segregation"]["law"].get<std::string>()));
  Json resolved;
  const JsonReader block(closure["fits"]["continuum"], "/continuum", resolved);
  const continuum::ContinuumCase spec = continuum::parse_continuum_case(block);
  EXPECT_GT(spec.H, 4.0);
  EXPECT_FALSE(spec.segregation.empty());

  std::ifstream md(report / "report.md");
  std::stringstream text;
  text << md.rdbuf();
  for (const char* stage : {"| dem |", "| calibrate |", "| continuum |", "| compare |", "| plots |"})
    EXPECT_NE(text.str().find(stage), std::string::npos) << "report.md does not name stage " << stage;
  EXPECT_NE(text.str().find("skill"), std::string::npos);
  EXPECT_NE(text.str().find("bottom"), std::string::npos);
}

TEST_F(RunSmoke, BadInputLeavesNoReportFolder) {
  // Each bad case: exit 2, every expected piece of the message, and no report folder.
  const auto expect_refused = [&](const std::function<void(Json&)>& spoil, std::initializer_list<const char*> message) {
    Json bad = tiny_case();
    spoil(bad);
    write_case(bad);
    const CliResult run = run_granseg(dir, "run case.json -o report");
    EXPECT_EQ(run.status, 2) << run.err;
    for (const char* piece : message) EXPECT_NE(run.err.find(piece), std::string::npos) << piece << "\n" << run.err;
    EXPECT_FALSE(fs::exists(dir / "report"));
  };
  expect_refused([](Json& c) { c["report"]["fit_fraction"] = 1.5; }, {"/report/fit_fraction"});
  expect_refused(
      [](Json& c) {
        c["report"]["candidates"] = Json::array({"shear_rate", "temprature"});
      },
      {"/report/candidates/1", "did you mean"});
  expect_refused([](Json& c) { c["report"]["gradients"] = "adjoint"; }, {"/report/gradients", "finite_differences"});
  expect_refused([](Json& c) { c["dem"]["mixture"]["size_ratio"] = 0.5; }, {"/dem/mixture/size_ratio"});
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();
}

// The shared run is redone when what made it changes: the plot script (an edited plot must be
// drawn again), the scene, and not when nothing did. Checked on a copy of the script in dir.
TEST_F(RunSmoke, CachedRunIsKeyedByThePlotScriptAndTheScene) {
  const fs::path binary(GRANSEG_BINARY);
  const fs::path script = calibration::testing::plot_script();
  ASSERT_TRUE(fs::is_regular_file(script)) << script;
  const fs::path copy = dir / "plot_report.py";
  fs::copy_file(script, copy);
  const std::string key = calibration::testing::tiny_run_key(binary, copy, tiny_case());
  EXPECT_EQ(calibration::testing::tiny_run_key(binary, copy, tiny_case()), key);
  EXPECT_EQ(calibration::testing::tiny_run_key(binary, script, tiny_case()), key) << "same text, same key";
  std::ofstream(copy, std::ios::app) << "# an edited plot\n";
  EXPECT_NE(calibration::testing::tiny_run_key(binary, copy, tiny_case()), key)
      << "an edited plot script reuses the old run";
  Json other = tiny_case();
  other["seed"] = 8;
  EXPECT_NE(calibration::testing::tiny_run_key(binary, script, other), key);
}

}  // namespace
}  // namespace granseg
