#include "common/errors.hpp"
#include "common/steady_state.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace granseg {
namespace {

// AR(1) noise e_k = phi e_{k-1} + sqrt(1 - phi^2) sigma w_k: stationary sd sigma, correlation
// time -1/ln(phi) samples (about 10 for phi = 0.9), like a DEM SI series sampled every record.
std::vector<double> ar1(std::size_t n, double phi, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> w(0.0, 1.0);
  std::vector<double> e(n);
  double v = sigma * w(rng);
  for (std::size_t k = 0; k < n; ++k) {
    v = phi * v + std::sqrt(1.0 - phi * phi) * sigma * w(rng);
    e[k] = v;
  }
  return e;
}

struct Series {
  std::vector<double> x, y, px, profiles;
  std::size_t bins = 0;
};

// SI relaxing as plateau (1 - exp(-x / tau)) plus AR(1) noise; profiles of `bins` bins relaxing
// the same way towards a linear profile, each bin with its own noise, one record per 4 samples.
Series relaxing(std::size_t n, double tau, double plateau, double sigma, std::uint64_t seed, double trend = 0.0) {
  std::mt19937_64 rng(seed);
  Series s;
  s.bins = 12;
  const std::vector<double> noise = ar1(n, 0.9, sigma, rng);
  for (std::size_t k = 0; k < n; ++k) {
    const double x = static_cast<double>(k);
    s.x.push_back(x);
    s.y.push_back(plateau * (1.0 - std::exp(-x / tau)) + trend * x + noise[k]);
  }
  std::vector<std::vector<double>> bin_noise;
  for (std::size_t j = 0; j < s.bins; ++j) bin_noise.push_back(ar1(n / 4, 0.7, 2.0 * sigma, rng));
  for (std::size_t r = 0; r < n / 4; ++r) {
    const double x = static_cast<double>(4 * r);
    s.px.push_back(x);
    for (std::size_t j = 0; j < s.bins; ++j) {
      const double target = (static_cast<double>(j) / static_cast<double>(s.bins - 1) - 0.5);
      s.profiles.push_back(0.5 + target * (1.0 - std::exp(-x / tau)) + trend * x * target + bin_noise[j][r]);
    }
  }
  return s;
}

// SI rising linearly from 0 to 0.3 over x = 0 .. 200, then flat with AR(1) noise up to x_end.
Series rise_then_plateau(double x_end, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Series s;
  const auto n = static_cast<std::size_t>(x_end) + 1;
  const std::vector<double> noise = ar1(n, 0.9, 0.01, rng);
  for (std::size_t k = 0; k < n; ++k) {
    const double x = static_cast<double>(k);
    s.x.push_back(x);
    s.y.push_back(0.3 * std::min(x / 200.0, 1.0) + noise[k]);
  }
  return s;
}

// The length test: a plateau sampled for less than the approach took is a pause, not yet a
// steady state, however flat it is (the trend test alone passed the 8 d R = 2 bed's pause at
// 300 d, bench/steady/results); the same plateau sampled for longer is steady.
TEST(SteadyState, APlateauShorterThanTheApproachIsNotYetSteady) {
  const Series pause = rise_then_plateau(320.0, 11);
  const SteadyAssessment a = assess_steady(pause.x, pause.y, {}, {}, 0);
  ASSERT_TRUE(a.judged);
  EXPECT_TRUE(a.trend_ok) << describe_steady(a);  // flat over its window
  ASSERT_TRUE(a.dx95_found);
  EXPECT_NEAR(a.dx95, 190.0, 15.0);  // 95 % of the rise at x = 190; a batch-fifth running mean
  EXPECT_FALSE(a.length_ok) << describe_steady(a);
  EXPECT_FALSE(a.steady);
  EXPECT_NE(describe_steady(a).find("shorter than the approach"), std::string::npos) << describe_steady(a);
  const Series longer = rise_then_plateau(700.0, 11);
  const SteadyAssessment b = assess_steady(longer.x, longer.y, {}, {}, 0);
  EXPECT_TRUE(b.length_ok) << describe_steady(b);
  EXPECT_TRUE(b.steady) << describe_steady(b);
}

// A series that starts on its plateau has no approach to wait for: its 95 % crossing is noise.
// This one (strongly correlated noise, seed 125, found by scanning seeds) first crosses the 95 %
// level at x = 219, after its window's start at 200, and is steady by the trend test; the
// length test must not hold it back.
TEST(SteadyState, NoiseOnAPlateauNeedsNoApproach) {
  std::mt19937_64 rng(125);
  const std::vector<double> y = ar1(400, 0.98, 0.01, rng);
  std::vector<double> x(y.size());
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = static_cast<double>(k);
  const SteadyAssessment a = assess_steady(x, y, {}, {}, 0);
  ASSERT_TRUE(a.dx95_found);
  EXPECT_GT(a.dx95 - x.front(), a.window_end - a.window_start);  // the crossing is late
  EXPECT_TRUE(a.length_ok) << describe_steady(a);
  EXPECT_TRUE(a.steady) << describe_steady(a);
}

TEST(BatchMean, IsTheClassicalErrorForIndependentBatches) {
  // Four batches of two with means 1, 2, 3, 4: mean 2.5, sd of the means sqrt(5/3), SE sd / 2.
  const std::vector<double> y{1, 1, 2, 2, 3, 3, 4, 4};
  const BatchMean bm = batch_mean(y.data(), y.size(), 4);
  EXPECT_DOUBLE_EQ(bm.mean, 2.5);
  EXPECT_NEAR(bm.standard_error, std::sqrt(5.0 / 3.0) / 2.0, 1e-15);
  EXPECT_EQ(bm.batch_length, 2u);
  EXPECT_THROW(batch_mean(y.data(), 7, 4), InputError);
}

TEST(BatchMean, CoversTheMeanOfCorrelatedNoise) {
  // The naive SE (sd / sqrt(n)) of AR(1) noise with phi = 0.9 is sqrt((1 - phi) / (1 + phi)) =
  // 0.23 of the true one; batch means of 100 samples (10 correlation times) recover it. Over 400
  // series the 2-SE interval must cover 0 in about 95 % (t with 9 dof: 92 %); the naive one
  // would cover only about 35 %.
  std::mt19937_64 rng(7);
  int covered = 0;
  constexpr int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const std::vector<double> e = ar1(1000, 0.9, 1.0, rng);
    const BatchMean bm = batch_mean(e.data(), e.size(), 10);
    if (std::fabs(bm.mean) <= 2.0 * bm.standard_error) ++covered;
  }
  EXPECT_GE(covered, 0.86 * trials);  // 92 % expected; 0.86 is 4 binomial sd below it
  EXPECT_LE(covered, 0.98 * trials);
}

TEST(Mser5, CutsTheRelaxationOfANoiseFreeSeries) {
  // Without noise the remaining variance keeps falling as the cut moves on, so MSER cuts as late
  // as it may: half of the series.
  std::vector<double> y;
  for (int k = 0; k < 1000; ++k) y.push_back(1.0 - std::exp(-k / 50.0));
  EXPECT_EQ(mser5_truncation(y), 500u);
}

TEST(SteadyState, ARelaxingSeriesIsSteadyAfterItsRelaxation) {
  // tau = 150 samples, plateau 0.6, noise sd 0.02 with correlation time 10 samples: the
  // relaxation's remaining amplitude falls below the noise after about 3.4 tau = 500 samples.
  int steady = 0, dx95_within = 0;
  constexpr int seeds = 20;
  for (int seed = 1; seed <= seeds; ++seed) {
    const Series s = relaxing(3000, 150.0, 0.6, 0.02, static_cast<std::uint64_t>(seed));
    const SteadyAssessment a = assess_steady(s.x, s.y, s.px, s.profiles, s.bins);
    if (!a.steady) continue;
    ++steady;
    // The window starts where the relaxation is under the noise, never inside it.
    EXPECT_GE(a.window_start, 2.0 * 150.0) << "seed " << seed;
    EXPECT_LE(a.window_start, 1500.0) << "seed " << seed;  // MSER's search limit
    EXPECT_NEAR(a.value, 0.6, 4.0 * a.value_error + 1e-3) << "seed " << seed;
    // dx_95 of the noise-free curve is tau ln 20 = 449 (the start is the running mean of the
    // first batch, a little above 0, which moves it by a few samples).
    ASSERT_TRUE(a.dx95_found);
    if (std::fabs(a.dx95 - 150.0 * std::log(20.0)) <= 3.0 * a.dx95_error) ++dx95_within;
  }
  // Both tests at 2 sigma with 8 and about 5 degrees of freedom reject a truly steady window
  // now and then; 20 seeds of which at least 15 pass leaves room for that and fails a detector
  // that misses the plateau.
  EXPECT_GE(steady, 15);
  EXPECT_GE(dx95_within, steady - 2);
}

TEST(SteadyState, ASlowLinearTrendIsNeverSteady) {
  // The same series with a drift of 0.1 over the run on top of the plateau: 5 noise sd, but only
  // 0.05 (2.5 sd) within the second half that MSER can keep.
  for (int seed = 1; seed <= 20; ++seed) {
    const Series s = relaxing(3000, 150.0, 0.6, 0.02, static_cast<std::uint64_t>(seed), 0.1 / 3000.0);
    const SteadyAssessment a = assess_steady(s.x, s.y, s.px, s.profiles, s.bins);
    EXPECT_FALSE(a.steady) << "seed " << seed << ": trend " << a.trend << " +- " << a.trend_error << ", chi2 "
                           << a.profile_chi2;
  }
}

TEST(SteadyState, ProfilesThatStillMoveAreNotSteady) {
  // A flat SI but profiles that keep changing (bins exchanging mass without changing SI): only
  // the profile test can see it.
  Series s = relaxing(3000, 150.0, 0.6, 0.02, 3);
  for (std::size_t r = 0; r < s.px.size(); ++r)
    for (std::size_t j = 0; j < s.bins; ++j)
      s.profiles[r * s.bins + j] += (j % 2 == 0 ? 1.0 : -1.0) * 0.2 * s.px[r] / 3000.0;
  const SteadyAssessment a = assess_steady(s.x, s.y, s.px, s.profiles, s.bins);
  EXPECT_TRUE(a.trend_ok);
  EXPECT_FALSE(a.profiles_ok) << a.profile_chi2;
  EXPECT_FALSE(a.steady);
}

TEST(SteadyState, TooShortASeriesIsNeverSteady) {
  const Series s = relaxing(30, 5.0, 0.6, 0.0, 1);
  EXPECT_FALSE(assess_steady(s.x, s.y, {}, {}, 0).steady);
}

TEST(SteadyState, MismatchedSizesAreRefused) {
  EXPECT_THROW(assess_steady({0, 1}, {0}, {}, {}, 0), InputError);
  EXPECT_THROW(assess_steady({0, 1}, {0, 1}, {0}, {1, 2, 3}, 2), InputError);
}

}  // namespace
}  // namespace granseg
