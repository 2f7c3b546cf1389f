#pragma once
// Kinematic fits from coarse-grained DEM profiles (time-averaged over the calibration window):
// the exponential velocity profile v_x = v_slip exp(-z/lambda) (+ a constant creep floor when
// the data ask for it), a smoothed shear-rate table, T(z) as a table and as T = a gdot^n, and
// p(z), phi(z) as tables. These become the continuum's kinematic input tables.
#include "calibration/least_squares.hpp"

#include <vector>

namespace granseg::calibration {

// Depth profiles on common bin centres z (measured from the bottom wall). Optional fields may
// be empty; a non-empty field has z.size() entries.
struct KinematicProfiles {
  std::vector<double> z;
  std::vector<double> vx;
  std::vector<double> T;
  std::vector<double> p;
  std::vector<double> phi;
  std::vector<double> shear_rate;  // measured dv_x/dz (sign as in the DEM); optional
};

struct KinematicsFitSettings {
  // Bins with v_x below this fraction of the largest |v_x| are left out of the exponential fit
  // (creep noise dominates there and would decide lambda).
  double velocity_cutoff = 0.01;
  // Half-width (in d_S, converted to bins of the profile) of the local linear regression that
  // smooths dv_x/dz. The kinematic segregation term reads the table's gradient, the second
  // derivative of v_x: at the old +-0.5 d_S its noise in the creep zone had either sign and the
  // inverse fit settled on a tiny kappa. In a scan from 0.5 to 3 d_S on the paper mixture and the
  // default case (bench/pipeline/results/accuracy.md), 1.5 d_S cut the held-out SI-change error
  // of the best law on both files (1.57 -> 0.53, 0.78 -> 0.25) and raised the default case's
  // skill (-0.15 -> 0.13), at a small loss on the paper's (0.45 -> 0.42); wider widths cost more
  // skill. The curvature bias of a linear fit to exp(-z/lambda) over +-L is about
  // +(L/lambda)^2/10, 1.6 % at the paper's lambda = 3.8 d_S.
  double smoothing_half_length = 1.5;
  // The shear rate the table never goes below, as a fraction of its largest value: the creep
  // zone's rate is not zero, and a zero would switch diffusion off there.
  double shear_rate_floor_fraction = 1e-4;
  // T = a gdot^n is fitted only where the measured rate exceeds this fraction of its maximum:
  // deeper in the creep zone the measured rate is noise.
  double power_law_cutoff = 0.01;
};

struct Table1D {
  std::vector<double> z;
  std::vector<double> value;
};

struct KinematicsFit {
  FitResult velocity;            // v_slip, lambda (exponential)
  FitResult velocity_floor;      // v_slip, lambda, v_floor (exponential + constant)
  bool floor_preferred = false;  // by AIC
  Table1D shear_rate;            // smoothed |dv_x/dz|, floored (see settings)
  Table1D shear_rate_measured;   // the local-regression slope before flooring
  FitResult temperature_law;     // a, n in T = a gdot^n
  Table1D temperature;
  Table1D pressure;
  Table1D solid_fraction;
};

// InputError when z does not increase, a field has the wrong length or holds non-finite values.
KinematicsFit fit_kinematics(const KinematicProfiles& profiles, const KinematicsFitSettings& settings = {});

// Pieces, for tests and reuse.
FitResult fit_exponential_velocity(const std::vector<double>& z, const std::vector<double>& vx, bool with_floor,
                                   double velocity_cutoff);
// Slope of a local linear regression over 2*half_width+1 bins (shorter at the ends).
std::vector<double> smoothed_derivative(const std::vector<double>& z, const std::vector<double>& f,
                                        std::size_t half_width);
// ln T = ln a + n ln gdot over the bins where T > 0 and gdot > cutoff * max(gdot).
FitResult fit_temperature_power_law(const std::vector<double>& gdot, const std::vector<double>& T, double cutoff = 0.0);

}  // namespace granseg::calibration
