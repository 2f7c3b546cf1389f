// The one reader of a case's "report" block (calibration/report_settings.hpp): defaults, the
// resolved block the closure file records, and one clear message per bad key.
#include "calibration/report_settings.hpp"
#include "common/errors.hpp"
#include "tests/common/input_error_of.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>

namespace granseg::calibration {
namespace {

// The message of reading `block`, or "" when it reads.
std::string error_of(const Json& block) {
  Json resolved;
  return testing::input_error_of([&] { read_report_settings(block, resolved); });
}

void expect_refused(const Json& block, std::initializer_list<const char*> pieces) {
  const std::string message = error_of(block);
  ASSERT_FALSE(message.empty()) << block.dump() << " was accepted";
  for (const char* piece : pieces) EXPECT_NE(message.find(piece), std::string::npos) << piece << "\n" << message;
}

TEST(ReportSettings, AnAbsentBlockReadsAsTheDefaults) {
  Json resolved;
  const ReportSettings s = read_report_settings(Json::object(), resolved);
  EXPECT_TRUE(s.plots);
  EXPECT_EQ(s.python, default_plot_python);
  EXPECT_TRUE(s.plot_script.empty());
  EXPECT_EQ(s.realisations, 1);
  EXPECT_EQ(s.calibration.fit_fraction, 0.5);
  EXPECT_EQ(s.calibration.cells, 100);
  // The resolved block names every default, as the closure file records it.
  for (const char* key : {"plots", "python", "plot_script", "realisations", "fit_fraction", "cells", "rtol", "atol",
                          "bed_threshold", "gradients", "diffusion_composition"})
    EXPECT_TRUE(resolved.contains(key)) << key << " missing from " << resolved.dump();
  EXPECT_EQ(resolved["python"], default_plot_python);
}

TEST(ReportSettings, GivenKeysAreReadAndResolved) {
  Json resolved;
  const ReportSettings s = read_report_settings(Json{{"plots", false},
                                                     {"realisations", 3},
                                                     {"fit_fraction", 0.25},
                                                     {"candidates", {"shear_rate"}},
                                                     {"diffusion_composition", true}},
                                                resolved);
  EXPECT_FALSE(s.plots);
  EXPECT_TRUE(s.calibration.diffusion_composition);
  EXPECT_EQ(s.realisations, 3);
  EXPECT_EQ(s.calibration.fit_fraction, 0.25);
  ASSERT_EQ(s.calibration.candidates.size(), 1u);
  EXPECT_EQ(resolved["realisations"], 3);
  EXPECT_EQ(resolved["fit_fraction"], 0.25);
}

TEST(ReportSettings, ACaseDocumentWithAndWithoutTheBlock) {
  Json resolved;
  CaseDocument without = CaseDocument::from_json(Json{{"schema", 1}}, "case.json");
  EXPECT_EQ(read_report_settings(without, resolved).realisations, 1);
  EXPECT_EQ(resolved["realisations"], 1);
  CaseDocument with = CaseDocument::from_json(Json{{"schema", 1}, {"report", {{"realisations", 2}}}}, "case.json");
  EXPECT_EQ(read_report_settings(with, resolved).realisations, 2);
  EXPECT_EQ(resolved["realisations"], 2);
}

TEST(ReportSettings, BadInputNamesTheKey) {
  expect_refused(Json{{"fit_fraction", 1.5}}, {"/report/fit_fraction"});
  expect_refused(Json{{"realisations", 0}}, {"/report/realisations"});
  expect_refused(Json{{"realisations", max_realisations + 1}}, {"/report/realisations"});
  expect_refused(Json{{"plots", "yes"}}, {"/report/plots"});
  expect_refused(Json{{"python", 3}}, {"/report/python"});
  expect_refused(Json{{"plot", false}}, {"/report/plot", "plots"});  // a typo: did you mean
  expect_refused(Json{{"candidates", {"shear_rate", "temprature"}}}, {"/report/candidates/1", "did you mean"});
  expect_refused(Json{{"gradients", "adjoint"}}, {"/report/gradients", "finite_differences"});
  expect_refused(Json::array(), {"/report", "expected an object"});
  EXPECT_EQ(error_of(Json{{"realisations", max_realisations}}), "");
}

}  // namespace
}  // namespace granseg::calibration
