#include "calibration/dump_import.hpp"

#include "calibration/diffusion_fit.hpp"
#include "calibration/frame_bed.hpp"
#include "common/errors.hpp"
#include "dem/dem_output.hpp"
#include "dem/observables.hpp"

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
  for (std::size_t l = 0; l < lags.size(); ++l) {
    const auto lag = static_cast<std::size_t>(lags[l]);
    if (lag <= end)
      add_frame_pair(frames[end - lag], frames[end], l, lags.size(), {bins.lo, bins.spacing(), bins.bins},
                     {sums.count, sums.sum_dz, sums.sum_dz2});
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
  // The flowing weight loads the top, as in bed_from_frames.
  const FrameCoarseGraining how = frame_coarse_graining(frames.front(), s, s.cg, frame_fields());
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
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const dem::Frame& frame = frames[k];
    const dem::CgProfile profile = frame_profile(frame, how);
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
