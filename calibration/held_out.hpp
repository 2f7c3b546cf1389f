#pragma once
// The held-out scores of a forecast started from the DEM profile at the end of the fit window,
// against persistence (the forecast that nothing changes after the fit window) on equal footing:
//   held-out RMS = sqrt(mean over held-out records of RMS(k)^2), for the forecast and for
//                  persistence, RMS(k) over the cells at DEM record k;
//   skill        = 1 - RMS_forecast / RMS_persistence;
//   dSI          = the change of SI over the held-out window, read off the least-squares straight
//                  line through SI(t) at the fit-window end and every held-out record, for the DEM
//                  and for the forecast alike (trend_change, calibration/trend_statistics.hpp);
//   dSI error    = |dSI_model - dSI_DEM| / |dSI_DEM|.
#include "continuum/model.hpp"
#include "continuum/solver.hpp"

#include <cstddef>
#include <vector>

namespace granseg::calibration {

// The RMS over n cells of a - b.
double profile_rms_difference(const double* a, const double* b, std::size_t n);

// The DEM side of the held-out scores, the same for every candidate: the records from the
// fit-window end on (times, and C_L on the cells as [times][cells]), persistence's RMS over the
// held-out records and the DEM's dSI trend. dem_c holds every record; `from` is the fit-window end.
struct HeldOutTarget {
  std::vector<double> times, dem_c;
  std::size_t cells = 0;
  double persistence_rms = 0.0, dSI_dem = 0.0;
};
HeldOutTarget held_out_target(const continuum::Grid& grid, const std::vector<double>& times,
                              const std::vector<double>& dem_c, std::size_t from);

// The held-out scores of one forecast (its records: the target's times) against that target:
// the forecast's and persistence's RMS, the skill, both dSI trends and the dSI error, as defined
// above.
struct HeldOutScores {
  double forecast_rms = 0.0, persistence_rms = 0.0, skill = 0.0;
  double dSI_dem = 0.0, dSI_model = 0.0, dSI_error = 0.0;
};
HeldOutScores held_out_scores(const HeldOutTarget& target, const continuum::ContinuumResult& forecast);

}  // namespace granseg::calibration
