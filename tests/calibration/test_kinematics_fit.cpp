#include "calibration/kinematics_fit.hpp"

#include "common/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::calibration {
namespace {

KinematicProfiles synthetic_profiles(double noise_level, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  KinematicProfiles p;
  for (int i = 0; i < 50; ++i) {
    const double z = 0.25 + 0.5 * i;
    const double gdot = 1.5 / 3.0 * std::exp(-z / 3.0);
    p.z.push_back(z);
    p.vx.push_back(1.5 * std::exp(-z / 3.0) + noise_level * noise(rng));
    p.T.push_back(0.2 * std::pow(gdot, 1.6) * (1.0 + noise_level * noise(rng)));
    p.p.push_back(10.0 + 1.1 * (25.0 - z));
    p.phi.push_back(0.58);
  }
  return p;
}

TEST(KinematicsFit, RecoversSlipDecayLengthAndTemperatureLaw) {
  const KinematicsFit fit = fit_kinematics(synthetic_profiles(0.002, 1));
  ASSERT_TRUE(fit.velocity.identifiable) << fit.velocity.reason;
  EXPECT_NEAR(fit.velocity.value("v_slip"), 1.5, 3 * fit.velocity.error("v_slip"));
  EXPECT_NEAR(fit.velocity.value("lambda"), 3.0, 3 * fit.velocity.error("lambda"));
  EXPECT_GT(fit.velocity.r_squared, 0.99);
  ASSERT_TRUE(fit.temperature_law.identifiable) << fit.temperature_law.reason;
  EXPECT_NEAR(fit.temperature_law.value("n"), 1.6, 3 * fit.temperature_law.error("n"));  // 1.613 +- 0.018
  EXPECT_EQ(fit.shear_rate.z.size(), 50u);
  EXPECT_EQ(fit.pressure.value.size(), 50u);
  // The smoothed shear rate follows gdot = (v_slip/lambda) exp(-z/lambda) in the shear band.
  for (std::size_t k = 2; k < 12; ++k)
    EXPECT_NEAR(fit.shear_rate.value[k], 0.5 * std::exp(-fit.shear_rate.z[k] / 3.0),
                0.05 * 0.5 * std::exp(-fit.shear_rate.z[k] / 3.0) + 0.01);
  for (double g : fit.shear_rate.value) EXPECT_GT(g, 0.0);
}

TEST(KinematicsFit, AFloorIsPreferredOnlyWhenTheDataHaveOne) {
  auto p = synthetic_profiles(0.001, 2);
  EXPECT_FALSE(fit_kinematics(p).floor_preferred);
  for (auto& v : p.vx) v += 0.2;
  const KinematicsFit with_floor = fit_kinematics(p);
  EXPECT_TRUE(with_floor.floor_preferred);
  EXPECT_NEAR(with_floor.velocity_floor.value("v_floor"), 0.2, 3 * with_floor.velocity_floor.error("v_floor"));
}

TEST(KinematicsFit, FlatVelocityIsAnError) {
  auto p = synthetic_profiles(0.0, 3);
  for (auto& v : p.vx) v = 1.0;
  EXPECT_THROW(fit_kinematics(p), InputError);
}

TEST(KinematicsFit, BadProfilesAreInputErrors) {
  auto p = synthetic_profiles(0.0, 4);
  p.T.pop_back();
  EXPECT_THROW(fit_kinematics(p), InputError);
  p = synthetic_profiles(0.0, 4);
  p.vx[3] = std::nan("");
  EXPECT_THROW(fit_kinematics(p), InputError);
}

// v_x = 1.5 exp(-z/3) on bins of the given spacing, with white noise of the given size.
KinematicProfiles noisy_velocity(double spacing, double noise_level, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  KinematicProfiles p;
  for (double z = 0.5 * spacing; z < 24.0; z += spacing) {
    p.z.push_back(z);
    p.vx.push_back(1.5 * std::exp(-z / 3.0) + noise_level * noise(rng));
  }
  return p;
}

// RMS over the shear band (z in [2, 8]) of the table's gradient, by differences of neighbouring
// bins, against the exact d(gdot)/dz = -(0.5/3) exp(-z/3).
double gradient_error(const Table1D& t) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 1; k < t.z.size(); ++k) {
    const double zm = 0.5 * (t.z[k] + t.z[k - 1]);
    if (zm < 2.0 || zm > 8.0) continue;
    const double g = (t.value[k] - t.value[k - 1]) / (t.z[k] - t.z[k - 1]);
    const double exact = -(0.5 / 3.0) * std::exp(-zm / 3.0);
    sum += (g - exact) * (g - exact);
    ++n;
  }
  return std::sqrt(sum / n);
}

TEST(KinematicsFit, SmoothingWidthIsALengthNotABinCount) {
  // Without noise the smoothed rate at z = 3 is the same on 0.25 and 0.125 d_S bins (only the
  // curvature bias of the local line, which depends on the length, remains).
  const auto coarse = fit_kinematics(noisy_velocity(0.25, 0.0, 1)).shear_rate;
  const auto fine = fit_kinematics(noisy_velocity(0.125, 0.0, 1)).shear_rate;
  const auto at = [](const Table1D& t, double z) {  // linear interpolation
    std::size_t k = 1;
    while (t.z[k] < z) ++k;
    const double w = (z - t.z[k - 1]) / (t.z[k] - t.z[k - 1]);
    return (1.0 - w) * t.value[k - 1] + w * t.value[k];
  };
  EXPECT_NEAR(at(coarse, 3.0), at(fine, 3.0), 5e-3 * at(coarse, 3.0));
  // The bias of a line through an exponential over +-L is about +(L/lambda)^2/10 (3 % here, on
  // 13 bins): the smoothed rate lies a little above the exact one, never below.
  const double exact = 0.5 * std::exp(-1.0);
  EXPECT_GT(at(coarse, 3.0), exact);
  EXPECT_LT(at(coarse, 3.0), 1.04 * exact);
}

TEST(KinematicsFit, ShearRateGradientIsSmoothEnoughForTheKinematicTerm) {
  // White noise of 0.3 % of the slip velocity on every bin: the gradient of the
  // default table stays within 15 % of the shear band's mean |dgdot/dz|, the old +-0.5 d_S
  // smoothing does not.
  KinematicsFitSettings narrow;
  narrow.smoothing_half_length = 0.5;
  double wide_error = 0.0, narrow_error = 0.0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto p = noisy_velocity(0.25, 0.005, seed);
    wide_error += gradient_error(fit_kinematics(p).shear_rate) / 5;
    narrow_error += gradient_error(fit_kinematics(p, narrow).shear_rate) / 5;
  }
  const double mean_gradient = (0.5 / 3.0) * 3.0 / 6.0 * (std::exp(-2.0 / 3.0) - std::exp(-8.0 / 3.0));
  EXPECT_LT(wide_error, 0.15 * mean_gradient);
  EXPECT_GT(narrow_error, 3.0 * wide_error);
}

TEST(KinematicsFit, SmoothedDerivativeIsExactForALine) {
  std::vector<double> z, f;
  for (int i = 0; i < 10; ++i) {
    z.push_back(i * 0.3);
    f.push_back(2.0 - 4.0 * z.back());
  }
  for (double s : smoothed_derivative(z, f, 2)) EXPECT_NEAR(s, -4.0, 1e-12);
}

}  // namespace
}  // namespace granseg::calibration
