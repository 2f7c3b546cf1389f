// Stage 1 of `granseg run`: the DEM, through the DEM library's own run loop (the one behind
// `granseg dem`), with the profile fields the calibration reads switched on whatever the case's
// field list says. An interrupt stops the loop at its next chunk; the stage then fails, so the
// report folder (DEM output and checkpoint included) is removed as a whole.
#include "app/run_pipeline.hpp"
#include "common/errors.hpp"
#include "common/interrupt.hpp"
#include "dem/dem_run.hpp"

#include <iostream>

namespace granseg::app::pipeline {

namespace {

dem::CgFieldSet calibration_fields() {
  dem::CgFieldSet set;
  for (auto f : {dem::CgField::c, dem::CgField::phi, dem::CgField::vx, dem::CgField::shear_rate, dem::CgField::T,
                 dem::CgField::p, dem::CgField::I, dem::CgField::omega_L, dem::CgField::omega_S})
    set.set(static_cast<std::size_t>(f));
  return set;
}

}  // namespace

DemStageReport run_dem_stage(const dem::SceneConfig& scene, dem::DemOutputConfig output, const Json& resolved_case,
                             std::uint64_t seed, const std::filesystem::path& target,
                             const std::atomic<bool>* stop) {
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
  const dem::DemRunReport run = dem::run_dem_case(request);
  if (run.interrupted)
    throw RunError("interrupted by " + interrupt_signal_name() + " during the DEM stage (at step " +
                   std::to_string(run.end_step) + "); no report folder was written");
  DemStageReport report;
  report.settle = run.settle;
  report.particle_steps = run.particle_steps;
  report.flowing = run.flowing;
  report.end_time = run.end_time;
  report.threads = run.threads;
  return report;
}

}  // namespace granseg::app::pipeline
