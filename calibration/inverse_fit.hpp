#pragma once
// The global inverse fit: the closure parameters for which the continuum c(z,t), run with the
// fitted kinematics from the DEM's own initial profile, best matches the DEM's C_L(z,t) in least
// squares (GSL Levenberg-Marquardt; the Jacobian from CVODES forward sensitivities, or central
// differences of whole runs on request; standard errors from (J^T J)^-1 s^2). Parameters with a domain are fitted in a
// transformed variable (ln for positive ones, logit for those in (0,1)) so that no trial step leaves the continuum's
// valid range; values and errors are reported in the natural variable (delta method).
//
// The fits are compared on a held-out window by calibration/held_out.hpp.
#include "calibration/least_squares.hpp"
#include "calibration/segregation_laws.hpp"
#include "continuum/case.hpp"

#include <optional>
#include <string>
#include <vector>

namespace granseg::calibration {

// Observed C_L(z, t) on the bed in continuum coordinates (z = 0 at the bottom, z <= H).
// times[0] is the start; c is [times][z] row-major.
struct ObservedProfiles {
  std::vector<double> times;
  std::vector<double> z;
  std::vector<double> c;
  std::size_t records() const { return times.size(); }
  std::size_t bins() const { return z.size(); }
  const double* row(std::size_t k) const { return c.data() + k * z.size(); }
};

// InputError for mismatched sizes, non-increasing times or z, values outside [0, 1].
void check_observed(const ObservedProfiles& data, double H);

// The continuum run from the observed profile at record 0, interpolated to the observed z at
// the observed times of records [0, last]; [last+1][bins] row-major (row 0 is the start).
std::vector<double> predict_observed(const continuum::ContinuumCase& spec, const ObservedProfiles& data,
                                     std::size_t last);

struct InverseFitSettings {
  // Where Levenberg-Marquardt's Jacobian comes from: the continuum's forward sensitivities
  // (integrated with the run, to its tolerances) or central differences of whole runs.
  enum class Gradients { sensitivities, finite_differences };
  Gradients gradients = Gradients::sensitivities;
  std::size_t fit_records = 0;               // records [0, fit_records) form the fit window (0 = all)
  NonlinearOptions solver;                   // LM settings
  std::optional<std::vector<double>> start;  // natural variables; default: law_start
};

struct InverseFit {
  std::string law;
  FitResult fit;               // natural variables
  std::vector<double> values;  // fitted values (== fit parameter values)
  double rms = 0.0;            // C_L RMS over the fit window (records 1..fit_records-1)
};

InverseFit fit_inverse(const continuum::ContinuumCase& base, const ObservedProfiles& data, const SegregationLaw& law,
                       const InverseFitSettings& settings = {});

}  // namespace granseg::calibration
