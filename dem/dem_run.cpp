#include "dem/dem_run.hpp"

#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "dem/checkpoint.hpp"
#include "dem/coarse_grain.hpp"
#include "dem/dem_output.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/observables.hpp"
#include "dem/progress.hpp"
#include "dem/steady_monitor.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <ostream>
#include <vector>

namespace granseg::dem {

namespace {

// The step of output k of a series: the first step at or after k * interval.
struct Schedule {
  double interval = 0.0;
  double dt = 1.0;
  std::int64_t next = 0;
  bool enabled() const { return interval > 0.0; }
  std::int64_t step_of(std::int64_t k) const {
    return static_cast<std::int64_t>(std::ceil(static_cast<double>(k) * interval / dt - 1e-9));
  }
  std::int64_t next_step() const { return step_of(next); }
  void start_at(std::int64_t step) {
    if (!enabled()) return;
    next =
        std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(static_cast<double>(step) * dt / interval)) - 1);
    while (step_of(next) < step) ++next;
  }
  bool due(std::int64_t step) const { return enabled() && next_step() <= step; }
  void passed(std::int64_t step) {
    if (!enabled()) return;
    while (step_of(next) <= step) ++next;
  }
};

// The profile grid is fixed for a whole run (a time series needs one Nz). Its top is chosen when
// shearing starts and stored in the checkpoint file beside the engine's state, so a resumed run
// bins exactly like the uninterrupted one.
constexpr const char* grid_top_dataset = "/granseg_dem_output/profile_z_top";

double grid_top_from(const std::string& checkpoint, double fallback, std::ostream* log) {
  const H5File file = H5File::open_read(checkpoint);
  if (!file.exists(grid_top_dataset)) {
    if (log)
      *log << "granseg dem: warning: " << checkpoint
           << " holds no profile grid; profiles are binned up to the current lid + headroom\n";
    return fallback;
  }
  return file.read_doubles(grid_top_dataset).at(0);
}

std::vector<std::pair<std::string, double>> wall_force_scalars(const Simulation& sim) {
  const WallForces& f = sim.wall_forces();
  return {{"force_bottom_x", f.bottom.x}, {"force_bottom_y", f.bottom.y},      {"force_bottom_z", f.bottom.z},
          {"force_top_z", f.top_z},       {"force_side_y0", f.side_low_y},     {"force_side_yW", f.side_high_y},
          {"lid_load", sim.lid().load},   {"lid_velocity", sim.lid().velocity}};
}

// The overlap statistics of a scalar record: the largest overlap over the steps since the last
// record (and at this step), and the contacts at this step by their overlap.
std::vector<std::pair<std::string, double>> overlap_scalars(const Simulation& sim) {
  const OverlapCensus census = sim.overlap_census();
  const OverlapWatch& watch = sim.interval_watch();
  return {{"overlap_max", std::max(watch.largest, census.largest)},
          {"overlap_mean", census.mean},
          {"overlap_contacts", static_cast<double>(census.contacts)},
          {"overlap_count_1pct", static_cast<double>(census.above_1pct)},
          {"overlap_count_2pct", static_cast<double>(census.above_2pct)},
          {"overlap_count_5pct", static_cast<double>(census.above_5pct)},
          {"overlap_warning_steps", static_cast<double>(watch.steps_above_warning)}};
}

// A line for the log when the interval's largest overlap passed the warning level; after
// `max_overlap_warnings` of them only the count in the output says how often.
constexpr int max_overlap_warnings = 10;

void warn_overlap(std::ostream& log, const Simulation& sim, int& warned) {
  const OverlapWatch& w = sim.interval_watch();
  const double level = sim.config().stability.overlap_warning;
  if (w.steps_above_warning == 0 || warned >= max_overlap_warnings) return;
  log << "granseg dem: warning: overlap of " << 100.0 * w.largest << " % of the smaller diameter at step " << w.step
      << " (particle " << w.id_i << (w.id_j >= 0 ? " with particle " + std::to_string(w.id_j) : " with a side wall")
      << "), above /dem/stability/overlap_warning = " << 100.0 * level << " % in " << w.steps_above_warning
      << " step(s) since the last record; the run goes on (it stops above overlap_abort = "
      << 100.0 * sim.config().stability.overlap_abort << " %)";
  if (++warned == max_overlap_warnings) log << "; further warnings only in /observables/scalars/overlap_warning_steps";
  log << "\n";
}

void put_overlap_summary(DemOutputWriter& writer, const OverlapWatch& run) {
  writer.put("/run/overlap/max", run.largest);
  writer.put("/run/overlap/max_step", run.step);
  writer.put("/run/overlap/max_pair", std::vector<std::int64_t>{run.id_i, run.id_j});
  writer.put("/run/overlap/steps", run.steps);
  writer.put("/run/overlap/warning_steps", run.steps_above_warning);
}

// The case with the keys a resumed run may change removed: those of the output that do not shape
// the records (checkpoint, lammps_dump, progress), or with `physics_only` everything but the
// physics of the state (seed and the dem block without run, threads, stability and output).
Json reduced_case(const Json& resolved, bool physics_only) {
  Json out;
  if (resolved.contains("seed")) out["seed"] = resolved["seed"];
  if (resolved.contains("dem") && resolved["dem"].is_object()) out["dem"] = resolved["dem"];
  Json& dem = out["dem"];
  if (!dem.is_object()) dem = Json::object();
  if (physics_only) {
    for (const char* key : {"run", "threads", "stability", "output"}) dem.erase(key);
    return out;
  }
  Json output = dem.contains("output") ? dem["output"] : Json::object();
  for (const char* key : {"checkpoint", "lammps_dump", "progress"}) output.erase(key);
  return Json{{"output", output}};
}

// The first JSON pointer at which `a` and `b` differ, with both values ("" when equal).
std::string first_difference(const Json& a, const Json& b, const std::string& prefix) {
  const Json patch = Json::diff(a, b);
  if (patch.empty()) return "";
  const std::string pointer = patch.front()["path"].get<std::string>();
  const Json::json_pointer p(pointer);
  auto value = [&](const Json& doc) { return doc.contains(p) ? doc.at(p).dump() : std::string("(absent)"); };
  return prefix + pointer + " = " + value(b) + " in the case, " + value(a) + " in the checkpoint";
}

std::string first_output_difference(const Json& stored, const Json& current) {
  return first_difference(reduced_case(stored, false), reduced_case(current, false), "/dem");
}

// A checkpoint continues only the physics it was made with: the scene, contact law, settling and
// seed must be the case's. The run length, threads, stability levels and outputs may change
// (a finished run can be extended, issue 13); they are recorded in the new file's case.
void require_same_physics(const Json& stored, const Json& current, const std::string& checkpoint) {
  const std::string differs = first_difference(reduced_case(stored, true), reduced_case(current, true), "");
  if (differs.empty()) return;
  throw InputError("--resume " + checkpoint + ": " + differs +
                   "; a resumed run may change only /dem/run, /dem/threads, /dem/stability and /dem/output");
}

}  // namespace

void remove_stale_partials(const std::filesystem::path& target, std::ostream* log) {
  namespace fs = std::filesystem;
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = "." + target.filename().string() + ".partial-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());
    const auto dash = rest.find('-');
    if (dash == std::string::npos || dash == 0) continue;
    // Named, so that `end` points into a string that lives as long as it is read.
    const std::string pid_text = rest.substr(0, dash);
    char* end = nullptr;
    const long pid = std::strtol(pid_text.c_str(), &end, 10);
    if (pid <= 0 || *end != '\0' || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // its writer may still run
    std::error_code removed;
    fs::remove_all(entry.path(), removed);
    if (log && !removed)
      *log << "granseg dem: removed " << entry.path().string() << ", left by process " << pid << ", which is gone\n";
  }
}

std::int64_t checkpoint_step_if_continuing(const std::string& checkpoint, const Json& resolved_case) {
  const H5File file = H5File::open_read(checkpoint);
  if (!file.exists("/checkpoint/clock")) throw InputError(checkpoint + ": not a granseg DEM checkpoint");
  const Json stored = read_stamped_case(file);
  if (!first_difference(reduced_case(stored, true), reduced_case(resolved_case, true), "").empty()) return -1;
  return file.read_ints("/checkpoint/clock").at(0);
}

std::string default_checkpoint_path(const std::filesystem::path& target) { return target.string() + ".checkpoint.h5"; }
std::string default_lammps_dump_path(const std::filesystem::path& target) { return target.string() + ".lammpstrj"; }

DemRunReport run_dem_case(const DemRunRequest& request) {
  const DemOutputConfig& out = request.output;
  std::ostream* log = request.log;
  DemRunReport report;
  const std::string checkpoint = !request.checkpoint.empty()    ? request.checkpoint
                                 : !out.checkpoint_path.empty() ? out.checkpoint_path
                                                                : default_checkpoint_path(request.target);
  const std::string dump_path = !request.lammps_dump.empty()    ? request.lammps_dump
                                : !out.lammps_dump_path.empty() ? out.lammps_dump_path
                                                                : default_lammps_dump_path(request.target);
  report.checkpoint = checkpoint;
  // Files a killed run left under temporary names (AtomicOutput) are of no use: what it had
  // finished is in its last checkpoint.
  for (const std::string& path : {request.target.string(), checkpoint, dump_path}) remove_stale_partials(path, log);
  if (!request.resume.empty()) {
    const Json stored = read_stamped_case(H5File::open_read(request.resume));
    require_same_physics(stored, request.resolved_case, request.resume);
    const Json::json_pointer run("/dem/run");
    if (log && stored.contains(run) && request.resolved_case.contains(run) &&
        stored.at(run) != request.resolved_case.at(run))
      *log << "granseg dem: the run length changes from " << stored.at(run).dump() << " (checkpoint) to "
           << request.resolved_case.at(run).dump() << "\n";
  }

  // The run's own steady judgement needs the SI scalars and C_L profiles; a resumed run judges
  // the whole run (its restored records first).
  const bool monitored = out.scalar_interval > 0.0 && out.profiles.enabled() &&
                         out.profiles.fields.test(static_cast<std::size_t>(CgField::c));
  if (request.scene.run.until_steady && !monitored)
    throw InputError(
        "/dem/run/until_steady: needs scalar output (/dem/output/scalars/interval > 0) and C_L profiles "
        "(/dem/output/profiles with field c)");
  std::optional<SteadyMonitor> monitor;
  if (monitored) monitor.emplace(request.scene.walls.velocity);

  std::unique_ptr<Simulation> sim;
  report.resumed = !request.resume.empty();
  if (!report.resumed) {
    sim = std::make_unique<Simulation>(request.scene, request.seed);
    if (log) *log << "granseg dem: settling " << sim->state().size() << " spheres\n";
    report.settle = sim->settle(request.stop);
    if (report.settle.interrupted)
      throw RunError("interrupted while settling (t = " + std::to_string(report.settle.time) +
                     "), before any shear output or checkpoint");
    if (log)
      *log << "granseg dem: settled after t = " << report.settle.time << " (" << report.settle.steps
           << " steps, max speed " << report.settle.max_speed
           << (report.settle.converged ? ")\n" : ", NOT converged: settle/max_time reached)\n");
  } else {
    sim = std::make_unique<Simulation>(Simulation::resume(request.resume, request.scene));
    if (log) *log << "granseg dem: resumed from " << request.resume << " at t = " << sim->time() << "\n";
  }
  report.threads = sim->threads();
  report.flowing = sim->state().n_flowing;

  Frame frame;
  sim->fill_frame(frame, false);
  const CellGeometry cell0 = frame.cell;
  const double fresh_top = cell0.z_top + out.headroom;
  const double z_top = report.resumed ? grid_top_from(request.resume, fresh_top, log) : fresh_top;
  const CgGrid z_grid = CgGrid::with_spacing(cell0.z_bottom, z_top, out.bin_width);
  const CgGrid y_grid = CgGrid::with_spacing(0.0, cell0.width, out.width_profiles.bin_width);
  const CgGrid map_y = CgGrid::with_spacing(0.0, cell0.width, out.map.y_bin_width);
  const CgGrid map_z = CgGrid::with_spacing(cell0.z_bottom, z_top, out.map.z_bin_width);

  DemOutputWriter writer(request.target, request.resolved_case, request.seed);
  // A resumed run starts its file with the records of the run so far (kept in the checkpoint),
  // when they were made with the same output settings; otherwise its file starts here.
  bool records_restored = false;
  if (report.resumed) {
    const H5File saved = H5File::open_read(request.resume);
    const std::string differs = first_output_difference(read_stamped_case(saved), request.resolved_case);
    if (differs.empty()) records_restored = writer.restore_records(saved);
    if (!records_restored && log)
      *log << "granseg dem: warning: " << request.resume
           << (differs.empty() ? " holds no records (written by an earlier granseg)"
                               : " was written with other output settings (" + differs + ")")
           << "; " << request.target.string() << " holds the records from t = " << sim->time() << " on\n";
  }
  // The run's own steady judgement sees the whole run: the restored records first.
  if (monitor && records_restored) monitor->restore(writer);
  writer.put("/run/threads", static_cast<std::int64_t>(sim->threads()));
  writer.put("/run/dt", sim->dt());
  writer.put("/run/collision_time", sim->constants().collision_time);
  writer.put("/run/resumed_from", request.resume);
  if (!records_restored) writer.put("/run/first_step", sim->step_count());
  if (!report.resumed) {
    writer.put("/run/settle/time", report.settle.time);
    writer.put("/run/settle/steps", report.settle.steps);
    writer.put("/run/settle/converged", static_cast<std::int64_t>(report.settle.converged));
  }
  std::optional<LammpsDumpWriter> dump;
  if (out.lammps_dump_interval > 0.0) dump.emplace(dump_path);
  std::optional<DisplacementTracker> tracker;
  if (out.displacements.enabled())
    tracker.emplace(CgGrid::with_spacing(cell0.z_bottom, z_top, out.displacements.bin_width), out.displacements.lags,
                    out.displacements.sample_interval);
  if (tracker && report.resumed) {
    // The windows that straddle the checkpoint continue (and the sums since the last written
    // record), so the resumed run writes the sums of the uninterrupted one.
    const std::optional<DisplacementTrackerState> saved = read_displacement_tracker(H5File::open_read(request.resume));
    const bool continued = saved && tracker->same_settings(*saved);
    if (continued)
      tracker->restore(*saved, request.resume);
    else if (log)
      *log << "granseg dem: warning: " << request.resume
           << (saved ? " holds displacement windows of other bins, lags or sample interval"
                     : " holds no displacement windows (written by an earlier granseg or without displacement output)")
           << "; displacement windows restart at t = " << sim->time() << "\n";
    writer.put("/run/displacements_continued", static_cast<std::int64_t>(continued));
  } else if (tracker) {
    writer.put("/run/displacements_continued", std::int64_t{1});  // nothing to continue: as if continued
  }

  const double dt = sim->dt();
  Schedule scalars{out.scalar_interval, dt};
  Schedule profiles{out.profiles.enabled() ? out.profiles.interval : 0.0, dt};
  Schedule width{out.width_profiles.enabled() ? out.width_profiles.interval : 0.0, dt};
  Schedule map{out.map.enabled() ? out.map.interval : 0.0, dt};
  Schedule snapshots{out.snapshots.interval, dt};
  Schedule samples{tracker ? out.displacements.sample_interval : 0.0, dt};
  Schedule sums{tracker ? out.displacements.interval : 0.0, dt};
  Schedule checkpoints{out.checkpoint_interval, dt};
  Schedule dumps{out.lammps_dump_interval, dt};
  Schedule steady_checks{
      request.scene.run.until_steady ? request.scene.run.steady_check / std::abs(request.scene.walls.velocity) : 0.0,
      dt};
  const std::vector<Schedule*> frame_outputs{&scalars, &profiles, &width, &map, &snapshots, &samples, &sums, &dumps};
  report.first_step = sim->step_count();
  for (Schedule* s : frame_outputs) {
    s->start_at(report.first_step);
    if (records_restored) s->passed(report.first_step);  // the checkpoint holds this step's records
  }
  checkpoints.start_at(report.first_step);
  steady_checks.start_at(report.first_step + 1);
  const std::int64_t end_step = static_cast<std::int64_t>(std::ceil(sim->run_end_time() / dt - 1e-9));
  report.end_time = sim->run_end_time();

  const std::int64_t particle_steps0 = sim->particle_steps();
  const double end_time = report.end_time;
  const double fraction0 = end_time > 0.0 ? std::min(1.0, sim->time() / end_time) : 1.0;
  std::optional<ProgressLine> progress;
  if (log) progress.emplace(*log, log == &std::cerr && stderr_is_terminal(), out.progress_seconds, fraction0);
  double si = 0.0;
  auto progress_sample = [&] {
    return ProgressSample{sim->time(), sim->shear_displacement(), si, sim->particle_steps() - particle_steps0,
                          end_time > 0.0 ? std::min(1.0, sim->time() / end_time) : 1.0};
  };
  // Chunks short enough for a lively progress line and a prompt reaction to `stop`.
  const std::int64_t chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(0.5 / dt)));
  std::int64_t last_checkpoint = report.resumed ? report.first_step : -1;
  std::string last_checkpoint_path = report.resumed ? request.resume : "";  // the resumed run's own until it saves one
  auto save_checkpoint = [&] {
    sim->save_checkpoint(checkpoint, request.resolved_case, [&](H5File& into) {
      into.write_scalar(grid_top_dataset, z_top);
      if (tracker) write_displacement_tracker(into, tracker->state());
      writer.save_records(into);
    });
    last_checkpoint = sim->step_count();
    last_checkpoint_path = checkpoint;
  };
  const auto wall_start = std::chrono::steady_clock::now();
  int overlap_warnings = 0;
  std::string unstable;  // why the engine stopped, when it did

  try {
    while (true) {
      const std::int64_t step = sim->step_count();
      bool need_frame = false;
      for (Schedule* s : frame_outputs) need_frame |= s->due(step);
      if (need_frame) {
        const bool contacts = (profiles.due(step) && cg_needs_contacts(out.profiles.fields)) ||
                              (width.due(step) && cg_needs_contacts(out.width_profiles.fields));
        sim->fill_frame(frame, contacts);
        const double t = frame.time;
        if (scalars.due(step)) {
          const CellScalars cs = compute_cell_scalars(frame);
          si = cs.si;
          if (monitor) monitor->add_si(t, si);
          auto named = named_scalars(cs);
          for (auto& force : wall_force_scalars(*sim)) named.push_back(force);
          for (auto& overlap : overlap_scalars(*sim)) named.push_back(overlap);
          writer.write_scalars(step, t, named);
          if (log) warn_overlap(*log, *sim, overlap_warnings);
          sim->reset_interval_watch();
        }
        if (profiles.due(step)) {
          const CgProfile profile = coarse_grain_profile(frame, CgAxis::z, z_grid, out.cg, out.profiles.fields);
          if (monitor) monitor->add_profile(t, profile);
          writer.write_profile("profiles", profile, step, t);
        }
        if (width.due(step)) {
          const auto [lo, hi] = out.width_profiles.z_range;
          const auto range = hi > lo ? std::make_pair(frame.cell.z_bottom + lo, frame.cell.z_bottom + hi)
                                     : std::make_pair(frame.cell.z_bottom, frame.cell.z_top);
          writer.write_profile("width_profiles",
                               coarse_grain_profile(frame, CgAxis::y, y_grid, out.cg, out.width_profiles.fields, range),
                               step, t);
        }
        if (map.due(step)) writer.write_map(coarse_grain_map(frame, map_y, map_z, out.cg, out.map.fields), step, t);
        if (snapshots.due(step)) writer.write_snapshot(frame, out.snapshots.walls);
        if (samples.due(step) && !tracker->sampled_at(step)) tracker->sample(frame);  // resumed: done before
        if (sums.due(step) && step > report.first_step) writer.write_displacements(step, t, tracker->take());
        if (dumps.due(step)) dump->write(frame);
      }
      if (checkpoints.due(step) && last_checkpoint != step) save_checkpoint();
      for (Schedule* s : frame_outputs) s->passed(step);
      checkpoints.passed(step);
      if (step >= end_step) break;
      if (steady_checks.due(step)) {
        steady_checks.passed(step);
        if (monitor->assess().steady) {
          report.stopped_steady = true;
          break;
        }
      }
      if (request.stop && request.stop->load()) {
        report.interrupted = true;
        break;
      }
      std::int64_t next = std::min(end_step, step + chunk);
      for (Schedule* s : frame_outputs)
        if (s->enabled()) next = std::min(next, s->next_step());
      if (checkpoints.enabled()) next = std::min(next, checkpoints.next_step());
      if (steady_checks.enabled()) next = std::min(next, steady_checks.next_step());
      try {
        sim->step(next - step);
      } catch (const RunError& e) {
        unstable = e.what();  // the state is broken: no checkpoint of it, no record at this step
        break;
      }
      if (progress) progress->update(progress_sample());
    }
    if (!unstable.empty()) {
      // The records written so far are kept, in a file marked incomplete, beside the last
      // checkpoint (written before the instability, so intact).
      writer.put("/run/end_step", sim->step_count());
      writer.put("/run/particle_steps", sim->step_count() * static_cast<std::int64_t>(sim->state().size()));
      writer.put("/run/interrupted", std::int64_t{0});
      writer.put("/run/complete", std::int64_t{0});
      writer.put("/run/stop_reason", unstable);
      put_overlap_summary(writer, sim->run_watch());
      writer.commit();
      const std::string kept = last_checkpoint >= 0 ? "; the last checkpoint " + last_checkpoint_path + " (step " +
                                                          std::to_string(last_checkpoint) + ") is intact"
                                                    : "; no checkpoint was written yet";
      throw RunError(unstable + "; the records up to there are in " + request.target.string() +
                     " (marked incomplete: /run/complete = 0, /run/stop_reason)" + kept);
    }
    // The checkpoint first: it keeps the sums since the last record, which a continuation writes
    // in its next record, as the uninterrupted run does.
    if (last_checkpoint != sim->step_count()) save_checkpoint();
    // Windows sampled since the last write would otherwise be lost to this file.
    if (tracker && sums.enabled()) {
      DisplacementSums rest = tracker->take();
      double windows = 0.0;
      for (double c : rest.count) windows += c;
      if (windows > 0.0) writer.write_displacements(sim->step_count(), sim->time(), rest);
    }
  } catch (const RunError& e) {
    if (!unstable.empty()) throw;
    const std::string kept = last_checkpoint >= 0 ? "; the last checkpoint " + last_checkpoint_path + " (step " +
                                                        std::to_string(last_checkpoint) + ") is intact"
                                                  : "; no checkpoint was written yet";
    throw RunError(std::string(e.what()) + kept + "; no output file was written");
  }
  report.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  report.end_step = sim->step_count();
  report.end_time = sim->time();  // earlier than the run length when stopped as steady or interrupted
  report.particle_steps = sim->particle_steps() - particle_steps0;
  if (progress) progress->finish(progress_sample());
  writer.put("/run/end_step", report.end_step);
  // Of the whole shearing phase (every step moves every sphere), resumed or not.
  writer.put("/run/particle_steps", report.end_step * static_cast<std::int64_t>(sim->state().size()));
  writer.put("/run/interrupted", static_cast<std::int64_t>(report.interrupted));
  writer.put("/run/complete", static_cast<std::int64_t>(!report.interrupted));
  writer.put("/run/stop_reason", std::string(report.interrupted ? "interrupted" : ""));
  writer.put("/run/stopped_steady", static_cast<std::int64_t>(report.stopped_steady));
  put_overlap_summary(writer, sim->run_watch());
  if (monitor) monitor->write(writer);
  writer.commit();
  if (dump) dump->commit();
  if (log) {
    const OverlapWatch& w = sim->run_watch();
    *log << "granseg dem: largest overlap " << 100.0 * w.largest << " % of the smaller diameter (step " << w.step
         << "); " << w.steps_above_warning << " of " << w.steps << " steps above the warning level "
         << 100.0 * sim->config().stability.overlap_warning << " %\n";
    *log << "granseg dem: wrote " << request.target.string() << " (checkpoint " << checkpoint << ")\n";
  }
  return report;
}

}  // namespace granseg::dem
