#include "calibration/steady_comparison.hpp"

#include "calibration/inverse_fit.hpp"
#include "calibration/segregation_laws.hpp"
#include "calibration/steady_band.hpp"
#include "common/errors.hpp"
#include "common/linear_interpolation.hpp"
#include "continuum/model.hpp"
#include "continuum/terms.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace granseg::calibration {

namespace {

double finite_number(const Json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>()
                                                                : std::numeric_limits<double>::quiet_NaN();
}

// The fit of `law` in the closure: an inverse-fit candidate, a local regression, or the
// closure's own segregation law.
const Json* fit_of(const Json& closure, const std::string& law) {
  const Json& fits = closure["fits"];
  for (const char* group : {"candidates", "local_segregation"})
    if (fits.contains(group) && fits[group].is_object() && fits[group].contains(law)) return &fits[group][law];
  if (closure["segregation"]["law"] == law) return &closure["segregation"];
  return nullptr;
}

// The derivative of SI = 2 (COM_L - COM_S) / H along a change dc that keeps the mass of large
// grains (sum h dc = 0): COM_L moves by sum h z dc / M_L and COM_S by -sum h z dc / M_S.
double si_derivative(const continuum::Grid& grid, const double* c, const double* dc, double H) {
  double mL = 0.0, mS = 0.0, moment = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    mL += grid.widths[i] * c[i];
    mS += grid.widths[i] * (1.0 - c[i]);
    moment += grid.widths[i] * grid.centres[i] * dc[i];
  }
  return 2.0 / H * moment * (1.0 / mL + 1.0 / mS);
}

// The first x at which `y` reaches `level` coming from y[0]'s side, interpolated; NaN if never.
double crossing(const std::vector<double>& x, const std::vector<double>& y, double level) {
  const bool rising = level >= y.front();
  for (std::size_t k = 1; k < y.size(); ++k) {
    const bool reached = rising ? y[k] >= level : y[k] <= level;
    if (!reached) continue;
    return y[k] == y[k - 1] ? x[k] : x[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (x[k] - x[k - 1]);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

// One law's scalars by the names they have in comparison.h5 and in summary.json, so that the
// two outputs list the same set.
std::vector<std::pair<const char*, double>> law_scalars(const SteadyLawComparison& law) {
  return {{"SI", law.SI},
          {"SI_band", law.SI_band},
          {"rms", law.rms},
          {"SI_error", law.SI_error},
          {"coverage", law.coverage},
          {"band_mean_half_width", law.band_mean_half_width},
          {"bottom_min", law.features.bottom_min},
          {"peak", law.features.peak},
          {"peak_z", law.features.peak_z},
          {"dx95", law.dx95},
          {"total_coverage", law.total_coverage},
          {"total_band_mean_half_width", law.total_band_mean_half_width}};
}

}  // namespace

ProfileFeatures profile_features(const std::vector<double>& z, const std::vector<double>& c, double H) {
  ProfileFeatures f;
  f.bottom_min = 2.0;
  std::size_t at = 0;
  for (std::size_t i = 0; i < z.size() && z[i] <= 0.25 * H; ++i)
    if (c[i] < f.bottom_min) {
      f.bottom_min = c[i];
      f.bottom_min_z = z[i];
      at = i;
    }
  if (f.bottom_min > 1.0) {  // no cell in the lowest quarter: the lowest cell
    f.bottom_min = c.front();
    f.bottom_min_z = z.front();
  }
  f.peak = f.bottom_min;
  f.peak_z = f.bottom_min_z;
  for (std::size_t i = at; i < z.size() && z[i] <= 0.5 * H; ++i)
    if (c[i] > f.peak) {
      f.peak = c[i];
      f.peak_z = z[i];
    }
  return f;
}

BandParameters band_parameters(const Json& closure, const PredictionCandidate& law) {
  BandParameters out;
  const Json* fit = fit_of(closure, law.name);
  const SegregationLaw* seg = nullptr;
  for (const SegregationLaw& l : segregation_laws())
    if (law.name == l.name) seg = &l;
  std::vector<double> sd;
  std::vector<std::size_t> index;
  if (fit && seg) {
    const Json& order = (*fit)["parameter_order"];
    const Json& params = (*fit)["parameters"];
    const Json& cov = (*fit)["covariance"];
    std::vector<double> values;
    for (const LawParameter& p : seg->parameters) {
      double v = finite_number(params.contains(p.name) ? params[p.name] : Json(), "value");
      if (fit->contains("values_used")) v = finite_number((*fit)["values_used"], p.name);
      values.push_back(v);
    }
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::string name = order[k].get<std::string>();
      const Json& p = params[name];
      const double se = finite_number(p, "standard_error");
      const double re = finite_number(p, "realisation_standard_error");
      std::size_t slot = seg->parameters.size();
      for (std::size_t j = 0; j < seg->parameters.size(); ++j)
        if (name == seg->parameters[j].name) slot = j;
      if (slot == seg->parameters.size() || !std::isfinite(se) || !(se > 0.0) || !std::isfinite(values[slot])) {
        out.skipped.push_back(law.name + "/" + name + ": no finite standard error");
        continue;
      }
      const double v = values[slot];
      const double h = v != 0.0 ? 1e-4 * std::fabs(v) : 1e-6;
      std::vector<double> up = values, down = values;
      up[slot] += h;
      down[slot] -= h;
      out.perturbations.push_back({seg->continuum_case(law.spec, up), seg->continuum_case(law.spec, down), 2.0 * h});
      out.names.push_back(name);
      index.push_back(k);
      sd.push_back(std::isfinite(re) ? std::max(se, re) : se);
    }
    // The fit's correlations, with each standard deviation raised to the realisation error.
    const std::size_t n = index.size();
    const auto fit_covariance = [&](std::size_t a, std::size_t b) {
      const bool stored = cov.is_array() && cov.size() > index[a] && cov[index[a]].is_array() &&
                          cov[index[a]].size() > index[b] && cov[index[a]][index[b]].is_number();
      return stored ? cov[index[a]][index[b]].get<double>() : 0.0;
    };
    out.covariance.assign(n * n, 0.0);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) {
        const double va = fit_covariance(a, a), vb = fit_covariance(b, b);
        const double correlation =
            a == b ? 1.0 : (va > 0.0 && vb > 0.0 ? fit_covariance(a, b) / std::sqrt(va * vb) : 0.0);
        out.covariance[a * n + b] = correlation * sd[a] * sd[b];
      }
  } else {
    out.skipped.push_back(law.name + ": no fit with a covariance in the closure");
  }
  // The diffusion parameters (the MSD fit's, with their correlations), independent of the
  // segregation fit: a block of their own in the covariance.
  // A const Json's operator[] must not be given a missing key (an assertion, or undefined
  // behaviour without one): absent blocks read as null.
  static const Json absent;
  const auto member = [](const Json& j, const char* key) -> const Json& {
    return j.is_object() && j.contains(key) ? j[key] : absent;
  };
  const Json& diffusion = member(closure, "diffusion");
  const Json& dpar = member(diffusion, "parameters");
  const Json& dcov = member(diffusion, "covariance");
  const auto& d_terms = continuum::find_diffusion_term(law.spec.diffusion.name, "/diffusion/law").parameters;
  const std::size_t n = out.names.size();  // the segregation block's size
  std::vector<std::size_t> d_index;
  std::vector<double> d_sd;
  for (std::size_t k = 0; dpar.is_object() && k < d_terms.size() && k < law.spec.diffusion.parameters.size(); ++k) {
    const std::string name = d_terms[k].name;
    const double se = dpar.contains(name) ? finite_number(dpar[name], "standard_error") : std::nan("");
    const double v = law.spec.diffusion.parameters[k];
    if (!(std::isfinite(se) && se > 0.0 && v > 0.0)) {
      out.skipped.push_back("diffusion/" + name + ": no finite standard error (a published or default value)");
      continue;
    }
    continuum::ClosurePerturbation p{law.spec, law.spec, 2e-4 * v};
    p.plus.diffusion.parameters[k] += 1e-4 * v;
    p.minus.diffusion.parameters[k] -= 1e-4 * v;
    out.perturbations.push_back(std::move(p));
    out.names.push_back("diffusion/" + name);
    d_index.push_back(k);
    d_sd.push_back(se);
  }
  if (!d_index.empty()) {
    const std::size_t m = n + d_index.size();
    std::vector<double> grown(m * m, 0.0);
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = 0; b < n; ++b) grown[a * m + b] = out.covariance[a * n + b];
    const auto stored = [&](std::size_t a, std::size_t b) {
      return dcov.is_array() && dcov.size() > a && dcov[a].is_array() && dcov[a].size() > b && dcov[a][b].is_number()
                 ? dcov[a][b].get<double>()
                 : 0.0;
    };
    for (std::size_t a = 0; a < d_index.size(); ++a)
      for (std::size_t b = 0; b < d_index.size(); ++b) {
        const double va = stored(d_index[a], d_index[a]), vb = stored(d_index[b], d_index[b]);
        const double correlation =
            a == b ? 1.0 : (va > 0.0 && vb > 0.0 ? stored(d_index[a], d_index[b]) / std::sqrt(va * vb) : 0.0);
        grown[(n + a) * m + n + b] = correlation * d_sd[a] * d_sd[b];
      }
    out.covariance = std::move(grown);
  }
  return out;
}

SteadyLawComparison steady_law(const PredictionCandidate& law, const Json& closure, double c_mean,
                               const continuum::Grid& grid, const std::optional<continuum::KinematicsSpec>& late) {
  SteadyLawComparison lc;
  lc.name = law.name;
  const Json* fit = fit_of(closure, law.name);
  lc.identifiable = !(fit && fit->contains("quality") && (*fit)["quality"].contains("identifiable") &&
                      (*fit)["quality"]["identifiable"].is_boolean() && !(*fit)["quality"]["identifiable"].get<bool>());
  continuum::ContinuumCase spec = law.spec;
  spec.mode = continuum::ContinuumCase::Mode::steady;
  spec.c_mean = c_mean;
  spec.initial = {};  // the steady state keeps only the mass
  BandParameters band = band_parameters(closure, law);
  for (auto& p : band.perturbations) {
    for (continuum::ContinuumCase* side : {&p.plus, &p.minus}) {
      side->mode = spec.mode;
      side->c_mean = spec.c_mean;
      side->initial = spec.initial;
    }
  }
  const continuum::ContinuumResult r = continuum::solve_steady(spec, band.perturbations);
  lc.c = r.profiles;
  lc.SI = r.SI.front();
  const double H = spec.H;
  const std::size_t n = r.cells(), k = band.names.size();
  std::vector<double> dsi(k);
  for (std::size_t p = 0; p < k; ++p) dsi[p] = si_derivative(grid, lc.c.data(), r.sensitivities.data() + p * n, H);
  lc.band.assign(n, 0.0);
  double si_var = 0.0;
  for (std::size_t p = 0; p < k; ++p)
    for (std::size_t q = 0; q < k; ++q) {
      const double cov = band.covariance[p * k + q];
      si_var += dsi[p] * cov * dsi[q];
      for (std::size_t i = 0; i < n; ++i) lc.band[i] += r.sensitivities[p * n + i] * cov * r.sensitivities[q * n + i];
    }
  for (double& b : lc.band) b = 2.0 * std::sqrt(std::max(b, 0.0));
  lc.SI_band = 2.0 * std::sqrt(std::max(si_var, 0.0));
  lc.band_parameters = band.names;
  for (const auto& s : band.skipped) lc.band_parameters.push_back("not in band: " + s);
  if (late) {
    continuum::ContinuumCase moved = spec;
    moved.kinematics = *late;
    const continuum::ContinuumResult m = continuum::solve_steady(moved, {});
    lc.drift.resize(n);
    for (std::size_t i = 0; i < n; ++i) lc.drift[i] = m.profiles[i] - lc.c[i];
  }
  return lc;
}

namespace {

// The transient from the DEM's first profile: SI on the DEM's records, then on to 20 times the
// run's length for dx_95 when the model relaxes more slowly than the DEM.
void add_transient(const PredictionCandidate& law, const BedData& bed, const continuum::Grid& grid,
                   SteadyLawComparison& lc) {
  continuum::ContinuumCase transient = law.spec;
  transient.mode = continuum::ContinuumCase::Mode::transient;
  transient.initial.kind = continuum::InitialSpec::Kind::cells;
  transient.initial.cells = bed_profile_on_cells(bed, 0, grid.centres);
  double m0 = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) m0 += grid.widths[i] * transient.initial.cells[i];
  transient.c_mean = std::clamp(m0 / transient.H, 1e-6, 1.0 - 1e-6);
  const double t0 = bed.times.front(), span = bed.times.back() - t0;
  std::vector<double> outputs;
  for (std::size_t r2 = 1; r2 < bed.records(); ++r2) outputs.push_back(bed.times[r2] - t0);
  for (int j = 1; j <= 40; ++j) outputs.push_back(span * std::pow(20.0, j / 40.0));
  transient.time.t_end = outputs.back();
  transient.time.outputs = outputs;
  transient.time.stop_tolerance = 0.0;
  const continuum::ContinuumResult tr = continuum::solve_transient(transient);
  std::vector<double> dx_all, si_all;
  for (std::size_t r2 = 0; r2 < tr.records(); ++r2) {
    dx_all.push_back(bed.U * (t0 + tr.times[r2]));
    si_all.push_back(tr.SI[r2]);
    if (r2 < bed.records()) {
      lc.dx.push_back(dx_all.back());
      lc.SI_series.push_back(si_all.back());
    }
  }
  lc.dx95 = crossing(dx_all, si_all, si_all.front() + 0.95 * (lc.SI - si_all.front()));
  lc.dx_long = std::move(dx_all);
  lc.SI_long = std::move(si_all);
}

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// The scores of one law's profile and band(s) against the DEM's steady profile on the cells.
void score(const SteadyComparison& out, double H, SteadyLawComparison& lc) {
  const std::size_t n = lc.c.size();
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += (lc.c[i] - out.dem_c[i]) * (lc.c[i] - out.dem_c[i]);
  lc.rms = std::sqrt(ss / static_cast<double>(n));
  lc.SI_error = (lc.SI - out.dem_SI) / out.dem_SI;
  lc.coverage = band_coverage(lc.c, out.dem_c, lc.band);
  lc.band_mean_half_width = mean_of(lc.band);
  lc.total_band = combined_band(lc.band, lc.law_sd, lc.drift);
  lc.total_coverage = band_coverage(lc.c, out.dem_c, lc.total_band);
  lc.total_band_mean_half_width = mean_of(lc.total_band);
  lc.features = profile_features(out.z, lc.c, H);
}

}  // namespace

std::optional<SteadyLawComparison> law_average(const continuum::Grid& grid, std::vector<SteadyLawComparison>& laws,
                                               std::vector<std::string>& members) {
  std::vector<std::vector<double>> profiles, bands, drifts, series, long_series;
  std::vector<double> si, si_bands;
  for (const SteadyLawComparison& lc : laws)
    if (lc.identifiable) {
      members.push_back(lc.name);
      profiles.push_back(lc.c);
      bands.push_back(lc.band);
      if (!lc.drift.empty()) drifts.push_back(lc.drift);
      series.push_back(lc.SI_series);
      long_series.push_back(lc.SI_long.empty() ? lc.SI_series : lc.SI_long);
      si.push_back(lc.SI);
      si_bands.push_back(lc.SI_band);
    }
  if (profiles.empty()) return std::nullopt;
  const std::vector<double> equal(profiles.size(), 1.0);
  const WeightedSpread spread = weighted_spread(profiles, equal);
  for (SteadyLawComparison& lc : laws) lc.law_sd = spread.sd;
  SteadyLawComparison avg;
  avg.name = "law_average";
  avg.c = spread.mean;
  avg.band = weighted_spread(bands, equal).mean;
  if (drifts.size() == profiles.size()) avg.drift = weighted_spread(drifts, equal).mean;
  avg.law_sd = spread.sd;
  avg.SI = continuum::segregation_index(grid, avg.c.data()).SI;
  // SI's band: the members' mean parameter band with twice the spread of their SI.
  double si_var = 0.0, si_band = 0.0;
  for (std::size_t j = 0; j < si.size(); ++j) {
    si_var += (si[j] - mean_of(si)) * (si[j] - mean_of(si)) / static_cast<double>(si.size());
    si_band += si_bands[j] / static_cast<double>(si.size());
  }
  avg.SI_band = std::sqrt(si_band * si_band + 4.0 * si_var);
  avg.dx = laws.front().dx;
  avg.SI_series = weighted_spread(series, equal).mean;
  // dx_95 on the members' long transients (every law runs on the same records), as each law's own.
  const SteadyLawComparison& first = laws.front();
  avg.dx_long = first.dx_long.empty() ? first.dx : first.dx_long;
  avg.SI_long = weighted_spread(long_series, equal).mean;
  if (!avg.SI_long.empty())
    avg.dx95 = crossing(avg.dx_long, avg.SI_long, avg.SI_long.front() + 0.95 * (avg.SI - avg.SI_long.front()));
  avg.band_parameters = {"mean parameter band of: "};
  for (const auto& m : members) avg.band_parameters.front() += m + " ";
  avg.total_band = combined_band(avg.band, avg.law_sd, avg.drift);
  return avg;
}

SteadyComparison compare_steady(const DemSteadyState& dem, const BedData& bed, const Json& closure,
                                const ClosurePredictions& predictions) {
  const SteadyAssessment& a = dem.assessment;
  if (!a.steady)
    throw InputError(bed.source + ": the DEM run has not reached steady state (" + describe_steady(a) +
                     "); run it longer (dem/run/until_steady) first");
  if (predictions.candidates.empty()) throw InputError("steady comparison: the closure holds no runnable law");
  if (dem.fields.empty())
    throw InputError(bed.source + ": the steady window (dx = " + format_number(a.window_start, 4) + " .. " +
                     format_number(a.window_end, 4) +
                     ") holds too few profile records to average; write profiles "
                     "more often (dem/output/profiles/interval)");
  SteadyComparison out;
  out.dem = dem;
  const continuum::Grid grid =
      continuum::make_grid(predictions.candidates.front().spec.grid, predictions.candidates.front().spec.H);
  out.z = grid.centres;
  const SteadyField& c = dem.field("c");
  double mass = 0.0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    out.dem_c.push_back(std::clamp(interpolate_clamped(dem.z, c.mean, grid.centres[i]), 0.0, 1.0));
    out.dem_c_error.push_back(interpolate_clamped(dem.z, c.standard_error, grid.centres[i]));
    mass += grid.widths[i] * out.dem_c.back();
  }
  const double H = predictions.candidates.front().spec.H;
  out.dem_SI = continuum::segregation_index(grid, out.dem_c.data()).SI;
  out.dem_SI_error = a.value_error;
  out.dem_features = profile_features(out.z, out.dem_c, H);
  const double c_mean = std::clamp(mass / H, 1e-6, 1.0 - 1e-6);
  const auto late = steady_window_kinematics(dem, H, predictions.candidates.front().spec.kinematics);
  out.drift_source = late ? "steady-window kinematics"
                          : "not in band: the steady state lacks one of vx, shear_rate, T, p, phi, or the closure "
                            "a kinematic table";
  for (const PredictionCandidate& law : predictions.candidates) {
    SteadyLawComparison lc = steady_law(law, closure, c_mean, grid, late);
    add_transient(law, bed, grid, lc);
    score(out, H, lc);
    out.laws.push_back(std::move(lc));
  }
  if (auto avg = law_average(grid, out.laws, out.average_members)) {
    for (SteadyLawComparison& lc : out.laws) score(out, H, lc);
    score(out, H, *avg);
    out.average = std::move(avg);
  }
  return out;
}

namespace {

void write_law(H5File& file, const std::string& l, const SteadyLawComparison& law) {
  file.write(l + "c", law.c);
  file.write(l + "band", law.band);
  file.write(l + "dx", law.dx);
  file.write(l + "SI_series", law.SI_series);
  for (const auto& [name, v] :
       {std::pair{"law_sd", &law.law_sd}, {"drift", &law.drift}, {"total_band", &law.total_band}})
    if (!v->empty()) file.write(l + name, *v);
  for (const auto& [name, value] : law_scalars(law))
    if (std::isfinite(value)) file.write_scalar(l + name, value);
  std::string params;
  for (const auto& p : law.band_parameters) params += (params.empty() ? "" : "; ") + p;
  file.write_string(l + "band_parameters", params);
}

}  // namespace

void write_steady_comparison(H5File& file, const SteadyComparison& cmp) {
  const std::string g = "/comparison/steady/";
  const SteadyAssessment& a = cmp.dem.assessment;
  file.write(g + "z", cmp.z);
  file.write(g + "dem/c", cmp.dem_c);
  file.write(g + "dem/c_error", cmp.dem_c_error);
  file.write_scalar(g + "dem/SI", cmp.dem_SI);
  file.write_scalar(g + "dem/SI_error", cmp.dem_SI_error);
  file.write_scalar(g + "dem/window_start", a.window_start);
  file.write_scalar(g + "dem/window_end", a.window_end);
  if (a.dx95_found) {
    file.write_scalar(g + "dem/dx95", a.dx95);
    file.write_scalar(g + "dem/dx95_error", a.dx95_error);
  }
  file.write_scalar(g + "dem/bottom_min", cmp.dem_features.bottom_min);
  file.write_scalar(g + "dem/peak", cmp.dem_features.peak);
  file.write_scalar(g + "dem/peak_z", cmp.dem_features.peak_z);
  file.write_scalar(g + "dem/realisations", static_cast<std::int64_t>(cmp.dem.realisations));
  file.write(g + "dem/dx", cmp.dem.dx);
  file.write(g + "dem/SI_series", cmp.dem.SI);
  for (const SteadyLawComparison& law : cmp.laws) write_law(file, g + "laws/" + law.name + "/", law);
  if (cmp.average) {
    write_law(file, g + "average/", *cmp.average);
    std::string members;
    for (const auto& m : cmp.average_members) members += (members.empty() ? "" : " ") + m;
    file.write_string(g + "average/members", members);
  }
  file.write_string(g + "drift_source", cmp.drift_source);
}

Json steady_comparison_json(const SteadyComparison& cmp) {
  const auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  const SteadyAssessment& a = cmp.dem.assessment;
  Json dem = {{"SI", cmp.dem_SI},
              {"SI_error", cmp.dem_SI_error},
              {"window", {a.window_start, a.window_end}},
              {"dx95", a.dx95_found ? Json(a.dx95) : Json(nullptr)},
              {"dx95_error", a.dx95_found ? Json(a.dx95_error) : Json(nullptr)},
              {"bottom_min", cmp.dem_features.bottom_min},
              {"peak", cmp.dem_features.peak},
              {"peak_z", cmp.dem_features.peak_z},
              {"realisations", cmp.dem.realisations},
              {"errors", cmp.dem.errors}};
  Json laws = Json::object();
  for (const SteadyLawComparison& law : cmp.laws) {
    // Non-finite values as null: what the JSON dump writes for them anyway.
    Json entry = {{"band_parameters", law.band_parameters}};
    for (const auto& [name, value] : law_scalars(law)) entry[name] = num(value);
    laws[law.name] = entry;
  }
  Json out = {{"dem", dem}, {"laws", laws}, {"drift", cmp.drift_source}};
  if (cmp.average) {
    Json entry = {{"members", cmp.average_members}};
    for (const auto& [name, value] : law_scalars(*cmp.average)) entry[name] = num(value);
    out["law_average"] = entry;
  }
  return out;
}

}  // namespace granseg::calibration
