#include "calibration/closure_file.hpp"
#include "tests/common/temp_folder_test.hpp"

#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/provenance.hpp"
#include "continuum/case.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;

FitResult fit_of(std::vector<FittedParameter> params, bool identifiable = true) {
  FitResult f;
  f.model = "test";
  f.parameters = std::move(params);
  const std::size_t p = f.parameters.size();
  f.covariance.assign(p * p, 0.0);
  for (std::size_t k = 0; k < p; ++k)
    f.covariance[k * p + k] = f.parameters[k].standard_error * f.parameters[k].standard_error;
  f.n = 100;
  f.rss = 0.5;
  f.r_squared = 0.9;
  f.aic = -300;
  f.identifiable = identifiable;
  if (!identifiable) f.reason = "huge error: kappa";
  return f;
}

ClosureContent content() {
  ClosureContent c;
  c.d_S = 1.0;
  c.R = 1.5;
  c.H = 20.0;
  c.segregation_law = "kinematic";
  c.segregation = fit_of({{"S", "d_S", 0.09, 0.004}, {"kappa", "1", 0.21, 0.03}});
  c.diffusion_law = "shear_rate";
  c.diffusion = fit_of({{"A", "1", 0.045, 0.002}});
  c.shear_rate = {{0, 10, 20}, {0.5, 0.02, 0.001}};
  c.pressure = {{0, 20}, {40, 10}};
  c.solid_fraction = {{0, 20}, {0.6, 0.58}};
  c.data_hash = hash_text("some data");
  c.settings = {{"fit_fraction", 0.5}};
  return c;
}

class ClosureFile : public granseg::testing::TempFolderTest {
 protected:
  // The edited closure must fail validation with a message naming `pointer`.
  void expect_invalid(const std::function<void(Json&)>& edit, const std::string& pointer) {
    Json c = make_closure_json(content());
    edit(c);
    try {
      validate_closure(c, "closure.json");
      FAIL() << "no error for " << pointer;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("closure.json: " + pointer), std::string::npos) << e.what();
    }
  }
};

TEST_F(ClosureFile, RoundTripsWithValuesErrorsUnitsCovarianceHashAndProvenance) {
  const auto path = (dir / "closure.json").string();
  write_closure_file(path, make_closure_json(content()));
  const Json c = read_closure_file(path);
  EXPECT_DOUBLE_EQ(c["segregation"]["parameters"]["kappa"]["value"].get<double>(), 0.21);
  EXPECT_DOUBLE_EQ(c["segregation"]["parameters"]["S"]["standard_error"].get<double>(), 0.004);
  EXPECT_EQ(c["segregation"]["parameters"]["S"]["unit"], "d_S");
  EXPECT_DOUBLE_EQ(c["segregation"]["covariance"][1][1].get<double>(), 0.03 * 0.03);
  EXPECT_EQ(c["data_hash"], hash_text("some data"));
  // The provenance of this build (common/provenance.hpp), not just any object.
  const Json& p = c["provenance"];
  const Json now = provenance_json();
  EXPECT_EQ(p["program"], "granseg");
  EXPECT_EQ(p["version"], program_version());
  EXPECT_EQ(p["git_commit"], git_commit());
  EXPECT_EQ(p["compiler"], now["compiler"]);
  EXPECT_EQ(p["libraries"], now["libraries"]);
  for (const char* library : {"sundials", "hdf5", "gsl"})
    EXPECT_FALSE(p["libraries"][library].get<std::string>().empty()) << library;
  EXPECT_EQ(p["omp_max_threads"], now["omp_max_threads"]);
  const std::string date = p["date_utc"].get<std::string>();  // 2026-12-18T01:02:03Z
  ASSERT_EQ(date.size(), 20u) << date;
  EXPECT_EQ(date.substr(0, 2), "20") << date;
  EXPECT_EQ(date[10], 'T') << date;
  EXPECT_EQ(date.back(), 'Z') << date;
  EXPECT_EQ(c["settings"]["fit_fraction"], 0.5);
}

TEST_F(ClosureFile, TermsMergeIntoAContinuumBlockThatTheContinuumAccepts) {
  const Json terms = closure_continuum_terms(make_closure_json(content()), "closure.json");
  Json block = {{"H", 20}, {"R", 1.5}, {"c_mean", 0.5}, {"initial", {{"kind", "mixed"}}}};
  for (const auto& [key, value] : terms.items()) block[key] = value;
  block["kinematics"]["solid_fraction"] = terms["kinematics"]["solid_fraction"];
  const Json doc = {{"schema", 1}, {"name", "merged"}, {"seed", 1}, {"continuum", block}};
  CaseDocument case_doc = CaseDocument::from_json(doc, "merged");
  const continuum::ContinuumCase spec = continuum::parse_continuum_case(case_doc.block("continuum"));
  ASSERT_EQ(spec.segregation.size(), 1u);
  EXPECT_EQ(spec.segregation[0].name, "kinematic");
  EXPECT_DOUBLE_EQ(spec.segregation[0].parameters[0], 0.09);
  EXPECT_DOUBLE_EQ(spec.segregation[0].parameters[1], 0.21);
  EXPECT_EQ(spec.diffusion.name, "shear_rate");
  EXPECT_DOUBLE_EQ(spec.diffusion.parameters[0], 0.045);
  ASSERT_TRUE(spec.kinematics.shear_rate.has_value());
  EXPECT_EQ(spec.kinematics.shear_rate->table.value.size(), 3u);
}

TEST_F(ClosureFile, ANonIdentifiableFitIsStoredWithItsReasonButCannotDriveARun) {
  ClosureContent c = content();
  c.segregation = fit_of({{"S", "d_S", 0.09, 0.004}, {"kappa", "1", std::nan(""), std::nan("")}}, false);
  c.segregation.covariance.assign(4, std::nan(""));
  const Json closure = make_closure_json(c);  // nulls, not NaN
  EXPECT_TRUE(closure["segregation"]["parameters"]["kappa"]["value"].is_null());
  validate_closure(closure, "closure.json");
  try {
    closure_continuum_terms(closure, "closure.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not identifiable (huge error: kappa)"), std::string::npos) << e.what();
  }
}

TEST_F(ClosureFile, NaNIsNeverWrittenAndNothingIsLeftBehind) {
  ClosureContent c = content();
  c.shear_rate.value[1] = std::nan("");
  EXPECT_THROW(make_closure_json(c), RunError);
  Json bad = make_closure_json(content());
  bad["segregation"]["law"] = "kinematik";
  const auto path = (dir / "closure.json").string();
  EXPECT_THROW(write_closure_file(path, bad), InputError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 0);
}

TEST_F(ClosureFile, BadDocumentsNameThePointerAndValue) {
  expect_invalid([](Json& c) { c["schema"] = 2; }, "/schema");
  expect_invalid([](Json& c) { c["segregation"]["law"] = "kinematik"; }, "/segregation/law");
  expect_invalid([](Json& c) { c["segregation"]["parameters"]["S"]["value"] = "0.1"; },
                 "/segregation/parameters/S/value");
  expect_invalid([](Json& c) { c["segregation"]["parameters"].erase("kappa"); }, "/segregation/parameters/kappa");
  expect_invalid([](Json& c) { c["diffusion"]["parameters"]["A"]["standard_error"] = -1; },
                 "/diffusion/parameters/A/standard_error");
  expect_invalid([](Json& c) { c["kinematics"]["shear_rate"]["z"][1] = 30; }, "/kinematics/shear_rate/z");
  expect_invalid([](Json& c) { c["kinematics"]["solid_fraction"]["value"][0] = 1.2; },
                 "/kinematics/solid_fraction/value");
  expect_invalid([](Json& c) { c["data_hash"] = "xyz"; }, "/data_hash");
  expect_invalid([](Json& c) { c["mixture"]["R"] = 0.5; }, "/mixture/R");
  expect_invalid([](Json& c) { c["segregation"]["covariance"] = Json::array({1}); }, "/segregation/covariance");
  expect_invalid([](Json& c) { c["extra"] = 1; }, "/extra");
  expect_invalid([](Json& c) { c["segregation"]["parameters"]["S"]["realisation_standard_error"] = -0.1; },
                 "/segregation/parameters/S/realisation_standard_error");
  expect_invalid([](Json& c) { c["segregation"]["parameters"]["S"]["realisation_standard_error"] = "0.1"; },
                 "/segregation/parameters/S/realisation_standard_error");
}

// An ensemble's jackknife error over realisations is an optional, non-negative entry.
TEST_F(ClosureFile, ARealisationErrorIsKeptWhenGiven) {
  Json c = make_closure_json(content());
  c["segregation"]["parameters"]["S"]["realisation_standard_error"] = 0.02;
  const auto path = (dir / "closure.json").string();
  write_closure_file(path, c);
  EXPECT_DOUBLE_EQ(
      read_closure_file(path)["segregation"]["parameters"]["S"]["realisation_standard_error"].get<double>(), 0.02);
}

TEST_F(ClosureFile, ABrokenFileNamesItsPath) {
  const auto path = (dir / "broken.json").string();
  std::ofstream(path) << "{\"schema\": 1,\n  \"kind\": }";
  try {
    read_closure_file(path);
    FAIL() << "a broken closure file was read";
  } catch (const InputError& e) {
    // The path, then line:column of the parse error (line 2, at the '}').
    EXPECT_EQ(std::string(e.what()).rfind(path + ":2:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("invalid JSON"), std::string::npos) << e.what();
  }
  // A file that parses but is no closure names its path and the pointer.
  const auto other = (dir / "case.json").string();
  std::ofstream(other) << "{\"schema\": 1, \"name\": \"x\"}";
  try {
    read_closure_file(other);
    FAIL() << "a case file was read as a closure";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(other + ": /", 0), 0u) << e.what();
  }
  try {
    read_closure_file((dir / "missing.json").string());
    FAIL() << "a missing file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "missing.json").string() + ": cannot open file"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace granseg::calibration
