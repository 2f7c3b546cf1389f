#pragma once
// The shape test behind the comparison's "bottom peak" flag: the seed paper's pattern of large
// grains kept near the bottom below a small-rich layer, with large grains again above it.
#include <vector>

namespace granseg::calibration {

// Whether a profile c(z) has a large-particle peak near the bottom: a local maximum in the lowest
// quarter standing 0.05 above the minimum between it and mid-height, with c rising again by 0.05
// somewhere above that minimum (so a monotone, inversely segregated profile is not a peak).
bool has_bottom_peak(const std::vector<double>& z, const std::vector<double>& c, double H);

}  // namespace granseg::calibration
