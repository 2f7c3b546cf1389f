#include "common/linear_interpolation.hpp"

#include <algorithm>
#include <cstddef>

namespace granseg {

double interpolate_clamped(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const auto it = std::upper_bound(xs.begin(), xs.end(), x);
  const std::size_t b = static_cast<std::size_t>(it - xs.begin()), a = b - 1;
  return ys[a] + (ys[b] - ys[a]) * (x - xs[a]) / (xs[b] - xs[a]);
}

double interpolate_clamped_by_fraction(const std::vector<double>& xs, const double* ys, double x) {
  if (x <= xs.front()) return ys[0];
  if (x >= xs.back()) return ys[xs.size() - 1];
  const auto it = std::upper_bound(xs.begin(), xs.end(), x);
  const std::size_t b = static_cast<std::size_t>(it - xs.begin()), a = b - 1;
  const double s = (x - xs[a]) / (xs[b] - xs[a]);
  return ys[a] + s * (ys[b] - ys[a]);
}

}  // namespace granseg
