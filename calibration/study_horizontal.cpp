#include "calibration/study_horizontal.hpp"

#include "common/h5file.hpp"
#include "dem/cg_map_series.hpp"
#include "dem/dem_output.hpp"

#include <algorithm>

namespace granseg::calibration {

MixtureHorizontal measure_horizontal(const std::string& dem_path, const std::string& shown_as) {
  MixtureHorizontal out;
  // A file written without snapshots (dem/output/snapshots/interval 0) has no maps to give; that
  // is a missing measurement of the study, not a failure of it. A damaged file still throws.
  if (!H5File::open_read(dem_path).exists("/particles/flowing/position")) {
    out.reason =
        shown_as + " holds no particle snapshots (dem/output/snapshots/interval was 0); the y-z maps need them";
    return out;
  }
  const std::vector<dem::Frame> frames = dem::read_snapshots(dem_path);
  out.snapshots = frames.size();
  if (frames.size() < 3) {
    out.reason = shown_as + " holds " + std::to_string(frames.size()) +
                 " particle snapshot(s); the y-z maps need the start and at least 2 more";
    return out;
  }
  const auto [y, z] = dem::map_grids(frames.front().cell, study_map_bin, study_map_bin);
  dem::CgSettings cg;
  cg.width = study_map_kernel_width;
  const dem::ConcentrationMapSeries series = dem::concentration_map_series(frames, y, z, cg);
  out.settings.baseline_records = 1;
  out.settings.window_first = 1;
  out.settings.window_last = 0;
  out.settings.blocks = std::min(study_map_blocks, frames.size() - 1);
  out.map = subtract_baseline(series, out.settings);
  out.wall = wall_enrichment(series, out.settings);
  out.measured = true;
  return out;
}

}  // namespace granseg::calibration
