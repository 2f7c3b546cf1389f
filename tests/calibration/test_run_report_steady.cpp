// report.md's steady section and steady.png show the preferred law and the law average with both
// bands (the parameter band and the whole band), and the numbers are the comparison's own: the
// section's table is read back column by column on a made-up comparison; the plot script is run
// on the shared tiny run's folder with that comparison added to its comparison.h5.
#include "calibration/run_report.hpp"
#include "common/h5file.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;

// A prediction on `z` whose every score is set to a value that prints exactly (3 significant
// digits), different from law to law through `k`.
SteadyLawComparison prediction(const std::string& name, const std::vector<double>& z, int k) {
  SteadyLawComparison law;
  law.name = name;
  law.c.assign(z.size(), 0.3 + 0.1 * k);
  law.band.assign(z.size(), 0.02);
  law.law_sd.assign(z.size(), 0.01);
  law.drift.assign(z.size(), 0.01);
  law.total_band.assign(z.size(), 0.03);
  law.dx.assign({0.0, 10.0, 20.0});
  law.SI_series.assign({-0.5, 0.1, 0.2 + 0.01 * k});
  law.SI = 0.25 + 0.01 * k;
  law.SI_band = 0.05;
  law.rms = 0.011 + 0.001 * k;
  law.SI_error = 0.125 + 0.01 * k;
  law.coverage = 0.5 + 0.01 * k;
  law.band_mean_half_width = 0.02;
  law.total_coverage = 0.75 + 0.01 * k;
  law.total_band_mean_half_width = 0.033;
  law.features = {0.125, 0.5, 0.625 + 0.01 * k, 1.25};
  law.dx95 = 150.0 + k;
  law.band_parameters = {"S", "diffusion/A", "not in band: " + name + "/kappa: no finite standard error"};
  return law;
}

SteadyReport made_up_report(const std::vector<double>& z, bool with_average) {
  SteadyReport r;
  r.dem.assessment.steady = r.dem.assessment.judged = true;
  r.dem.assessment.window_start = 10.0;
  r.dem.assessment.window_end = 20.0;
  r.dem.assessment.dx95_found = true;
  r.dem.assessment.dx95 = 120.0;
  r.dem.assessment.dx95_error = 15.0;
  r.dem.dx = {0.0, 10.0, 20.0};
  r.dem.SI = {-0.5, 0.2, 0.21};
  SteadyComparison s;
  s.dem = r.dem;
  s.z = z;
  s.dem_c.assign(z.size(), 0.45);
  s.dem_c_error.assign(z.size(), 0.01);
  s.dem_SI = 0.2;
  s.dem_SI_error = 0.02;
  s.dem_features = {0.25, 0.5, 0.375, 1.5};
  s.laws = {prediction("shear_rate", z, 1), prediction("kinematic", z, 2)};
  if (with_average) {
    s.average = prediction("law_average", z, 3);
    s.average->band_parameters = {"mean parameter band of: shear_rate kinematic "};
    s.average_members = {"shear_rate", "kinematic"};
  }
  s.drift_source = "steady-window kinematics";
  r.comparison = s;
  return r;
}

// The cells of the table row whose first cell is `label`, by the header's column names.
std::map<std::string, std::string> table_row(const std::string& md, const std::string& label) {
  const auto cells = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream in(line.substr(1));
    for (std::string cell; std::getline(in, cell, '|');) out.push_back(cell.substr(1, cell.size() - 2));
    return out;
  };
  std::vector<std::string> header;
  std::map<std::string, std::string> row;
  std::stringstream in(md);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| prediction |", 0) == 0) header = cells(line);
    if (line.rfind("| " + label + " |", 0) == 0)
      for (std::size_t i = 0; i < header.size() && i < cells(line).size(); ++i) row[header[i]] = cells(line)[i];
  }
  return row;
}

TEST(RunReportSteady, ThePreferredLawAndTheLawAverageCarryBothBandsScores) {
  const std::vector<double> z = {0.5, 1.5, 2.5, 3.5};
  const std::string md = steady_markdown(made_up_report(z, true), "kinematic");
  // The preferred law (k = 2) and the law average (k = 3), each score the comparison's.
  const std::map<std::string, std::map<std::string, std::string>> expected = {
      {"**kinematic** (preferred)",
       {{"steady RMS", "0.013"},
        {"SI", "0.27 +-0.05"},
        {"SI error", "14.5 %"},
        {"bottom min", "0.125"},
        {"peak", "0.645"},
        {"peak z", "1.25"},
        {"parameter band coverage", "52 %"},
        {"parameter band half-width", "0.02"},
        {"whole band coverage", "77 %"},
        {"whole band half-width", "0.033"},
        {"dx_95", "152"}}},
      {"**law_average**",
       {{"steady RMS", "0.014"}, {"SI error", "15.5 %"}, {"whole band coverage", "78 %"}, {"dx_95", "153"}}},
      {"DEM (steady window)",
       {{"SI", "0.2 +-0.02"}, {"bottom min", "0.25"}, {"peak z", "1.5"}, {"dx_95", "120 +- 15"}}},
      {"shear_rate", {{"whole band coverage", "76 %"}}},
  };
  for (const auto& [label, scores] : expected) {
    const auto row = table_row(md, label);
    ASSERT_FALSE(row.empty()) << "no row " << label << " in\n" << md;
    for (const auto& [column, value] : scores) EXPECT_EQ(row.at(column), value) << label << " / " << column;
  }
  // The preferred law and the law average lead the table.
  EXPECT_LT(md.find("| **kinematic** (preferred) |"), md.find("| **law_average** |"));
  EXPECT_LT(md.find("| **law_average** |"), md.find("| shear_rate |"));
  // One sentence per band, from what the comparison records of it.
  EXPECT_NE(md.find("for kinematic it holds S, diffusion/A (left out: kinematic/kappa: no finite standard error)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("2 identifiable laws (shear_rate, kinematic)"), std::string::npos) << md;
  EXPECT_NE(md.find("the kinematic drift (the law's steady profile on the steady-window kinematics"), std::string::npos)
      << md;
  EXPECT_NE(md.find("its parameter band is the mean parameter band of: shear_rate kinematic"), std::string::npos) << md;
}

TEST(RunReportSteady, WithoutAnIdentifiableLawThereIsNoAverageAndTheReportSaysSo) {
  SteadyReport r = made_up_report({0.5, 1.5}, false);
  r.comparison->drift_source = "not in band: the steady state lacks one of vx";
  const std::string md = steady_markdown(r, "kinematic");
  EXPECT_TRUE(table_row(md, "**law_average**").empty()) << md;
  EXPECT_FALSE(table_row(md, "**kinematic** (preferred)").empty()) << md;
  EXPECT_NE(md.find("no law-choice spread (no identifiable law)"), std::string::npos) << md;
  EXPECT_NE(md.find("the kinematic drift is left out (the steady state lacks one of vx)"), std::string::npos) << md;
  // Not compared: the DEM's verdict and why, no table.
  r.comparison.reset();
  r.not_compared = "the DEM run has not reached steady state";
  const std::string none = steady_markdown(r, "kinematic");
  EXPECT_NE(none.find("No steady comparison: the DEM run has not reached steady state"), std::string::npos);
  EXPECT_EQ(none.find("| prediction |"), std::string::npos);
}

// plot_report.py on a copy of the tiny run's folder, its comparison.h5 given `steady`.
int plot_with_steady(const fs::path& folder, const SteadyReport& steady, std::string& err) {
  const auto tiny = testing::tiny_run();
  if (!tiny.ok()) {
    err = tiny.run.err;
    return -1;
  }
  fs::copy(tiny.report, folder, fs::copy_options::recursive);
  fs::remove(folder / "steady.png");
  {
    H5File file = H5File::open_write((folder / "comparison.h5").string());
    write_steady_comparison(file, *steady.comparison);
  }
  const std::string command = "/usr/bin/python3 " + testing::shell_quote(testing::plot_script().string()) + " " +
                              testing::shell_quote(folder.string()) + " > /dev/null 2> " +
                              testing::shell_quote((folder / "plot_err.txt").string());
  const int raw = std::system(command.c_str());
  err = testing::read_text(folder / "plot_err.txt");
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

class RunReportSteadyPlot : public granseg::testing::TempFolderTest {
 protected:
  std::vector<double> cells() {
    const auto tiny = testing::tiny_run();
    if (!tiny.ok()) return {};
    return H5File::open_read((tiny.report / "comparison.h5").string()).read_doubles("/comparison/z");
  }
};

TEST_F(RunReportSteadyPlot, DrawsBothBandsOfTheLawAverageAndRefusesOneWithoutItsWholeBand) {
  const std::vector<double> z = cells();
  ASSERT_FALSE(z.empty());
  std::string err;
  ASSERT_EQ(plot_with_steady(dir / "ok", made_up_report(z, true), err), 0) << err;
  EXPECT_TRUE(fs::is_regular_file(dir / "ok" / "steady.png"));
  // The law average's whole band is what the plot draws: without it, one message and no PNG.
  SteadyReport broken = made_up_report(z, true);
  broken.comparison->average->total_band.clear();  // write_steady_comparison leaves an empty part out
  EXPECT_EQ(plot_with_steady(dir / "broken", broken, err), 2) << err;
  EXPECT_NE(err.find("/comparison/steady/average/total_band"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "broken" / "steady.png"));
}

}  // namespace
}  // namespace granseg::calibration
