#include "calibration/profile_peak.hpp"

#include <algorithm>
#include <cstddef>

namespace granseg::calibration {

bool has_bottom_peak(const std::vector<double>& z, const std::vector<double>& c, double H) {
  // The seed paper's pattern: large grains kept near the bottom below a small-rich layer, with
  // large again above it. A monotone profile (the inverse start itself) is not a peak.
  std::size_t mid = 0, low = 0;
  while (mid < z.size() && z[mid] <= 0.5 * H) ++mid;
  while (low < z.size() && z[low] <= 0.25 * H) ++low;
  if (low < 2 || mid <= low || mid >= z.size()) return false;
  const double rise = bottom_peak_rise;
  for (std::size_t k = 0; k < low; ++k) {
    if (!((k == 0 || c[k] >= c[k - 1]) && c[k] >= c[k + 1])) continue;
    const auto valley =
        std::min_element(c.begin() + static_cast<std::ptrdiff_t>(k), c.begin() + static_cast<std::ptrdiff_t>(mid));
    const double above = *std::max_element(valley, c.end());
    if (c[k] - *valley > rise && above - *valley > rise) return true;
  }
  return false;
}

}  // namespace granseg::calibration
