#include "calibration/diffusion_fit.hpp"

#include "common/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::calibration {
namespace {

double known_D(double z) { return 0.01 * (1.0 + z / 10.0); }

// Random walks dz = v dt + sqrt(2 D(z)) dW with a segregation drift that differs by species
// (large up, small down), recorded every frame_dt. Walkers stay far from z = 0 and 20.
std::vector<dem::Frame> random_walk_frames(std::size_t particles, std::size_t frames, double drift, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> start(3.0, 17.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double frame_dt = 0.5;
  const int substeps = 10;
  const double h = frame_dt / substeps;
  dem::Frame f;
  f.resize(particles);
  for (std::size_t i = 0; i < particles; ++i) {
    f.id[i] = static_cast<std::int64_t>(i);
    f.species[i] = i % 2 ? dem::Species::large : dem::Species::small;
    f.radius[i] = i % 2 ? 0.75 : 0.5;
    f.z[i] = start(rng);
  }
  std::vector<dem::Frame> out;
  for (std::size_t k = 0; k < frames; ++k) {
    f.time = frame_dt * static_cast<double>(k);
    f.step = static_cast<std::int64_t>(k);
    out.push_back(f);
    for (int s = 0; s < substeps; ++s)
      for (std::size_t i = 0; i < particles; ++i) {
        const double v = f.species[i] == dem::Species::large ? drift : -drift;
        f.z[i] += v * h + std::sqrt(2.0 * known_D(f.z[i]) * h) * gauss(rng);
      }
  }
  return out;
}

DiffusionSettings settings() {
  DiffusionSettings s;
  s.z_lo = 4.0;
  s.z_hi = 16.0;
  s.bins = 6;
  s.lags = {1, 2, 3, 4};
  return s;
}

TEST(Diffusion, RecoversKnownDOfZWithTheDriftRemovedWithinFivePercent) {
  // A drift of 0.05 d per unit time moves 0.1 d in the longest lag: (v tau)^2 = 0.01 d^2 would
  // be a 25-60 % error in the MSD if it were not removed.
  const auto frames = random_walk_frames(4000, 80, 0.05, 7);
  const DiffusionProfile profile = measure_diffusion(frames, settings());
  for (std::size_t b = 0; b < profile.z.size(); ++b) {
    ASSERT_TRUE(profile.identifiable[b]) << profile.fits[b].reason;
    EXPECT_NEAR(profile.D[b], known_D(profile.z[b]), 0.05 * known_D(profile.z[b])) << "bin at z = " << profile.z[b];
    EXPECT_NEAR(profile.drift_L[b], 0.05, 0.01);
    EXPECT_NEAR(profile.drift_S[b], -0.05, 0.01);
  }
}

TEST(Diffusion, WithoutDriftRemovalTheDriftWouldShow) {
  // The same walks, read with drift: the raw second moment exceeds 2 D tau by (v tau)^2. This is
  // the failure the variance estimator guards against (it checks the test above can fail).
  const auto frames = random_walk_frames(2000, 40, 0.05, 8);
  const auto& a = frames[0];
  const auto& b = frames[4];
  double raw = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.z[i] > 8 && a.z[i] < 10) {
      raw += (b.z[i] - a.z[i]) * (b.z[i] - a.z[i]);
      ++n;
    }
  raw /= static_cast<double>(n);
  EXPECT_GT(raw / (2.0 * known_D(9.0) * 2.0), 1.15);
}

TEST(Diffusion, FitsTheShearRateAndTemperatureLaws) {
  // D(z) = 0.01 (1 + z/10) written as A gdot dbar^2 with gdot = D / (A dbar^2), A = 0.042.
  const auto frames = random_walk_frames(4000, 60, 0.02, 9);
  const DiffusionProfile profile = measure_diffusion(frames, settings());
  std::vector<double> gdot, T, dbar;
  for (double z : profile.z) {
    dbar.push_back(1.25);
    gdot.push_back(known_D(z) / (0.042 * 1.25 * 1.25));
    T.push_back(std::pow(0.3 + 0.01 * z, 2.0));  // sqrt(T) not proportional to D
  }
  const DiffusionLawFits laws = fit_diffusion_laws(profile, gdot, T, dbar);
  ASSERT_TRUE(laws.shear_rate.identifiable) << laws.shear_rate.reason;
  EXPECT_NEAR(laws.shear_rate.value("A"), 0.042, 3 * laws.shear_rate.error("A"));
  EXPECT_NEAR(laws.shear_rate.value("A"), 0.042, 0.05 * 0.042);
  EXPECT_EQ(laws.preferred, "shear_rate");
  EXPECT_GT(laws.shear_rate.r_squared, laws.temperature.r_squared);
}

TEST(Diffusion, SparseBinsAreNotIdentifiable) {
  // About 2 walkers per bin over 5 window starts: 10 displacements, fewer than min_samples = 30.
  const auto frames = random_walk_frames(12, 6, 0.0, 10);
  auto s = settings();
  s.lags = {1, 2, 3};
  const DiffusionProfile profile = measure_diffusion(frames, s);
  for (std::size_t b = 0; b < profile.z.size(); ++b) {
    EXPECT_FALSE(profile.identifiable[b]);
    EXPECT_EQ(profile.D[b], 0.0);
  }
}

TEST(Diffusion, BadSettingsAreInputErrors) {
  const auto frames = random_walk_frames(10, 5, 0.0, 11);
  auto s = settings();
  s.lags = {1, 2};
  EXPECT_THROW(measure_diffusion(frames, s), InputError);
  s.lags = {1, 2, 9};
  EXPECT_THROW(measure_diffusion(frames, s), InputError);
  s = settings();
  EXPECT_THROW(measure_diffusion({frames[0]}, s), InputError);
}

}  // namespace
}  // namespace granseg::calibration
