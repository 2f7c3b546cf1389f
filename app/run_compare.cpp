// Stage 4 of `granseg run`: each candidate's prediction held against the DEM on the continuum
// cells. Two forecasts per law: the free run from the DEM's first profile over the whole run,
// and the held-out forecast started from the DEM profile at the end of the fit window, which
// competes with persistence (the forecast that nothing changes after the fit window) on equal
// footing. Skill = 1 - RMS_model / RMS_persistence over the held-out records.
#include "app/run_pipeline.hpp"
#include "calibration/closure_file.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "common/provenance.hpp"
#include "continuum/model.hpp"
#include "continuum/output.hpp"
#include "continuum/terms.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::app::pipeline {

namespace {

double rms_between(const double* a, const double* b, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(n));
}

Json table_json(const continuum::Table& t) { return {{"kind", "table"}, {"z", t.z}, {"value", t.value}}; }

}  // namespace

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
    const auto valley = std::min_element(c.begin() + static_cast<std::ptrdiff_t>(k), c.begin() + static_cast<std::ptrdiff_t>(mid));
    const double above = *std::max_element(valley, c.end());
    if (c[k] - *valley > rise && above - *valley > rise) return true;
  }
  return false;
}

Comparison compare(const BedData& bed, const Calibration& cal) {
  Comparison cmp;
  const std::size_t records = bed.records();
  const std::size_t from = cal.fit_records - 1;
  if (cal.candidates.empty()) throw RunError("no candidate law was fitted");
  const continuum::Grid grid = continuum::make_grid(cal.candidates.front().spec.grid, bed.H);
  const std::size_t n = grid.size();
  cmp.z = grid.centres;
  for (std::size_t k = 0; k < records; ++k) {
    const auto row = bed_profile_on_cells(bed, k, grid.centres);
    cmp.dem_c.insert(cmp.dem_c.end(), row.begin(), row.end());
    cmp.dem_SI.push_back(continuum::segregation_index(grid, row.data()).SI);
  }
  const auto dem_row = [&](std::size_t k) { return cmp.dem_c.data() + k * n; };
  cmp.dem_bottom_peak = has_bottom_peak(cmp.z, std::vector<double>(dem_row(records - 1), dem_row(records - 1) + n), bed.H);

  double persistence = 0.0;
  for (std::size_t k = from + 1; k < records; ++k) {
    const double e = rms_between(dem_row(from), dem_row(k), n);
    persistence += e * e;
  }
  const double held = static_cast<double>(records - 1 - from);
  persistence = std::sqrt(persistence / held);

  for (const auto& cand : cal.candidates) {
    LawComparison law;
    law.name = cand.name;
    law.aic = cand.fit.aic;
    const continuum::ContinuumResult free = predict(cand.spec, bed, 0, records - 1);
    const continuum::ContinuumResult forecast = predict(cand.spec, bed, from, records - 1);
    if (free.records() != records || forecast.records() != records - from)
      throw RunError("continuum run of '" + cand.name + "' stopped before the last DEM time");
    continuum::check_finite(free);
    continuum::check_finite(forecast);
    double si2 = 0.0, held_sq = 0.0, held_free_sq = 0.0;
    for (std::size_t k = 0; k < records; ++k) {
      law.c.insert(law.c.end(), free.profile(k), free.profile(k) + n);
      law.rms.push_back(rms_between(free.profile(k), dem_row(k), n));
      law.SI.push_back(free.SI[k]);
      const double dsi = free.SI[k] - cmp.dem_SI[k];
      si2 += dsi * dsi;
      law.si_max = std::max(law.si_max, std::abs(dsi));
      if (k > from) {
        held_free_sq += law.rms.back() * law.rms.back();
        const double e = rms_between(forecast.profile(k - from), dem_row(k), n);
        held_sq += e * e;
      }
    }
    law.rms_last = law.rms.back();
    law.si_rms = std::sqrt(si2 / static_cast<double>(records));
    law.heldout_rms = std::sqrt(held_sq / held);
    law.heldout_rms_free = std::sqrt(held_free_sq / held);
    law.persistence_rms = persistence;
    law.skill = persistence > 0 ? 1 - law.heldout_rms / persistence : 0.0;
    law.skill_free = persistence > 0 ? 1 - law.heldout_rms_free / persistence : 0.0;
    law.dSI_dem = cmp.dem_SI.back() - cmp.dem_SI[from];
    law.dSI_model = forecast.SI.back() - forecast.SI.front();
    law.dSI_error = law.dSI_dem != 0 ? std::abs(law.dSI_model - law.dSI_dem) / std::abs(law.dSI_dem) : 0.0;
    law.bottom_peak = has_bottom_peak(cmp.z, free.final_profile(), bed.H);
    cmp.laws.push_back(std::move(law));
  }
  return cmp;
}

void write_comparison_h5(const std::string& path, const BedData& bed, const Calibration& cal, const Comparison& cmp,
                         const Json& resolved_case, std::uint64_t seed) {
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
  f.write_scalar("/comparison/fit_end_time", cal.fit_end_time);
  f.write("/comparison/dem/c", cmp.dem_c, {records, n});
  f.write("/comparison/dem/SI", cmp.dem_SI);
  f.set_attribute("/comparison", "preferred", cal.preferred);
  f.set_attribute("/comparison", "z_offset_in_dem", bed.z_offset);
  for (const auto& law : cmp.laws) {
    const std::string base = "/comparison/candidates/" + law.name;
    f.write(base + "/c", law.c, {records, n});
    f.write(base + "/SI", law.SI);
    f.write(base + "/rms", law.rms);
  }
  for (const auto& law : cal.laws) {
    if (law.x.empty()) continue;
    const std::string base = "/fits/" + law.name;
    f.write(base + "/x", law.x);
    f.write(base + "/y", law.y);
    f.write(base + "/model", law.model);
    f.set_attribute(base, "title", law.title);
    f.set_attribute(base, "x_label", law.x_label);
    f.set_attribute(base, "y_label", law.y_label);
    f.set_attribute(base, "log_x", law.log_x ? "yes" : "no");
  }
}

Json continuum_block(const continuum::ContinuumCase& spec) {
  const continuum::Grid grid = continuum::make_grid(spec.grid, spec.H);
  continuum::Table initial;
  initial.z.push_back(0.0);
  initial.value.push_back(spec.initial.cells.empty() ? spec.c_mean : spec.initial.cells.front());
  for (std::size_t i = 0; i < grid.size() && !spec.initial.cells.empty(); ++i) {
    initial.z.push_back(grid.centres[i]);
    initial.value.push_back(spec.initial.cells[i]);
  }
  initial.z.push_back(spec.H);
  initial.value.push_back(initial.value.back());
  Json segregation = Json::array();
  for (const auto& term : spec.segregation) {
    Json t = {{"term", term.name}};
    const auto& info = continuum::find_segregation_term(term.name, "/continuum/segregation");
    for (std::size_t p = 0; p < info.parameters.size(); ++p) t[info.parameters[p].name] = term.parameters[p];
    segregation.push_back(t);
  }
  const auto& d_info = continuum::find_diffusion_term(spec.diffusion.name, "/continuum/diffusion");
  Json diffusion = {{"term", spec.diffusion.name}, {std::string(d_info.parameters[0].name), spec.diffusion.parameters[0]}};
  Json kinematics = Json::object();
  if (spec.kinematics.shear_rate) kinematics["shear_rate"] = table_json(spec.kinematics.shear_rate->table);
  if (spec.kinematics.temperature) kinematics["temperature"] = table_json(spec.kinematics.temperature->table);
  if (spec.kinematics.pressure) kinematics["pressure"] = table_json(spec.kinematics.pressure->table);
  if (spec.kinematics.solid_fraction) kinematics["solid_fraction"] = table_json(spec.kinematics.solid_fraction->table);
  Json block = {{"H", spec.H},
                {"d_S", spec.d_S},
                {"R", spec.R},
                {"grid", {{"kind", "uniform"}, {"cells", spec.grid.cells}}},
                {"initial", table_json(initial)},
                {"kinematics", kinematics},
                {"segregation", segregation},
                {"diffusion", diffusion},
                {"time", {{"t_end", spec.time.t_end}, {"outputs", spec.time.outputs}}},
                {"solver", {{"rtol", spec.solver.rtol}, {"atol", spec.solver.atol}}}};
  if (spec.factors.asymmetry_alpha > 0) block["factors"] = {{"asymmetry", {{"alpha", spec.factors.asymmetry_alpha}}}};
  return block;
}

Json closure_json(const BedData& bed, const Calibration& cal, const Json& resolved_settings) {
  const Candidate* best = nullptr;
  for (const auto& cand : cal.candidates)
    if (cand.name == cal.preferred) best = &cand;
  if (!best) throw RunError("no fitted candidate named '" + cal.preferred + "'");
  calibration::ClosureContent content;
  content.d_S = bed.d_S;
  content.R = bed.R;
  content.H = bed.H;
  content.segregation_law = best->name;
  content.segregation = best->fit;
  content.diffusion_law = cal.diffusion_law;
  content.diffusion = cal.diffusion_law == "temperature" ? cal.diffusion.temperature : cal.diffusion.shear_rate;
  if (cal.diffusion_from_default) {
    content.diffusion.identifiable = false;
    content.diffusion.reason = "the MSD fits were not identifiable; the run used the published A = 0.042";
  }
  const auto& k = best->spec.kinematics;
  const auto table = [](const continuum::Table& t) { return calibration::Table1D{t.z, t.value}; };
  if (k.shear_rate) content.shear_rate = table(k.shear_rate->table);
  if (k.temperature) content.temperature = table(k.temperature->table);
  if (k.pressure) content.pressure = table(k.pressure->table);
  if (k.solid_fraction) content.solid_fraction = table(k.solid_fraction->table);
  Json candidates = Json::object();
  for (const auto& cand : cal.candidates) {
    candidates[cand.name] = cand.fit.to_json();
    candidates[cand.name]["law"] = cand.terms;
  }
  Json local = Json::object();
  for (const auto& law : cal.laws) local[law.name] = law.fit.to_json();
  content.fits = {
      {"fit_window", {{"records", cal.fit_records}, {"t_start", bed.times.front()}, {"t_end", cal.fit_end_time}}},
      {"bed", {{"z_offset_in_dem", bed.z_offset}, {"U", bed.U}}},
      {"velocity", cal.kinematics.velocity.to_json()},
      {"velocity_with_floor", cal.kinematics.velocity_floor.to_json()},
      {"temperature_law", cal.kinematics.temperature_law.to_json()},
      {"diffusion_shear_rate", cal.diffusion.shear_rate.to_json()},
      {"diffusion_temperature", cal.diffusion.temperature.to_json()},
      {"candidates", candidates},
      {"local_regressions", local},
      {"continuum", continuum_block(best->spec)}};
  content.data_hash = bed.data_hash;
  content.settings = resolved_settings;
  return calibration::make_closure_json(content);
}

}  // namespace granseg::app::pipeline
