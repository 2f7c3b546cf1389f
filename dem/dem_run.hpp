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
// record, so a series continued across files is read from the continuation's file on (an old
// checkpoint without the tracker restarts the windows, with a warning and
// /run/displacements_continued = 0).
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
  std::filesystem::path target;  // the HDF5 output
  std::string checkpoint;        // empty: default_checkpoint_path(target) unless the case names one
  std::string lammps_dump;       // empty: default_lammps_dump_path(target) unless the case names one
  std::string resume;            // a checkpoint to continue from (empty: fresh run)
  std::ostream* log = nullptr;   // settling report, progress line, final message (nullptr: silent)
  const std::atomic<bool>* stop = nullptr;  // when set, the run stops cleanly at the next chunk
};

struct DemRunReport {
  SettleReport settle;  // empty when resumed
  bool resumed = false;
  bool interrupted = false;  // stopped through `stop`; output and checkpoint are complete up to here
  bool stopped_steady = false;  // run/until_steady: stopped once the run's own series was steady
  int threads = 1;
  std::size_t flowing = 0;
  std::int64_t first_step = 0;
  std::int64_t end_step = 0;
  std::int64_t particle_steps = 0;  // in this call, spheres x steps, walls included
  double end_time = 0.0;     // shearing time reached
  double wall_seconds = 0.0;  // of the shearing loop
  std::string checkpoint;     // where the last checkpoint is
};

std::string default_checkpoint_path(const std::filesystem::path& target);
std::string default_lammps_dump_path(const std::filesystem::path& target);

// Runs the case. RunError on instability or I/O failure: the output file is then not created
// (AtomicOutput), and the message says which checkpoint is intact.
DemRunReport run_dem_case(const DemRunRequest& request);

}  // namespace granseg::dem
