#include "dem/cg_map_series.hpp"

#include "common/errors.hpp"

#include <cmath>
#include <string>

namespace granseg::dem {

std::pair<CgGrid, CgGrid> map_grids(const CellGeometry& cell, double y_bin_width, double z_bin_width) {
  if (!(cell.width > 0.0) || !(cell.z_top > cell.z_bottom))
    throw InputError("y-z map: the cell has no width or no height");
  if (!(y_bin_width > 0.0) || !(z_bin_width > 0.0))
    throw InputError("y-z map: bin widths must be positive, got " + std::to_string(y_bin_width) + " and " +
                     std::to_string(z_bin_width));
  return {CgGrid::with_spacing(0.0, cell.width, y_bin_width),
          CgGrid::with_spacing(cell.z_bottom, cell.z_top, z_bin_width)};
}

ConcentrationMapSeries concentration_map_series(const std::vector<Frame>& frames, const CgGrid& y, const CgGrid& z,
                                                const CgSettings& settings) {
  if (frames.empty()) throw InputError("y-z maps: no frames");
  ConcentrationMapSeries out;
  out.y = y;
  out.z = z;
  CgFieldSet fields;
  fields.set(static_cast<std::size_t>(CgField::c));
  fields.set(static_cast<std::size_t>(CgField::rho));
  const CellGeometry& first = frames.front().cell;
  for (std::size_t t = 0; t < frames.size(); ++t) {
    const CellGeometry& cell = frames[t].cell;
    if (std::abs(cell.length_x - first.length_x) > 1e-9 * first.length_x ||
        std::abs(cell.width - first.width) > 1e-9 * first.width)
      throw InputError("y-z maps: frame " + std::to_string(t) + " (t = " + std::to_string(frames[t].time) +
                       ") has a cell of " + std::to_string(cell.length_x) + " x " + std::to_string(cell.width) +
                       ", the first " + std::to_string(first.length_x) + " x " + std::to_string(first.width));
    const CgMap map = coarse_grain_map(frames[t], y, z, settings, fields);
    out.times.push_back(frames[t].time);
    out.c.insert(out.c.end(), map[CgField::c].begin(), map[CgField::c].end());
    out.rho.insert(out.rho.end(), map[CgField::rho].begin(), map[CgField::rho].end());
  }
  return out;
}

AveragedMap average_maps(const ConcentrationMapSeries& series, std::size_t first, std::size_t last) {
  if (first >= last || last > series.records())
    throw InputError("y-z maps: the window [" + std::to_string(first) + ", " + std::to_string(last) +
                     ") is empty or outside the " + std::to_string(series.records()) + " records");
  const std::size_t cells = series.cells();
  AveragedMap out;
  out.c.assign(cells, 0.0);
  out.rho.assign(cells, 0.0);
  std::vector<double> rho_L(cells, 0.0);
  for (std::size_t t = first; t < last; ++t)
    for (std::size_t b = 0; b < cells; ++b) {
      out.rho[b] += series.rho[t * cells + b];
      rho_L[b] += series.rho[t * cells + b] * series.c[t * cells + b];
    }
  const double frames = static_cast<double>(last - first);
  for (std::size_t b = 0; b < cells; ++b) {
    out.c[b] = out.rho[b] > 1e-12 ? rho_L[b] / out.rho[b] : 0.0;
    out.rho[b] /= frames;
  }
  return out;
}

}  // namespace granseg::dem
