#pragma once
// The parts of a steady prediction's uncertainty band that the closure's parameter covariance
// leaves out (docs/steady_state.md), and how they combine.
//
// - Law choice: the candidates fitted on one start disagree on the steady profile by far more
//   than each one's parameter error, and which of them the AIC on the start prefers depends on
//   the start (bench/steady/results/diagnosis.md). Their spread is part of the prediction's error:
//   the weighted mean and standard deviation of the candidates' steady profiles, cell by cell.
// - Kinematic drift: every closure runs on the fit window's kinematics, but the bed's shear rate,
//   temperature and packing change as it sorts. The steady profile of the same law on the DEM's
//   steady-window kinematics, minus the one on the fit window's, is that drift's effect on the
//   prediction (signed; the average of several laws shifts by their mean shift); its size is
//   taken as a 2-sigma half-width.
// All parts are taken as independent and added in quadrature:
//   band_i = sqrt(parameter_i^2 + (2 sd_law,i)^2 + drift_i^2).
#include "calibration/dem_steady_state.hpp"
#include "continuum/case.hpp"

#include <optional>
#include <vector>

namespace granseg::calibration {

struct WeightedSpread {
  std::vector<double> mean, sd;  // per cell
};
// The weighted mean and standard deviation over `profiles` (all of one length), weights >= 0
// and not all zero (std::invalid_argument otherwise).
WeightedSpread weighted_spread(const std::vector<std::vector<double>>& profiles, const std::vector<double>& weights);

// The band above, every part a per-cell vector of one length (an empty part counts as zero).
std::vector<double> combined_band(const std::vector<double>& parameter_band, const std::vector<double>& law_sd,
                                  const std::vector<double>& drift);

// The share of cells where |model - dem| <= band.
double band_coverage(const std::vector<double>& model, const std::vector<double>& dem, const std::vector<double>& band);

// `fit` (a candidate's kinematics) with its shear-rate, temperature, pressure and solid-fraction
// tables replaced by the same fits (kinematics_fit.hpp) on the DEM's steady-window profiles;
// nothing when the steady state lacks one of those fields.
std::optional<continuum::KinematicsSpec> steady_window_kinematics(const DemSteadyState& dem, double H,
                                                                  const continuum::KinematicsSpec& fit);

}  // namespace granseg::calibration
