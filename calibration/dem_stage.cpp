// Stage 1 of the pipeline (calibration/pipeline.hpp): the DEM, through the DEM library's own run
// loop (the one behind `granseg dem`), with the profile fields the calibration reads switched on
// whatever the case's field list says. An interrupt stops the loop at its next chunk; the stage
// then fails, so the report folder (DEM output and checkpoint included) is removed as a whole.
// A `granseg run` killed outright (kill -9, a crash) leaves its temporary report folder behind
// (".REPORT.partial-PID-N"). The next run of the same report takes over the DEM checkpoints in
// it: a realisation whose checkpoint continues the same physics resumes from it (its output
// then holds the whole run, bit-identical to an uninterrupted one at the same thread count),
// and the folders are removed once the new report is in place (calibration/pipeline.cpp).
#include "calibration/dem_stage.hpp"
#include "common/errors.hpp"
#include "common/interrupt.hpp"
#include "dem/dem_run.hpp"

#include <signal.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace granseg::calibration {

namespace {

dem::CgFieldSet calibration_fields() {
  dem::CgFieldSet set;
  for (auto f : {dem::CgField::c, dem::CgField::phi, dem::CgField::vx, dem::CgField::shear_rate, dem::CgField::T,
                 dem::CgField::p, dem::CgField::I, dem::CgField::omega_L, dem::CgField::omega_S})
    set.set(static_cast<std::size_t>(f));
  return set;
}

// The checkpoint of `target`'s name in a report folder left by a killed run of the same report
// (a sibling ".REPORT.partial-PID-N" of a process that is gone), the one furthest on; "" if none
// continues this case's physics.
std::string abandoned_checkpoint(const std::filesystem::path& target, const Json& resolved_case) {
  namespace fs = std::filesystem;
  const fs::path dir = target.parent_path();
  const std::string own = dir.filename().string();
  const auto mark = own.find(".partial-");
  if (own.empty() || own[0] != '.' || mark == std::string::npos) return "";
  const std::string prefix = own.substr(0, mark + 9);
  std::string best;
  std::int64_t best_step = -1;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name == own || name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    const fs::path candidate = entry.path() / (target.filename().string() + ".checkpoint.h5");
    if (!fs::is_regular_file(candidate)) continue;
    try {
      const std::int64_t step = dem::checkpoint_step_if_continuing(candidate.string(), resolved_case);
      if (step > best_step) best = candidate.string(), best_step = step;
    } catch (const std::exception&) {
      // unreadable or of other physics: not taken over (removed with its folder later)
    }
  }
  return best;
}

}  // namespace

DemStageReport run_dem_stage(const dem::SceneConfig& scene, dem::DemOutputConfig output, const Json& resolved_case,
                             std::uint64_t seed, const std::filesystem::path& target, const std::atomic<bool>* stop) {
  if (output.profiles.interval <= 0.0) output.profiles.interval = 2.5;
  output.profiles.fields |= calibration_fields();
  dem::DemRunRequest request;
  request.scene = scene;
  request.output = output;
  request.resolved_case = resolved_case;
  request.seed = seed;
  request.target = target;
  request.log = &std::cerr;
  request.stop = stop;
  const std::string abandoned = abandoned_checkpoint(target, resolved_case);
  if (!abandoned.empty()) {
    // Copied into this run's folder: the abandoned folder goes once the report is in place.
    request.resume = target.string() + ".taken_over.checkpoint.h5";
    std::filesystem::copy_file(abandoned, request.resume, std::filesystem::copy_options::overwrite_existing);
    std::cerr << "granseg run: taking over " << abandoned << ", left by a run that was killed\n";
  }
  dem::DemRunReport run = dem::run_dem_case(request);
  if (!abandoned.empty()) std::filesystem::remove(request.resume);  // its state is in the new checkpoint
  if (run.interrupted)
    throw RunError("interrupted by " + interrupt_signal_name() + " during the DEM stage (at step " +
                   std::to_string(run.end_step) + "); no report folder was written");
  return run;
}

}  // namespace granseg::calibration
