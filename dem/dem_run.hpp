#pragma once
// The run loop of a DEM case: build (or resume) the shear cell, settle, shear to the end of the
// run, and at every due step compute and write what the `dem/output` block asks for: scalars,
// profiles, width profiles, y-z maps, snapshots, displacement sums, LAMMPS dump frames and
// checkpoints. `granseg dem` is a thin layer over run_dem_case(); `granseg run` can call it too.
//
// Sampling: output k of a series with interval dt_out falls on the first step at or after
// k * dt_out of the shearing time (as Simulation::advance_to_time rounds). The schedule depends
// only on the step number, so a resumed run samples exactly the steps an uninterrupted run does,
// and its values at those steps are bit-identical (same case, seed and thread count). So are the
// displacement sums: the checkpoint keeps the tracker's window history and the sums since the
// last record, so windows straddling the resume point are counted as without it. A run that ends
// writes those pending sums as a closing record; its continuation writes them again in its next
// record (an old checkpoint without the tracker restarts the windows, with a warning and
// /run/displacements_continued = 0).
//
// Crash safety: every checkpoint also carries the records written so far (time series,
// snapshots, grids, /run items; DemOutputWriter::save_records), written into the checkpoint
// before it is renamed into place, so a checkpoint is complete or absent and always matches its
// records. A resumed run (also one killed by kill -9 at any moment) puts them back and goes on
// from the step after the checkpoint's: its output holds the whole run, with the numbers of an
// uninterrupted run at the same thread count (only /run/resumed_from and the provenance differ).
// A checkpoint of other output settings, or of an earlier granseg, gives a file from the
// checkpoint on, with a warning. The physics of the case must be the checkpoint's (InputError
// naming the first differing key); /dem/run may be longer (a finished run is extended: the
// output holds the whole extended run), and /dem/threads, /dem/stability and /dem/output may
// differ. Temporary files of killed runs (".NAME.partial-PID-N" of a process that is gone)
// beside the output, checkpoint or dump are removed at the start. Not carried over: the LAMMPS
// dump frames before the checkpoint (a continuation's dump starts after it).
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

namespace granseg::dem {

struct DemRunRequest {
  SceneConfig scene;
  DemOutputConfig output;
  nlohmann::json resolved_case;  // stored in the output and in checkpoints
  std::uint64_t seed = 1;
  std::filesystem::path target;             // the HDF5 output
  std::string checkpoint;                   // empty: default_checkpoint_path(target) unless the case names one
  std::string lammps_dump;                  // empty: default_lammps_dump_path(target) unless the case names one
  std::string resume;                       // a checkpoint to continue from (empty: fresh run)
  std::ostream* log = nullptr;              // settling report, progress line, final message (nullptr: silent)
  const std::atomic<bool>* stop = nullptr;  // when set, the run stops cleanly at the next chunk
};

struct DemRunReport {
  SettleReport settle;  // empty when resumed
  bool resumed = false;
  bool interrupted = false;     // stopped through `stop`; output and checkpoint are complete up to here
  bool stopped_steady = false;  // run/until_steady: stopped once the run's own series was steady
  int threads = 1;
  std::size_t flowing = 0;
  std::int64_t first_step = 0;
  std::int64_t end_step = 0;
  std::int64_t particle_steps = 0;  // in this call, spheres x steps, walls included
  double end_time = 0.0;            // shearing time reached
  double wall_seconds = 0.0;        // of the shearing loop
  std::string checkpoint;           // where the last checkpoint is
};

std::string default_checkpoint_path(const std::filesystem::path& target);
std::string default_lammps_dump_path(const std::filesystem::path& target);

// Removes what killed runs left beside `target` under AtomicOutput's temporary names
// (".NAME.partial-PID-N"), when process PID is gone; `log` names each removal.
void remove_stale_partials(const std::filesystem::path& target, std::ostream* log);

// The shearing step of `checkpoint` when it continues the physics of `resolved_case` (same
// seed and dem block but for run, threads, stability and output), -1 otherwise; InputError when
// it is not a readable checkpoint.
std::int64_t checkpoint_step_if_continuing(const std::string& checkpoint, const nlohmann::json& resolved_case);

// Runs the case. RunError on instability or I/O failure, the message saying which checkpoint is
// intact. After an I/O failure no output file is created (AtomicOutput). After an instability
// (dem/simulation.hpp) the records written so far are committed, marked /run/complete = 0 with
// the reason in /run/stop_reason, and the error says so.
// Every scalar record also holds the overlap statistics: overlap_max (largest overlap / smaller
// diameter over the steps since the previous record), overlap_mean, overlap_contacts and
// overlap_count_{1,2,5}pct (the touching contacts at this step), overlap_warning_steps (steps
// since the previous record whose largest overlap passed /dem/stability/overlap_warning); and
// /run/overlap/{max,max_step,max_pair,steps,warning_steps} sum up the run.
DemRunReport run_dem_case(const DemRunRequest& request);

}  // namespace granseg::dem
