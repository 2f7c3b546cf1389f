// Simulation::settle: bringing the fill to rest under gravity and the lid's load before the
// shear starts (the bottom is at rest while settling). Kept apart from the force loop in
// simulation.cpp because it is a protocol over step(), not part of the integrator.
//
// The bed counts as settled when the grains' mass-weighted RMS speed and the lid's speed have
// both stayed below /dem/settle/speed_tolerance for `quiet_hold` time units (and min_time has
// passed). Why not the largest grain speed: once the bed has compacted, a few grains keep
// dropping into gaps or rattling in cages at 0.1-0.5 d/sqrt(d/g) for tens of time units while
// the bed height no longer changes; waiting for the very last of them made settling take 25-50
// time units. Why the hold: a momentary lull, such as the lid at the turning point of its
// bounce on the bed, must not count.
#include "dem/simulation.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::dem {

namespace {
// Longer than the period of the lid bouncing on the bed (about 1 time unit for the default
// case at k_n/(P d) = 1e3, shorter at higher stiffness) and than a free fall through one small
// diameter (sqrt(2) time units would be the fall from rest; grains in gaps fall less).
constexpr double quiet_hold = 1.0;
constexpr double check_interval = 0.1;  // time between two checks of the criterion
}  // namespace

SettleReport Simulation::settle(const std::atomic<bool>* stop) {
  SettleReport report;
  const auto chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(check_interval / constants_.dt));
  const auto start = step_;
  const double tolerance = config_.settle.speed_tolerance;
  double quiet_since = -1.0;  // time from which the criterion has held, -1 while it does not
  while (true) {
    step(chunk);
    double vmax2 = 0.0, mv2 = 0.0, mass = 0.0;
    for (std::size_t i = 0; i < state_.n_flowing; ++i) {
      const double v2 = norm2(state_.velocity[i]);
      vmax2 = std::max(vmax2, v2);
      mv2 += state_.mass[i] * v2;
      mass += state_.mass[i];
    }
    const double rms = mass > 0.0 ? std::sqrt(mv2 / mass) : 0.0;
    report.max_speed = std::max(std::sqrt(vmax2), std::abs(lid_.velocity));
    report.time = time_;
    report.steps = step_ - start;
    const bool quiet = rms < tolerance && std::abs(lid_.velocity) < tolerance;
    if (!quiet)
      quiet_since = -1.0;
    else if (quiet_since < 0.0)
      quiet_since = time_;
    if (quiet && time_ >= config_.settle.min_time && time_ - quiet_since >= quiet_hold - 1e-9) {
      report.converged = true;
      break;
    }
    if (time_ >= config_.settle.max_time) break;
    if (stop && stop->load()) {
      report.interrupted = true;
      return report;  // still settling: no shear phase was started
    }
  }
  start_shearing();
  return report;
}

}  // namespace granseg::dem
