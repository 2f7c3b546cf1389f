// The DEM output seen from the continuum: profiles cut to the bed (where grains are) and shifted
// so that z = 0 is the bottom of the bed, and the vertical diffusivity measured from the stored
// displacement sums. The diffusion part is an adapter: calibration::measure_diffusion works on
// particle frames, and the DEM stores the sums it needs instead.
#include "app/run_pipeline.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/provenance.hpp"
#include "dem/dem_output.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace granseg::app::pipeline {

namespace {

std::vector<double> cut_rows(const dem::ProfileSeries& s, std::size_t first, std::size_t count) {
  std::vector<double> out;
  out.reserve(s.step.size() * count);
  for (std::size_t r = 0; r < s.step.size(); ++r)
    for (std::size_t k = 0; k < count; ++k) out.push_back(s.value[r * s.bins() + first + k]);
  return out;
}

// Where the profile first / last reaches `level`, interpolated between bin centres.
double crossing(const std::vector<double>& z, const std::vector<double>& f, double level, bool from_top) {
  const std::size_t n = z.size();
  for (std::size_t s = 0; s + 1 < n; ++s) {
    const std::size_t a = from_top ? n - 1 - s : s, b = from_top ? a - 1 : a + 1;
    if (f[a] < level && f[b] >= level) return z[a] + (level - f[a]) / (f[b] - f[a]) * (z[b] - z[a]);
    if (f[a] >= level) return z[a];
  }
  throw RunError("the DEM solid-fraction profile never reaches " + std::to_string(level) + ": no bed found");
}

// D per bin from var(dz) = 2 D tau + b over the lags, with each species' mean displacement (its
// drift) removed before pooling.
calibration::DiffusionProfile diffusion_from_sums(const H5File& file, double z_offset, double fit_end_time) {
  calibration::DiffusionProfile out;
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
  if (dims.size() != 4 || dims[1] != 2 || dims[2] != L || dims[3] != nz)
    throw InputError(file.path() + ": " + base + "/count/value: shape disagrees with lags and z");
  const std::size_t frame = 2 * L * nz;
  std::vector<double> n(frame, 0.0), s1(frame, 0.0), s2(frame, 0.0);
  std::size_t used = 0;
  for (std::size_t r = 0; r < times.size(); ++r) {
    if (times[r] > fit_end_time * (1 + 1e-9) && used > 0) break;
    for (std::size_t k = 0; k < frame; ++k) {
      n[k] += count[r * frame + k];
      s1[k] += sum_dz[r * frame + k];
      s2[k] += sum_dz2[r * frame + k];
    }
    ++used;
  }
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
    calibration::FitResult fit;
    if (enough && y.size() >= 3) {
      fit = calibration::linear_fit(X, y, {}, {"D", "b"}, {"d_S^2 / sqrt(d_S/g)", "d_S^2"},
                                    "var(dz) = 2 D tau + b", {.may_vanish = {"b"}});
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

}  // namespace

std::vector<double> time_average(const std::vector<double>& field, std::size_t bins, std::size_t first,
                                 std::size_t last) {
  std::vector<double> mean(bins, 0.0);
  if (last <= first) return mean;
  for (std::size_t r = first; r < last; ++r)
    for (std::size_t k = 0; k < bins; ++k) mean[k] += field[r * bins + k];
  for (double& v : mean) v /= static_cast<double>(last - first);
  return mean;
}

BedData load_bed_data(const std::string& dem_path, const dem::SceneConfig& scene, const RunSettings& settings) {
  BedData bed;
  bed.R = scene.mixture.size_ratio;
  bed.d_S = dem::small_diameter();
  bed.U = scene.walls.velocity;
  const dem::ProfileSeries phi = dem::read_profile_series(dem_path, "profiles", "phi");
  if (phi.step.size() < 3)
    throw RunError(dem_path + ": " + std::to_string(phi.step.size()) +
                   " profile records; the comparison needs at least 3 (lengthen dem/run or shorten "
                   "dem/output/profiles/interval)");
  // The bed: where the run-averaged solid fraction exceeds a share of its peak.
  const auto mean_phi = time_average(phi.value, phi.bins(), 0, phi.step.size());
  const double peak = *std::max_element(mean_phi.begin(), mean_phi.end());
  const double z_lo = crossing(phi.coordinate, mean_phi, settings.bed_threshold * peak, false);
  const double z_hi = crossing(phi.coordinate, mean_phi, settings.bed_threshold * peak, true);
  if (!(z_hi > z_lo + 4 * bed.d_S)) throw RunError(dem_path + ": the bed is thinner than 4 d_S; nothing to compare");
  std::size_t first = 0, count = 0;
  for (std::size_t k = 0; k < phi.bins(); ++k) {
    if (phi.coordinate[k] < z_lo) first = k + 1;
    else if (phi.coordinate[k] <= z_hi) ++count;
  }
  bed.z_offset = z_lo;
  bed.H = z_hi - z_lo;
  for (std::size_t k = 0; k < count; ++k) bed.z.push_back(phi.coordinate[first + k] - z_lo);
  bed.times = phi.time;
  bed.phi = cut_rows(phi, first, count);
  const auto load = [&](const char* field, std::vector<double>& into) {
    const dem::ProfileSeries s = dem::read_profile_series(dem_path, "profiles", field);
    if (s.bins() != phi.bins() || s.step != phi.step)
      throw InputError(dem_path + ": profile \"" + field + "\" is not on the grid and steps of \"phi\"");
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

  const double fit_end = bed.times.front() + settings.fit_fraction * (bed.times.back() - bed.times.front());
  const H5File file = H5File::open_read(dem_path);
  bed.diffusion = diffusion_from_sums(file, z_lo, fit_end);

  std::ostringstream data;
  data.precision(17);
  for (double v : bed.times) data << v << ' ';
  for (double v : bed.c) data << v << ' ';
  for (double v : bed.vx) data << v << ' ';
  bed.data_hash = hash_text(data.str());
  return bed;
}

}  // namespace granseg::app::pipeline
