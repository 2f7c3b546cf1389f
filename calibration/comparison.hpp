#pragma once
// Predictions held against the DEM on the continuum cells, law by law. Two forecasts per law:
// the free run from the DEM's first profile over the whole run, and the held-out forecast started
// from the DEM profile at the end of the fit window, which competes with persistence (the
// forecast that nothing changes after the fit window) on equal footing:
//   RMS(k)      = sqrt(mean over cells of (c_model - c_DEM)^2) at DEM record k (free run);
//   SI error    = RMS and max over all records of SI_model - SI_DEM (free run);
//   held-out    = the held-out RMS, skill, dSI and dSI error of calibration/held_out.hpp. dSI is
//                 read off the trend of SI(t): a DEM snapshot's SI scatters by 1e-3 to 2e-3 about
//                 its trend, as much as the whole change of a 50-100 time-unit window, so the
//                 difference of two snapshots measures noise (the default case's endpoint dSI is
//                 -0.0003 while its trend rises by +0.005); the endpoint differences are kept as
//                 dSI_*_endpoints.
// The noise floor says how good any forecast could be: the RMS left over the held-out records
// when every cell's DEM C_L gets its own straight line in time (a smooth forecast fitted to the
// held-out data itself, so it never enters a fit), and the skill that RMS would score. It is a
// diagnostic: a forecast cannot beat the snapshots' own scatter.
// The DEM's C_L is interpolated linearly from the bin centres to the cell centres (clamped at the
// ends), so both are compared on the same cells.
#include "calibration/dem_profiles.hpp"
#include "calibration/kinematic_drift.hpp"
#include "calibration/prediction.hpp"

#include <cstddef>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace granseg::calibration {

struct LawComparison {
  std::string name;
  std::vector<double> rms;  // C_L(z) RMS at every DEM record (free run from the start)
  std::vector<double> SI;   // predicted SI at every DEM record
  std::vector<double> c;    // predicted profiles [records][cells]
  double rms_last = 0.0;
  double si_rms = 0.0, si_max = 0.0;  // SI(t) error over all records
  double heldout_rms = 0.0;           // forecast from the DEM state at the end of the fit window
  double heldout_rms_free = 0.0;      // the free run over the same records
  double persistence_rms = 0.0;
  double skill = 0.0, skill_free = 0.0;
  double dSI_dem = 0.0, dSI_model = 0.0, dSI_error = 0.0;     // change over the held-out window (trends)
  double dSI_dem_endpoints = 0.0, dSI_model_endpoints = 0.0;  // last minus first record
  bool bottom_peak = false;  // the predicted final profile has a large peak near the bottom
  double aic = 0.0;
  // Jackknife standard errors over the realisations of an ensemble (add_realisation_spread in
  // calibration/realisation_spread.hpp); NaN, and so not written, for one DEM file or fewer than 3
  // realisations.
  double skill_se = std::numeric_limits<double>::quiet_NaN();
  double dSI_dem_se = std::numeric_limits<double>::quiet_NaN();
  double dSI_model_se = std::numeric_limits<double>::quiet_NaN();
  double dSI_error_se = std::numeric_limits<double>::quiet_NaN();
};

// The scalar scores of a law by the names they carry in comparison.h5 and summary.json: one list
// for both writers. A score may be non-finite (an unknown AIC); writers leave such a score out or
// write null.
std::vector<std::pair<const char*, double>> scalar_scores(const LawComparison& law);

struct Comparison {
  std::size_t fit_records = 0;  // DEM records [0, fit_records) form the fit window
  double fit_end_time = 0.0;
  std::vector<double> z;      // continuum cell centres
  std::vector<double> dem_c;  // [records][cells]
  std::vector<double> dem_SI;
  bool dem_bottom_peak = false;
  double noise_floor_rms = 0.0;  // held-out RMS of the per-cell straight lines (see above)
  double skill_ceiling = 0.0;    // 1 - noise_floor_rms / persistence RMS
  std::size_t realisations = 1;  // DEM realisations averaged (bed.member_c; 1 for one file)
  KinematicDrift drift;
  std::vector<LawComparison> laws;
};

// Every law on the cells of the first law's grid (all laws share one bed). RunError when a law's
// run stops before the last DEM time; InputError for fewer than 2 fit or 1 held-out record.
// An ensemble of 3 or more realisations also gets the jackknife standard errors of its held-out
// scores (add_realisation_spread).
Comparison compare_predictions(const BedData& bed, const std::vector<PredictionCandidate>& laws,
                               std::size_t fit_records);

}  // namespace granseg::calibration
