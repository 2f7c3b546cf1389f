// `granseg study` through the real executable: two tiny mixtures end to end (every output exists,
// holds finite numbers and names both mixtures; the joint fit, the y-z maps and the figures), the
// same study from the DEM files it wrote (bit-identical), the refusal of scenes that cannot be
// pooled and of DEM files of another scene (exit 2, no output), and the paper's trend checks and
// the joint fit's choice of law on made-up input.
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
    // The predicted C_L(dx, z) from the inverse start: one row per record, on the steady grid,
    // starting from the inverse start (large grains below: C_L 1 in the bottom cell).
    const auto map = h5.read_doubles(g + "/cl_map");
    ASSERT_EQ(map.size(), dx.size() * z.size());
    EXPECT_GT(map.front(), 0.99);
    for (double v : map) EXPECT_TRUE(v >= 0.0 && v <= 1.0);
    // The y-z map of the calibration run: the tiny run writes 5 snapshots, so it is measured.
    const std::string yz = std::string("/study/yz/") + m;
    EXPECT_EQ(h5.read_doubles(yz + "/difference").size(),
              h5.read_doubles(yz + "/y").size() * h5.read_doubles(yz + "/z").size());
    EXPECT_TRUE(std::isfinite(h5.read_doubles(yz + "/wall_enrichment/error").front()));
    EXPECT_TRUE(summary["wall_enrichment"][m].contains("enrichment")) << summary["wall_enrichment"].dump();
  }
  // The joint fit over both mixtures (one R: no transfer), and the figures.
  EXPECT_EQ(summary["joint"]["models"].size(), 3u) << summary["joint"].dump();
  EXPECT_EQ(summary["joint"]["transfer"].size(), 0u);
  // Every model is scored, a fit that stopped short of its optimum too (joint_fit.cpp, `usable`):
  // on this bed s ln R M^b stops 3.5 of its (too small) errors short and still gets its delta AIC.
  for (const Json& model : summary["joint"]["models"]) {
    const std::string reason = model["fit"]["quality"].value("reason", "");
    if (reason.rfind("not converged", 0) == 0) {
      EXPECT_TRUE(model["delta_aic"].is_number()) << model["model"];
    }
  }
  EXPECT_EQ(summary["joint"]["models"][0]["held_out"]["count"], 2);  // s ln R: both mixtures predicted
  for (const char* piece : {"## The joint fit across mixtures", "| s_ln_R |", "## Horizontal segregation",
                            "![study_steady.png](study_steady.png)", "![study_yz.png](study_yz.png)"})
    EXPECT_NE(report.find(piece), std::string::npos) << piece;
  for (const char* png : {"study_steady.png", "study_cl_maps.png", "study_si.png", "study_com.png", "study_yz.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / png)) << png;

  // The same study from the DEM files it wrote: the runs are skipped, every number is the same.
  const auto again = run_granseg(dir,
                                 "study tiny_M1.json tiny_M3.json -o again --calibration-shear 20 --no-plots "
                                 "--dem out/tiny_M1/dem.h5 out/tiny_M3/dem.h5");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(again.err.find("granseg run: dem"), std::string::npos) << again.err;
  const H5File h5_again = H5File::open_read((dir / "again" / "study.h5").string());
  for (const char* m : {"tiny_M1", "tiny_M3"})
    for (const char* d : {"c", "band", "SI", "cl_map"}) {
      const std::string path = std::string("/study/") + m + "/" + d;
      EXPECT_EQ(h5.read_doubles(path), h5_again.read_doubles(path)) << path;
    }
  const Json again_summary = Json::parse(read_text(dir / "again" / "study.json"));
  EXPECT_EQ(again_summary["mixtures"][0]["record"]["dem_file"], "out/tiny_M1/dem.h5");
  EXPECT_FALSE(fs::exists(dir / "again" / "study_steady.png"));  // --no-plots

  // A DEM file of the other mixture, or one file too few: refused before anything runs.
  const auto swapped = run_granseg(dir,
                                   "study tiny_M1.json tiny_M3.json -o bad --calibration-shear 20 "
                                   "--dem out/tiny_M3/dem.h5 out/tiny_M1/dem.h5");
  EXPECT_EQ(swapped.status, 2) << swapped.err;
  EXPECT_NE(swapped.err.find("out/tiny_M3/dem.h5: /dem/mixture/mass_ratio is 3.0, but 1.0"), std::string::npos)
      << swapped.err;
  const auto short_list = run_granseg(dir, "study tiny_M1.json tiny_M3.json -o bad --dem out/tiny_M1/dem.h5");
  EXPECT_EQ(short_list.status, 2) << short_list.err;
  EXPECT_NE(short_list.err.find("--dem gives 1 DEM file(s) for 2 case(s)"), std::string::npos) << short_list.err;
  const auto missing = run_granseg(dir, "study tiny_M1.json -o bad --dem out/none.h5");
  EXPECT_EQ(missing.status, 2) << missing.err;
  EXPECT_NE(missing.err.find("out/none.h5 (given for tiny_M1.json): no such file"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir / "bad"));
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

TEST(StudyJoint, PoolsTheLawMostMixturesPreferTiesToTheEarlier) {
  std::vector<Calibration> cals(3);
  cals[0].preferred = "temperature";
  cals[1].preferred = "shear_rate";
  cals[2].preferred = "shear_rate";
  std::vector<CalibratedMixture> mixtures;
  for (const auto& c : cals) mixtures.push_back({"m", nullptr, &c, nullptr});
  EXPECT_EQ(pooled_law(mixtures, ""), "shear_rate");
  EXPECT_EQ(pooled_law(mixtures, "temperature"), "temperature");  // named by the study
  mixtures.pop_back();                                            // one each: the first mixture's
  EXPECT_EQ(pooled_law(mixtures, ""), "temperature");
  const StudyJoint one = study_joint_fit({mixtures.front()}, "temperature");
  EXPECT_NE(one.skipped.find("at least 2 mixtures"), std::string::npos) << one.skipped;
  EXPECT_EQ(one.to_json()["skipped"], one.skipped);
}

}  // namespace
}  // namespace granseg::calibration
