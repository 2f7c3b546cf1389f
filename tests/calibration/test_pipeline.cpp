// The pipeline library (calibration/pipeline.hpp) without the CLI: the case as it reads it, the
// realisation plan, the checks made before the DEM starts, and the stages after the DEM, run on
// the DEM output of the shared tiny `granseg run` (tiny_run_cache.hpp). Those stages must give
// what the executable gave: the same closure file and the same summary numbers.
#include "calibration/closure_file.hpp"
#include "calibration/pipeline.hpp"
#include "common/errors.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;
using testing::tiny_case;

class Pipeline : public granseg::testing::TempFolderTest {};

Json without(Json j, const char* key) {
  j.erase(key);
  return j;
}

TEST(PipelinePlan, RealisationsAreNumberedFromTheCaseSeed) {
  const std::vector<Realisation> plan = realisation_plan(7, 3);
  ASSERT_EQ(plan.size(), 3u);
  EXPECT_EQ(plan[0].seed, 7u);
  EXPECT_EQ(plan[0].file, "dem.h5");
  EXPECT_EQ(plan[1].seed, 8u);
  EXPECT_EQ(plan[1].file, "dem_2.h5");
  EXPECT_EQ(plan[2].seed, 9u);
  EXPECT_EQ(plan[2].file, "dem_3.h5");
  EXPECT_EQ(realisation_plan(1, 1).size(), 1u);
}

TEST(PipelineCaseReading, ResolvesTheReportBlockAndTheThreadOverride) {
  CaseDocument doc = CaseDocument::from_json(tiny_case(), "tiny.json");
  const PipelineCase pc = read_pipeline_case(doc, 3);
  EXPECT_EQ(pc.name, "tiny");
  EXPECT_EQ(pc.seed, 7u);
  EXPECT_EQ(pc.scene.threads, 3);
  EXPECT_EQ(pc.resolved["dem"]["threads"], 3);
  EXPECT_EQ(pc.settings.calibration.cells, 40);
  EXPECT_EQ(pc.resolved["report"]["cells"], 40);
  EXPECT_TRUE(pc.resolved["report"].contains("realisations"));  // defaults recorded

  CaseDocument no_report = CaseDocument::from_json(without(tiny_case(), "report"), "tiny.json");
  const PipelineCase defaults = read_pipeline_case(no_report);
  EXPECT_EQ(defaults.settings.calibration.cells, 100);
  EXPECT_EQ(defaults.resolved["report"]["cells"], 100);
}

TEST_F(Pipeline, BadInputIsRefusedBeforeTheDemAndLeavesNothing) {
  const auto refused = [&](Json c, const fs::path& plot_script, const std::string& needle) {
    CaseDocument doc = CaseDocument::from_json(std::move(c), "tiny.json");
    PipelineRequest request;
    request.target = dir / "report";
    request.default_plot_script = plot_script;
    request.plot = [](const PlotRequest&) { FAIL() << "plotted"; };
    try {
      run_pipeline(doc, request);
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::is_empty(dir)) << needle;
  };
  Json bad = tiny_case();
  bad["report"]["fit_fraction"] = 1.5;
  refused(bad, testing::plot_script(), "/report/fit_fraction");
  refused(tiny_case(), dir / "no_such_script.py", "/report/plot_script");
  Json python = tiny_case();
  python["report"]["python"] = (dir / "no_such_python").string();
  refused(python, testing::plot_script(), "/report/python");
  refused(without(tiny_case(), "dem"), testing::plot_script(), "/dem");
}

TEST_F(Pipeline, StagesAfterTheDemGiveWhatTheExecutableGave) {
  const auto tiny = testing::tiny_run();
  ASSERT_TRUE(tiny.ok()) << tiny.run.err;
  fs::copy_file(tiny.report / "dem.h5", dir / "dem.h5");
  CaseDocument doc = CaseDocument::from_json(tiny_case(), "case.json");
  const PipelineCase pc = read_pipeline_case(doc, 2);  // the cached run used --threads 2
  StageClock clock(nullptr);
  const Analysis a = analyse_dem_outputs(pc, dir, realisation_plan(pc.seed, 1), clock);
  ASSERT_EQ(clock.times().size(), 3u);
  EXPECT_EQ(clock.times()[0].stage, "calibrate");
  for (const char* name : {closure_file_name, continuum_file_name, comparison_file_name})
    EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;

  const Json written = read_closure_file((dir / closure_file_name).string());
  const Json by_run = read_closure_file((tiny.report / closure_file_name).string());
  EXPECT_EQ(without(written, "provenance"), without(by_run, "provenance"));
  EXPECT_EQ(without(a.closure, "provenance"), without(by_run, "provenance"));

  const Json summary = summary_json(a.bed, a.cal, a.cmp, a.steady, clock.times());
  const Json summary_by_run = read_json_file((tiny.report / summary_file_name).string());
  EXPECT_EQ(without(summary, "stage_seconds"), without(summary_by_run, "stage_seconds"));
}

}  // namespace
}  // namespace granseg::calibration
