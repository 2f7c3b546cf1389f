#pragma once
// When a series of the DEM output is due: output k of a series with interval dt_out falls on the
// first step at or after k * dt_out of the shearing time. It depends only on the step number, so
// a resumed run samples exactly the steps an uninterrupted run does (dem/dem_run.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace granseg::dem {

struct OutputSchedule {
  double interval = 0.0;  // 0: the series is off
  double dt = 1.0;
  std::int64_t next = 0;  // the index k of the next output
  bool enabled() const { return interval > 0.0; }
  std::int64_t step_of(std::int64_t k) const {
    return static_cast<std::int64_t>(std::ceil(static_cast<double>(k) * interval / dt - 1e-9));
  }
  std::int64_t next_step() const { return step_of(next); }
  // The first output at or after `step`.
  void start_at(std::int64_t step) {
    if (!enabled()) return;
    next =
        std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(static_cast<double>(step) * dt / interval)) - 1);
    while (step_of(next) < step) ++next;
  }
  bool due(std::int64_t step) const { return enabled() && next_step() <= step; }
  // Every output up to and including `step` is done.
  void passed(std::int64_t step) {
    if (!enabled()) return;
    while (step_of(next) <= step) ++next;
  }
};

}  // namespace granseg::dem
