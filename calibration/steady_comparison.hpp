#pragma once
// The steady profile a closure predicts, with its uncertainty band, held against the DEM's
// steady profile with its error bars.
//
// The prediction: the continuum's steady mode (no time stepping) with the law's case and the
// DEM's own mass of large grains (the mean of its steady C_L over the bed). Its band: the
// closure parameters' covariance pushed through the steady profile's derivatives by those
// parameters (continuum::solve_steady with perturbations, forward mode through the solve):
//   var c_i = sum_ab (dc_i/dx_a) Sigma_ab (dc_i/dx_b),  band_i = 2 sqrt(var c_i),
// and likewise for SI. Sigma is the fit's covariance with each standard deviation raised to the
// parameter's realisation standard error where the closure holds one (3 or more realisations:
// the residual-based errors are lower bounds, docs/steady_state.md), plus the diffusion
// coefficient's own variance (independent of the segregation fit). Kinematic tables carry no
// error in the closure file, so the band leaves their uncertainty out.
//
// The transient from the DEM's first profile gives SI(dx) over the run and the predicted dx_95,
// by the same definition as the DEM's (common/steady_state.hpp, on the DEM's record spacing).
//
// Scores, each against the DEM's steady profile interpolated to the continuum cells:
//   rms           sqrt(mean over cells (c_model - c_DEM)^2);
//   SI error      (SI_model - SI_DEM) / SI_DEM, both of the profile on the cells;
//   bottom min    the smallest C_L in the lowest quarter of the bed, model and DEM;
//   peak          the largest C_L in the lower half above that minimum, its height and z;
//   coverage      the share of cells where the DEM's steady C_L lies inside the model's band;
//   band width    the mean half-width of the band over the cells;
//   dx_95         model and DEM, with the DEM's error.
//
// That band holds the fit's parameter errors only. The whole band (steady_band.hpp) adds the
// law-choice spread over the identifiable candidates and the kinematic drift (the same law on the
// DEM's steady-window kinematics); its coverage and mean half-width are scored beside it.
//
// The law average: the closures fitted on a start disagree, and the AIC on the start picks
// another law from another start (bench/steady/results/diagnosis.md). The equal-weight mean of
// the identifiable candidates' steady profiles is a prediction that needs no choice; its band is
// its members' mean parameter band and drift with the law spread, as above. Equal weights, not
// Akaike weights: the inverse fits' AIC treats thousands of correlated residuals as independent,
// so its differences (1e3 and more) would put all weight on one law, the one that changes with
// the start.
#include "calibration/closure_predictions.hpp"
#include "calibration/dem_steady_state.hpp"
#include "common/h5file.hpp"
#include "common/json_input.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace granseg::calibration {

struct ProfileFeatures {
  double bottom_min = 0.0, bottom_min_z = 0.0;
  double peak = 0.0, peak_z = 0.0;
};
// Features of c on heights z over a bed of height H, as defined above.
ProfileFeatures profile_features(const std::vector<double>& z, const std::vector<double>& c, double H);

struct SteadyLawComparison {
  std::string name;
  std::vector<double> c, band;  // predicted steady C_L and 2-sigma half-width per cell
  double SI = 0.0, SI_band = 0.0;
  std::vector<double> dx, SI_series;  // the transient from the DEM's first profile, on the DEM's records
  // The same transient on to 20 times the run's length, where dx_95 is read (empty: dx, SI_series).
  std::vector<double> dx_long, SI_long;
  double dx95 = std::numeric_limits<double>::quiet_NaN();
  double rms = 0.0, SI_error = 0.0, coverage = 0.0, band_mean_half_width = 0.0;
  ProfileFeatures features;
  std::vector<std::string> band_parameters;  // what the band includes
  // The whole band (steady_band.hpp): law-choice standard deviation, drift (the steady profile on
  // the steady-window kinematics minus this one: signed) and their sum.
  std::vector<double> law_sd, drift, total_band;
  double total_coverage = 0.0, total_band_mean_half_width = 0.0;
  bool identifiable = true;  // the closure's inverse fit of this law is identifiable
};

struct SteadyComparison {
  DemSteadyState dem;
  std::vector<double> z;                    // continuum cells
  std::vector<double> dem_c, dem_c_error;   // DEM steady C_L and its standard error on the cells
  double dem_SI = 0.0, dem_SI_error = 0.0;  // of dem_c on the cells, error from the SI series
  ProfileFeatures dem_features;
  std::vector<SteadyLawComparison> laws;
  // The equal-weight mean over the identifiable laws (name "law_average"; band = total_band);
  // absent when no law is identifiable.
  std::optional<SteadyLawComparison> average;
  std::vector<std::string> average_members;
  std::string drift_source;  // "steady-window kinematics" or why the drift is left out
};

// The parameter covariance the band uses for `law` (a candidate of the closure), and the
// perturbations of the law's case that go with it, in the same order. Parameters without a
// finite standard error are left out (named in `skipped`).
struct BandParameters {
  std::vector<std::string> names;
  std::vector<double> covariance;  // [k][k]
  std::vector<continuum::ClosurePerturbation> perturbations;
  std::vector<std::string> skipped;
};
BandParameters band_parameters(const Json& closure, const PredictionCandidate& law);

// The steady profile of one law at mean concentration `c_mean` on `grid`, with its parameter band
// (the covariance pushed through the steady solve's derivatives) and, given the DEM's
// steady-window kinematics `late`, the drift. No scores: those need a DEM profile.
SteadyLawComparison steady_law(const PredictionCandidate& law, const Json& closure, double c_mean,
                               const continuum::Grid& grid, const std::optional<continuum::KinematicsSpec>& late);

// The equal-weight average of the identifiable laws among `laws` (their names into `members`),
// with the law-choice spread set as law_sd on every law and on the average, and the average's
// whole band; nothing when no law is identifiable. No scores.
std::optional<SteadyLawComparison> law_average(const continuum::Grid& grid, std::vector<SteadyLawComparison>& laws,
                                               std::vector<std::string>& members);

// Every law of `predictions` in steady mode against `dem` (InputError when the DEM is not
// steady: the message says so, with the trend and profile tests' values).
SteadyComparison compare_steady(const DemSteadyState& dem, const BedData& bed, const Json& closure,
                                const ClosurePredictions& predictions);

// /comparison/steady/{z, dem/{c, c_error, SI, SI_error, dx95, dx95_error, window_start, window_end,
// bottom_min, peak, peak_z, realisations}, laws/<law>/{c, band, SI, SI_band, dx, SI_series, dx95,
// rms, SI_error, coverage, band_mean_half_width, bottom_min, peak, peak_z, law_sd, drift, total_band,
// total_coverage, total_band_mean_half_width}, average/{the same, members}} into an open file.
void write_steady_comparison(H5File& file, const SteadyComparison& cmp);
// The same scores as JSON for summary.json.
Json steady_comparison_json(const SteadyComparison& cmp);

}  // namespace granseg::calibration
