#pragma once
// Calibration straight from particle frames (a LAMMPS dump or granseg snapshots): coarse-grain
// every frame with the DEM's own code (dem/coarse_grain.hpp), fit the kinematics on the time
// average, the diffusion laws on the MSD, and every candidate segregation law by local
// regression; the law with the smallest AIC goes into the closure. This is the library side of
// `granseg calibrate`. The global inverse fit needs a continuum base case and is run separately
// (inverse_fit.hpp).
#include "calibration/closure_file.hpp"
#include "calibration/diffusion_fit.hpp"
#include "calibration/segregation_laws.hpp"
#include "dem/frame.hpp"

#include <vector>

namespace granseg::calibration {

struct FrameCalibrationSettings {
  double R = 1.5;  // d_L / d_S
  double d_S = 1.0;
  double bin_width = 0.5;     // coarse-graining bins
  double kernel_width = 2.0;  // Lucy support radius (seed paper: 2 d)
  std::size_t diffusion_bins = 8;
  std::vector<std::size_t> lags{1, 2, 3, 4};
  double density = 6.0 / 3.141592653589793;  // material density (m(d=1) = 1)
  double gravity = 1.0;
  // Samples enter the local regression only where both species are present.
  double c_margin = 0.02;
};

struct FrameCalibration {
  ClosureContent closure;
  KinematicsFit kinematics;
  DiffusionProfile diffusion;
  DiffusionLawFits diffusion_laws;
  std::vector<LocalLawFit> local_laws;
  std::vector<double> z;       // bin centres, z = 0 at the bottom wall
  std::vector<double> c_mean;  // time-averaged C_L(z)
};

// InputError for fewer than 2 frames, frames without flowing particles, or a cell with no height.
FrameCalibration calibrate_frames(const std::vector<dem::Frame>& frames, const FrameCalibrationSettings& settings);

}  // namespace granseg::calibration
