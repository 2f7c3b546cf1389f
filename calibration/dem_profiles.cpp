#include "calibration/dem_profiles.hpp"

#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/linear_interpolation.hpp"
#include "common/output_stamp.hpp"
#include "common/provenance.hpp"
#include "dem/dem_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace granseg::calibration {

namespace {

std::vector<double> cut_rows(const dem::ProfileSeries& s, std::size_t first, std::size_t count) {
  std::vector<double> out;
  out.reserve(s.step.size() * count);
  for (std::size_t r = 0; r < s.step.size(); ++r)
    for (std::size_t k = 0; k < count; ++k) out.push_back(s.value[r * s.bins() + first + k]);
  return out;
}

// A hand-made or damaged file must not carry a NaN into the fits (the DEM itself never writes one).
void require_finite_series(const std::string& path, const std::string& field, const dem::ProfileSeries& s) {
  for (std::size_t k = 0; k < s.coordinate.size(); ++k)
    if (!std::isfinite(s.coordinate[k]))
      throw InputError(path + ": /observables/profiles/z[" + std::to_string(k) + "] is not finite");
  for (std::size_t r = 0; r < s.time.size(); ++r)
    if (!std::isfinite(s.time[r]) || (r > 0 && !(s.time[r] > s.time[r - 1])))
      throw InputError(path + ": /observables/profiles/" + field + "/time[" + std::to_string(r) +
                       "]: times must be finite and increasing, got " + format_number(s.time[r]));
  for (std::size_t i = 0; i < s.value.size(); ++i)
    if (!std::isfinite(s.value[i]))
      throw InputError(path + ": /observables/profiles/" + field + "/value[" + std::to_string(i / s.bins()) + "][" +
                       std::to_string(i % s.bins()) + "] is not finite");
}

}  // namespace

StoredDisplacementSums read_displacement_sums(const std::string& dem_path, double fit_end_time) {
  StoredDisplacementSums out;
  const H5File file = H5File::open_read(dem_path);
  const std::string base = "/observables/displacements";
  if (!file.exists(base + "/count/value")) return out;
  const auto z = file.read_doubles(base + "/z");
  const auto lag_time = file.read_doubles(base + "/lag_time");
  const auto times = file.read_doubles(base + "/count/time");
  std::vector<std::size_t> dims;
  const auto count = file.read_doubles(base + "/count/value", &dims);
  const auto sum_dz = file.read_doubles(base + "/sum_dz/value");
  const auto sum_dz2 = file.read_doubles(base + "/sum_dz2/value");
  const std::size_t L = lag_time.size(), nz = z.size();
  if (dims.size() != 4 || dims[0] != times.size() || dims[1] != 2 || dims[2] != L || dims[3] != nz ||
      sum_dz.size() != count.size() || sum_dz2.size() != count.size())
    throw InputError(file.path() + ": " + base + "/count/value: shape disagrees with lags, z and the sums");
  const std::size_t frame = 2 * L * nz;
  std::vector<double> n(frame, 0.0), s1(frame, 0.0), s2(frame, 0.0);
  // Only sums written by the end of the fit window: each record holds the displacements since the
  // previous one, so a record written later (a paper case writes one every 2500 time units) mixes
  // held-out motion into the fit. No such record: no diffusion profile (the calibration then says
  // the MSD fit is missing and uses the published coefficient).
  std::size_t used = 0;
  for (std::size_t r = 0; r < times.size(); ++r) {
    if (times[r] > fit_end_time * (1 + 1e-9)) break;
    for (std::size_t k = 0; k < frame; ++k) {
      n[k] += count[r * frame + k];
      s1[k] += sum_dz[r * frame + k];
      s2[k] += sum_dz2[r * frame + k];
    }
    ++used;
  }
  if (used == 0) return out;
  for (std::size_t k = 0; k < frame; ++k)
    if (!std::isfinite(n[k]) || !std::isfinite(s1[k]) || !std::isfinite(s2[k]))
      throw InputError(file.path() + ": " + base + ": the displacement sums hold non-finite values");
  // The counts are whole numbers (the DEM adds 1 per displacement) and diffusion_from_sums takes
  // them as size_t: a damaged one (1.5e161 in a fuzzed file) would not convert.
  constexpr double max_count = 9007199254740992.0;  // 2^53: beyond it a double no longer counts by one
  for (std::size_t k = 0; k < frame; ++k)
    if (!(n[k] >= 0 && n[k] <= max_count && n[k] == std::floor(n[k])))
      throw InputError(file.path() + ": " + base + "/count/value: " + format_number(n[k]) +
                       " is not a count of displacements");
  out.z = z;
  out.lag_time = lag_time;
  out.count = std::move(n);
  out.sum_dz = std::move(s1);
  out.sum_dz2 = std::move(s2);
  out.records = used;
  return out;
}

// D per bin from var(dz) = 2 D tau + b over the lags, with each species' mean displacement (its
// drift) removed before pooling.
DiffusionProfile diffusion_from_sums(const StoredDisplacementSums& sums, double z_offset) {
  DiffusionProfile out;
  if (sums.empty()) return out;
  const std::vector<double>& z = sums.z;
  const std::vector<double>& lag_time = sums.lag_time;
  const std::vector<double>& n = sums.count;
  const std::vector<double>& s1 = sums.sum_dz;
  const std::vector<double>& s2 = sums.sum_dz2;
  const std::size_t L = lag_time.size(), nz = z.size();
  const std::size_t min_samples = 30;
  for (std::size_t b = 0; b < nz; ++b) {
    std::vector<double> X, y;
    std::size_t samples = 0;
    bool enough = true;
    double drift[2] = {0.0, 0.0};
    for (std::size_t l = 0; l < L; ++l) {
      double scatter = 0.0, total = 0.0;
      for (int sp = 0; sp < 2; ++sp) {
        const std::size_t k = (static_cast<std::size_t>(sp) * L + l) * nz + b;
        if (n[k] < 2) continue;
        scatter += s2[k] - s1[k] * s1[k] / n[k];
        total += n[k];
        if (l == 0) drift[sp] = s1[k] / n[k] / lag_time[0];
      }
      samples += static_cast<std::size_t>(total);
      if (total < static_cast<double>(min_samples)) {
        enough = false;
        continue;
      }
      X.push_back(2.0 * lag_time[l]);
      X.push_back(1.0);
      y.push_back(scatter / total);
    }
    out.z.push_back(z[b] - z_offset);
    out.drift_S.push_back(drift[0]);
    out.drift_L.push_back(drift[1]);
    out.samples.push_back(samples);
    FitResult fit;
    if (enough && y.size() >= 3) {
      fit = linear_fit(X, y, {}, {"D", "b"}, {"d_S^2 / sqrt(d_S/g)", "d_S^2"}, "var(dz) = 2 D tau + b",
                       {.may_vanish = {"b"}});
    } else {
      fit.model = "var(dz) = 2 D tau + b";
      fit.reason = "fewer than " + std::to_string(min_samples) + " displacements at some lag";
    }
    const bool ok = fit.identifiable && fit.size() == 2 && fit.value("D") > 0;
    out.identifiable.push_back(ok);
    out.D.push_back(ok ? fit.value("D") : 0.0);
    out.D_error.push_back(ok ? fit.error("D") : 0.0);
    out.fits.push_back(fit);
  }
  return out;
}

// Where the profile first / last reaches `level`, interpolated between bin centres.
double bed_edge(const std::string& what, const std::vector<double>& z, const std::vector<double>& f, double level,
                bool from_top) {
  const std::size_t n = z.size();
  for (std::size_t s = 0; s + 1 < n; ++s) {
    const std::size_t a = from_top ? n - 1 - s : s, b = from_top ? a - 1 : a + 1;
    if (f[a] < level && f[b] >= level) return z[a] + (level - f[a]) / (f[b] - f[a]) * (z[b] - z[a]);
    if (f[a] >= level) return z[a];
  }
  throw InputError(what + " never reaches " + format_number(level) + ": no bed found");
}

bool is_hdf5_file(const std::string& path) {
  static const char signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  // The superblock sits at 0, 512, 1024, 2048, ... (HDF5 file format, "Format Signature").
  for (std::streamoff offset = 0; offset + 8 <= size; offset = offset == 0 ? 512 : 2 * offset) {
    char head[8];
    in.seekg(offset);
    if (!in.read(head, 8)) return false;
    if (std::memcmp(head, signature, 8) == 0) return true;
  }
  return false;
}

StoredDemCase read_stored_dem_case(const std::string& dem_path) {
  const H5File file = H5File::open_read(dem_path);
  if (!file.exists("/h5md") || !file.exists("/parameters/case"))
    throw InputError(dem_path + ": not a granseg output (no /h5md or /parameters/case)");
  StoredDemCase out;
  out.resolved = read_stamped_case(file);
  if (!out.resolved.is_object() || !out.resolved.contains("dem") || !out.resolved["dem"].is_object())
    throw InputError(dem_path + ": /parameters/case has no dem block (not a DEM output)");
  try {
    Json scratch;
    out.scene = dem::parse_scene_config(JsonReader(out.resolved["dem"], "/dem", scratch));
  } catch (const InputError& e) {
    throw InputError(dem_path + ": /parameters/case: " + e.what());
  }
  if (file.exists("/parameters/seed")) out.seed = static_cast<std::uint64_t>(file.read_ints("/parameters/seed").at(0));
  if (file.exists("/parameters/case_hash")) out.case_hash = file.read_string("/parameters/case_hash");
  return out;
}

BedScene bed_scene(const dem::SceneConfig& scene) {
  return {scene.mixture.size_ratio, dem::small_diameter(), scene.walls.velocity};
}

std::vector<double> time_average(const std::vector<double>& field, std::size_t bins, std::size_t first,
                                 std::size_t last) {
  std::vector<double> mean(bins, 0.0);
  if (last <= first) return mean;
  for (std::size_t r = first; r < last; ++r)
    for (std::size_t k = 0; k < bins; ++k) mean[k] += field[r * bins + k];
  for (double& v : mean) v /= static_cast<double>(last - first);
  return mean;
}

std::vector<double> bed_profile_on_cells(const BedData& bed, std::size_t record, const std::vector<double>& centres) {
  const std::size_t nb = bed.bins();
  const std::vector<double> row(bed.c.begin() + static_cast<std::ptrdiff_t>(record * nb),
                                bed.c.begin() + static_cast<std::ptrdiff_t>((record + 1) * nb));
  std::vector<double> out;
  for (double z : centres) out.push_back(std::clamp(interpolate_clamped(bed.z, row, z), 0.0, 1.0));
  return out;
}

BedData load_bed_profiles(const std::string& dem_path, const BedScene& scene, double bed_threshold) {
  BedData bed;
  bed.source = dem_path;
  bed.R = scene.R;
  bed.d_S = scene.d_S;
  bed.U = scene.U;
  const dem::ProfileSeries phi = dem::read_profile_series(dem_path, "profiles", "phi");
  require_finite_series(dem_path, "phi", phi);
  if (phi.step.size() < 3)
    throw InputError(dem_path + ": /observables/profiles/phi: " + std::to_string(phi.step.size()) +
                     " profile records; the comparison needs at least 3 (lengthen dem/run or shorten "
                     "dem/output/profiles/interval)");
  if (phi.bins() < 2) throw InputError(dem_path + ": /observables/profiles/z: fewer than 2 bins");
  // The bed: where the run-averaged solid fraction exceeds a share of its peak.
  const auto mean_phi = time_average(phi.value, phi.bins(), 0, phi.step.size());
  const double peak = *std::max_element(mean_phi.begin(), mean_phi.end());
  if (!(peak > 0)) throw InputError(dem_path + ": /observables/profiles/phi is zero everywhere: no bed found");
  const double z_lo =
      bed_edge(dem_path + ": /observables/profiles/phi", phi.coordinate, mean_phi, bed_threshold * peak, false);
  const double z_hi =
      bed_edge(dem_path + ": /observables/profiles/phi", phi.coordinate, mean_phi, bed_threshold * peak, true);
  if (!(z_hi > z_lo + 4 * bed.d_S))
    throw InputError(dem_path + ": /observables/profiles/phi: the bed is thinner than 4 d_S; nothing to compare");
  std::size_t first = 0, count = 0;
  for (std::size_t k = 0; k < phi.bins(); ++k) {
    if (phi.coordinate[k] < z_lo)
      first = k + 1;
    else if (phi.coordinate[k] <= z_hi)
      ++count;
  }
  bed.z_offset = z_lo;
  bed.H = z_hi - z_lo;
  for (std::size_t k = 0; k < count; ++k) bed.z.push_back(phi.coordinate[first + k] - z_lo);
  bed.times = phi.time;
  bed.phi = cut_rows(phi, first, count);
  const auto load = [&](const char* field, std::vector<double>& into) {
    const dem::ProfileSeries s = dem::read_profile_series(dem_path, "profiles", field);
    if (s.bins() != phi.bins() || s.step != phi.step)
      throw InputError(dem_path + ": /observables/profiles/" + field + " is not on the grid and steps of \"phi\"");
    require_finite_series(dem_path, field, s);
    into = cut_rows(s, first, count);
  };
  load("c", bed.c);
  load("vx", bed.vx);
  load("shear_rate", bed.shear_rate);
  load("T", bed.T);
  load("p", bed.p);
  load("I", bed.I);
  load("omega_L", bed.omega_L);
  load("omega_S", bed.omega_S);
  for (std::size_t i = 0; i < bed.c.size(); ++i)
    if (bed.c[i] < -1e-9 || bed.c[i] > 1 + 1e-9)
      throw InputError(dem_path + ": /observables/profiles/c: value " + format_number(bed.c[i]) + " at record " +
                       std::to_string(i / count) + " lies outside [0, 1]");

  std::ostringstream data;
  data.precision(17);
  for (double v : bed.times) data << v << ' ';
  for (double v : bed.c) data << v << ' ';
  for (double v : bed.vx) data << v << ' ';
  bed.data_hash = hash_text(data.str());
  return bed;
}

BedData load_bed_data(const std::string& dem_path, const BedScene& scene, double bed_threshold, double fit_fraction) {
  BedData bed = load_bed_profiles(dem_path, scene, bed_threshold);
  const double fit_end = bed.times.front() + fit_fraction * (bed.times.back() - bed.times.front());
  bed.diffusion = diffusion_from_sums(read_displacement_sums(dem_path, fit_end), bed.z_offset);
  return bed;
}

}  // namespace granseg::calibration
