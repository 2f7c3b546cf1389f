#pragma once
// C_L y-z maps of a sequence of snapshots and their time average: the "coordinates" of
// coarse_grain_map (a (y, z) grid across the width, averaged over the periodic x) applied frame by
// frame, and the average over a window of frames taken MercuryCG's way: the additive fields are
// averaged first and the ratio formed last, c = sum_t rho_L,t / sum_t rho_t (a mass-weighted mean
// of the frames' C_L), so a cell that a frame leaves nearly empty does not count as much as a full
// one. What the maps mean (the t = 0 baseline, the wall enrichment) is calibration's
// (calibration/yz_baseline.hpp).
#include "dem/coarse_grain.hpp"
#include "dem/frame.hpp"

#include <vector>

namespace granseg::dem {

// Every frame's C_L and density on one (y, z) grid, [record][y][z] row-major.
struct ConcentrationMapSeries {
  CgGrid y, z;
  std::vector<double> times;
  std::vector<double> c, rho;
  std::size_t records() const { return times.size(); }
  std::size_t cells() const { return y.bins * z.bins; }
};

// The grid across the cell of `cell`: y over [0, width], z over [z_bottom, z_top], bins of about
// the given widths (CgGrid::with_spacing). InputError for a cell without width or height, or a
// bin width that is not positive.
std::pair<CgGrid, CgGrid> map_grids(const CellGeometry& cell, double y_bin_width, double z_bin_width);

// InputError for no frames, or frames whose cells differ in length or width (maps across the
// width of different cells cannot be compared cell by cell).
ConcentrationMapSeries concentration_map_series(const std::vector<Frame>& frames, const CgGrid& y, const CgGrid& z,
                                                const CgSettings& settings);

// The time average over records [first, last): C_L (0 where the window holds no mass) and the
// density, [y][z]. InputError for an empty or out-of-range window.
struct AveragedMap {
  std::vector<double> c, rho;
};
AveragedMap average_maps(const ConcentrationMapSeries& series, std::size_t first, std::size_t last);

}  // namespace granseg::dem
