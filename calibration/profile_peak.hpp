#pragma once
// The shape test behind the comparison's "bottom peak" flag: the seed paper's pattern of large
// grains kept near the bottom below a small-rich layer, with large grains again above it.
#include <vector>

namespace granseg::calibration {

// The rise a bottom peak needs: the peak and the profile above it both stand this far above the
// minimum between them (a few times the DEM profiles' bin noise). The report states it.
inline constexpr double bottom_peak_rise = 0.05;

// Whether a profile c(z) has a large-particle peak near the bottom: a local maximum in the lowest
// quarter standing bottom_peak_rise above the minimum between it and mid-height, with c rising
// again by bottom_peak_rise somewhere above that minimum (so a monotone, inversely segregated
// profile is not a peak).
bool has_bottom_peak(const std::vector<double>& z, const std::vector<double>& c, double H);

}  // namespace granseg::calibration
