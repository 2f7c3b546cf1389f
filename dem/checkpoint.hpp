#pragma once
// What a checkpoint file holds beside the engine's state (Simulation::save_checkpoint): the
// run loop's own state, which a resumed run needs to continue its outputs exactly. Written into
// the checkpoint before it is committed (the `extra` writer of save_checkpoint), so a checkpoint
// is complete or absent. Checkpoints written before a part existed are read without it.
#include "common/h5file.hpp"
#include "dem/observables.hpp"

#include <optional>
#include <string>

namespace granseg::dem {

// The displacement tracker (ids, species, z history, running sums, samples seen), under
// /granseg_dem_output/displacement_tracker.
void write_displacement_tracker(H5File& file, const DisplacementTrackerState& state);
// std::nullopt when the checkpoint holds no tracker (an older checkpoint, or a run without
// displacement output); InputError naming the file and dataset when it holds a broken one.
std::optional<DisplacementTrackerState> read_displacement_tracker(const H5File& file);

}  // namespace granseg::dem
