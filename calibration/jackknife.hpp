#pragma once
// The delete-one jackknife over the DEM realisations of an ensemble: every statistic is
// recomputed on the mean of all members but one, and
//   SE(theta) = sqrt((N - 1) / N * sum_j (theta_(j) - mean_j theta_(j))^2).
// For a statistic linear in the members (the DEM's dSI when every member holds the same mass of
// large grains) this is exactly the classical standard error of a mean, sd / sqrt(N).
#include "calibration/dem_profiles.hpp"

#include <cstddef>
#include <vector>

namespace granseg::calibration {

// The delete-one jackknife standard error of a statistic from its N leave-one-out values.
double jackknife_standard_error(const std::vector<double>& leave_one_out);

// The mean C_L [times][z] of all of bed.member_c but member j.
std::vector<double> leave_one_out_c(const BedData& bed, std::size_t j);

}  // namespace granseg::calibration
