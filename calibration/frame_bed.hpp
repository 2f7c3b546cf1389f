#pragma once
// Particle frames (LAMMPS dumps, or any dem::Frame series) seen as a bed, the same BedData a
// granseg DEM file gives (dem_profiles.hpp), so that frames are calibrated by the same inverse
// fits, fit window and law selection as a granseg run (bed_calibration.hpp). What a frame cannot
// give is said where it is made:
// - the pressure is hydrostatic (a dump has no contact forces): the top presses with the flowing
//   weight, the seed paper's load, plus the weight above;
// - the profiles are instantaneous (a granseg record averages its interval's samples);
// - the diffusivity is the frames' MSD (measure_diffusion) over the fit window, on 1 d bins and
//   lags of about 0.5, 1, 2, 4 and 8 time units, like the DEM's displacement sums.
#include "calibration/dem_profiles.hpp"
#include "dem/coarse_grain.hpp"
#include "dem/frame.hpp"

#include <span>
#include <string>
#include <vector>

namespace granseg::calibration {

// What every use of a frame series needs to know of its scene, which a dump does not say.
struct FrameSeriesSettings {
  double R = 1.5;  // d_L / d_S
  double d_S = 1.0;
  double bin_width = 0.25;                   // coarse-graining bins (the DEM's default)
  double density = 6.0 / 3.141592653589793;  // material density (m(d=1) = 1)
  double gravity = 1.0;
  double diffusion_bin_width = 1.0;  // MSD bins, as the DEM's displacement sums
  std::string source;                // named in messages and in BedData::source
};

struct FrameBedSettings : FrameSeriesSettings {
  double kernel_width = 2.0;   // Lucy support radius (seed paper: 2 d)
  double bed_threshold = 0.5;  // the bed: mean phi above this share of its peak
};

// The hydrostatic pressure of a frame series' scene on bins of `spacing` (top first): the top
// load, the flowing weight over the cell's area (the seed paper's), plus the weight of the
// density profile `rho` above each bin centre. A dump has no contact forces to measure p from.
double top_load(const dem::Frame& frame, double gravity);
std::vector<double> hydrostatic_pressure(const std::vector<double>& rho, double spacing, double gravity, double load);

// How a frame becomes a depth profile without contact forces: the fields on `grid` by `cg`, with
// c clamped to [0, 1] (the kernel's ratio leaves it by rounding at the bed's edges), p the
// hydrostatic pressure under `load` from the frame's own density and I formed from that p. The
// frame route of calibrate (bed_from_frames) and the dump import (dump_import.hpp) share it, so an
// imported file holds the profiles the dump itself is calibrated from.
struct FrameCoarseGraining {
  dem::CgGrid grid;
  dem::CgSettings cg;
  dem::CgFieldSet fields;  // c, phi, rho and shear_rate at least; p and I are added
  FrameSeriesSettings scene;
  double load = 0.0;  // top_load of the series
};
// The coarse-graining of the series that starts with `first`; InputError naming the source when
// its cell has no height.
FrameCoarseGraining frame_coarse_graining(const dem::Frame& first, const FrameSeriesSettings& scene,
                                          const dem::CgSettings& cg, const dem::CgFieldSet& fields);
dem::CgProfile frame_profile(const dem::Frame& frame, const FrameCoarseGraining& how);

// Adds the height change from frame `a` to the later frame `b` of every flowing particle to
// displacement sums laid out [species (0 small, 1 large)][lag][bin] (dem::DisplacementSums), at
// lag `lag_index` of `lags`, in the bin (of `width` from `z_lo`) that holds its height in `a`.
struct HeightBins {
  double z_lo = 0.0;
  double width = 1.0;
  std::size_t count = 0;
};
struct DisplacementArrays {
  std::vector<double>& count;
  std::vector<double>& sum_dz;
  std::vector<double>& sum_dz2;
};
void add_frame_pair(const dem::Frame& a, const dem::Frame& b, std::size_t lag_index, std::size_t lags,
                    const HeightBins& bins, DisplacementArrays sums);

// The displacement sums of the DEM (dem::DisplacementSums, as a file stores them) from frames:
// every frame an origin, `lags` in frames, the lag times from the frames' mean interval, bins of
// `bin_width` from `z_lo` by the height at the origin, per species (0 small, 1 large).
StoredDisplacementSums displacement_sums(std::span<const dem::Frame> frames, const std::vector<std::size_t>& lags,
                                         double z_lo, double bin_width, std::size_t bins);

// InputError for fewer than 3 frames, frames that hold other particles than the first, times that
// do not increase, or no bed. The fit window's end sets the frames the MSD uses.
BedData bed_from_frames(const std::vector<dem::Frame>& frames, const FrameBedSettings& settings, double fit_fraction);

}  // namespace granseg::calibration
