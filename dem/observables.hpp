#pragma once
// Whole-cell observables of a Frame (segregation index, centres of mass, energies) and the
// per-particle vertical displacement statistics from which calibration measures D(z).
// Wall particles are never material here.
#include "dem/coarse_grain.hpp"
#include "dem/frame.hpp"

#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <utility>
#include <vector>

namespace granseg::dem {

struct CellScalars {
  double com_L = 0.0;  // mass-weighted mean height of the large particles above z_bottom
  double com_S = 0.0;
  double si = 0.0;                 // SI = 2 (COM_L - COM_S) / H, H = z_top - z_bottom
  double top_height = 0.0;         // z_top - z_bottom
  double kinetic_energy = 0.0;     // sum 1/2 m v^2, translation
  double rotational_energy = 0.0;  // sum 1/5 m r^2 |omega|^2 (solid spheres), 0 without omega
  double dx = 0.0;                 // shear displacement U t of the bottom wall
};

// RunError if the frame has no large or no small particles (SI undefined).
CellScalars compute_cell_scalars(const Frame& frame);

// The scalars as (name, value) pairs, in the order and with the names the output file uses.
std::vector<std::pair<std::string, double>> named_scalars(const CellScalars& scalars);

// Sums of vertical displacements dz = z(t0 + lag) - z(t0) of the flowing particles, binned by
// the starting height z(t0) and by species, over every window start t0 sampled since the last
// take(). z is not periodic, so z needs no unwrapping. From them calibration forms
//   <dz> = sum_dz / count,  MSD about the drift = sum_dz2 / count - <dz>^2
// per (species, lag, depth), which removes the segregation drift of each species.
struct DisplacementSums {
  std::vector<int> lags;         // in samples
  double sample_interval = 0.0;  // time between samples
  CgGrid bins;                   // starting-height bins
  // Row-major [species (0 small, 1 large)][lag][bin].
  std::vector<double> count, sum_dz, sum_dz2;
  std::size_t index(int species, std::size_t lag, std::size_t bin) const {
    return (static_cast<std::size_t>(species) * lags.size() + lag) * bins.bins + bin;
  }
  std::vector<std::size_t> dims() const { return {2, lags.size(), bins.bins}; }
  // Empty sums (all counts 0) over these lags and bins.
  static DisplacementSums zero(const std::vector<int>& lags, double sample_interval, const CgGrid& bins);
};

// Everything a DisplacementTracker holds, for checkpoints: restored on --resume, the windows
// that straddle the checkpoint are counted and the sums go on bit for bit.
struct DisplacementTrackerState {
  CgGrid bins;
  std::vector<int> lags;
  double sample_interval = 0.0;
  std::vector<std::int64_t> ids;             // flowing particles, id order
  std::vector<int> species;                  // 0 small, 1 large, per id
  std::vector<std::vector<double>> history;  // z per id of the kept samples, oldest first
  DisplacementSums sums;                     // since the last take()
  std::int64_t samples_seen = 0;
  std::int64_t last_step = -1;  // step of the newest sample (-1: none)
};

class DisplacementTracker {
 public:
  DisplacementTracker(CgGrid bins, std::vector<int> lags, double sample_interval);

  // Adds a sample. Frames must carry the same flowing particles (matched by id); a particle
  // starting outside the bins is counted in the nearest end bin.
  void sample(const Frame& frame);
  // The sums since the previous take(), then starts new sums (the history of samples is kept,
  // so windows that straddle a take() are counted once, in the later sums).
  DisplacementSums take();
  std::size_t samples_seen() const { return samples_seen_; }
  // Whether the newest sample is the frame of `step` (a resumed run must not sample it again).
  bool sampled_at(std::int64_t step) const { return last_step_ == step && samples_seen_ > 0; }

  DisplacementTrackerState state() const;
  // Whether `saved` was taken with this tracker's bins, lags and sample interval (a resumed run
  // with other settings cannot continue its windows).
  bool same_settings(const DisplacementTrackerState& saved) const;
  // Continues from `saved` (same settings, checked). InputError naming `source` when its arrays
  // do not fit together.
  void restore(const DisplacementTrackerState& saved, const std::string& source);

 private:
  CgGrid bins_;
  std::vector<int> lags_;
  double sample_interval_;
  std::vector<std::int64_t> ids_;
  std::vector<int> species_;
  std::deque<std::vector<double>> history_;  // z of each flowing particle (id order), newest last
  DisplacementSums sums_;
  std::size_t samples_seen_ = 0;
  std::int64_t last_step_ = -1;
  void reset_sums();
};

}  // namespace granseg::dem
