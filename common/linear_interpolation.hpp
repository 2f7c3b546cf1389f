#pragma once
// Linear interpolation in a table, the one the DEM profiles are moved between grids with (bin
// centres to continuum cells, one realisation's bins to another's).
#include <vector>

namespace granseg {

// The piecewise-linear interpolant of (xs, ys) at x, for increasing xs; the end values beyond its
// ends. Between nodes a and b: ys[a] + (ys[b] - ys[a]) (x - xs[a]) / (xs[b] - xs[a]), in that order
// (callers' outputs depend on its bits).
double interpolate_clamped(const std::vector<double>& xs, const std::vector<double>& ys, double x);

// The same interpolant with the fraction taken first: ys[a] + s (ys[b] - ys[a]),
// s = (x - xs[a]) / (xs[b] - xs[a]). The continuum-to-bins moves of the inverse fit and the
// LAMMPS-frame calibration use this order; their outputs depend on its bits, so the two orders
// stay two functions here rather than one rounding for both. ys holds xs.size() values.
double interpolate_clamped_by_fraction(const std::vector<double>& xs, const double* ys, double x);

}  // namespace granseg
