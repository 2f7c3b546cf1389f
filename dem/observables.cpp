#include "dem/observables.hpp"

#include "common/errors.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace granseg::dem {

CellScalars compute_cell_scalars(const Frame& frame) {
  CellScalars out;
  double mass_L = 0.0, mass_S = 0.0, moment_L = 0.0, moment_S = 0.0;
  const bool spin = frame.has_angular_velocity();
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (frame.species[i] == Species::wall) continue;
    const double m = frame.mass[i];
    const double height = frame.z[i] - frame.cell.z_bottom;
    if (frame.species[i] == Species::large) {
      mass_L += m;
      moment_L += m * height;
    } else {
      mass_S += m;
      moment_S += m * height;
    }
    out.kinetic_energy += 0.5 * m * (frame.vx[i] * frame.vx[i] + frame.vy[i] * frame.vy[i] + frame.vz[i] * frame.vz[i]);
    if (spin) {
      // Solid sphere: I = 2/5 m r^2, E = 1/2 I |omega|^2.
      const double w2 = frame.wx[i] * frame.wx[i] + frame.wy[i] * frame.wy[i] + frame.wz[i] * frame.wz[i];
      out.rotational_energy += 0.2 * m * frame.radius[i] * frame.radius[i] * w2;
    }
  }
  if (!(mass_L > 0.0) || !(mass_S > 0.0))
    throw RunError("segregation index needs both species; the frame at step " + std::to_string(frame.step) + " has " +
                   (mass_L > 0.0 ? "no small" : "no large") + " particles");
  out.top_height = frame.cell.z_top - frame.cell.z_bottom;
  if (!(out.top_height > 0.0)) throw RunError("segregation index: the lid is not above the bottom wall");
  out.com_L = moment_L / mass_L;
  out.com_S = moment_S / mass_S;
  out.si = 2.0 * (out.com_L - out.com_S) / out.top_height;  // SI = 2 (COM_L - COM_S) / H
  out.dx = frame.cell.wall_velocity * frame.time;
  return out;
}

std::vector<std::pair<std::string, double>> named_scalars(const CellScalars& s) {
  return {{"SI", s.si},
          {"COM_L", s.com_L},
          {"COM_S", s.com_S},
          {"top_height", s.top_height},
          {"kinetic_energy", s.kinetic_energy},
          {"rotational_energy", s.rotational_energy},
          {"dx", s.dx}};
}

DisplacementTracker::DisplacementTracker(CgGrid bins, std::vector<int> lags, double sample_interval)
    : bins_(bins), lags_(std::move(lags)), sample_interval_(sample_interval) {
  if (lags_.empty()) throw InputError("displacement tracker: no lags");
  for (std::size_t k = 0; k < lags_.size(); ++k)
    if (lags_[k] < 1 || (k > 0 && lags_[k] <= lags_[k - 1]))
      throw InputError("displacement tracker: lags must be increasing whole numbers >= 1");
  reset_sums();
}

DisplacementSums DisplacementSums::zero(const std::vector<int>& lags, double sample_interval, const CgGrid& bins) {
  DisplacementSums sums;
  sums.lags = lags;
  sums.sample_interval = sample_interval;
  sums.bins = bins;
  const std::size_t n = 2 * lags.size() * bins.bins;
  sums.count.assign(n, 0.0);
  sums.sum_dz.assign(n, 0.0);
  sums.sum_dz2.assign(n, 0.0);
  return sums;
}

void DisplacementTracker::reset_sums() { sums_ = DisplacementSums::zero(lags_, sample_interval_, bins_); }

void DisplacementTracker::sample(const Frame& frame) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < frame.size(); ++i)
    if (frame.species[i] != Species::wall) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return frame.id[a] < frame.id[b]; });
  if (history_.empty()) {
    ids_.clear();
    species_.clear();
    for (std::size_t i : order) {
      ids_.push_back(frame.id[i]);
      species_.push_back(frame.species[i] == Species::large ? 1 : 0);
    }
  } else {
    bool same = order.size() == ids_.size();
    for (std::size_t k = 0; same && k < order.size(); ++k) same = frame.id[order[k]] == ids_[k];
    if (!same)
      throw RunError("displacement tracker: the frame at step " + std::to_string(frame.step) +
                     " does not hold the same flowing particles as the first sample");
  }
  std::vector<double> z(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) z[k] = frame.z[order[k]];
  history_.push_back(std::move(z));
  const auto max_lag = static_cast<std::size_t>(lags_.back());
  if (history_.size() > max_lag + 1) history_.pop_front();
  ++samples_seen_;
  last_step_ = frame.step;

  const std::vector<double>& now = history_.back();
  const double h = bins_.spacing();
  for (std::size_t l = 0; l < lags_.size(); ++l) {
    const auto lag = static_cast<std::size_t>(lags_[l]);
    if (history_.size() <= lag) break;
    const std::vector<double>& start = history_[history_.size() - 1 - lag];
    for (std::size_t k = 0; k < now.size(); ++k) {
      const double dz = now[k] - start[k];
      const double t = std::floor((start[k] - bins_.lo) / h);
      const auto bin = static_cast<std::size_t>(std::clamp(t, 0.0, static_cast<double>(bins_.bins - 1)));
      const std::size_t at = sums_.index(species_[k], l, bin);
      sums_.count[at] += 1.0;
      sums_.sum_dz[at] += dz;
      sums_.sum_dz2[at] += dz * dz;
    }
  }
}

DisplacementSums DisplacementTracker::take() {
  DisplacementSums out = std::move(sums_);
  reset_sums();
  return out;
}

DisplacementTrackerState DisplacementTracker::state() const {
  DisplacementTrackerState out;
  out.bins = bins_;
  out.lags = lags_;
  out.sample_interval = sample_interval_;
  out.ids = ids_;
  out.species = species_;
  out.history.assign(history_.begin(), history_.end());
  out.sums = sums_;
  out.samples_seen = static_cast<std::int64_t>(samples_seen_);
  out.last_step = last_step_;
  return out;
}

bool DisplacementTracker::same_settings(const DisplacementTrackerState& saved) const {
  // Exact comparisons: both sides come from the same case numbers through the same arithmetic.
  return saved.bins.lo == bins_.lo && saved.bins.hi == bins_.hi && saved.bins.bins == bins_.bins &&
         saved.lags == lags_ && saved.sample_interval == sample_interval_;
}

void DisplacementTracker::restore(const DisplacementTrackerState& saved, const std::string& source) {
  if (!same_settings(saved))
    throw InputError(source + ": displacement tracker was saved with other bins, lags or sample interval");
  const std::size_t n = saved.ids.size();
  const std::size_t cells = 2 * lags_.size() * bins_.bins;
  bool fits = saved.species.size() == n && saved.history.size() <= static_cast<std::size_t>(lags_.back()) + 1 &&
              saved.sums.count.size() == cells && saved.sums.sum_dz.size() == cells &&
              saved.sums.sum_dz2.size() == cells && saved.samples_seen >= 0 &&
              static_cast<std::size_t>(saved.samples_seen) >= saved.history.size();
  for (const auto& z : saved.history) fits = fits && z.size() == n;
  for (int s : saved.species) fits = fits && (s == 0 || s == 1);
  if (!fits) throw InputError(source + ": displacement tracker arrays do not fit together");
  ids_ = saved.ids;
  species_ = saved.species;
  history_.assign(saved.history.begin(), saved.history.end());
  reset_sums();
  sums_.count = saved.sums.count;
  sums_.sum_dz = saved.sums.sum_dz;
  sums_.sum_dz2 = saved.sums.sum_dz2;
  samples_seen_ = static_cast<std::size_t>(saved.samples_seen);
  last_step_ = saved.last_step;
}

}  // namespace granseg::dem
