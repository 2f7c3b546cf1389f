#include "calibration/comparison.hpp"

#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "continuum/model.hpp"
#include "continuum/output.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::calibration {

std::vector<std::pair<const char*, double>> scalar_scores(const LawComparison& law) {
  return {{"rms_last", law.rms_last},
          {"si_rms", law.si_rms},
          {"si_max", law.si_max},
          {"heldout_rms", law.heldout_rms},
          {"heldout_rms_free_run", law.heldout_rms_free},
          {"persistence_rms", law.persistence_rms},
          {"skill", law.skill},
          {"skill_free_run", law.skill_free},
          {"dSI_dem", law.dSI_dem},
          {"dSI_model", law.dSI_model},
          {"dSI_relative_error", law.dSI_error},
          {"dSI_dem_endpoints", law.dSI_dem_endpoints},
          {"dSI_model_endpoints", law.dSI_model_endpoints},
          {"aic_fit_window", law.aic},
          {"skill_standard_error", law.skill_se},
          {"dSI_dem_standard_error", law.dSI_dem_se},
          {"dSI_model_standard_error", law.dSI_model_se},
          {"dSI_relative_error_standard_error", law.dSI_error_se}};
}

namespace {

double rms_between(const double* a, const double* b, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(n));
}

// Least-squares line y = y_mean + slope (t - t_mean) through the records [first, last];
// y(k) gives the value of record k. slope is 0 when all times are equal (stt = 0).
struct Line {
  double t_mean = 0.0, y_mean = 0.0, slope = 0.0, stt = 0.0;
};

template <class Values>
Line fit_line(const std::vector<double>& t, std::size_t first, std::size_t last, Values y) {
  const double n = static_cast<double>(last - first + 1);
  Line line;
  for (std::size_t k = first; k <= last; ++k) {
    line.t_mean += t[k] / n;
    line.y_mean += y(k) / n;
  }
  double sty = 0.0;
  for (std::size_t k = first; k <= last; ++k) {
    line.stt += (t[k] - line.t_mean) * (t[k] - line.t_mean);
    sty += (t[k] - line.t_mean) * (y(k) - line.y_mean);
  }
  line.slope = line.stt > 0 ? sty / line.stt : 0.0;
  return line;
}
}  // namespace

double trend_change(const std::vector<double>& t, const std::vector<double>& y) {
  if (t.size() < 2 || t.size() != y.size())
    throw InputError("trend: need at least 2 points with one value each, got " + std::to_string(t.size()) + " times and " +
                     std::to_string(y.size()) + " values");
  const Line line = fit_line(t, 0, t.size() - 1, [&](std::size_t k) { return y[k]; });
  if (!(line.stt > 0)) throw InputError("trend: all times are equal");
  return line.slope * (t.back() - t.front());
}

double straight_line_residual_rms(const std::vector<double>& times, const std::vector<double>& c, std::size_t cells,
                                  std::size_t first, std::size_t last) {
  if (last <= first || last >= times.size() || c.size() != times.size() * cells || cells == 0)
    throw InputError("straight-line residual: records " + std::to_string(first) + ".." + std::to_string(last) +
                     " do not fit " + std::to_string(times.size()) + " records of " + std::to_string(cells) + " cells");
  const double n = static_cast<double>(last - first + 1);
  double sum = 0.0;
  for (std::size_t i = 0; i < cells; ++i) {
    const Line line = fit_line(times, first, last, [&](std::size_t k) { return c[k * cells + i]; });
    for (std::size_t k = first; k <= last; ++k) {
      const double e = c[k * cells + i] - line.y_mean - line.slope * (times[k] - line.t_mean);
      sum += e * e;
    }
  }
  return std::sqrt(sum / (n * static_cast<double>(cells)));
}

continuum::ContinuumResult predict(const continuum::ContinuumCase& spec, const BedData& bed, std::size_t from,
                                   std::size_t to) {
  continuum::ContinuumCase run = spec;
  const continuum::Grid grid = continuum::make_grid(run.grid, run.H);
  run.initial.kind = continuum::InitialSpec::Kind::cells;
  run.initial.cells = bed_profile_on_cells(bed, from, grid.centres);
  double mass = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) mass += grid.widths[i] * run.initial.cells[i];
  run.c_mean = std::clamp(mass / run.H, 1e-6, 1 - 1e-6);
  run.time.outputs.clear();
  for (std::size_t k = from + 1; k <= to; ++k) run.time.outputs.push_back(bed.times[k] - bed.times[from]);
  run.time.t_end = run.time.outputs.back();
  return continuum::solve_transient(run);
}

bool has_bottom_peak(const std::vector<double>& z, const std::vector<double>& c, double H) {
  // The seed paper's pattern: large grains kept near the bottom below a small-rich layer, with
  // large again above it. A monotone profile (the inverse start itself) is not a peak.
  std::size_t mid = 0, low = 0;
  while (mid < z.size() && z[mid] <= 0.5 * H) ++mid;
  while (low < z.size() && z[low] <= 0.25 * H) ++low;
  if (low < 2 || mid <= low || mid >= z.size()) return false;
  const double rise = 0.05;
  for (std::size_t k = 0; k < low; ++k) {
    if (!((k == 0 || c[k] >= c[k - 1]) && c[k] >= c[k + 1])) continue;
    const auto valley =
        std::min_element(c.begin() + static_cast<std::ptrdiff_t>(k), c.begin() + static_cast<std::ptrdiff_t>(mid));
    const double above = *std::max_element(valley, c.end());
    if (c[k] - *valley > rise && above - *valley > rise) return true;
  }
  return false;
}

HeldOutTarget held_out_target(const continuum::Grid& grid, const std::vector<double>& times,
                              const std::vector<double>& dem_c, std::size_t from) {
  const std::size_t n = grid.size();
  HeldOutTarget t;
  t.cells = n;
  t.times.assign(times.begin() + static_cast<std::ptrdiff_t>(from), times.end());
  t.dem_c.assign(dem_c.begin() + static_cast<std::ptrdiff_t>(from * n), dem_c.end());
  const auto row = [&](std::size_t k) { return t.dem_c.data() + k * n; };
  double persistence = 0.0;
  std::vector<double> SI;
  for (std::size_t k = 0; k < t.times.size(); ++k) {
    SI.push_back(continuum::segregation_index(grid, row(k)).SI);
    if (k == 0) continue;
    const double p = rms_between(row(0), row(k), n);
    persistence += p * p;
  }
  t.persistence_rms = std::sqrt(persistence / static_cast<double>(t.times.size() - 1));
  t.dSI_dem = trend_change(t.times, SI);
  return t;
}

HeldOutScores held_out_scores(const HeldOutTarget& target, const continuum::ContinuumResult& forecast) {
  const std::size_t n = target.cells;
  double forecast_sq = 0.0;
  for (std::size_t k = 1; k < target.times.size(); ++k) {
    const double e = rms_between(forecast.profile(k), target.dem_c.data() + k * n, n);
    forecast_sq += e * e;
  }
  HeldOutScores s;
  s.persistence_rms = target.persistence_rms;
  s.forecast_rms = std::sqrt(forecast_sq / static_cast<double>(target.times.size() - 1));
  s.skill = s.persistence_rms > 0 ? 1 - s.forecast_rms / s.persistence_rms : 0.0;
  s.dSI_dem = target.dSI_dem;
  s.dSI_model = trend_change(target.times, forecast.SI);
  s.dSI_error = s.dSI_dem != 0 ? std::abs(s.dSI_model - s.dSI_dem) / std::abs(s.dSI_dem) : 0.0;
  return s;
}

std::vector<std::pair<const char*, double>> drift_entries(const KinematicDrift& drift) {
  return {{"shear_rate", drift.shear_rate},
          {"velocity", drift.velocity},
          {"temperature", drift.temperature},
          {"solid_fraction", drift.solid_fraction}};
}

std::string describe_drift(const KinematicDrift& drift) {
  std::string text;
  for (const auto& [name, value] : drift_entries(drift))
    if (std::isfinite(value)) text += std::string(text.empty() ? "" : ", ") + name + " " + format_number(value, 3);
  return text;
}

KinematicDrift kinematic_drift(const BedData& bed, std::size_t fit_records) {
  const std::size_t records = bed.records(), nb = bed.bins();
  const auto drift = [&](const std::vector<double>& field) {
    if (fit_records < 2 || fit_records >= records || nb == 0 || field.size() != records * nb)
      return std::numeric_limits<double>::quiet_NaN();
    double change = 0.0, level = 0.0;
    for (std::size_t j = 0; j < nb; ++j) {
      double early = 0.0, late = 0.0;
      for (std::size_t k = 1; k < fit_records; ++k) early += field[k * nb + j];
      for (std::size_t k = fit_records; k < records; ++k) late += field[k * nb + j];
      early /= static_cast<double>(fit_records - 1);
      late /= static_cast<double>(records - fit_records);
      change += (late - early) * (late - early);
      level += early * early;
    }
    return level > 0.0 ? std::sqrt(change / level) : std::numeric_limits<double>::quiet_NaN();
  };
  KinematicDrift d;
  d.shear_rate = drift(bed.shear_rate);
  d.velocity = drift(bed.vx);
  d.temperature = drift(bed.T);
  d.solid_fraction = drift(bed.phi);
  return d;
}

Comparison compare_predictions(const BedData& bed, const std::vector<PredictionLaw>& laws, std::size_t fit_records) {
  Comparison cmp;
  const std::size_t records = bed.records();
  if (laws.empty()) throw RunError("no candidate law to compare");
  if (fit_records < 2 || fit_records + 1 > records)
    throw InputError(bed.source + ": the fit window holds " + std::to_string(fit_records) + " of " +
                     std::to_string(records) + " records; the comparison needs at least 2 in it and 1 after it");
  cmp.fit_records = fit_records;
  cmp.fit_end_time = bed.times[fit_records - 1];
  cmp.drift = kinematic_drift(bed, fit_records);
  const std::size_t from = fit_records - 1;
  const continuum::Grid grid = continuum::make_grid(laws.front().spec.grid, laws.front().spec.H);
  const std::size_t n = grid.size();
  cmp.z = grid.centres;
  for (std::size_t k = 0; k < records; ++k) {
    const auto row = bed_profile_on_cells(bed, k, grid.centres);
    cmp.dem_c.insert(cmp.dem_c.end(), row.begin(), row.end());
    cmp.dem_SI.push_back(continuum::segregation_index(grid, row.data()).SI);
  }
  const auto dem_row = [&](std::size_t k) { return cmp.dem_c.data() + k * n; };
  cmp.dem_bottom_peak =
      has_bottom_peak(cmp.z, std::vector<double>(dem_row(records - 1), dem_row(records - 1) + n), laws.front().spec.H);

  // The floor over the held-out records only (the fit-end record is where every forecast starts).
  cmp.noise_floor_rms = records - from >= 3 ? straight_line_residual_rms(bed.times, cmp.dem_c, n, from + 1, records - 1) : 0.0;
  const double held = static_cast<double>(records - 1 - from);
  const HeldOutTarget target = held_out_target(grid, bed.times, cmp.dem_c, from);

  for (const auto& candidate : laws) {
    if (candidate.spec.grid.cells != laws.front().spec.grid.cells || candidate.spec.H != laws.front().spec.H)
      throw RunError("law '" + candidate.name + "' is not on the grid of '" + laws.front().name + "'");
    LawComparison law;
    law.name = candidate.name;
    law.aic = candidate.aic;
    const continuum::ContinuumResult free = predict(candidate.spec, bed, 0, records - 1);
    const continuum::ContinuumResult forecast = predict(candidate.spec, bed, from, records - 1);
    if (free.records() != records || forecast.records() != records - from)
      throw RunError("continuum run of '" + candidate.name + "' stopped before the last DEM time");
    continuum::check_finite(free);
    continuum::check_finite(forecast);
    double si2 = 0.0, held_free_sq = 0.0;
    for (std::size_t k = 0; k < records; ++k) {
      law.c.insert(law.c.end(), free.profile(k), free.profile(k) + n);
      law.rms.push_back(rms_between(free.profile(k), dem_row(k), n));
      law.SI.push_back(free.SI[k]);
      const double dsi = free.SI[k] - cmp.dem_SI[k];
      si2 += dsi * dsi;
      law.si_max = std::max(law.si_max, std::abs(dsi));
      if (k > from) held_free_sq += law.rms.back() * law.rms.back();
    }
    const HeldOutScores scores = held_out_scores(target, forecast);
    law.rms_last = law.rms.back();
    law.si_rms = std::sqrt(si2 / static_cast<double>(records));
    law.heldout_rms = scores.forecast_rms;
    law.heldout_rms_free = std::sqrt(held_free_sq / held);
    law.persistence_rms = scores.persistence_rms;
    law.skill = scores.skill;
    law.skill_free = scores.persistence_rms > 0 ? 1 - law.heldout_rms_free / scores.persistence_rms : 0.0;
    law.dSI_dem = scores.dSI_dem;
    law.dSI_model = scores.dSI_model;
    law.dSI_dem_endpoints = cmp.dem_SI.back() - cmp.dem_SI[from];
    law.dSI_model_endpoints = forecast.SI.back() - forecast.SI.front();
    law.dSI_error = scores.dSI_error;
    law.bottom_peak = has_bottom_peak(cmp.z, free.final_profile(), candidate.spec.H);
    cmp.laws.push_back(std::move(law));
  }
  const double persistence = cmp.laws.front().persistence_rms;
  cmp.skill_ceiling = persistence > 0 ? 1 - cmp.noise_floor_rms / persistence : 0.0;
  add_realisation_spread(bed, laws, cmp);
  return cmp;
}

double jackknife_standard_error(const std::vector<double>& leave_one_out) {
  const double N = static_cast<double>(leave_one_out.size());
  if (leave_one_out.size() < 2) return std::nan("");
  double mean = 0.0;
  for (double v : leave_one_out) mean += v;
  mean /= N;
  double ss = 0.0;
  for (double v : leave_one_out) ss += (v - mean) * (v - mean);
  return std::sqrt((N - 1.0) / N * ss);
}

std::vector<double> leave_one_out_c(const BedData& bed, std::size_t j) {
  const std::size_t members = bed.member_c.size();
  if (members < 2 || j >= members) throw RunError("leave_one_out_c: no realisation " + std::to_string(j) + " to leave out");
  std::vector<double> c(bed.member_c.front().size(), 0.0);
  for (std::size_t v = 0; v < c.size(); ++v) {
    double sum = 0.0;
    for (std::size_t m = 0; m < members; ++m)
      if (m != j) sum += bed.member_c[m][v];
    c[v] = sum / static_cast<double>(members - 1);
  }
  return c;
}

void add_realisation_spread(const BedData& bed, const std::vector<PredictionLaw>& laws, Comparison& cmp) {
  const std::size_t members = bed.member_c.size();
  cmp.realisations = std::max<std::size_t>(members, 1);
  if (members < 3) return;
  const std::size_t records = bed.records(), nb = bed.bins(), from = cmp.fit_records - 1;
  for (const auto& m : bed.member_c)
    if (m.size() != records * nb) throw RunError(bed.source + ": a realisation's C_L does not match the ensemble's records");
  const continuum::Grid grid = continuum::make_grid(laws.front().spec.grid, laws.front().spec.H);
  const std::size_t n = grid.size();

  // Leave-one-out values [law][member] of each law's scores, [member] of the DEM's dSI.
  const std::size_t L = laws.size();
  std::vector<std::vector<double>> skill(L), dSI_model(L), dSI_error(L);
  std::vector<double> dSI_dem;
  BedData others = bed;
  others.member_c.clear();
  for (std::size_t j = 0; j < members; ++j) {
    others.c = leave_one_out_c(bed, j);
    std::vector<double> dem_c;
    dem_c.reserve(records * n);
    for (std::size_t k = 0; k < records; ++k) {
      const std::vector<double> row = bed_profile_on_cells(others, k, grid.centres);
      dem_c.insert(dem_c.end(), row.begin(), row.end());
    }
    const HeldOutTarget target = held_out_target(grid, bed.times, dem_c, from);
    dSI_dem.push_back(target.dSI_dem);
    for (std::size_t l = 0; l < L; ++l) {
      const continuum::ContinuumResult forecast = predict(laws[l].spec, others, from, records - 1);
      if (forecast.records() != records - from)
        throw RunError("continuum run of '" + laws[l].name + "' without realisation " + std::to_string(j + 1) +
                       " stopped before the last DEM time");
      continuum::check_finite(forecast);
      const HeldOutScores s = held_out_scores(target, forecast);
      skill[l].push_back(s.skill);
      dSI_model[l].push_back(s.dSI_model);
      dSI_error[l].push_back(s.dSI_error);
    }
  }
  const double dSI_dem_se = jackknife_standard_error(dSI_dem);
  for (std::size_t l = 0; l < L; ++l) {
    LawComparison& law = cmp.laws[l];
    law.skill_se = jackknife_standard_error(skill[l]);
    law.dSI_dem_se = dSI_dem_se;
    law.dSI_model_se = jackknife_standard_error(dSI_model[l]);
    law.dSI_error_se = jackknife_standard_error(dSI_error[l]);
  }
}

void write_comparison_h5(const std::string& path, const BedData& bed, const Comparison& cmp,
                         const std::string& preferred, const Json& resolved_case, std::uint64_t seed,
                         const Json& sources) {
  H5File f = H5File::create(path);
  write_output_stamp(f, resolved_case, seed);
  const std::size_t records = bed.records(), n = cmp.z.size();
  std::vector<double> time, dx;
  for (double t : bed.times) {
    time.push_back(t);
    dx.push_back(bed.U * t);
  }
  f.write("/comparison/z", cmp.z);
  f.write("/comparison/time", time);
  f.write("/comparison/dx", dx);
  f.write_scalar("/comparison/fit_end_time", cmp.fit_end_time);
  f.write_scalar("/comparison/fit_records", static_cast<std::int64_t>(cmp.fit_records));
  f.write("/comparison/dem/c", cmp.dem_c, {records, n});
  f.write("/comparison/dem/SI", cmp.dem_SI);
  f.write_scalar("/comparison/dem/bottom_peak", static_cast<std::int64_t>(cmp.dem_bottom_peak));
  f.write_scalar("/comparison/dem/heldout_noise_floor_rms", cmp.noise_floor_rms);
  f.write_scalar("/comparison/dem/skill_ceiling", cmp.skill_ceiling);
  f.write_scalar("/comparison/dem/realisations", static_cast<std::int64_t>(cmp.realisations));
  for (const auto& [name, value] : drift_entries(cmp.drift))
    if (std::isfinite(value)) f.write_scalar(std::string("/comparison/dem/kinematic_drift/") + name, value);
  f.set_attribute("/comparison", "preferred", preferred);
  f.set_attribute("/comparison", "z_offset_in_dem", bed.z_offset);
  if (!sources.empty()) f.write_string("/comparison/sources", sources.dump(2));
  for (const auto& law : cmp.laws) {
    const std::string base = "/comparison/candidates/" + law.name;
    f.write(base + "/c", law.c, {records, n});
    f.write(base + "/SI", law.SI);
    f.write(base + "/rms", law.rms);
    for (const auto& [name, value] : scalar_scores(law))
      if (std::isfinite(value)) f.write_scalar(base + "/scores/" + name, value);  // an unknown AIC stays out
    f.write_scalar(base + "/scores/bottom_peak", static_cast<std::int64_t>(law.bottom_peak));
  }
}

}  // namespace granseg::calibration
