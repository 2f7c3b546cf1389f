#include "calibration/yz_baseline.hpp"

#include "common/errors.hpp"

#include <cmath>
#include <string>

namespace granseg::calibration {

namespace {

struct Range {
  std::size_t first = 0, last = 0;
};

// The window, checked against the records and the block count.
Range checked_window(const dem::ConcentrationMapSeries& series, const YzBaselineSettings& s) {
  const std::size_t records = series.records();
  if (s.baseline_records < 1 || s.baseline_records > records)
    throw InputError("y-z maps: baseline_records " + std::to_string(s.baseline_records) + " outside 1.." +
                     std::to_string(records));
  const Range w{s.window_first, s.window_last == 0 ? records : s.window_last};
  if (w.first >= w.last || w.last > records)
    throw InputError("y-z maps: the window [" + std::to_string(w.first) + ", " + std::to_string(w.last) +
                     ") is empty or outside the " + std::to_string(records) + " records");
  if (s.blocks < 2 || s.blocks > w.last - w.first)
    throw InputError("y-z maps: " + std::to_string(s.blocks) + " blocks for a window of " +
                     std::to_string(w.last - w.first) + " records (need 2 or more blocks of at least one record)");
  if (!(s.wall_band > 0.0) || !(2.0 * s.wall_band < series.y.hi - series.y.lo))
    throw InputError("y-z maps: wall_band " + std::to_string(s.wall_band) + " leaves no interior in a width of " +
                     std::to_string(series.y.hi - series.y.lo));
  return w;
}

// Contiguous blocks of the window, the remainder spread over the first blocks.
std::vector<Range> blocks_of(const Range& w, std::size_t blocks) {
  std::vector<Range> out;
  const std::size_t n = w.last - w.first;
  std::size_t at = w.first;
  for (std::size_t k = 0; k < blocks; ++k) {
    const std::size_t size = n / blocks + (k < n % blocks ? 1 : 0);
    out.push_back({at, at + size});
    at += size;
  }
  return out;
}

double standard_deviation(const std::vector<double>& v) {
  double mean = 0.0;
  for (double x : v) mean += x / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

// C_S(walls) - C_S(interior) of one map, mass-weighted within the z range.
double enrichment_of(const dem::ConcentrationMapSeries& series, const std::vector<double>& c,
                     const std::vector<double>& rho, const YzBaselineSettings& s) {
  double band_mass = 0.0, band_small = 0.0, inner_mass = 0.0, inner_small = 0.0;
  const double width = series.y.hi - series.y.lo;
  for (std::size_t j = 0; j < series.y.bins; ++j) {
    const double y = series.y.centre(j) - series.y.lo;
    const bool band = y < s.wall_band || y > width - s.wall_band;
    for (std::size_t k = 0; k < series.z.bins; ++k) {
      const double z = series.z.centre(k);
      if (s.z_range && (z < s.z_range->first || z > s.z_range->second)) continue;
      const std::size_t b = j * series.z.bins + k;
      (band ? band_mass : inner_mass) += rho[b];
      (band ? band_small : inner_small) += rho[b] * (1.0 - c[b]);
    }
  }
  if (!(band_mass > 0.0) || !(inner_mass > 0.0))
    throw InputError("y-z maps: no grains in the wall bands or in the interior (wall_band, z_range)");
  return band_small / band_mass - inner_small / inner_mass;
}

std::vector<double> frame_row(const std::vector<double>& field, std::size_t t, std::size_t cells) {
  return {field.begin() + static_cast<std::ptrdiff_t>(t * cells),
          field.begin() + static_cast<std::ptrdiff_t>((t + 1) * cells)};
}

}  // namespace

YzMapDifference subtract_baseline(const dem::ConcentrationMapSeries& series, const YzBaselineSettings& settings) {
  const Range w = checked_window(series, settings);
  const std::size_t cells = series.cells();
  YzMapDifference out;
  out.y = series.y;
  out.z = series.z;
  const dem::AveragedMap base = dem::average_maps(series, 0, settings.baseline_records);
  const dem::AveragedMap window = dem::average_maps(series, w.first, w.last);
  out.baseline = base.c;
  out.window = window.c;
  std::vector<std::vector<double>> block_c;
  for (const Range& b : blocks_of(w, settings.blocks)) block_c.push_back(dem::average_maps(series, b.first, b.last).c);
  out.difference.assign(cells, 0.0);
  out.difference_error.assign(cells, 0.0);
  const double nb = static_cast<double>(settings.blocks);
  const double baseline_frames = static_cast<double>(settings.baseline_records);
  for (std::size_t b = 0; b < cells; ++b) {
    if (!(base.rho[b] > 1e-12) || !(window.rho[b] > 1e-12)) continue;  // no grains: no difference, no error
    out.difference[b] = window.c[b] - base.c[b];
    std::vector<double> blocks, frames;
    for (const auto& c : block_c) blocks.push_back(c[b]);
    for (std::size_t t = w.first; t < w.last; ++t) frames.push_back(series.c[t * cells + b]);
    const double window_error = standard_deviation(blocks) / std::sqrt(nb);
    const double baseline_error = standard_deviation(frames) / std::sqrt(baseline_frames);
    out.difference_error[b] = std::hypot(window_error, baseline_error);
  }
  return out;
}

WallEnrichment wall_enrichment(const dem::ConcentrationMapSeries& series, const YzBaselineSettings& settings) {
  const Range w = checked_window(series, settings);
  const std::size_t cells = series.cells();
  WallEnrichment out;
  out.blocks = settings.blocks;
  const dem::AveragedMap base = dem::average_maps(series, 0, settings.baseline_records);
  const dem::AveragedMap window = dem::average_maps(series, w.first, w.last);
  out.baseline = enrichment_of(series, base.c, base.rho, settings);
  out.window = enrichment_of(series, window.c, window.rho, settings);
  std::vector<double> blocks, frames;
  for (const Range& b : blocks_of(w, settings.blocks)) {
    const dem::AveragedMap m = dem::average_maps(series, b.first, b.last);
    blocks.push_back(enrichment_of(series, m.c, m.rho, settings));
  }
  for (std::size_t t = w.first; t < w.last; ++t)
    frames.push_back(enrichment_of(series, frame_row(series.c, t, cells), frame_row(series.rho, t, cells), settings));
  out.window_error = standard_deviation(blocks) / std::sqrt(static_cast<double>(settings.blocks));
  // frames holds at least `blocks` >= 2 values (checked_window)
  out.baseline_error = standard_deviation(frames) / std::sqrt(static_cast<double>(settings.baseline_records));
  out.enrichment = out.window - out.baseline;
  out.error = std::hypot(out.window_error, out.baseline_error);
  return out;
}

Json WallEnrichment::to_json() const {
  return {{"enrichment", enrichment}, {"error", error},
          {"window", window},         {"window_error", window_error},
          {"baseline", baseline},     {"baseline_error", baseline_error},
          {"blocks", blocks}};
}

}  // namespace granseg::calibration
