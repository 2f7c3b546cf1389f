#include "calibration/dump_import.hpp"

#include "calibration/diffusion_fit.hpp"
#include "calibration/frame_bed.hpp"
#include "common/errors.hpp"
#include "continuum/closures.hpp"
#include "dem/dem_output.hpp"
#include "dem/observables.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::calibration {

namespace {

using dem::CgField;

// Every field a frame gives without contact forces; p and I are formed from the hydrostatic
// pressure instead.
dem::CgFieldSet frame_fields() {
  dem::CgFieldSet fields;
  for (const auto& info : dem::cg_field_table())
    if (!info.needs_contacts && info.field != CgField::p && info.field != CgField::I)
      fields.set(static_cast<std::size_t>(info.field));
  return fields;
}

// The pairs of `frames` that end on frame `end`, one per lag that fits, binned by the height at
// their origin (displacement_sums of frame_bed.hpp, restricted to one end frame).
dem::DisplacementSums sums_ending_at(const std::vector<dem::Frame>& frames, std::size_t end,
                                     const std::vector<int>& lags, const dem::CgGrid& bins, double interval) {
  dem::DisplacementSums sums = dem::DisplacementSums::zero(lags, interval, bins);
  const double width = bins.spacing();
  for (std::size_t l = 0; l < lags.size(); ++l) {
    const auto lag = static_cast<std::size_t>(lags[l]);
    if (lag > end) continue;
    const dem::Frame& a = frames[end - lag];
    const dem::Frame& b = frames[end];
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a.species[i] == dem::Species::wall) continue;
      const double u = (a.z[i] - bins.lo) / width;
      if (u < 0.0 || u >= static_cast<double>(bins.bins)) continue;
      const int species = a.species[i] == dem::Species::large ? 1 : 0;
      const std::size_t at = sums.index(species, l, static_cast<std::size_t>(u));
      const double dz = b.z[i] - a.z[i];
      sums.count[at] += 1.0;
      sums.sum_dz[at] += dz;
      sums.sum_dz2[at] += dz * dz;
    }
  }
  return sums;
}

}  // namespace

DumpImportSummary import_frames(const std::vector<dem::Frame>& frames, const Json& resolved_case, std::uint64_t seed,
                                const DumpImportSettings& s, const std::filesystem::path& target) {
  if (frames.size() < 3)
    throw InputError(s.source + ": " + std::to_string(frames.size()) +
                     " frames; a DEM file needs at least 3 profile records (write the dump more often or run longer)");
  check_frame_series(frames, s.source);
  if (s.snapshot_every < 1) throw InputError("the snapshot interval must be at least 1 frame");
  const dem::CellGeometry& cell = frames.front().cell;
  if (!(cell.z_top > cell.z_bottom)) throw InputError(s.source + ": the cell has no height (z_top <= z_bottom)");
  const dem::CgGrid grid = dem::CgGrid::with_spacing(cell.z_bottom, cell.z_top, s.bin_width);
  const auto disp_bins = static_cast<std::size_t>(std::ceil((cell.z_top - cell.z_bottom) / s.diffusion_bin_width));
  const dem::CgGrid disp_grid{cell.z_bottom, cell.z_bottom + static_cast<double>(disp_bins) * s.diffusion_bin_width,
                              disp_bins};
  DumpImportSummary summary;
  summary.frames = frames.size();
  for (int lag : {1, 2, 4, 8, 16})
    if (static_cast<std::size_t>(lag) < frames.size()) summary.lags.push_back(lag);
  const double interval = (frames.back().time - frames.front().time) / static_cast<double>(frames.size() - 1);

  dem::DemOutputWriter writer(target, resolved_case, seed);
  writer.put("/run/source", s.source);
  writer.put("/run/frames", static_cast<std::int64_t>(frames.size()));
  const dem::CgFieldSet fields = frame_fields();
  const double load = top_load(frames.front(), s.gravity);  // the flowing weight, as bed_from_frames
  const auto p_index = static_cast<std::size_t>(CgField::p), I_index = static_cast<std::size_t>(CgField::I);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const dem::Frame& frame = frames[k];
    dem::CgProfile profile = dem::coarse_grain_profile(frame, dem::CgAxis::z, grid, s.cg, fields);
    auto& c = profile.values[static_cast<std::size_t>(CgField::c)];
    for (double& v : c) v = std::clamp(v, 0.0, 1.0);
    const std::vector<double>& rho = profile[CgField::rho];
    const std::vector<double>& phi = profile[CgField::phi];
    const std::vector<double>& gdot = profile[CgField::shear_rate];
    std::vector<double> p = hydrostatic_pressure(rho, grid.spacing(), s.gravity, load);
    std::vector<double> I(grid.bins);
    for (std::size_t b = 0; b < grid.bins; ++b)
      I[b] = continuum::inertial_number(gdot[b], continuum::mixture_diameter(s.d_S, s.d_S * s.R, c[b]), p[b], phi[b],
                                        s.density);
    profile.fields.set(p_index);
    profile.fields.set(I_index);
    profile.values[p_index] = std::move(p);
    profile.values[I_index] = std::move(I);
    writer.write_profile("profiles", profile, frame.step, frame.time);
    dem::CellScalars scalars;
    try {
      scalars = dem::compute_cell_scalars(frame);
    } catch (const RunError& e) {  // a frame without one of the species: bad input, not a failed run
      throw InputError(s.source + ": frame " + std::to_string(k) + " (t = " + format_number(frame.time) +
                       "): " + e.what());
    }
    writer.write_scalars(frame.step, frame.time, dem::named_scalars(scalars));
    if (k > 0)
      writer.write_displacements(frame.step, frame.time, sums_ending_at(frames, k, summary.lags, disp_grid, interval));
    if (k % s.snapshot_every == 0) {
      writer.write_snapshot(frame, /*walls=*/false);
      ++summary.snapshots;
    }
  }
  writer.commit();
  return summary;
}

}  // namespace granseg::calibration
