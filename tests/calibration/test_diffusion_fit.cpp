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

TEST(Diffusion, RecoversKnownDOfZWithTheDriftRemovedWithinThreeErrors) {
  // A drift of 0.05 d per unit time moves 0.1 d in the longest lag: (v tau)^2 = 0.01 d^2 would
  // be a 25-60 % error in the MSD if it were not removed.
  const auto frames = random_walk_frames(4000, 80, 0.05, 7);
  const DiffusionProfile profile = measure_diffusion(frames, settings());
  for (std::size_t b = 0; b < profile.z.size(); ++b) {
    ASSERT_TRUE(profile.identifiable[b]) << profile.fits[b].reason;
    // Within three of the estimator's own (jackknife) errors, which are 1-1.6 % of D.
    EXPECT_NEAR(profile.D[b], known_D(profile.z[b]), 3 * profile.D_error[b]) << "bin at z = " << profile.z[b];
    EXPECT_LT(profile.D_error[b], 0.02 * known_D(profile.z[b])) << "bin at z = " << profile.z[b];
    // The drift over the 76 windows of 4 frames (tau = 2): a walker's mean displacement scatters
    // by sqrt(0.21 * 2 D * 0.5) = 0.065 (0.21: the sum of squared window counts per frame step
    // over 76^2), 0.032 in velocity, and a bin holds about 290 walkers of a species: 0.0019.
    EXPECT_NEAR(profile.drift_L[b], 0.05, 3 * 0.0019) << "bin at z = " << profile.z[b];
    EXPECT_NEAR(profile.drift_S[b], -0.05, 3 * 0.0019) << "bin at z = " << profile.z[b];
  }
}

TEST(Diffusion, WithoutDriftRemovalTheDriftWouldShow) {
  // The walks of the test above, read by the same estimator with drift removal off: each lag's
  // mean square is then 2 D tau + b + (v tau)^2, and the fit var = 2 D tau + b over the lags
  // turns (v tau)^2 into an excess of D equal to half the weighted least-squares slope of
  // v^2 tau^2 on tau (the bin fit's weights: (n - 1) / (2 tau^2), n = frames - lag per walker).
  const auto frames = random_walk_frames(4000, 80, 0.05, 7);
  DiffusionSettings s = settings();
  const DiffusionProfile removed = measure_diffusion(frames, s);
  s.remove_drift = false;
  const DiffusionProfile raw = measure_diffusion(frames, s);
  double sw = 0, st = 0, stt = 0, sy = 0, sty = 0;
  for (const std::size_t lag : s.lags) {
    const double tau = 0.5 * static_cast<double>(lag), w = static_cast<double>(frames.size() - lag) / (tau * tau);
    const double y = 0.05 * 0.05 * tau * tau;
    sw += w, st += w * tau, stt += w * tau * tau, sy += w * y, sty += w * tau * y;
  }
  const double excess = 0.5 * (sw * sty - st * sy) / (sw * stt - st * st);  // 0.0037 d^2 per unit time
  ASSERT_EQ(raw.z.size(), removed.z.size());
  for (std::size_t b = 0; b < raw.z.size(); ++b) {
    ASSERT_TRUE(raw.identifiable[b]) << raw.fits[b].reason;
    // 14-25 % of D (11-18 % measured): far outside the three errors (3-5 %) the test above
    // allows, so that test fails on an estimator that leaves the drift in.
    EXPECT_GT(raw.D[b] - known_D(raw.z[b]), 3 * removed.D_error[b]) << "bin at z = " << raw.z[b];
    // Both read the same displacements, so their diffusive noise cancels in the difference;
    // what is left is the measured drift's scatter about 0.05: 0.0019 per species (see the test
    // above), 2 * 0.0019 / 0.05 / sqrt(2) = 5.4 % of v^2 for the pair (up to 6.1 % measured).
    EXPECT_NEAR(raw.D[b] - removed.D[b], excess, 3 * 0.054 * excess) << "bin at z = " << raw.z[b];
  }
}

TEST(Diffusion, FitsTheShearRateAndTemperatureLaws) {
  // D(z) = 0.01 (1 + z/10) written as A gdot dbar^2 with gdot = D / (A dbar^2), A = 0.042.
  const auto frames = random_walk_frames(4000, 60, 0.02, 9);
  const DiffusionProfile profile = measure_diffusion(frames, settings());
  std::vector<double> gdot, T, dbar, c;
  for (double z : profile.z) {
    dbar.push_back(1.25);
    gdot.push_back(known_D(z) / (0.042 * 1.25 * 1.25));
    T.push_back(std::pow(0.3 + 0.01 * z, 2.0));  // sqrt(T) not proportional to D
    c.push_back(0.05 * z);                       // D does not depend on it here
  }
  const DiffusionLawFits laws = fit_diffusion_laws(profile, gdot, T, dbar, c);
  ASSERT_TRUE(laws.shear_rate.identifiable) << laws.shear_rate.reason;
  EXPECT_NEAR(laws.shear_rate.value("A"), 0.042, 3 * laws.shear_rate.error("A"));
  EXPECT_LT(laws.shear_rate.error("A"), 0.01 * 0.042);  // 0.4 % measured: the check above is tight
  EXPECT_EQ(laws.preferred, "shear_rate");
  EXPECT_GT(laws.shear_rate.r_squared, laws.temperature.r_squared);
  // The composition variant finds no fall with c: beta within 3 errors of 0.
  const FitResult& with_c = laws.shear_rate_composition;
  ASSERT_EQ(with_c.size(), 2u);
  EXPECT_LT(std::fabs(with_c.value("beta")), 3 * with_c.error("beta"));
}

// D = A gdot dbar^2 (1 - beta c) with A = 0.042 and beta = 0.6: the composition law recovers both
// within 3 errors and is preferred by AIC; the plain law misses the fall with c.
TEST(Diffusion, FitsTheCompositionDependentLaw) {
  const auto frames = random_walk_frames(4000, 60, 0.02, 9);
  const DiffusionProfile profile = measure_diffusion(frames, settings());
  std::vector<double> gdot, T, dbar, c;
  for (double z : profile.z) {
    const double cz = 0.05 * z;  // 0.15-0.85 over the walkers' heights
    c.push_back(cz);
    dbar.push_back(1.0 + 0.5 * cz);
    gdot.push_back(known_D(z) / (0.042 * dbar.back() * dbar.back() * (1.0 - 0.6 * cz)));
    T.push_back(std::pow(0.3 + 0.01 * z, 2.0));
  }
  const DiffusionLawFits laws = fit_diffusion_laws(profile, gdot, T, dbar, c);
  const FitResult& fit = laws.shear_rate_composition;
  ASSERT_TRUE(fit.identifiable) << fit.reason;
  EXPECT_NEAR(fit.value("A"), 0.042, 3 * fit.error("A"));
  EXPECT_NEAR(fit.value("beta"), 0.6, 3 * fit.error("beta"));
  EXPECT_LT(fit.error("beta"), 0.05);  // a few per cent measured: the check above is tight
  EXPECT_EQ(laws.preferred, "shear_rate_composition");
  EXPECT_LT(fit.aic, laws.shear_rate.aic - 10.0);
  EXPECT_EQ(&laws.of("shear_rate_composition"), &fit);
  // Without the composition laws in the selection (report/diffusion_composition false) they are
  // still fitted, and a one-parameter law is preferred.
  const DiffusionLawFits plain = fit_diffusion_laws(profile, gdot, T, dbar, c, false);
  ASSERT_FALSE(plain.preferred.empty());
  EXPECT_EQ(plain.of(plain.preferred).size(), 1u) << plain.preferred;
  EXPECT_TRUE(plain.shear_rate_composition.identifiable);
  EXPECT_THROW(laws.of("nonsense"), RunError);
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
