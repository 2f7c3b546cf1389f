#include "calibration/frame_bed.hpp"

#include "calibration/bed_calibration.hpp"
#include "common/errors.hpp"
#include "common/provenance.hpp"
#include "continuum/closures.hpp"
#include "dem/coarse_grain.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace granseg::calibration {

namespace {

using dem::CgField;

void check_frames(const std::vector<dem::Frame>& frames, const std::string& source) {
  if (frames.size() < 3)
    throw InputError(source + ": " + std::to_string(frames.size()) +
                     " frames; the inverse fits need at least 3 (write the dump more often or run longer)");
  check_frame_series(frames, source);
}

// The DEM's default displacement lags (1, 2, 4, 8, 16 samples) with the dump's interval as the
// sample interval, those shorter than the window.
std::vector<std::size_t> diffusion_lags(std::size_t frames) {
  std::vector<std::size_t> lags;
  for (std::size_t lag : {1, 2, 4, 8, 16})
    if (lag < frames) lags.push_back(lag);
  return lags;
}

}  // namespace

double top_load(const dem::Frame& frame, double gravity) {
  double flowing_mass = 0.0;
  for (std::size_t i = 0; i < frame.size(); ++i)
    if (frame.species[i] != dem::Species::wall) flowing_mass += frame.mass[i];
  return flowing_mass * gravity / (frame.cell.length_x * frame.cell.width);
}

std::vector<double> hydrostatic_pressure(const std::vector<double>& rho, double spacing, double gravity, double load) {
  std::vector<double> p(rho.size());
  double above = load;
  for (std::size_t b = rho.size(); b-- > 0;) {
    above += 0.5 * rho[b] * gravity * spacing;  // the bin's upper half lies above its centre
    p[b] = above;
    above += 0.5 * rho[b] * gravity * spacing;
  }
  return p;
}

FrameCoarseGraining frame_coarse_graining(const dem::Frame& first, const FrameSeriesSettings& scene,
                                          const dem::CgSettings& cg, const dem::CgFieldSet& fields) {
  const dem::CellGeometry& cell = first.cell;
  if (!(cell.z_top > cell.z_bottom)) throw InputError(scene.source + ": the cell has no height (z_top <= z_bottom)");
  return {dem::CgGrid::with_spacing(cell.z_bottom, cell.z_top, scene.bin_width), cg, fields, scene,
          top_load(first, scene.gravity)};
}

dem::CgProfile frame_profile(const dem::Frame& frame, const FrameCoarseGraining& how) {
  dem::CgProfile profile = dem::coarse_grain_profile(frame, dem::CgAxis::z, how.grid, how.cg, how.fields);
  auto& c = profile.values[static_cast<std::size_t>(CgField::c)];
  for (double& v : c) v = std::clamp(v, 0.0, 1.0);
  const std::vector<double>& phi = profile[CgField::phi];
  const std::vector<double>& gdot = profile[CgField::shear_rate];
  std::vector<double> p = hydrostatic_pressure(profile[CgField::rho], how.grid.spacing(), how.scene.gravity, how.load);
  std::vector<double> I(how.grid.bins);
  for (std::size_t b = 0; b < how.grid.bins; ++b)
    I[b] = continuum::inertial_number(gdot[b],
                                      continuum::mixture_diameter(how.scene.d_S, how.scene.d_S * how.scene.R, c[b]),
                                      p[b], phi[b], how.scene.density);
  for (CgField f : {CgField::p, CgField::I}) profile.fields.set(static_cast<std::size_t>(f));
  profile.values[static_cast<std::size_t>(CgField::p)] = std::move(p);
  profile.values[static_cast<std::size_t>(CgField::I)] = std::move(I);
  return profile;
}

void add_frame_pair(const dem::Frame& a, const dem::Frame& b, std::size_t lag_index, std::size_t lags,
                    const HeightBins& bins, DisplacementArrays sums) {
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a.species[i] == dem::Species::wall) continue;
    const double u = (a.z[i] - bins.z_lo) / bins.width;
    if (u < 0.0 || u >= static_cast<double>(bins.count)) continue;
    const std::size_t species = a.species[i] == dem::Species::large ? 1 : 0;
    const std::size_t at = (species * lags + lag_index) * bins.count + static_cast<std::size_t>(u);
    const double dz = b.z[i] - a.z[i];
    sums.count[at] += 1.0;
    sums.sum_dz[at] += dz;
    sums.sum_dz2[at] += dz * dz;
  }
}

StoredDisplacementSums displacement_sums(std::span<const dem::Frame> frames, const std::vector<std::size_t>& lags,
                                         double z_lo, double bin_width, std::size_t bins) {
  StoredDisplacementSums sums;
  if (frames.size() < 2) return sums;
  const double interval = (frames.back().time - frames.front().time) / static_cast<double>(frames.size() - 1);
  for (std::size_t b = 0; b < bins; ++b) sums.z.push_back(z_lo + (static_cast<double>(b) + 0.5) * bin_width);
  for (std::size_t lag : lags) sums.lag_time.push_back(static_cast<double>(lag) * interval);
  const std::size_t L = lags.size();
  sums.count.assign(2 * L * bins, 0.0);
  sums.sum_dz.assign(2 * L * bins, 0.0);
  sums.sum_dz2.assign(2 * L * bins, 0.0);
  for (std::size_t l = 0; l < L; ++l)
    for (std::size_t k = 0; k + lags[l] < frames.size(); ++k)
      add_frame_pair(frames[k], frames[k + lags[l]], l, L, {z_lo, bin_width, bins},
                     {sums.count, sums.sum_dz, sums.sum_dz2});
  sums.records = 1;
  return sums;
}

BedData bed_from_frames(const std::vector<dem::Frame>& frames, const FrameBedSettings& s, double fit_fraction) {
  check_frames(frames, s.source);
  const dem::CellGeometry& cell = frames.front().cell;
  dem::CgSettings cg;
  cg.width = s.kernel_width;
  dem::CgFieldSet fields;
  for (CgField f : {CgField::c, CgField::phi, CgField::rho, CgField::vx, CgField::shear_rate, CgField::T,
                    CgField::omega_L, CgField::omega_S})
    fields.set(static_cast<std::size_t>(f));
  const FrameCoarseGraining how = frame_coarse_graining(frames.front(), s, cg, fields);
  const dem::CgGrid& grid = how.grid;
  const std::size_t nb = grid.bins, nf = frames.size();
  std::vector<dem::CgProfile> profiles;
  profiles.reserve(nf);
  std::vector<double> mean_phi(nb, 0.0);
  for (const auto& frame : frames) {
    profiles.push_back(frame_profile(frame, how));
    for (std::size_t b = 0; b < nb; ++b) mean_phi[b] += profiles.back()[CgField::phi][b] / static_cast<double>(nf);
  }

  // The bed, as load_bed_profiles finds it in a granseg file.
  const std::vector<double> centres = grid.centres();
  const double peak = *std::max_element(mean_phi.begin(), mean_phi.end());
  if (!(peak > 0)) throw InputError(s.source + ": the frames hold no flowing particles: no bed found");
  const std::string what = s.source + ": the frames' mean phi";
  const double z_lo = bed_edge(what, centres, mean_phi, s.bed_threshold * peak, false);
  const double z_hi = bed_edge(what, centres, mean_phi, s.bed_threshold * peak, true);
  if (!(z_hi > z_lo + 4 * s.d_S)) throw InputError(s.source + ": the bed is thinner than 4 d_S; nothing to calibrate");
  BedData bed;
  bed.source = s.source;
  bed.R = s.R;
  bed.d_S = s.d_S;
  bed.U = cell.wall_velocity;
  bed.z_offset = z_lo;
  bed.H = z_hi - z_lo;
  std::vector<std::size_t> inside;
  for (std::size_t b = 0; b < nb; ++b)
    if (centres[b] >= z_lo && centres[b] <= z_hi) {
      inside.push_back(b);
      bed.z.push_back(centres[b] - z_lo);
    }

  std::ostringstream data;
  data.precision(17);
  for (std::size_t k = 0; k < nf; ++k) {
    const dem::CgProfile& pr = profiles[k];
    bed.times.push_back(frames[k].time);
    data << frames[k].time << ' ';
    for (std::size_t b : inside) {
      bed.c.push_back(pr[CgField::c][b]);
      bed.phi.push_back(pr[CgField::phi][b]);
      bed.vx.push_back(pr[CgField::vx][b]);
      bed.shear_rate.push_back(pr[CgField::shear_rate][b]);
      bed.T.push_back(pr[CgField::T][b]);
      bed.p.push_back(pr[CgField::p][b]);
      bed.I.push_back(pr[CgField::I][b]);
      bed.omega_L.push_back(pr[CgField::omega_L][b]);
      bed.omega_S.push_back(pr[CgField::omega_S][b]);
      data << pr[CgField::c][b] << ' ' << pr[CgField::vx][b] << ' ';
    }
  }
  bed.data_hash = hash_text(data.str());

  // The MSD over the fit window's frames, summed exactly as the DEM sums its displacements (per
  // species, lag and 1 d bin of the height at the window's start, every frame an origin) and
  // fitted by the same estimator (diffusion_from_sums), so a dump of a granseg run gives the
  // granseg file's D.
  const std::size_t window = fit_window_records(bed.times, fit_fraction);
  const std::vector<std::size_t> lags = diffusion_lags(window);
  if (lags.size() >= 3) {
    const auto bins = static_cast<std::size_t>(std::ceil((cell.z_top - cell.z_bottom) / s.diffusion_bin_width));
    const std::span<const dem::Frame> window_frames(frames.data(), window);
    bed.diffusion =
        diffusion_from_sums(displacement_sums(window_frames, lags, cell.z_bottom, s.diffusion_bin_width, bins), z_lo);
  }
  return bed;
}

}  // namespace granseg::calibration
