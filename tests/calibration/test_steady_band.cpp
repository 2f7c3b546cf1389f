// The band's parts (calibration/steady_band.hpp) on cases where each part is known by hand.
#include "calibration/steady_band.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace granseg::calibration {
namespace {

TEST(SteadyBand, WeightedSpreadIsTheWeightedMeanAndStandardDeviation) {
  const WeightedSpread equal = weighted_spread({{1.0, 2.0}, {3.0, 4.0}}, {1.0, 1.0});
  EXPECT_DOUBLE_EQ(equal.mean[0], 2.0);
  EXPECT_DOUBLE_EQ(equal.mean[1], 3.0);
  EXPECT_DOUBLE_EQ(equal.sd[0], 1.0);
  EXPECT_DOUBLE_EQ(equal.sd[1], 1.0);
  // Weights 3:1: mean 1.5, variance 0.75 * 0.25 + 0.25 * 2.25 = 0.75 (rounding only: 1e-15).
  const WeightedSpread skewed = weighted_spread({{1.0}, {3.0}}, {3.0, 1.0});
  EXPECT_NEAR(skewed.mean[0], 1.5, 1e-15);
  EXPECT_NEAR(skewed.sd[0], std::sqrt(0.75), 1e-15);
  // One profile: no spread.
  EXPECT_EQ(weighted_spread({{0.2, 0.4}}, {1.0}).sd, (std::vector<double>{0.0, 0.0}));
}

TEST(SteadyBand, WeightedSpreadRefusesBadWeightsAndShapes) {
  EXPECT_THROW(weighted_spread({}, {}), std::invalid_argument);
  EXPECT_THROW(weighted_spread({{1.0}}, {1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(weighted_spread({{1.0}, {2.0}}, {0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(weighted_spread({{1.0}, {2.0}}, {-1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(weighted_spread({{1.0}, {2.0, 3.0}}, {1.0, 1.0}), std::invalid_argument);
}

TEST(SteadyBand, PartsAddInQuadratureWithTheLawSpreadAtTwoSigma) {
  // 0.03 and 2 * 0.02: 0.05; 2 * 0.025 and 0.12: 0.13 (rounding only).
  const std::vector<double> b = combined_band({0.03, 0.0}, {0.02, 0.025}, {0.0, 0.12});
  EXPECT_NEAR(b[0], 0.05, 1e-15);
  EXPECT_NEAR(b[1], 0.13, 1e-15);
  // An empty part counts as zero.
  EXPECT_EQ(combined_band({0.01, 0.02}, {}, {}), (std::vector<double>{0.01, 0.02}));
  EXPECT_THROW(combined_band({0.01, 0.02}, {0.01}, {}), std::invalid_argument);
}

TEST(SteadyBand, CoverageCountsTheCellsInsideTheBand) {
  EXPECT_DOUBLE_EQ(band_coverage({0.1, 0.2, 0.3, 0.4}, {0.1, 0.25, 0.3, 0.5}, {0.0, 0.06, 0.01, 0.05}), 0.75);
  EXPECT_THROW(band_coverage({0.1}, {0.1, 0.2}, {0.1, 0.1}), std::invalid_argument);
}

continuum::KinematicsSpec table_kinematics() {
  continuum::KinematicsSpec k;
  k.shear_rate = continuum::ShearRateSpec{continuum::ShearRateSpec::Kind::table};
  k.temperature = continuum::TemperatureSpec{continuum::TemperatureSpec::Kind::table};
  k.pressure = continuum::PressureSpec{continuum::PressureSpec::Kind::table};
  k.solid_fraction = continuum::SolidFractionSpec{continuum::SolidFractionSpec::Kind::table};
  return k;
}

TEST(SteadyBand, SteadyWindowKinematicsAreTheFitsOfTheSteadyProfiles) {
  DemSteadyState dem;
  for (int i = 0; i < 20; ++i) dem.z.push_back(0.2 + 0.4 * i);
  std::vector<double> vx, T, p, phi, gdot;
  for (double z : dem.z) {
    vx.push_back(2.0 - 0.25 * z);  // linear: the smoothed shear rate is 0.25 everywhere
    T.push_back(0.01 + 0.001 * z);
    p.push_back(10.0 - z);
    phi.push_back(0.58);
    gdot.push_back(-0.25);
  }
  const std::vector<double> none(dem.z.size(), 0.0);
  dem.fields = {{"vx", vx, none}, {"T", T, none}, {"p", p, none}, {"phi", phi, none}};
  EXPECT_FALSE(steady_window_kinematics(dem, 8.0, table_kinematics()));  // no shear_rate field
  dem.fields.push_back({"shear_rate", gdot, none});
  const auto k = steady_window_kinematics(dem, 8.0, table_kinematics());
  ASSERT_TRUE(k);
  const continuum::Table& g = k->shear_rate->table;
  EXPECT_DOUBLE_EQ(g.z.front(), 0.0);
  EXPECT_DOUBLE_EQ(g.z.back(), 8.0);
  for (double v : g.value) EXPECT_NEAR(v, 0.25, 1e-12);      // a regression slope of exact data: rounding only
  EXPECT_NEAR(k->temperature->table.value[3], T[2], 1e-15);  // the table's z[3] is dem.z[2]
  EXPECT_NEAR(k->pressure->table.value.back(), p.back(), 1e-15);
}

}  // namespace
}  // namespace granseg::calibration
