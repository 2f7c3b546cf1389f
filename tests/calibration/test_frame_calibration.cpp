#include "calibration/frame_calibration.hpp"

#include "common/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::calibration {
namespace {

// A 10 x 5 x 12 cell: wall spheres at z = 0 and 12, flowing spheres in between with
// v_x = 2 exp(-z/3) and vertical random walks; large particles drift up at 0.01.
std::vector<dem::Frame> sheared_frames(std::size_t count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  dem::Frame f;
  f.cell = {10.0, 5.0, 0.0, 12.0, 2.0};
  const auto add = [&](double x, double y, double z, dem::Species sp, double r) {
    f.id.push_back(static_cast<std::int64_t>(f.id.size()));
    f.species.push_back(sp);
    f.radius.push_back(r);
    f.mass.push_back(8.0 * r * r * r);
    f.x.push_back(x), f.y.push_back(y), f.z.push_back(z);
    f.vx.push_back(0), f.vy.push_back(0), f.vz.push_back(0);
  };
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 5; ++j) {
      add(i + 0.5, j + 0.5, 0.0, dem::Species::wall, 0.5);
      add(i + 0.5, j + 0.5, 12.0, dem::Species::wall, 0.5);
    }
  for (int k = 0; k < 1200; ++k)
    add(10 * u(rng), 5 * u(rng), 1.0 + 10.0 * u(rng), k % 2 ? dem::Species::large : dem::Species::small,
        k % 2 ? 0.75 : 0.5);
  std::vector<dem::Frame> frames;
  for (std::size_t s = 0; s < count; ++s) {
    f.time = static_cast<double>(s);
    f.step = static_cast<std::int64_t>(s) * 100;
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.species[i] == dem::Species::wall) {
        f.vx[i] = f.z[i] < 6 ? 2.0 : 0.0;
        continue;
      }
      f.vx[i] = 2.0 * std::exp(-f.z[i] / 3.0) + 0.01 * g(rng);
      f.vz[i] = 0.02 * g(rng);
    }
    frames.push_back(f);
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (f.species[i] == dem::Species::wall) continue;
      const double drift = f.species[i] == dem::Species::large ? 0.01 : -0.01;
      f.z[i] = std::clamp(f.z[i] + drift + std::sqrt(2 * 0.01) * g(rng), 1.0, 11.0);
      f.x[i] = std::fmod(f.x[i] + 2.0 * std::exp(-f.z[i] / 3.0) + 10.0, 10.0);
    }
  }
  return frames;
}

TEST(FrameCalibration, FitsKinematicsAndWritesAValidClosure) {
  FrameCalibrationSettings s;
  const FrameCalibration cal = calibrate_frames(sheared_frames(12, 1), s);
  ASSERT_TRUE(cal.kinematics.velocity.identifiable) << cal.kinematics.velocity.reason;
  // The kernel smooths v_x over 2 d, which barely changes an exponential of length 3.
  EXPECT_NEAR(cal.kinematics.velocity.value("lambda"), 3.0, 0.3);
  EXPECT_EQ(cal.local_laws.size(), segregation_laws().size());
  EXPECT_FALSE(cal.diffusion.z.empty());
  const Json closure = make_closure_json(cal.closure);
  validate_closure(closure, "frames");
  EXPECT_EQ(closure["data_hash"].get<std::string>().size(), 16u);
  EXPECT_DOUBLE_EQ(closure["mixture"]["H"].get<double>(), 12.0);
}

// The diffusion profile of the same walks: D = 0.01 and a drift of +-0.01 per frame. The bins
// within 0.5 d of the clamps at z = 1 and 11 (a walker's spread over 4 frames is 0.28 d) see
// their spread cut off and are left out. D must lie within three of its own (jackknife)
// errors. The drift has no error of its own: over the 36 windows of 4 frames a walker's mean
// displacement scatters by 0.093 d (2 D times the sum of squared window counts per step,
// over 36^2), 0.023 per frame, and a bin holds about 90 walkers of a species: 0.0024 per bin;
// the mean of L - S over the six bins is then 0.02 within 3 sqrt(2/6) 0.0024 = 0.0042.
TEST(FrameCalibration, RecoversTheKnownDiffusionAndDrift) {
  const FrameCalibration cal = calibrate_frames(sheared_frames(40, 1), {});
  const DiffusionProfile& d = cal.diffusion;
  ASSERT_EQ(d.z.size(), 8u);  // 1.5 d bins over the 12 d cell
  double separation = 0.0;
  std::size_t bins = 0;
  for (std::size_t b = 0; b < d.z.size(); ++b) {
    if (d.z[b] - 0.75 < 1.5 || d.z[b] + 0.75 > 10.5) continue;
    ASSERT_TRUE(d.identifiable[b]) << "bin at z = " << d.z[b];
    EXPECT_NEAR(d.D[b], 0.01, 3 * d.D_error[b]) << "bin at z = " << d.z[b];
    EXPECT_LT(d.D_error[b], 0.05 * 0.01) << "bin at z = " << d.z[b];  // 2-5 % measured
    EXPECT_NEAR(d.drift_L[b], 0.01, 3 * 0.0024) << "bin at z = " << d.z[b];
    EXPECT_NEAR(d.drift_S[b], -0.01, 3 * 0.0024) << "bin at z = " << d.z[b];
    separation += (d.drift_L[b] - d.drift_S[b]);
    ++bins;
  }
  ASSERT_EQ(bins, 6u);
  EXPECT_NEAR(separation / 6.0, 0.02, 0.0042);
}

TEST(FrameCalibration, TooFewFramesIsAnInputError) {
  EXPECT_THROW(calibrate_frames(sheared_frames(1, 2), {}), InputError);
}

}  // namespace
}  // namespace granseg::calibration
