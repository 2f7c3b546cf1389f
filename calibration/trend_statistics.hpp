#pragma once
// Least-squares straight lines in time, the noise-robust statistics of the held-out scores. A DEM
// snapshot's SI scatters about its trend by as much as the whole change of a held-out window, so
// changes are read off the fitted line rather than the difference of two snapshots.
#include <cstddef>
#include <vector>

namespace granseg::calibration {

// The change of y over [t.front(), t.back()] by its least-squares straight line: slope times the
// span. InputError for fewer than 2 points, sizes that differ or equal times.
double trend_change(const std::vector<double>& t, const std::vector<double>& y);

// The RMS, over records [first, last] and all cells, of c minus its per-cell least-squares
// straight line in time over those records; c is [records][cells].
double straight_line_residual_rms(const std::vector<double>& times, const std::vector<double>& c, std::size_t cells,
                                  std::size_t first, std::size_t last);

}  // namespace granseg::calibration
