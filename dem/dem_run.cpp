#include "dem/dem_run.hpp"

#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "common/stopwatch.hpp"
#include "dem/checkpoint.hpp"
#include "dem/coarse_grain.hpp"
#include "dem/dem_output.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/observables.hpp"
#include "dem/output_schedule.hpp"
#include "dem/progress.hpp"
#include "dem/run_resume.hpp"
#include "dem/steady_monitor.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <vector>

namespace granseg::dem {

namespace {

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

std::string default_checkpoint_path(const std::filesystem::path& target) { return target.string() + ".checkpoint.h5"; }
std::string default_lammps_dump_path(const std::filesystem::path& target) { return target.string() + ".lammpstrj"; }

namespace {

// The z and y grids of the profiles, maps and displacement bins: fixed for the whole run.
struct RunGrids {
  double z_top = 0.0;
  CgGrid z, y, map_y, map_z;
};

// One call of run_dem_case: the set-up, the shearing loop in chunks, and the closing records.
// Its pieces share the run's state (simulation, writer, schedules), so they are members.
class CaseRun {
 public:
  explicit CaseRun(const DemRunRequest& request);
  CaseRun(const CaseRun&) = delete;
  CaseRun& operator=(const CaseRun&) = delete;
  DemRunReport run();

 private:
  void check_resume() const;
  void start_simulation();
  void make_grids();
  void open_records();
  void start_displacements();
  void start_schedules();
  void shear();
  void write_due_records(std::int64_t step);
  void write_scalars(std::int64_t step, double t);
  void write_width_profile(std::int64_t step, double t);
  std::int64_t next_stop(std::int64_t step) const;
  void save_checkpoint();
  [[noreturn]] void fail_unstable();
  void close_shearing();
  void finish(const Stopwatch& wall);
  std::string checkpoint_kept() const;
  ProgressSample progress_sample() const;

  const DemRunRequest& request_;
  const DemOutputConfig& out_;
  std::ostream* log_;
  DemRunReport report_;
  std::string checkpoint_, dump_path_;
  std::optional<SteadyMonitor> monitor_;
  std::unique_ptr<Simulation> sim_;
  Frame frame_;
  RunGrids grids_;
  std::optional<DemOutputWriter> writer_;
  bool records_restored_ = false;
  std::optional<LammpsDumpWriter> dump_;
  std::optional<DisplacementTracker> tracker_;
  OutputSchedule scalars_, profiles_, width_, map_, snapshots_, samples_, sums_, checkpoints_, dumps_, steady_checks_;
  // The series that need a frame of the particles, in the order they are written.
  const std::array<OutputSchedule*, 8> frame_outputs_{&scalars_,   &profiles_, &width_, &map_,
                                                      &snapshots_, &samples_,  &sums_,  &dumps_};
  std::int64_t end_step_ = 0;
  std::int64_t particle_steps0_ = 0;
  double end_time_ = 0.0;
  std::optional<ProgressLine> progress_;
  // Of the last scalar record, for the progress line; none before this process writes one.
  double si_ = std::numeric_limits<double>::quiet_NaN();
  std::int64_t chunk_ = 1;
  std::int64_t last_checkpoint_ = -1;
  std::string last_checkpoint_path_;
  int overlap_warnings_ = 0;
  std::string unstable_;  // why the engine stopped, when it did
};

CaseRun::CaseRun(const DemRunRequest& request) : request_(request), out_(request.output), log_(request.log) {
  checkpoint_ = !request.checkpoint.empty()     ? request.checkpoint
                : !out_.checkpoint_path.empty() ? out_.checkpoint_path
                                                : default_checkpoint_path(request.target);
  dump_path_ = !request.lammps_dump.empty()     ? request.lammps_dump
               : !out_.lammps_dump_path.empty() ? out_.lammps_dump_path
                                                : default_lammps_dump_path(request.target);
  report_.checkpoint = checkpoint_;
}

void CaseRun::check_resume() const {
  if (request_.resume.empty()) return;
  const Json stored = read_stamped_case(H5File::open_read(request_.resume));
  require_same_physics(stored, request_.resolved_case, request_.resume);
  const Json::json_pointer run("/dem/run");
  if (log_ && stored.contains(run) && request_.resolved_case.contains(run) &&
      stored.at(run) != request_.resolved_case.at(run))
    *log_ << "granseg dem: the run length changes from " << stored.at(run).dump() << " (checkpoint) to "
          << request_.resolved_case.at(run).dump() << "\n";
}

void CaseRun::start_simulation() {
  report_.resumed = !request_.resume.empty();
  if (!report_.resumed) {
    sim_ = std::make_unique<Simulation>(request_.scene, request_.seed);
    if (log_) *log_ << "granseg dem: settling " << sim_->state().size() << " spheres\n";
    report_.settle = sim_->settle(request_.stop);
    if (report_.settle.interrupted)
      throw RunError("interrupted while settling (t = " + std::to_string(report_.settle.time) +
                     "), before any shear output or checkpoint");
    if (log_)
      *log_ << "granseg dem: settled after t = " << report_.settle.time << " (" << report_.settle.steps
            << " steps, max speed " << report_.settle.max_speed
            << (report_.settle.converged ? ")\n" : ", NOT converged: settle/max_time reached)\n");
  } else {
    sim_ = std::make_unique<Simulation>(Simulation::resume(request_.resume, request_.scene));
    if (log_) *log_ << "granseg dem: resumed from " << request_.resume << " at t = " << sim_->time() << "\n";
  }
  report_.threads = sim_->threads();
  report_.flowing = sim_->state().n_flowing;
}

void CaseRun::make_grids() {
  sim_->fill_frame(frame_, false);
  const CellGeometry cell0 = frame_.cell;
  const double fresh_top = cell0.z_top + out_.headroom;
  grids_.z_top = report_.resumed ? grid_top_from(request_.resume, fresh_top, log_) : fresh_top;
  grids_.z = CgGrid::with_spacing(cell0.z_bottom, grids_.z_top, out_.bin_width);
  grids_.y = CgGrid::with_spacing(0.0, cell0.width, out_.width_profiles.bin_width);
  grids_.map_y = CgGrid::with_spacing(0.0, cell0.width, out_.map.y_bin_width);
  grids_.map_z = CgGrid::with_spacing(cell0.z_bottom, grids_.z_top, out_.map.z_bin_width);
}

void CaseRun::open_records() {
  writer_.emplace(request_.target, request_.resolved_case, request_.seed);
  DemOutputWriter& writer = *writer_;
  // A resumed run starts its file with the records of the run so far (kept in the checkpoint),
  // when they were made with the same output settings; otherwise its file starts here.
  if (report_.resumed) {
    const H5File saved = H5File::open_read(request_.resume);
    const std::string differs = first_output_difference(read_stamped_case(saved), request_.resolved_case);
    if (differs.empty()) records_restored_ = writer.restore_records(saved);
    if (!records_restored_ && log_)
      *log_ << "granseg dem: warning: " << request_.resume
            << (differs.empty() ? " holds no records (written by an earlier granseg)"
                                : " was written with other output settings (" + differs + ")")
            << "; " << request_.target.string() << " holds the records from t = " << sim_->time() << " on\n";
  }
  // The run's own steady judgement sees the whole run: the restored records first.
  if (monitor_ && records_restored_) monitor_->restore(writer);
  writer.put("/run/threads", static_cast<std::int64_t>(sim_->threads()));
  writer.put("/run/dt", sim_->dt());
  writer.put("/run/collision_time", sim_->constants().collision_time);
  writer.put("/run/resumed_from", request_.resume);
  if (!records_restored_) writer.put("/run/first_step", sim_->step_count());
  if (!report_.resumed) {
    writer.put("/run/settle/time", report_.settle.time);
    writer.put("/run/settle/steps", report_.settle.steps);
    writer.put("/run/settle/converged", static_cast<std::int64_t>(report_.settle.converged));
  }
  if (out_.lammps_dump_interval > 0.0) dump_.emplace(dump_path_);
}

void CaseRun::start_displacements() {
  if (!out_.displacements.enabled()) return;
  tracker_.emplace(CgGrid::with_spacing(frame_.cell.z_bottom, grids_.z_top, out_.displacements.bin_width),
                   out_.displacements.lags, out_.displacements.sample_interval);
  if (!report_.resumed) {
    writer_->put("/run/displacements_continued", std::int64_t{1});  // nothing to continue: as if continued
    return;
  }
  // The windows that straddle the checkpoint continue (and the sums since the last written
  // record), so the resumed run writes the sums of the uninterrupted one.
  const std::optional<DisplacementTrackerState> saved = read_displacement_tracker(H5File::open_read(request_.resume));
  const bool continued = saved && tracker_->same_settings(*saved);
  if (continued)
    tracker_->restore(*saved, request_.resume);
  else if (log_)
    *log_ << "granseg dem: warning: " << request_.resume
          << (saved ? " holds displacement windows of other bins, lags or sample interval"
                    : " holds no displacement windows (written by an earlier granseg or without displacement output)")
          << "; displacement windows restart at t = " << sim_->time() << "\n";
  writer_->put("/run/displacements_continued", static_cast<std::int64_t>(continued));
}

void CaseRun::start_schedules() {
  const double dt = sim_->dt();
  scalars_ = {out_.scalar_interval, dt};
  profiles_ = {out_.profiles.enabled() ? out_.profiles.interval : 0.0, dt};
  width_ = {out_.width_profiles.enabled() ? out_.width_profiles.interval : 0.0, dt};
  map_ = {out_.map.enabled() ? out_.map.interval : 0.0, dt};
  snapshots_ = {out_.snapshots.interval, dt};
  samples_ = {tracker_ ? out_.displacements.sample_interval : 0.0, dt};
  sums_ = {tracker_ ? out_.displacements.interval : 0.0, dt};
  checkpoints_ = {out_.checkpoint_interval, dt};
  dumps_ = {out_.lammps_dump_interval, dt};
  const RunLength& run = request_.scene.run;
  steady_checks_ = {run.until_steady ? run.steady_check / std::abs(request_.scene.walls.velocity) : 0.0, dt};
  report_.first_step = sim_->step_count();
  for (OutputSchedule* s : frame_outputs_) {
    s->start_at(report_.first_step);
    if (records_restored_) s->passed(report_.first_step);  // the checkpoint holds this step's records
  }
  checkpoints_.start_at(report_.first_step);
  steady_checks_.start_at(report_.first_step + 1);
  end_step_ = static_cast<std::int64_t>(std::ceil(sim_->run_end_time() / dt - 1e-9));
  report_.end_time = sim_->run_end_time();

  particle_steps0_ = sim_->particle_steps();
  end_time_ = report_.end_time;
  const double fraction0 = end_time_ > 0.0 ? std::min(1.0, sim_->time() / end_time_) : 1.0;
  if (log_) progress_.emplace(*log_, log_ == &std::cerr && stderr_is_terminal(), out_.progress_seconds, fraction0);
  // Chunks short enough for a lively progress line and a prompt reaction to `stop`.
  chunk_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(0.5 / dt)));
  last_checkpoint_ = report_.resumed ? report_.first_step : -1;
  last_checkpoint_path_ = report_.resumed ? request_.resume : "";  // the resumed run's own until it saves one
}

ProgressSample CaseRun::progress_sample() const {
  return ProgressSample{sim_->time(), sim_->shear_displacement(), si_, sim_->particle_steps() - particle_steps0_,
                        end_time_ > 0.0 ? std::min(1.0, sim_->time() / end_time_) : 1.0};
}

void CaseRun::save_checkpoint() {
  sim_->save_checkpoint(checkpoint_, request_.resolved_case, [&](H5File& into) {
    into.write_scalar(grid_top_dataset, grids_.z_top);
    if (tracker_) write_displacement_tracker(into, tracker_->state());
    writer_->save_records(into);
  });
  last_checkpoint_ = sim_->step_count();
  last_checkpoint_path_ = checkpoint_;
}

void CaseRun::write_scalars(std::int64_t step, double t) {
  const CellScalars cs = compute_cell_scalars(frame_);
  si_ = cs.si;
  if (monitor_) monitor_->add_si(t, si_);
  auto named = named_scalars(cs);
  for (auto& force : wall_force_scalars(*sim_)) named.push_back(force);
  for (auto& overlap : overlap_scalars(*sim_)) named.push_back(overlap);
  writer_->write_scalars(step, t, named);
  if (log_) warn_overlap(*log_, *sim_, overlap_warnings_);
  sim_->reset_interval_watch();
}

void CaseRun::write_width_profile(std::int64_t step, double t) {
  const auto [lo, hi] = out_.width_profiles.z_range;
  const auto range = hi > lo ? std::make_pair(frame_.cell.z_bottom + lo, frame_.cell.z_bottom + hi)
                             : std::make_pair(frame_.cell.z_bottom, frame_.cell.z_top);
  writer_->write_profile("width_profiles",
                         coarse_grain_profile(frame_, CgAxis::y, grids_.y, out_.cg, out_.width_profiles.fields, range),
                         step, t);
}

// Every record due at `step` that needs the particles, from one frame.
void CaseRun::write_due_records(std::int64_t step) {
  bool need_frame = false;
  for (OutputSchedule* s : frame_outputs_) need_frame |= s->due(step);
  if (!need_frame) return;
  const bool contacts = (profiles_.due(step) && cg_needs_contacts(out_.profiles.fields)) ||
                        (width_.due(step) && cg_needs_contacts(out_.width_profiles.fields));
  sim_->fill_frame(frame_, contacts);
  const double t = frame_.time;
  if (scalars_.due(step)) write_scalars(step, t);
  if (profiles_.due(step)) {
    const CgProfile profile = coarse_grain_profile(frame_, CgAxis::z, grids_.z, out_.cg, out_.profiles.fields);
    if (monitor_) monitor_->add_profile(t, profile);
    writer_->write_profile("profiles", profile, step, t);
  }
  if (width_.due(step)) write_width_profile(step, t);
  if (map_.due(step))
    writer_->write_map(coarse_grain_map(frame_, grids_.map_y, grids_.map_z, out_.cg, out_.map.fields), step, t);
  if (snapshots_.due(step)) writer_->write_snapshot(frame_, out_.snapshots.walls);
  if (samples_.due(step) && !tracker_->sampled_at(step)) tracker_->sample(frame_);  // resumed: done before
  if (sums_.due(step) && step > report_.first_step) writer_->write_displacements(step, t, tracker_->take());
  if (dumps_.due(step)) dump_->write(frame_);
}

// The step to run to: the end of this chunk, or the next step something is due.
std::int64_t CaseRun::next_stop(std::int64_t step) const {
  std::int64_t next = std::min(end_step_, step + chunk_);
  for (const OutputSchedule* s : frame_outputs_)
    if (s->enabled()) next = std::min(next, s->next_step());
  if (checkpoints_.enabled()) next = std::min(next, checkpoints_.next_step());
  if (steady_checks_.enabled()) next = std::min(next, steady_checks_.next_step());
  return next;
}

// Shears to the end of the run, until steady, until `stop` or until the engine turns unstable
// (unstable_ says why).
void CaseRun::shear() {
  while (true) {
    const std::int64_t step = sim_->step_count();
    write_due_records(step);
    if (checkpoints_.due(step) && last_checkpoint_ != step) save_checkpoint();
    for (OutputSchedule* s : frame_outputs_) s->passed(step);
    checkpoints_.passed(step);
    if (step >= end_step_) return;
    if (steady_checks_.due(step)) {
      steady_checks_.passed(step);
      if (monitor_->assess().steady) {
        report_.stopped_steady = true;
        return;
      }
    }
    if (request_.stop && request_.stop->load()) {
      report_.interrupted = true;
      return;
    }
    const std::int64_t next = next_stop(step);
    try {
      sim_->step(next - step);
    } catch (const RunError& e) {
      unstable_ = e.what();  // the state is broken: no checkpoint of it, no record at this step
      return;
    }
    if (progress_) progress_->update(progress_sample());
  }
}

std::string CaseRun::checkpoint_kept() const {
  return last_checkpoint_ >= 0 ? "; the last checkpoint " + last_checkpoint_path_ + " (step " +
                                     std::to_string(last_checkpoint_) + ") is intact"
                               : "; no checkpoint was written yet";
}

// The records written so far are kept, in a file marked incomplete, beside the last checkpoint
// (written before the instability, so intact).
void CaseRun::fail_unstable() {
  DemOutputWriter& writer = *writer_;
  writer.put("/run/end_step", sim_->step_count());
  writer.put("/run/particle_steps", sim_->step_count() * static_cast<std::int64_t>(sim_->state().size()));
  writer.put("/run/interrupted", std::int64_t{0});
  writer.put("/run/complete", std::int64_t{0});
  writer.put("/run/stop_reason", unstable_);
  put_overlap_summary(writer, sim_->run_watch());
  writer.commit();
  throw RunError(unstable_ + "; the records up to there are in " + request_.target.string() +
                 " (marked incomplete: /run/complete = 0, /run/stop_reason)" + checkpoint_kept());
}

void CaseRun::close_shearing() {
  // The checkpoint first: it keeps the sums since the last record, which a continuation writes
  // in its next record, as the uninterrupted run does.
  if (last_checkpoint_ != sim_->step_count()) save_checkpoint();
  // Windows sampled since the last write would otherwise be lost to this file.
  if (tracker_ && sums_.enabled()) {
    DisplacementSums rest = tracker_->take();
    double windows = 0.0;
    for (double c : rest.count) windows += c;
    if (windows > 0.0) writer_->write_displacements(sim_->step_count(), sim_->time(), rest);
  }
}

void CaseRun::finish(const Stopwatch& wall) {
  report_.wall_seconds = wall.seconds();
  report_.end_step = sim_->step_count();
  report_.end_time = sim_->time();  // earlier than the run length when stopped as steady or interrupted
  report_.particle_steps = sim_->particle_steps() - particle_steps0_;
  if (progress_) progress_->finish(progress_sample());
  DemOutputWriter& writer = *writer_;
  writer.put("/run/end_step", report_.end_step);
  // Of the whole shearing phase (every step moves every sphere), resumed or not.
  writer.put("/run/particle_steps", report_.end_step * static_cast<std::int64_t>(sim_->state().size()));
  writer.put("/run/interrupted", static_cast<std::int64_t>(report_.interrupted));
  writer.put("/run/complete", static_cast<std::int64_t>(!report_.interrupted));
  writer.put("/run/stop_reason", std::string(report_.interrupted ? "interrupted" : ""));
  writer.put("/run/stopped_steady", static_cast<std::int64_t>(report_.stopped_steady));
  put_overlap_summary(writer, sim_->run_watch());
  if (monitor_) monitor_->write(writer);
  writer.commit();
  if (dump_) dump_->commit();
  if (log_) {
    const OverlapWatch& w = sim_->run_watch();
    *log_ << "granseg dem: largest overlap " << 100.0 * w.largest << " % of the smaller diameter (step " << w.step
          << "); " << w.steps_above_warning << " of " << w.steps << " steps above the warning level "
          << 100.0 * sim_->config().stability.overlap_warning << " %\n";
    *log_ << "granseg dem: wrote " << request_.target.string() << " (checkpoint " << checkpoint_ << ")\n";
  }
}

DemRunReport CaseRun::run() {
  // Files a killed run left under temporary names (AtomicOutput) are of no use: what it had
  // finished is in its last checkpoint.
  for (const std::string& path : {request_.target.string(), checkpoint_, dump_path_}) remove_stale_partials(path, log_);
  check_resume();
  // The run's own steady judgement needs the SI scalars and C_L profiles; a resumed run judges
  // the whole run (its restored records first).
  const bool monitored = out_.scalar_interval > 0.0 && out_.profiles.enabled() &&
                         out_.profiles.fields.test(static_cast<std::size_t>(CgField::c));
  if (request_.scene.run.until_steady && !monitored)
    throw InputError(
        "/dem/run/until_steady: needs scalar output (/dem/output/scalars/interval > 0) and C_L profiles "
        "(/dem/output/profiles with field c)");
  if (monitored) monitor_.emplace(request_.scene.walls.velocity);
  start_simulation();
  make_grids();
  open_records();
  start_displacements();
  start_schedules();
  const Stopwatch wall;
  try {
    shear();
    if (!unstable_.empty()) fail_unstable();
    close_shearing();
  } catch (const RunError& e) {
    if (!unstable_.empty()) throw;
    throw RunError(std::string(e.what()) + checkpoint_kept() + "; no output file was written");
  }
  finish(wall);
  return report_;
}

}  // namespace

DemRunReport run_dem_case(const DemRunRequest& request) { return CaseRun(request).run(); }

}  // namespace granseg::dem
