// The one linear interpolation (common/linear_interpolation.hpp): exact at the nodes, on the chord
// between them, held at the end values beyond the table, and with its operation order fixed.
#include "common/linear_interpolation.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace granseg {
namespace {

TEST(LinearInterpolation, HitsTheNodesAndFollowsTheChords) {
  const std::vector<double> xs{0.0, 1.0, 3.0, 7.0}, ys{2.0, -1.0, 5.0, 5.5};
  for (std::size_t k = 0; k < xs.size(); ++k) EXPECT_EQ(interpolate_clamped(xs, ys, xs[k]), ys[k]) << k;
  EXPECT_DOUBLE_EQ(interpolate_clamped(xs, ys, 0.25), 2.0 - 0.75);
  EXPECT_DOUBLE_EQ(interpolate_clamped(xs, ys, 2.0), 2.0);  // halfway from -1 to 5
  EXPECT_DOUBLE_EQ(interpolate_clamped(xs, ys, 6.0), 5.0 + 0.5 * 0.75);
}

TEST(LinearInterpolation, HoldsTheEndValuesBeyondTheTable) {
  const std::vector<double> xs{1.0, 2.0}, ys{4.0, 6.0};
  EXPECT_EQ(interpolate_clamped(xs, ys, -10.0), 4.0);
  EXPECT_EQ(interpolate_clamped(xs, ys, 2.5), 6.0);
  EXPECT_EQ(interpolate_clamped({5.0}, {3.0}, 0.0), 3.0);  // a one-node table is a constant
  EXPECT_EQ(interpolate_clamped({5.0}, {3.0}, 9.0), 3.0);
}

// Its outputs are written to closure files and comparison.h5, so the order of the operations is
// part of the contract: (dy * dx_to_x) / dx, not dy * (dx_to_x / dx), which rounds differently here.
TEST(LinearInterpolation, KeepsItsOperationOrder) {
  const double x1 = 1.0 / 3.0 + 0.5, y1 = 0.1 + 12 * 0.1, x = 0.01;
  const double expected = 0.1 + (y1 - 0.1) * (x - 0.0) / (x1 - 0.0);
  const double other_order = 0.1 + (x - 0.0) / (x1 - 0.0) * (y1 - 0.1);
  ASSERT_NE(expected, other_order);  // these inputs tell the two orders apart
  EXPECT_EQ(interpolate_clamped({0.0, x1}, {0.1, y1}, x), expected);
}

// The fraction-first variant: the same interpolant (the end values beyond the table, the node
// values at the nodes), rounded as y0 + s (y1 - y0), which the same inputs tell apart.
TEST(LinearInterpolation, TheFractionFirstVariantKeepsItsOwnOrder) {
  const double x1 = 1.0 / 3.0 + 0.5, y1 = 0.1 + 12 * 0.1, x = 0.01;
  const std::vector<double> xs{0.0, x1}, ys{0.1, y1};
  const double fraction_first = 0.1 + (x - 0.0) / (x1 - 0.0) * (y1 - 0.1);
  EXPECT_EQ(interpolate_clamped_by_fraction(xs, ys.data(), x), fraction_first);
  EXPECT_NE(interpolate_clamped_by_fraction(xs, ys.data(), x), interpolate_clamped(xs, ys, x));
  EXPECT_EQ(interpolate_clamped_by_fraction(xs, ys.data(), -1.0), 0.1);
  EXPECT_EQ(interpolate_clamped_by_fraction(xs, ys.data(), 5.0), y1);
  EXPECT_EQ(interpolate_clamped_by_fraction(xs, ys.data(), x1), y1);
}

}  // namespace
}  // namespace granseg
