#pragma once
// The shear band the continuum-driven calibration tests share (test_joint_fit.cpp,
// test_start_pooling.cpp): gdot = 0.5 exp(-z/3) + 1e-3 over a 25 d bed on 20 cells, D = 0.042
// gdot dbar^2, hydrostatic pressure (load 10) and solid fraction for the laws that need them,
// tolerances well below the 0.005 noise the tests add.
#include "continuum/case.hpp"

namespace granseg::calibration::testing {

inline continuum::ContinuumCase shear_band_case(double R) {
  continuum::ContinuumCase spec;
  spec.H = 25.0;
  spec.R = R;
  spec.c_mean = 0.5;
  spec.grid.cells = 20;
  continuum::ShearRateSpec shear;
  shear.gamma0 = 0.5;
  shear.length = 3.0;
  shear.floor = 1e-3;
  spec.kinematics.shear_rate = shear;
  continuum::PressureSpec pressure;
  pressure.load = 10.0;
  spec.kinematics.pressure = pressure;
  spec.kinematics.solid_fraction = continuum::SolidFractionSpec{};
  spec.diffusion = {"shear_rate", {0.042}};
  spec.solver.rtol = 1e-7;
  spec.solver.atol = 1e-10;
  return spec;
}

}  // namespace granseg::calibration::testing
