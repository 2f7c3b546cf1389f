#pragma once
// LAMMPS dumps (any dem::Frame series) written as a granseg DEM file, so that every command that
// reads one (calibrate, compare --steady, study --dem, the steady-state analysis) reads a run that
// went to LAMMPS on a cluster exactly as it reads granseg's own. `granseg dem import-lammps`.
//
// What the file holds, record per frame:
//  - /parameters/case: the case the dumps are a run of (its scene is what calibration reads: R,
//    U, the walls), and /run/source naming the dumps;
//  - /observables/profiles: every field a frame gives without contact forces, coarse-grained on
//    the bins of frame_bed.hpp (bin_width from the bottom wall to the lid, Lucy kernel of
//    kernel_width), so that `calibrate imported.h5` and `calibrate DUMPS` see the same bed;
//    p is hydrostatic and I is formed from it (frame_bed.hpp: a dump has no contact forces),
//    and c is clamped to [0, 1] as the dump path clamps it;
//  - /observables/scalars: SI, COM_L, COM_S, energies (dem/observables.hpp);
//  - /observables/displacements: the vertical displacement sums of frame_bed.hpp's
//    displacement_sums, each pair (origin, origin + lag) added to the record of the frame it ends
//    on, so that a reader that adds the records up to the fit window's end takes the pairs inside
//    the window, as the dump path does; lags of 1, 2, 4, 8 and 16 frames (those shorter than the
//    series), bins of diffusion_bin_width from the bottom wall by the height at the origin;
//  - /particles: every snapshot_every-th frame (the first always), for the y-z maps.
// The file has no /steady verdict: its steady state is judged from its own records.
#include "calibration/frame_bed.hpp"
#include "common/json_input.hpp"
#include "dem/coarse_grain.hpp"
#include "dem/frame.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granseg::calibration {

// The scene's R, bins (the case's dem/output/bin_width), material and displacement bins
// (dem/output/displacements/bin_width) as FrameSeriesSettings; source names the dumps as
// /run/source records them.
struct DumpImportSettings : FrameSeriesSettings {
  dem::CgSettings cg;              // kernel and width (the case's dem/output)
  std::size_t snapshot_every = 1;  // >= 1
};

struct DumpImportSummary {
  std::size_t frames = 0, snapshots = 0;
  std::vector<int> lags;  // in frames
};

// Writes `frames` as a granseg DEM file at `target` (atomically: nothing under that name on an
// error). InputError for fewer than 3 frames, frames that hold other particles than the first,
// times that do not increase, a cell without height or a frame without both species.
DumpImportSummary import_frames(const std::vector<dem::Frame>& frames, const Json& resolved_case, std::uint64_t seed,
                                const DumpImportSettings& settings, const std::filesystem::path& target);

}  // namespace granseg::calibration
