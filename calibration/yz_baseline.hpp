#pragma once
// Horizontal segregation from the DEM's y-z maps of C_L (dem/cg_map_series.hpp). Packing next to
// a flat side wall layers the grains even in a mixed bed, so a map of C_L across the width shows
// structure at t = 0 that is not segregation; what segregation made is the time-averaged map
// minus the map of the start (the baseline: the first snapshot, or the first few).
//
// The wall enrichment: small grains at the side walls, as C_S = 1 - C_L averaged (mass-weighted)
// over the wall bands (cells whose centre lies within `wall_band` of y = 0 or y = W) minus the
// same over the interior (the other cells), within an optional z range. It is measured on the
// window's average map and on the baseline's, and the result is their difference. Its error:
//   window   the block average: the window split into `blocks` contiguous blocks, each block's
//            enrichment measured on its own averaged map, error = sd(blocks) / sqrt(blocks);
//   baseline the frame-to-frame scatter of the window's single-frame enrichments over
//            sqrt(baseline frames) (the baseline is too short to block itself);
// added in quadrature. The difference map gets the same two errors cell by cell.
#include "common/json_input.hpp"
#include "dem/cg_map_series.hpp"

#include <optional>
#include <utility>
#include <vector>

namespace granseg::calibration {

struct YzBaselineSettings {
  std::size_t baseline_records = 1;                  // records [0, baseline_records) form the baseline
  std::size_t window_first = 1;                      // the averaging window [window_first, window_last)
  std::size_t window_last = 0;                       // 0: to the last record
  std::size_t blocks = 5;                            // for the block-average errors
  double wall_band = 2.0;                            // d_S from each side wall
  std::optional<std::pair<double, double>> z_range;  // DEM z; default the whole map
};

struct YzMapDifference {
  dem::CgGrid y, z;
  // [y][z] row-major
  std::vector<double> baseline, window, difference, difference_error;
};

struct WallEnrichment {
  double window = 0.0, window_error = 0.0;      // C_S(walls) - C_S(interior) of the window
  double baseline = 0.0, baseline_error = 0.0;  // the same of the baseline
  double enrichment = 0.0, error = 0.0;         // window - baseline
  std::size_t blocks = 0;
  Json to_json() const;
};

// InputError for a baseline or window outside the records, a window shorter than 2 blocks of one
// frame, fewer than 2 blocks, or a wall band that leaves no interior.
YzMapDifference subtract_baseline(const dem::ConcentrationMapSeries& series, const YzBaselineSettings& settings);
WallEnrichment wall_enrichment(const dem::ConcentrationMapSeries& series, const YzBaselineSettings& settings);

}  // namespace granseg::calibration
