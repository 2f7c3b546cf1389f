#pragma once
// How far an ensemble comparison's held-out scores can be trusted: their scatter over the DEM
// realisations behind the ensemble mean.
//
// In the confined cell one realisation's held-out change of SI scatters by about its own size
// from seed to seed (the default case's twelve seeds range from -0.004 to +0.009 around a mean of
// +0.0036), so a score such as "the predicted dSI is within 25 % of the DEM's" means little
// without the standard error of the DEM's dSI itself. The scores are not linear in the data (the
// skill is a ratio of RMS values, and every forecast starts from the ensemble's own profile at
// the end of the fit window), so the errors come from the delete-one jackknife over realisations:
// for every member j the whole held-out comparison is redone on the mean of the other N-1
// members (its start profile, its persistence and its dSI trend, with the law's closure
// unchanged), and each score takes the delete-one jackknife error of calibration/jackknife.hpp.
// The closure is held fixed: the errors describe the target's and the start's sampling noise,
// not the fitted parameters' (those are in the closure file's covariance).
#include "calibration/comparison.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/prediction.hpp"

#include <vector>

namespace granseg::calibration {

// Fills cmp.realisations and, with 3 or more members in bed.member_c, every law's skill_se,
// dSI_dem_se, dSI_model_se and dSI_error_se. `laws` are the laws of cmp.laws, in that order.
// Fewer members leave the errors NaN (unknown). RunError when a law's leave-one-out forecast
// stops before the last DEM time.
void add_realisation_spread(const BedData& bed, const std::vector<PredictionCandidate>& laws, Comparison& cmp);

}  // namespace granseg::calibration
