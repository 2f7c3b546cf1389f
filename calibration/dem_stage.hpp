#pragma once
// Stage 1 of the pipeline: one DEM realisation of the case, with the profile fields the
// calibration reads switched on.
#include "common/json_input.hpp"
#include "dem/dem_run.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

#include <atomic>
#include <cstdint>
#include <filesystem>

namespace granseg::calibration {

// The stage reports what the DEM run reported; the report's DEM line reads its settle,
// particle_steps, flowing, end_time and threads.
using DemStageReport = dem::DemRunReport;

// Builds, settles and shears the scene, writing the DEM output (profiles of every field the
// calibration needs, scalars, displacement sums, snapshots) to `target` atomically. Progress
// lines go to stderr. When `stop` becomes true the DEM stops at its next chunk and this throws
// RunError("interrupted ..."). A checkpoint of `target`'s name left in the report folder of a
// killed run of the same report is taken over (see dem_stage.cpp).
DemStageReport run_dem_stage(const dem::SceneConfig& scene, dem::DemOutputConfig output, const Json& resolved_case,
                             std::uint64_t seed, const std::filesystem::path& target,
                             const std::atomic<bool>* stop = nullptr);

}  // namespace granseg::calibration
