#pragma once
// Horizontal segregation of one study mixture, measured in its DEM file: the y-z map of C_L across
// the width with the start's map subtracted, and the small-grain enrichment at the flat side walls
// with its block error (yz_baseline.hpp). The maps are made from the file's particle snapshots
// (the stored /observables/map holds phi, not the density the mass weighting needs): the first
// snapshot is the baseline (the packing's own layering next to a flat wall, which is not
// segregation), the later ones the window.
#include "calibration/yz_baseline.hpp"

#include <string>

namespace granseg::calibration {

// What the study uses: 0.5 d bins and the Lucy kernel with a 1 d support, so that the smearing
// across a 2 d wall band's inner edge stays near 10 % (docs/study.md, "Limits").
inline constexpr double study_map_bin = 0.5;
inline constexpr double study_map_kernel_width = 1.0;
inline constexpr std::size_t study_map_blocks = 5;

struct MixtureHorizontal {
  bool measured = false;
  std::string reason;  // why not (measured false)
  YzBaselineSettings settings;
  YzMapDifference map;
  WallEnrichment wall;
  std::size_t snapshots = 0;
};

// The y-z map and the wall enrichment of the snapshots in `dem_path` (a granseg DEM file). A file
// with fewer than 3 snapshots (a baseline and a window of at least 2 blocks) is not measured, and
// says so; the window then has min(study_map_blocks, snapshots - 1) blocks.
// `shown_as` names the file in the reasons (the study reads a copy in its temporary folder).
MixtureHorizontal measure_horizontal(const std::string& dem_path, const std::string& shown_as);

}  // namespace granseg::calibration
