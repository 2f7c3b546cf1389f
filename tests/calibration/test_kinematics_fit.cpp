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
  EXPECT_NEAR(fit.temperature_law.value("n"), 1.6, 0.1);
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
