#include "calibration/dem_steady_state.hpp"

#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/linear_interpolation.hpp"
#include "continuum/model.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace granseg::calibration {

namespace {

// The bed's [times][z] fields that get a steady profile, by name.
std::vector<std::pair<const char*, const std::vector<double>*>> bed_fields(const BedData& bed) {
  return {{"c", &bed.c}, {"vx", &bed.vx}, {"shear_rate", &bed.shear_rate}, {"T", &bed.T}, {"phi", &bed.phi},
          {"p", &bed.p}, {"I", &bed.I}};
}

}  // namespace

const SteadyField& DemSteadyState::field(const std::string& name) const {
  for (const SteadyField& f : fields)
    if (f.name == name) return f;
  throw InputError("steady state: no field '" + name + "'");
}

double bed_segregation_index(const BedData& bed, std::size_t record) {
  // The bins are equal: unit widths (see continuum::segregation_index).
  const std::vector<double> unit_widths(bed.bins(), 1.0);
  return continuum::segregation_index(bed.z, unit_widths, bed.H, bed.c.data() + record * bed.bins()).SI;
}

DemSteadyState dem_steady_state(const BedData& bed, const SteadySettings& settings) {
  DemSteadyState s;
  s.H = bed.H;
  s.z = bed.z;
  for (std::size_t k = 0; k < bed.records(); ++k) {
    s.dx.push_back(bed.U * bed.times[k]);
    s.SI.push_back(bed_segregation_index(bed, k));
  }
  s.assessment = assess_steady(s.dx, s.SI, s.dx, bed.c, bed.bins(), settings);
  s.member_steady = {s.assessment.steady};
  s.verdict = "the bed's SI(dx) records";
  const std::size_t first = s.assessment.first;
  if (bed.records() - first < 2 * settings.batches) return s;  // too short to average: no fields
  for (const auto& [name, values] : bed_fields(bed)) {
    if (values->size() != bed.records() * bed.bins()) continue;  // not in this data set
    const ProfileMean pm = profile_batch_mean(*values, bed.bins(), first, bed.records(), settings.batches);
    s.fields.push_back({name, pm.mean, pm.standard_error});
  }
  return s;
}

double stored_steady_window_start(const std::string& dem_path) {
  const H5File file = H5File::open_read(dem_path);
  if (!file.exists("/steady/window_start")) return std::numeric_limits<double>::quiet_NaN();
  return file.read_doubles("/steady/window_start").at(0);
}

DemSteadyState dem_file_steady_state(const std::string& dem_path, const BedScene& scene, double bed_threshold) {
  SteadySettings settings;
  settings.window_start = stored_steady_window_start(dem_path);
  DemSteadyState s = dem_steady_state(load_bed_profiles(dem_path, scene, bed_threshold), settings);
  if (!std::isfinite(settings.window_start)) return s;
  // The run judged itself on its particle SI, sampled more often than the profiles: one verdict
  // per run, the DEM's; the bed's profiles are averaged over the same window.
  const H5File file = H5File::open_read(dem_path);
  const auto scalar = [&](const char* name) { return file.read_doubles(std::string("/steady/") + name).at(0); };
  SteadyAssessment& a = s.assessment;
  a.judged = !file.exists("/steady/judged") || file.read_ints("/steady/judged").at(0) == 1;
  a.steady = file.read_ints("/steady/steady").at(0) == 1;
  a.window_start = scalar("window_start");
  a.window_end = scalar("window_end");
  a.value = scalar("SI");
  a.value_error = scalar("SI_error");
  a.trend = scalar("trend");
  a.trend_error = scalar("trend_error");
  a.trend_ok = std::fabs(a.trend) <= settings.z * a.trend_error;
  a.profile_chi2 = scalar("profile_chi2");
  a.profiles_ok = a.profile_chi2 <= settings.z * settings.z;
  a.dx95_found = file.exists("/steady/dx95");
  a.dx95 = a.dx95_found ? scalar("dx95") : 0.0;
  a.dx95_error = a.dx95_found ? scalar("dx95_error") : 0.0;
  s.member_steady = {a.steady};
  s.verdict = "the DEM run's own (/steady in " + dem_path + ")";
  return s;
}

DemSteadyState combine_steady_states(const std::vector<DemSteadyState>& members) {
  if (members.empty()) throw InputError("steady state: no realisation to combine");
  if (members.size() == 1) return members.front();
  const DemSteadyState& first = members.front();
  DemSteadyState out = first;
  const std::size_t n = members.size();
  out.realisations = n;
  out.errors = n >= 3 ? "realisations" : "batch_means";
  out.member_steady.clear();
  bool all_steady = true, all_judged = true;
  double si = 0.0, si_var = 0.0, dx95 = 0.0, dx95_var = 0.0;
  std::vector<double> si_values, dx95_values;
  for (const DemSteadyState& m : members) {
    out.member_steady.push_back(m.assessment.steady);
    all_steady = all_steady && m.assessment.steady && m.assessment.dx95_found;
    all_judged = all_judged && m.assessment.judged;
    si_values.push_back(m.assessment.value);
    dx95_values.push_back(m.assessment.dx95);
    si += m.assessment.value / static_cast<double>(n);
    si_var += m.assessment.value_error * m.assessment.value_error;
    dx95 += m.assessment.dx95 / static_cast<double>(n);
    dx95_var += m.assessment.dx95_error * m.assessment.dx95_error;
  }
  const auto spread = [&](const std::vector<double>& v, double mean, double batch_var) {
    if (n < 3) return std::sqrt(batch_var) / static_cast<double>(n);
    double ss = 0.0;
    for (double x : v) ss += (x - mean) * (x - mean);
    return std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
  };
  out.assessment.steady = all_steady;
  out.assessment.judged = all_judged;
  out.assessment.value = si;
  out.assessment.value_error = spread(si_values, si, si_var);
  out.assessment.dx95 = dx95;
  out.assessment.dx95_error = spread(dx95_values, dx95, dx95_var);
  out.assessment.dx95_found = all_steady;
  for (SteadyField& f : out.fields) {
    std::vector<std::vector<double>> values;
    std::vector<double> batch_var(f.mean.size(), 0.0);
    for (const DemSteadyState& m : members) {
      const SteadyField* mf = nullptr;
      for (const SteadyField& g : m.fields)
        if (g.name == f.name) mf = &g;
      if (!mf) throw InputError("steady state: a realisation has no steady '" + f.name + "' profile");
      std::vector<double> on_grid(first.z.size()), se(first.z.size());
      for (std::size_t j = 0; j < first.z.size(); ++j) {
        on_grid[j] = interpolate_clamped(m.z, mf->mean, first.z[j]);
        se[j] = interpolate_clamped(m.z, mf->standard_error, first.z[j]);
        batch_var[j] += se[j] * se[j];
      }
      values.push_back(std::move(on_grid));
    }
    for (std::size_t j = 0; j < f.mean.size(); ++j) {
      std::vector<double> column;
      double mean = 0.0;
      for (const auto& v : values) {
        column.push_back(v[j]);
        mean += v[j] / static_cast<double>(n);
      }
      f.mean[j] = mean;
      f.standard_error[j] = spread(column, mean, batch_var[j]);
    }
  }
  return out;
}

}  // namespace granseg::calibration
