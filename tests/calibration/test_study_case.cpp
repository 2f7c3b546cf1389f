// The study's calibration runs made from the paper's cases, and the refusal of cases that cannot
// be held side by side. On the repository's own cases/paper files and edited copies of them.
#include "calibration/study_case.hpp"

#include "calibration/pipeline.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "tests/common/input_error_of.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

namespace granseg::calibration {
namespace {

Json paper_case(const std::string& name) {
  std::ifstream in(std::string(GRANSEG_SOURCE_DIR) + "/cases/paper/" + name + ".json");
  return Json::parse(in);
}

bool recorded(const StudyMixture& m, const std::string& piece) {
  for (const auto& s : m.substitutions)
    if (s.find(piece) != std::string::npos) return true;
  return false;
}

TEST(StudyCase, TheCalibrationRunIsShortMixedAndRecordsWhatChanged) {
  StudySettings settings;
  settings.calibration_shear = 300.0;
  settings.stiffness = 1e4;
  const StudyMixture m = study_mixture(paper_case("R2_M1-3"), "R2_M1-3.json", settings);
  EXPECT_EQ(m.name, "paper_R2_M1-3");
  EXPECT_EQ(m.size_ratio, 2.0);
  EXPECT_NEAR(m.mass_ratio, 1.0 / 3.0, 1e-15);
  const Json& c = m.calibration_case;
  EXPECT_EQ(c["dem"]["mixture"]["start"], "mixed");
  EXPECT_EQ(c["dem"]["run"]["shear_displacement"], 300.0);
  EXPECT_EQ(c["dem"]["contact"]["stiffness"], 1e4);
  // 300 d at U = 2 is 150 time units: 200 profile records.
  EXPECT_DOUBLE_EQ(c["dem"]["output"]["profiles"]["interval"].get<double>(), 150.0 / 200.0);
  EXPECT_TRUE(recorded(m, "/dem/mixture/start: \"inverse\" -> \"mixed\""));
  EXPECT_TRUE(recorded(m, "/dem/run/shear_displacement: 250000 -> 300.0"));
  EXPECT_TRUE(recorded(m, "/dem/contact/stiffness: 100000.0 -> 10000.0"));
  // The scene itself is the paper's: the mixture, box, walls and friction are untouched.
  for (const char* block : {"box", "walls"})
    EXPECT_EQ(c.at("dem").at(block), m.paper_case.at("dem").at(block)) << block;
  for (const char* key : {"size_ratio", "mass_ratio", "total_mass", "polydispersity"})
    EXPECT_EQ(c.at("dem").at("mixture").at(key), m.paper_case.at("dem").at("mixture").at(key)) << key;
  EXPECT_EQ(c.at("dem").at("contact").at("friction"), m.paper_case.at("dem").at("contact").at("friction"));
  EXPECT_EQ(study_record(m)["substitutions"].size(), m.substitutions.size());
  // And it is a case `granseg run` accepts, every block checked.
  CaseDocument doc = CaseDocument::from_json(c, "R2_M1-3.json (study)");
  const PipelineCase pc = read_pipeline_case(doc);
  EXPECT_EQ(pc.scene.mixture.start, dem::StartPattern::mixed);
  EXPECT_DOUBLE_EQ(pc.dem_output.profiles.interval, 0.75);
}

TEST(StudyCase, WithoutAStiffnessTheCasesOwnIsKept) {
  const StudyMixture m = study_mixture(paper_case("R1.5_M1"), "R1.5_M1.json", StudySettings{});
  EXPECT_EQ(m.calibration_case["dem"]["contact"]["stiffness"], 1e5);
  EXPECT_FALSE(recorded(m, "stiffness"));
}

TEST(StudyCase, TheSixPaperMixturesPool) {
  std::vector<StudyMixture> all;
  for (const char* name : {"R1.5_M1-3", "R1.5_M1", "R1.5_M3", "R2_M1-3", "R2_M1", "R2_M3"})
    all.push_back(study_mixture(paper_case(name), name, StudySettings{}));
  EXPECT_NO_THROW(check_study_poolable(all));
}

TEST(StudyCase, ScenesThatDifferBeyondTheMixtureAreRefused) {
  const StudyMixture a = study_mixture(paper_case("R1.5_M1"), "a.json", StudySettings{});
  Json wider = paper_case("R2_M1");
  wider["dem"]["box"]["width"] = 12.0;
  const StudyMixture b = study_mixture(wider, "b.json", StudySettings{});
  std::string message = testing::input_error_of([&] { check_study_poolable({a, b}); });
  EXPECT_NE(message.find("b.json: /dem/box/width is 12.0, but 11.25 in a.json"), std::string::npos) << message;

  Json extra = paper_case("R2_M1");
  extra["dem"]["contact"]["rolling_friction"] = 0.1;  // a key the first case does not have
  message = testing::input_error_of([&] {
    check_study_poolable({a, study_mixture(extra, "c.json", StudySettings{})});
  });
  EXPECT_NE(message.find("c.json: /dem/contact/rolling_friction is 0.1, but (not set) in a.json"), std::string::npos)
      << message;

  message = testing::input_error_of([&] { check_study_poolable({a, a}); });
  EXPECT_NE(message.find("the name 'paper_R1.5_M1' is also that of a.json"), std::string::npos) << message;
  Json renamed = paper_case("R1.5_M1");
  renamed["name"] = "other";
  message = testing::input_error_of([&] {
    check_study_poolable({a, study_mixture(renamed, "d.json", StudySettings{})});
  });
  EXPECT_NE(message.find("d.json: the same mixture (R = 1.5, M = 1) as a.json"), std::string::npos) << message;
}

TEST(StudyCase, BadCasesAndSettingsAreNamed) {
  Json no_dem = paper_case("R1.5_M1");
  no_dem.erase("dem");
  EXPECT_NE(testing::input_error_of([&] {
              study_mixture(no_dem, "x.json", StudySettings{});
            }).find("x.json: a study case needs a dem block"),
            std::string::npos);
  Json bad_ratio = paper_case("R1.5_M1");
  bad_ratio["dem"]["mixture"]["mass_ratio"] = "one";
  EXPECT_NE(testing::input_error_of([&] {
              study_mixture(bad_ratio, "y.json", StudySettings{});
            }).find("y.json: /dem/mixture/mass_ratio: expected a number, got \"one\""),
            std::string::npos);
  StudySettings zero;
  zero.calibration_shear = 0.0;
  EXPECT_NE(
      testing::input_error_of([&] { study_mixture(paper_case("R1.5_M1"), "z.json", zero); }).find("calibration shear"),
      std::string::npos);
}

}  // namespace
}  // namespace granseg::calibration
