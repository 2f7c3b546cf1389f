// `granseg study` through the real executable: two tiny mixtures end to end (every output exists,
// holds finite numbers and names both mixtures), the refusal of scenes that cannot be pooled
// (exit 2, no output), and the paper's trend checks on predictions made up for the purpose.
#include "calibration/study.hpp"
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
using testing::read_text;
using testing::run_granseg;

class StudyCommand : public granseg::testing::TempFolderTest {
 protected:
  // The tiny scene of the suite's shared run with mass ratio M, named `name`.
  void write_mixture(const std::string& name, double M) const {
    Json c = testing::tiny_case();
    c["name"] = name;
    c["dem"]["mixture"]["mass_ratio"] = M;
    c.erase("report");
    std::ofstream(dir / (name + ".json")) << c.dump(2);
  }
};

TEST_F(StudyCommand, TwoTinyMixturesEndToEnd) {
  write_mixture("tiny_M1", 1.0);
  write_mixture("tiny_M3", 3.0);
  // 20 d of shear: the shortest run whose calibration still fits every law on this bed.
  const auto r = run_granseg(dir, "study tiny_M1.json tiny_M3.json -o out --calibration-shear 20");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "out/report.md\n");
  const std::string report = read_text(dir / "out" / "report.md");
  for (const char* piece : {"## tiny_M1 (R = 1.5, M = 1)", "## tiny_M3 (R = 1.5, M = 3)", "| bottom_minimum |",
                            "| lower_plateau |", "Mixtures with every statement reproduced:",
                            "| final SI | tiny_M1 | tiny_M3 |", "`/dem/mixture/start: \"inverse\" -> \"mixed\"`"})
    EXPECT_NE(report.find(piece), std::string::npos) << piece;
  EXPECT_EQ(report.find("nan"), std::string::npos);
  const Json summary = Json::parse(read_text(dir / "out" / "study.json"));
  ASSERT_EQ(summary["mixtures"].size(), 2u);
  EXPECT_EQ(summary["mixtures"][1]["record"]["calibration_case"]["dem"]["run"]["shear_displacement"], 20.0);
  EXPECT_TRUE(summary.contains("provenance"));
  EXPECT_EQ(summary["trends"].size(), 2u);  // final SI and dx_95 over M at R = 1.5
  const H5File h5 = H5File::open_read((dir / "out" / "study.h5").string());
  for (const char* m : {"tiny_M1", "tiny_M3"}) {
    const std::string g = std::string("/study/") + m;
    const auto z = h5.read_doubles(g + "/z"), c = h5.read_doubles(g + "/c"), band = h5.read_doubles(g + "/band");
    ASSERT_FALSE(z.empty());
    ASSERT_EQ(c.size(), z.size());
    ASSERT_EQ(band.size(), z.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_TRUE(c[i] >= 0.0 && c[i] <= 1.0) << m << " cell " << i;
      EXPECT_TRUE(std::isfinite(band[i]) && band[i] >= 0.0) << m << " cell " << i;
    }
    const auto dx = h5.read_doubles(g + "/dx"), si = h5.read_doubles(g + "/SI");
    ASSERT_EQ(dx.size(), si.size());
    EXPECT_EQ(dx.front(), 0.0);
    EXPECT_NEAR(dx.back(), 2.5e5, 1e-9 * 2.5e5);  // the paper's length, the default
    EXPECT_LT(si.front(), 0.0);                   // the paper's inverse start
    EXPECT_TRUE(fs::exists(dir / "out" / m / "closure.json"));
    EXPECT_TRUE(fs::exists(dir / "out" / m / "report.md"));
    EXPECT_TRUE(fs::exists(dir / "out" / m / "study_case.json"));
  }
}

TEST_F(StudyCommand, ScenesThatCannotBePooledAreRefusedBeforeAnyRun) {
  write_mixture("tiny_M1", 1.0);
  Json wide = testing::tiny_case();
  wide["name"] = "wide";
  wide["dem"]["box"]["width"] = 6;
  std::ofstream(dir / "wide.json") << wide.dump(2);
  const auto r = run_granseg(dir, "study tiny_M1.json wide.json -o out");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("wide.json: /dem/box/width is 6, but 5 in tiny_M1.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".out"), std::string::npos) << entry.path();
}

MixturePrediction made_up(const std::string& name, double R, double M, double SI, double dx95) {
  MixturePrediction p;
  p.mixture.name = name;
  p.mixture.size_ratio = R;
  p.mixture.mass_ratio = M;
  p.SI = SI;
  p.dx95 = dx95;
  return p;
}

TEST(StudyTrends, PairsDifferingInOneRatioAreCheckedAgainstThePaper) {
  const std::vector<MixturePrediction> p = {made_up("a", 1.5, 1.0, 0.5, 1000.0), made_up("b", 1.5, 3.0, 0.7, 800.0),
                                            made_up("c", 2.0, 1.0, 0.4, 900.0), made_up("d", 2.0, 3.0, 0.8, 1200.0)};
  const auto trends = paper_trends(p);
  // a-b and c-d differ in M, a-c and b-d in R; a-d and b-c in both, so they are no pair.
  ASSERT_EQ(trends.size(), 8u);
  auto find = [&](const std::string& q, const std::string& lo, const std::string& hi) {
    for (const auto& t : trends)
      if (t.quantity == q && t.lower == lo && t.higher == hi) return t;
    ADD_FAILURE() << q << " " << lo << " " << hi;
    return TrendCheck{};
  };
  EXPECT_TRUE(find("final SI", "a", "b").as_paper);   // 0.5 -> 0.7
  EXPECT_FALSE(find("final SI", "a", "c").as_paper);  // 0.5 -> 0.4 with the larger R
  EXPECT_TRUE(find("dx_95", "a", "b").as_paper);      // faster at the higher M
  EXPECT_FALSE(find("dx_95", "c", "d").as_paper);     // slower at the higher M
  EXPECT_TRUE(find("dx_95", "a", "c").as_paper);
}

}  // namespace
}  // namespace granseg::calibration
