#include "calibration/yz_baseline.hpp"

#include "common/errors.hpp"
#include "tests/common/input_error_of.hpp"
#include "tests/dem/test_cg_frames.hpp"

#include <gtest/gtest.h>

#include <random>

namespace granseg::calibration {
namespace {

constexpr double band = 2.0;  // the wall band of the measure and of the synthetic wall layer

// A random packing of 2000 equal grains (radius 0.5, so C_S is a number fraction) in the seed
// paper's 20 x 11.25 cell over z in [0, 10], half of them large; with `wall_small` > 0.5, a grain
// whose centre lies within `band` of a side wall is small with that probability instead.
dem::Frame packing(std::uint64_t seed, double wall_small, double time) {
  dem::Frame f = dem::test_frames::uniform_frame(2000, 0.0, 10.0, seed, 0.5, 0.5);
  f.time = time;
  std::mt19937_64 rng(seed + 1000);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    const bool at_wall = f.y[i] < band || f.y[i] > f.cell.width - band;
    if (at_wall && wall_small > 0.5) f.species[i] = u01(rng) < wall_small ? dem::Species::small : dem::Species::large;
  }
  return f;
}

// 21 independent packings (frame 0 the baseline, 1..20 the window): the wall layer in frame 0
// when `layered_start`, in frames 1.. when `layered_later`.
dem::ConcentrationMapSeries series(bool layered_start, bool layered_later, double wall_small = 0.9) {
  std::vector<dem::Frame> frames;
  for (std::size_t t = 0; t <= 20; ++t)
    frames.push_back(packing(100 + t, (t == 0 ? layered_start : layered_later) ? wall_small : 0.5, double(t)));
  const auto [y, z] = dem::map_grids(frames.front().cell, 0.5, 0.5);
  dem::CgSettings cg;
  cg.width = 1.0;  // Lucy support 1 d: the smearing across the band's inner edge stays small
  return dem::concentration_map_series(frames, y, z, cg);
}

TEST(YzBaseline, HomogeneousPackingGivesZeroWithinItsError) {
  const auto s = series(false, false);
  const YzBaselineSettings settings;
  const WallEnrichment e = wall_enrichment(s, settings);
  EXPECT_LT(std::abs(e.enrichment), 3.0 * e.error) << e.enrichment << " +- " << e.error;
  EXPECT_GT(e.error, 0.0);
  EXPECT_LT(e.error, 0.03);  // 2000 grains a frame: the measure resolves a few-% enrichment
  const YzMapDifference d = subtract_baseline(s, settings);
  std::size_t filled = 0, outside = 0;
  for (std::size_t b = 0; b < d.difference.size(); ++b) {
    if (!(d.difference_error[b] > 0.0)) continue;
    ++filled;
    if (std::abs(d.difference[b]) > 3.0 * d.difference_error[b]) ++outside;
  }
  EXPECT_GT(filled, d.difference.size() / 2);
  // Gaussian cells leave 3 errors 0.3 % of the time; the block errors of 5 blocks are themselves
  // uncertain (a t-distribution with 4 degrees of freedom leaves 3 errors 4 % of the time).
  EXPECT_LT(static_cast<double>(outside), 0.06 * static_cast<double>(filled)) << outside << " of " << filled;
  std::cout << "homogeneous: enrichment " << e.enrichment << " +- " << e.error << ", cells outside 3 errors " << outside
            << " of " << filled << "\n";
}

TEST(YzBaseline, WallLayerOfSmallGrainsGivesItsSignAndSize) {
  const auto s = series(false, true);
  const WallEnrichment e = wall_enrichment(s, {});
  std::cout << "wall layer: enrichment " << e.enrichment << " +- " << e.error << " (window " << e.window << " +- "
            << e.window_error << ", baseline " << e.baseline << " +- " << e.baseline_error << ")\n";
  // Planted: C_S 0.9 in the bands against 0.5 inside, 0.4. The kernel spreads each grain over
  // +-1 d, which mixes the two sides of the band's inner edge and lowers the measure by up to 10 %
  // (the window's map: 0.367 +- 0.003 against the planted 0.4).
  EXPECT_GT(e.enrichment, 10.0 * e.error);
  EXPECT_NEAR(e.enrichment, 0.4, 0.04 + 3.0 * e.error);
  // The map, averaged over z: C_L down at both walls by about the planted 0.4, unchanged in the
  // middle (one frame's noise: about 0.02 a column).
  const YzMapDifference d = subtract_baseline(s, {});
  const auto column = [&](std::size_t j) {
    double sum = 0.0;
    for (std::size_t k = 0; k < d.z.bins; ++k) sum += d.difference[j * d.z.bins + k];
    return sum / static_cast<double>(d.z.bins);
  };
  EXPECT_LT(column(0), -0.25);
  EXPECT_LT(column(d.y.bins - 1), -0.25);
  EXPECT_LT(std::abs(column(d.y.bins / 2)), 0.08);
}

// Layering present from the start is the baseline, not segregation.
TEST(YzBaseline, LayeringAlreadyAtTheStartIsSubtracted) {
  const WallEnrichment e = wall_enrichment(series(true, true), {});
  EXPECT_GT(e.window, 0.3);
  EXPECT_GT(e.baseline, 0.3);
  EXPECT_LT(std::abs(e.enrichment), 3.0 * e.error) << e.enrichment << " +- " << e.error;
  const Json j = e.to_json();
  EXPECT_DOUBLE_EQ(j["enrichment"].get<double>(), e.enrichment);
  EXPECT_EQ(j["blocks"], 5);
}

TEST(YzBaseline, BadWindowsAndBandsAreInputErrors) {
  const auto s = series(false, false);
  const auto message = [&](const YzBaselineSettings& settings) {
    return granseg::testing::input_error_of([&] { wall_enrichment(s, settings); });
  };
  YzBaselineSettings b;
  b.baseline_records = 0;
  EXPECT_NE(message(b).find("baseline_records 0"), std::string::npos);
  b = {};
  b.window_last = 30;
  EXPECT_NE(message(b).find("window [1, 30)"), std::string::npos);
  b = {};
  b.blocks = 1;
  EXPECT_NE(message(b).find("1 blocks"), std::string::npos);
  b = {};
  b.wall_band = 6.0;
  EXPECT_NE(message(b).find("wall_band 6"), std::string::npos);
  b = {};
  b.z_range = std::make_pair(50.0, 60.0);
  EXPECT_NE(message(b).find("no grains"), std::string::npos);
}

}  // namespace
}  // namespace granseg::calibration
