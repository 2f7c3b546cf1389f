#pragma once
// Predictions held against the DEM on the continuum cells, law by law. Two forecasts per law:
// the free run from the DEM's first profile over the whole run, and the held-out forecast started
// from the DEM profile at the end of the fit window, which competes with persistence (the
// forecast that nothing changes after the fit window) on equal footing:
//   RMS(k)      = sqrt(mean over cells of (c_model - c_DEM)^2) at DEM record k (free run);
//   SI error    = RMS and max over all records of SI_model - SI_DEM (free run);
//   held-out    = sqrt(mean over held-out records of RMS(k)^2), for the forecast and for persistence;
//   skill       = 1 - RMS_forecast / RMS_persistence;
//   dSI         = the change of SI over the held-out window, read off the least-squares straight
//                 line through SI(t) at the fit-window end and every held-out record, for the DEM
//                 and for the forecast alike (trend_change). A DEM snapshot's SI scatters by
//                 1e-3 to 2e-3 about its trend, as much as the whole change of a 50-100 time-unit
//                 window, so the difference of two snapshots measures noise (the default case's
//                 endpoint dSI is -0.0003 while its trend rises by +0.005); the endpoint
//                 differences are kept as dSI_*_endpoints;
//   dSI error   = |dSI_model - dSI_DEM| / |dSI_DEM|.
// The noise floor says how good any forecast could be: the RMS left over the held-out records
// when every cell's DEM C_L gets its own straight line in time (a smooth forecast fitted to the
// held-out data itself, so it never enters a fit), and the skill that RMS would score. It is a
// diagnostic: a forecast cannot beat the snapshots' own scatter.
// The DEM's C_L is interpolated linearly from the bin centres to the cell centres (clamped at the
// ends), so both are compared on the same cells.
#include "calibration/dem_profiles.hpp"
#include "common/json_input.hpp"
#include "continuum/case.hpp"
#include "continuum/solver.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace granseg::calibration {

// A segregation law ready to predict: its runnable continuum case (kinematics, diffusion and the
// law's terms with their values; initial profile and time span are set by predict()).
struct PredictionLaw {
  std::string name;
  continuum::ContinuumCase spec;
  double aic = std::numeric_limits<double>::quiet_NaN();  // on the fit window (NaN: unknown)
};

// Runs `spec` from the DEM profile at record `from` and records the DEM's later output times up
// to record `to`.
continuum::ContinuumResult predict(const continuum::ContinuumCase& spec, const BedData& bed, std::size_t from,
                                   std::size_t to);

// The DEM side of the held-out scores, the same for every law: the records from the fit-window
// end on (times, and C_L on the cells as [times][cells]), persistence's RMS over the held-out
// records and the DEM's dSI trend. dem_c holds every record; `from` is the fit-window end.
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

struct LawComparison {
  std::string name;
  std::vector<double> rms;             // C_L(z) RMS at every DEM record (free run from the start)
  std::vector<double> SI;              // predicted SI at every DEM record
  std::vector<double> c;               // predicted profiles [records][cells]
  double rms_last = 0.0;
  double si_rms = 0.0, si_max = 0.0;   // SI(t) error over all records
  double heldout_rms = 0.0;            // forecast from the DEM state at the end of the fit window
  double heldout_rms_free = 0.0;       // the free run over the same records
  double persistence_rms = 0.0;
  double skill = 0.0, skill_free = 0.0;
  double dSI_dem = 0.0, dSI_model = 0.0, dSI_error = 0.0;  // change over the held-out window (trends)
  double dSI_dem_endpoints = 0.0, dSI_model_endpoints = 0.0;  // last minus first record
  bool bottom_peak = false;            // the predicted final profile has a large peak near the bottom
  double aic = 0.0;
  // Jackknife standard errors over the realisations of an ensemble (add_realisation_spread below); NaN,
  // and so not written, for one DEM file or fewer than 3 realisations.
  double skill_se = std::numeric_limits<double>::quiet_NaN();
  double dSI_dem_se = std::numeric_limits<double>::quiet_NaN();
  double dSI_model_se = std::numeric_limits<double>::quiet_NaN();
  double dSI_error_se = std::numeric_limits<double>::quiet_NaN();
};

// The scalar scores of a law by the names they carry in comparison.h5 and summary.json: one list
// for both writers. A score may be non-finite (an unknown AIC); writers leave such a score out or
// write null.
std::vector<std::pair<const char*, double>> scalar_scores(const LawComparison& law);

// How far the DEM's kinematics move between the fit window and the held-out records: per field,
// the RMS over the bed bins of (held-out mean - fit-window mean), over the RMS of the fit-window
// mean (records 1 .. fit_records - 1 against fit_records .. end; record 0 is the start of
// shearing). The closures' kinematic inputs are fit-window means, so no forecast follows such a
// drift: in the confined cell the bed compacts and its creep slows while it is sheared. NaN for a
// field the data do not hold.
struct KinematicDrift {
  double shear_rate = std::numeric_limits<double>::quiet_NaN();
  double velocity = std::numeric_limits<double>::quiet_NaN();
  double temperature = std::numeric_limits<double>::quiet_NaN();
  double solid_fraction = std::numeric_limits<double>::quiet_NaN();
};
KinematicDrift kinematic_drift(const BedData& bed, std::size_t fit_records);
// The drifts by the names they carry in comparison.h5 and summary.json.
std::vector<std::pair<const char*, double>> drift_entries(const KinematicDrift& drift);
// The known drifts as one line for people, "shear_rate 0.122, velocity 0.0628, ..." (3 digits);
// empty when none is known.
std::string describe_drift(const KinematicDrift& drift);

struct Comparison {
  std::size_t fit_records = 0;         // DEM records [0, fit_records) form the fit window
  double fit_end_time = 0.0;
  std::vector<double> z;               // continuum cell centres
  std::vector<double> dem_c;           // [records][cells]
  std::vector<double> dem_SI;
  bool dem_bottom_peak = false;
  double noise_floor_rms = 0.0;        // held-out RMS of the per-cell straight lines (see above)
  double skill_ceiling = 0.0;          // 1 - noise_floor_rms / persistence RMS
  std::size_t realisations = 1;        // DEM realisations averaged (bed.member_c; 1 for one file)
  KinematicDrift drift;
  std::vector<LawComparison> laws;
};

// Every law on the cells of the first law's grid (all laws share one bed). RunError when a law's
// run stops before the last DEM time; InputError for fewer than 2 fit or 1 held-out record.
// An ensemble of 3 or more realisations also gets the jackknife standard errors of its held-out
// scores (add_realisation_spread).
Comparison compare_predictions(const BedData& bed, const std::vector<PredictionLaw>& laws, std::size_t fit_records);

// The change of y over [t.front(), t.back()] by its least-squares straight line: slope times the
// span. InputError for fewer than 2 points, sizes that differ or equal times.
double trend_change(const std::vector<double>& t, const std::vector<double>& y);

// The RMS, over records [first, last] and all cells, of c minus its per-cell least-squares
// straight line in time over those records; c is [records][cells].
double straight_line_residual_rms(const std::vector<double>& times, const std::vector<double>& c, std::size_t cells,
                                  std::size_t first, std::size_t last);

// Whether a profile c(z) has a large-particle peak near the bottom: a local maximum in the lowest
// quarter standing 0.05 above the minimum between it and mid-height, with c rising again by 0.05
// somewhere above that minimum (so a monotone, inversely segregated profile is not a peak).
bool has_bottom_peak(const std::vector<double>& z, const std::vector<double>& c, double H);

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
// unchanged), and
//   SE(theta) = sqrt((N - 1) / N * sum_j (theta_(j) - mean_j theta_(j))^2).
// For a statistic linear in the members (the DEM's dSI when every member holds the same mass of
// large grains) this is exactly the classical standard error of a mean, sd / sqrt(N).
// The closure is held fixed: the errors describe the target's and the start's sampling noise,
// not the fitted parameters' (those are in the closure file's covariance).
//
// Fills cmp.realisations and, with 3 or more members in bed.member_c, every law's skill_se,
// dSI_dem_se, dSI_model_se and dSI_error_se. `laws` are the laws of cmp.laws, in that order.
// Fewer members leave the errors NaN (unknown). RunError when a law's leave-one-out forecast
// stops before the last DEM time.
void add_realisation_spread(const BedData& bed, const std::vector<PredictionLaw>& laws, Comparison& cmp);

// The delete-one jackknife standard error of a statistic from its N leave-one-out values.
double jackknife_standard_error(const std::vector<double>& leave_one_out);

// The mean C_L [times][z] of all of bed.member_c but member j.
std::vector<double> leave_one_out_c(const BedData& bed, std::size_t j);

// comparison.h5: /comparison/{z,time,dx,fit_end_time,dem/{c,SI}} and, per law,
// /comparison/candidates/<law>/{c,SI,rms} and its scores (rms_last, si_rms, si_max, heldout_rms,
// heldout_rms_free_run, persistence_rms, skill, skill_free_run, dSI_dem, dSI_model,
// dSI_relative_error, dSI_dem_endpoints, dSI_model_endpoints, bottom_peak, aic when known, and
// for an ensemble skill_standard_error, dSI_dem_standard_error, dSI_model_standard_error,
// dSI_relative_error_standard_error), /comparison/dem/realisations,
// /comparison/dem/kinematic_drift/{shear_rate,velocity,temperature,solid_fraction} (those known), and
// /comparison/dem/{heldout_noise_floor_rms,skill_ceiling}. Stamped with the resolved case, seed and
// provenance; `sources` (when not empty) goes to /comparison/sources as JSON text. The caller
// makes it atomic (a temporary path).
void write_comparison_h5(const std::string& path, const BedData& bed, const Comparison& cmp,
                         const std::string& preferred, const Json& resolved_case, std::uint64_t seed,
                         const Json& sources = Json::object());

}  // namespace granseg::calibration
