// The seed paper's steady-profile statements read off profiles whose features are known by
// construction: a piecewise-linear S-shape through chosen points, read on a fine grid.
#include "calibration/paper_features.hpp"
#include "common/errors.hpp"
#include "common/linear_interpolation.hpp"
#include "tests/common/input_error_of.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace granseg::calibration {
namespace {

struct Profile {
  std::vector<double> z, c;
};

// The piecewise-linear profile through (zs, cs) on cell centres 0.05, 0.15, ..., H - 0.05: the
// nodes fall on cell centres, so minima and maxima are read exactly.
Profile through(const std::vector<double>& zs, const std::vector<double>& cs, double H = 25.0) {
  Profile p;
  for (double z = 0.05; z < H; z += 0.1) {
    p.z.push_back(z);
    p.c.push_back(interpolate_clamped(zs, cs, z));
  }
  return p;
}

const MeasuredFeature& find(const std::vector<MeasuredFeature>& all, const std::string& name) {
  for (const auto& m : all)
    if (m.row->name == name) return m;
  throw std::runtime_error("no feature " + name);
}

// The paper's M = 1 profile: 0.2 at the bottom, a peak of 0.55 at 4.05 d, 0.4 at 13 d, 0.9 at
// 23.05 d. 13 d lies between two cell centres, so the profile is one straight line from the peak
// to 18.05 d through 0.4 at 13 d, which the interpolation between the cells then reads exactly.
Profile paper_like_M1() {
  const double at_18 = 0.55 - 0.15 * (18.05 - 4.05) / (13.0 - 4.05);
  return through({0.05, 4.05, 18.05, 23.05, 25.0}, {0.2, 0.55, at_18, 0.9, 0.85});
}

TEST(PaperFeatures, EachMixtureGetsItsOwnStatements) {
  const Profile p = paper_like_M1();
  auto names = [&](double M) {
    std::vector<std::string> out;
    for (const auto& m : measure_paper_features(M, p.z, p.c)) out.push_back(m.row->name);
    return out;
  };
  EXPECT_EQ(names(1.0), (std::vector<std::string>{"bottom_minimum", "lower_peak", "at_13d", "upper_maximum"}));
  EXPECT_EQ(names(1.0 / 3.0), (std::vector<std::string>{"bottom_minimum", "lower_peak", "mid_dip", "upper_peak"}));
  EXPECT_EQ(names(3.0), (std::vector<std::string>{"bottom_minimum", "lower_peak", "lower_plateau", "top_layer"}));
  // 0.3333 is M = 1/3 written in a case file to four digits: within the 1 % match.
  EXPECT_EQ(names(0.3333).size(), 4u);
  EXPECT_EQ(names(2.0), (std::vector<std::string>{"bottom_minimum", "lower_peak"}));
}

TEST(PaperFeatures, ReadsValuesAndPositionsOfAKnownProfile) {
  const Profile p = paper_like_M1();
  const auto all = measure_paper_features(1.0, p.z, p.c);
  // The nodes are cell centres and the profile is linear between them: exact up to the rounding
  // of the interpolation (a few ulps).
  const double exact = 1e-12;
  EXPECT_NEAR(find(all, "bottom_minimum").value, 0.2, exact);
  EXPECT_NEAR(find(all, "lower_peak").value, 0.55, exact);
  EXPECT_NEAR(find(all, "lower_peak").z, 4.05, exact);
  EXPECT_NEAR(find(all, "at_13d").value, 0.4, exact);
  EXPECT_NEAR(find(all, "upper_maximum").value, 0.9, exact);
  EXPECT_NEAR(find(all, "upper_maximum").z, 23.05, exact);
  for (const auto& m : all) {
    EXPECT_NEAR(m.miss, 0.0, exact) << m.row->name;  // every value on the paper's (up to rounding)
    EXPECT_TRUE(m.value_within) << m.row->name;
    EXPECT_TRUE(m.position_within) << m.row->name;
    EXPECT_EQ(m.half_width, 0.0) << m.row->name;  // no band given
  }
}

TEST(PaperFeatures, MissIsTheDistanceToThePapersRange) {
  // Bottom at 0.45 (0.15 above the paper's 0.10-0.30), peak of 0.7 at 6.05 d (0.05 above 0.65,
  // 2.05 d from the paper's 4 d).
  const Profile p = through({0.05, 6.05, 13.0, 23.05, 25.0}, {0.45, 0.7, 0.4, 0.9, 0.85});
  const auto all = measure_paper_features(1.0, p.z, p.c);
  const auto& bottom = find(all, "bottom_minimum");
  EXPECT_NEAR(bottom.miss, 0.15, 1e-12);
  EXPECT_FALSE(bottom.value_within);
  const auto& peak = find(all, "lower_peak");
  EXPECT_NEAR(peak.miss, 0.05, 1e-12);
  EXPECT_TRUE(peak.value_within);      // within the 0.1 tolerance
  EXPECT_FALSE(peak.position_within);  // 2.05 d from 4 d, beyond the 2 d tolerance
}

TEST(PaperFeatures, TheBandGivesEachFeatureItsHalfWidth) {
  const Profile p = paper_like_M1();
  std::vector<double> lower = p.c, upper = p.c;
  for (std::size_t i = 0; i < p.c.size(); ++i) lower[i] -= 0.03, upper[i] += 0.05;
  for (const auto& m : measure_paper_features(1.0, p.z, p.c, lower, upper))
    EXPECT_NEAR(m.half_width, 0.04, 1e-12) << m.row->name;  // (0.05 + 0.03) / 2 for a shifted band
}

TEST(PaperFeatures, TheM3PlateauIsAMeanAndTheTopLayerToo) {
  const Profile p = through({0.0, 10.0, 15.0, 25.0}, {0.6, 0.7, 1.0, 1.0});
  const auto all = measure_paper_features(3.0, p.z, p.c);
  // Mean over the cells in 0-10 d of a line from 0.6 to 0.7: 0.65 (the cells are symmetric).
  EXPECT_NEAR(find(all, "lower_plateau").value, 0.65, 1e-9);
  EXPECT_NEAR(find(all, "top_layer").value, 1.0, 1e-12);
}

TEST(PaperFeatures, BadProfilesAreRefusedAndWindowsOutsideTheBedAreUnreadable) {
  const Profile p = paper_like_M1();
  std::vector<double> short_c(p.c.begin(), p.c.end() - 1);
  EXPECT_NE(testing::input_error_of([&] { measure_paper_features(1.0, p.z, short_c); }).find("values on"),
            std::string::npos);
  EXPECT_NE(testing::input_error_of([&] { measure_paper_features(1.0, p.z, p.c, p.c, {}); }).find("both edges"),
            std::string::npos);
  // A profile that starts at 10 d has no cell in the bottom windows.
  const Profile high = through({10.0, 25.0}, {0.2, 0.9});
  std::vector<double> z, c;
  for (std::size_t i = 0; i < high.z.size(); ++i)
    if (high.z[i] > 10.0) z.push_back(high.z[i]), c.push_back(high.c[i]);
  const auto all = measure_paper_features(1.0, z, c);
  EXPECT_FALSE(find(all, "bottom_minimum").readable);
  EXPECT_FALSE(find(all, "bottom_minimum").value_within);
  EXPECT_FALSE(find(all, "lower_peak").readable);
  EXPECT_TRUE(find(all, "at_13d").readable);
  EXPECT_TRUE(find(all, "upper_maximum").readable);
  EXPECT_EQ(describe_feature(*find(all, "bottom_minimum").row), "min C_L over 0 d to 3 d");
  EXPECT_EQ(describe_feature(*find(all, "upper_maximum").row), "max C_L over 18 d to top");
}

}  // namespace
}  // namespace granseg::calibration
