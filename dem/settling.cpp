// Simulation::settle: bringing the fill to rest under gravity and the lid's load before the
// shear starts (the bottom is at rest while settling). Kept apart from the force loop in
// simulation.cpp because it is a protocol over step(), not part of the integrator.
#include "dem/simulation.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::dem {

SettleReport Simulation::settle() {
  SettleReport report;
  const auto chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(0.1 / constants_.dt));
  const auto start = step_;
  while (true) {
    step(chunk);
    double vmax2 = 0.0;
    for (std::size_t i = 0; i < state_.n_flowing; ++i) vmax2 = std::max(vmax2, norm2(state_.velocity[i]));
    report.max_speed = std::max(std::sqrt(vmax2), std::abs(lid_.velocity));
    report.time = time_;
    report.steps = step_ - start;
    if (time_ >= config_.settle.min_time && report.max_speed < config_.settle.speed_tolerance) {
      report.converged = true;
      break;
    }
    if (time_ >= config_.settle.max_time) break;
  }
  start_shearing();
  return report;
}

}  // namespace granseg::dem
