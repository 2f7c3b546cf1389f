#pragma once
// Linear interpolation in a table, the one the DEM profiles are moved between grids with (bin
// centres to continuum cells, one realisation's bins to another's).
#include <vector>

namespace granseg {

// The piecewise-linear interpolant of (xs, ys) at x, for increasing xs; the end values beyond its
// ends. Between nodes a and b: ys[a] + (ys[b] - ys[a]) (x - xs[a]) / (xs[b] - xs[a]), in that order
// (callers' outputs depend on its bits).
double interpolate_clamped(const std::vector<double>& xs, const std::vector<double>& ys, double x);

}  // namespace granseg
