#pragma once
// The synthetic bed of the calibration tests: a continuum case with every kinematic field a
// closure term reads. gdot = 0.5 exp(-z/3) + 1e-3 (the anchor's shear band), hydrostatic pressure
// under `load` (for the kinematic law's pressure head and the inertial number), the default solid
// fraction, T = 0.7 gdot^1.5, and D = 0.042 gdot dbar^2.
#include "continuum/case.hpp"

namespace granseg::testing {

inline continuum::ContinuumCase shear_band_bed(double H, int cells, double load) {
  continuum::ContinuumCase spec;
  spec.H = H;
  spec.R = 1.5;
  spec.grid.cells = cells;
  spec.kinematics.shear_rate = continuum::ShearRateSpec{};
  spec.kinematics.pressure = continuum::PressureSpec{};
  spec.kinematics.pressure->load = load;
  spec.kinematics.solid_fraction = continuum::SolidFractionSpec{};
  spec.kinematics.temperature =
      continuum::TemperatureSpec{continuum::TemperatureSpec::Kind::power_of_shear, 0.7, 1.5, {}};
  spec.diffusion = {"shear_rate", {0.042}};
  return spec;
}

}  // namespace granseg::testing
