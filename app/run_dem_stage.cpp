// Stage 1 of `granseg run`: the DEM run loop. It drives dem::Simulation and dem::DemOutputWriter
// the way `granseg dem` does, sampling every output on the first step at or after k * interval
// of the shearing time. It lives here until the DEM library offers its run loop as a function.
#include "app/run_pipeline.hpp"
#include "common/errors.hpp"
#include "dem/dem_output.hpp"
#include "dem/observables.hpp"
#include "dem/progress.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <optional>

namespace granseg::app::pipeline {

namespace {

// The fields the calibration reads; they are computed whatever the case's field list says.
dem::CgFieldSet calibration_fields() {
  dem::CgFieldSet set;
  for (auto f : {dem::CgField::c, dem::CgField::phi, dem::CgField::vx, dem::CgField::shear_rate, dem::CgField::T,
                 dem::CgField::p, dem::CgField::I, dem::CgField::omega_L, dem::CgField::omega_S})
    set.set(static_cast<std::size_t>(f));
  return set;
}

// An output sampled at k * interval, k = 0, 1, ...
struct Schedule {
  double interval = 0.0;
  long next = 0;
  bool on() const { return interval > 0.0; }
  double next_time() const { return on() ? interval * static_cast<double>(next) : std::numeric_limits<double>::infinity(); }
  // Due when the simulation has reached the next sample time (within one step).
  bool due(double t, double dt) const { return on() && t >= next_time() - 0.5 * dt; }
};

}  // namespace

DemStageReport run_dem_stage(const dem::SceneConfig& scene, dem::DemOutputConfig output, const Json& resolved_case,
                             std::uint64_t seed, const std::filesystem::path& target) {
  if (output.profiles.interval <= 0.0) output.profiles.interval = 2.5;
  output.profiles.fields |= calibration_fields();
  DemStageReport report;
  dem::Simulation sim(scene, seed);
  report.settle = sim.settle();
  report.threads = sim.threads();
  report.flowing = sim.state().n_flowing;
  const double t_end = sim.run_end_time();
  report.end_time = t_end;

  const dem::CellGeometry settled = sim.geometry();
  const dem::CgGrid z_grid =
      dem::CgGrid::with_spacing(settled.z_bottom, settled.z_top + output.headroom, output.bin_width);
  dem::DemOutputWriter writer(target, resolved_case, seed);
  writer.file().write_scalar("/run/settle/time", report.settle.time);
  writer.file().write_scalar("/run/settle/steps", report.settle.steps);
  writer.file().write_scalar("/run/threads", static_cast<std::int64_t>(report.threads));

  std::optional<dem::DisplacementTracker> tracker;
  if (output.displacements.enabled()) {
    const dem::CgGrid bins =
        dem::CgGrid::with_spacing(settled.z_bottom, settled.z_top, output.displacements.bin_width);
    tracker.emplace(bins, output.displacements.lags, output.displacements.sample_interval);
  }
  Schedule profiles{output.profiles.interval}, scalars{output.scalar_interval},
      snapshots{output.snapshots.interval}, samples{output.displacements.enabled() ? output.displacements.sample_interval : 0.0},
      sums{output.displacements.enabled() ? output.displacements.interval : 0.0};
  sums.next = 1;  // sums are written after a window has been sampled

  dem::ProgressLine progress(std::cerr, dem::stderr_is_terminal(), output.progress_seconds, 0.0);
  const std::int64_t steps_before = sim.particle_steps();
  dem::Frame frame;
  double last_si = 0.0;
  const double dt = sim.dt();
  const auto progress_sample = [&]() {
    dem::ProgressSample s;
    s.time = sim.time();
    s.dx = sim.shear_displacement();
    s.si = last_si;
    s.particle_steps = sim.particle_steps() - steps_before;
    s.fraction = t_end > 0 ? std::min(1.0, sim.time() / t_end) : 1.0;
    return s;
  };
  while (true) {
    const double t = sim.time();
    const bool want_profile = profiles.due(t, dt), want_scalars = scalars.due(t, dt),
               want_snapshot = snapshots.due(t, dt), want_sample = samples.due(t, dt) && tracker,
               want_sums = sums.due(t, dt) && tracker;
    if (want_profile || want_scalars || want_snapshot || want_sample || want_sums) {
      sim.fill_frame(frame, want_profile && output.needs_contacts());
      if (want_profile) {
        writer.write_profile("profiles", dem::coarse_grain_profile(frame, dem::CgAxis::z, z_grid, output.cg,
                                                                   output.profiles.fields),
                             frame.step, t);
        ++profiles.next;
      }
      if (want_scalars) {
        const dem::CellScalars cs = dem::compute_cell_scalars(frame);
        last_si = cs.si;
        writer.write_scalars(frame.step, t, dem::named_scalars(cs));
        ++scalars.next;
      }
      if (want_snapshot) {
        writer.write_snapshot(frame, output.snapshots.walls);
        ++snapshots.next;
      }
      if (want_sample) {
        tracker->sample(frame);
        ++samples.next;
      }
      if (want_sums) {
        writer.write_displacements(frame.step, t, tracker->take());
        ++sums.next;
      }
      progress.update(progress_sample());
    }
    if (t >= t_end - 0.5 * dt) break;
    const double next = std::min({profiles.next_time(), scalars.next_time(), snapshots.next_time(),
                                  samples.next_time(), sums.next_time(), t_end});
    sim.advance_to_time(next);
    if (sim.time() <= t) sim.step(1);  // a sample time within half a step of now: move on
  }
  if (tracker && tracker->samples_seen() > 0) writer.write_displacements(frame.step, sim.time(), tracker->take());
  progress.finish(progress_sample());
  report.particle_steps = sim.particle_steps() - steps_before;
  writer.file().write_scalar("/run/particle_steps", report.particle_steps);
  writer.commit();
  return report;
}

}  // namespace granseg::app::pipeline
