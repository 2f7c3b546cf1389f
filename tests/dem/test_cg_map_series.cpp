#include "dem/cg_map_series.hpp"

#include "common/errors.hpp"
#include "test_cg_frames.hpp"

#include <gtest/gtest.h>

namespace granseg::dem {
namespace {

// Two frames of one grain each at the centre of an 8 x 8 x 8 cell: a small grain of mass 1, then a large one of
// mass 3. The window's C_L is the large mass over the total (3/4), not the mean of 0 and 1.
TEST(CgMapSeries, TheWindowAverageIsMassWeighted) {
  std::vector<Frame> frames;
  for (int t = 0; t < 2; ++t) {
    Frame f;
    f.cell = CellGeometry{8.0, 8.0, 0.0, 8.0, 0.0};
    f.time = t;
    f.resize(1);
    f.id[0] = 1;
    f.species[0] = t == 0 ? Species::small : Species::large;
    f.radius[0] = 0.5;
    f.mass[0] = t == 0 ? 1.0 : 3.0;
    f.x[0] = 4.0;
    f.y[0] = 4.0;
    f.z[0] = 4.0;
    frames.push_back(f);
  }
  const auto [y, z] = map_grids(frames.front().cell, 0.5, 0.5);
  EXPECT_EQ(y.bins, 16u);
  const ConcentrationMapSeries s = concentration_map_series(frames, y, z, CgSettings{});
  ASSERT_EQ(s.records(), 2u);
  const std::size_t centre = 7 * z.bins + 7;  // the bin at (3.75, 3.75)
  EXPECT_DOUBLE_EQ(s.c[centre], 0.0);
  EXPECT_DOUBLE_EQ(s.c[s.cells() + centre], 1.0);
  const AveragedMap avg = average_maps(s, 0, 2);
  EXPECT_NEAR(avg.c[centre], 0.75, 1e-12);
  EXPECT_NEAR(avg.rho[centre], 0.5 * (s.rho[centre] + s.rho[s.cells() + centre]), 1e-12);
  EXPECT_EQ(avg.c[0], 0.0);  // far from the grain (3.75 > w = 2 away): no mass, 0, not NaN
  EXPECT_EQ(avg.rho[0], 0.0);
}

TEST(CgMapSeries, FramesOfDifferentCellsAndEmptyWindowsAreRefused) {
  std::vector<Frame> frames{test_frames::uniform_frame(50, 0.0, 5.0, 1), test_frames::uniform_frame(50, 0.0, 5.0, 2)};
  frames[1].cell.width = 12.0;
  const auto [y, z] = map_grids(frames.front().cell, 1.0, 1.0);
  EXPECT_THROW(concentration_map_series(frames, y, z, CgSettings{}), InputError);
  frames.pop_back();
  const ConcentrationMapSeries s = concentration_map_series(frames, y, z, CgSettings{});
  EXPECT_THROW(average_maps(s, 1, 1), InputError);
  EXPECT_THROW(average_maps(s, 0, 2), InputError);
  EXPECT_THROW(concentration_map_series({}, y, z, CgSettings{}), InputError);
  EXPECT_THROW(map_grids(frames.front().cell, 0.0, 1.0), InputError);
}

}  // namespace
}  // namespace granseg::dem
