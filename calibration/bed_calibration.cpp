#include "calibration/bed_calibration.hpp"

#include "calibration/closure_file.hpp"
#include "calibration/default_diffusivity.hpp"
#include "calibration/inverse_fit.hpp"
#include "calibration/jackknife.hpp"
#include "calibration/segregation_laws.hpp"
#include "common/errors.hpp"
#include "common/linear_interpolation.hpp"
#include "continuum/model.hpp"
#include "continuum/terms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace granseg::calibration {

continuum::Table bed_table(const std::vector<double>& zs, const std::vector<double>& vs, double H, double lo,
                           double hi) {
  continuum::Table t;
  t.z.push_back(0.0);
  for (double z : zs)
    if (z > 1e-9 && z < H - 1e-9) t.z.push_back(z);
  t.z.push_back(H);
  for (double z : t.z) t.value.push_back(std::clamp(interpolate_clamped(zs, vs, z), lo, hi));
  return t;
}

namespace {

Json table_json(const continuum::Table& t) { return {{"kind", "table"}, {"z", t.z}, {"value", t.value}}; }

PlottedFit proportional_law(const std::string& name, const std::string& title, const std::string& x_label,
                            const std::vector<double>& x, const std::vector<double>& y, const std::string& parameter,
                            const std::string& unit) {
  PlottedFit law{name, title, x_label, "omega_L  [sqrt(g d_S)]", false, x, y, {}, {}};
  if (x.size() >= 3) {
    law.fit = linear_fit(x, y, {}, {parameter}, {unit}, title);
    const double b = law.fit.size() == 1 ? law.fit.parameters[0].value : 0.0;
    for (double v : x) law.model.push_back(b * v);
  } else {
    law.fit.model = title;
    law.fit.reason = "fewer than 3 bins inside the mixture";
    law.model.assign(x.size(), 0.0);
  }
  return law;
}

// The inverse fit of a candidate on the fit window, from `start`: the same for the ensemble's fit
// and for its leave-one-out refits.
InverseFitSettings candidate_fit_settings(const Calibration& cal, const BedCalibrationSettings& settings,
                                          const std::vector<double>& start) {
  InverseFitSettings fit_settings;
  fit_settings.fit_records = cal.fit_records;
  fit_settings.gradients = settings.gradients;
  fit_settings.solver.max_iterations = 100;
  fit_settings.start = start;
  return fit_settings;
}

}  // namespace

BedCalibrationSettings parse_bed_calibration_settings(const JsonReader& report) {
  BedCalibrationSettings s;
  s.fit_fraction = report.number("fit_fraction", 0.5, Range::open(0.0, 1.0));
  s.cells = report.integer("cells", 100, 10, 5000);
  s.rtol = report.number("rtol", 1e-6, Range::open(0.0, 1.0));
  s.atol = report.number("atol", 1e-10, Range::positive());
  s.bed_threshold = report.number("bed_threshold", 0.5, Range::open(0.0, 1.0));
  s.diffusion_composition = report.boolean("diffusion_composition", false);
  s.gradients = report.choice("gradients", {"sensitivities", "finite_differences"}, "sensitivities") == "sensitivities"
                    ? InverseFitSettings::Gradients::sensitivities
                    : InverseFitSettings::Gradients::finite_differences;
  if (report.has("candidates")) {
    const Json& list = report.raw("candidates");
    if (!list.is_array() || list.empty()) report.fail("candidates", "a non-empty array of law names", list);
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::string pointer = report.pointer_of("candidates") + "/" + std::to_string(k);
      if (!list[k].is_string()) throw InputError(pointer + ": expected a law name, got " + describe_value(list[k]));
      const std::string name = list[k].get<std::string>();
      bool known = false;
      for (const auto& n : segregation_law_names()) known = known || n == name;
      if (!known) {
        throw_unknown_name(pointer, "candidate law", name, segregation_law_names());
      }
      s.candidates.push_back(name);
    }
  }
  return s;
}

std::size_t fit_window_records(const std::vector<double>& times, double fit_fraction) {
  const std::size_t records = times.size();
  if (records < 3) throw InputError("the fit window needs at least 3 records, got " + std::to_string(records));
  std::size_t n = 0;
  const double fit_end = times.front() + fit_fraction * (times.back() - times.front());
  while (n < records && times[n] <= fit_end * (1 + 1e-12)) ++n;
  return std::clamp<std::size_t>(n, 2, records - 1);
}

std::vector<PredictionCandidate> prediction_candidates(const Calibration& cal) {
  std::vector<PredictionCandidate> laws;
  for (const auto& cand : cal.candidates) laws.push_back({cand.name, cand.spec, cand.fit.aic});
  return laws;
}

void write_plotted_fits(H5File& f, const std::vector<PlottedFit>& laws) {
  for (const auto& law : laws) {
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

namespace {

// The plotted kinematic fits: v_x(z) against its exponential law, T against its power of gdot.
void add_kinematic_law_fits(const BedData& bed, const KinematicProfiles& kp, Calibration& cal) {
  const std::size_t nb = bed.bins();
  const auto& gdot = cal.kinematics.shear_rate.value;
  {
    const FitResult& chosen = cal.kinematics.floor_preferred ? cal.kinematics.velocity_floor : cal.kinematics.velocity;
    PlottedFit v{"velocity", chosen.model, "z  [d_S]", "v_x / U", false, bed.z, {}, {}, chosen};
    const bool floor = cal.kinematics.floor_preferred;
    for (std::size_t k = 0; k < nb; ++k) {
      v.y.push_back(kp.vx[k] / bed.U);
      double m = 0.0;
      if (v.fit.size() >= 2 && v.fit.identifiable)
        m = v.fit.value("v_slip") * std::exp(-bed.z[k] / v.fit.value("lambda")) +
            (floor ? v.fit.value("v_floor") : 0.0);
      v.model.push_back(m / bed.U);
    }
    cal.plotted_fits.push_back(v);
    PlottedFit t{"temperature_law",
                 cal.kinematics.temperature_law.model,
                 "shear rate gdot",
                 "T  [g d_S]",
                 true,
                 gdot,
                 kp.T,
                 {},
                 cal.kinematics.temperature_law};
    for (double g : gdot)
      t.model.push_back(t.fit.identifiable && t.fit.size() == 2 ? t.fit.value("a") * std::pow(g, t.fit.value("n"))
                                                                : 0.0);
    cal.plotted_fits.push_back(t);
  }
}

// Diffusion: the MSD profile on the bed, the two laws fitted to it, the preferred one (or the
// published A when neither is identifiable), and their plotted fits.
void calibrate_diffusion(const BedData& bed, const KinematicProfiles& kp, const std::vector<double>& c_mean,
                         bool with_composition, Calibration& cal) {
  const auto& gdot = cal.kinematics.shear_rate.value;
  DiffusionProfile dp;
  std::vector<double> g_d, T_d, dbar_d, c_d;
  for (std::size_t b = 0; b < bed.diffusion.z.size(); ++b) {
    const double z = bed.diffusion.z[b];
    if (z < 0 || z > bed.H) continue;
    dp.z.push_back(z);
    dp.fits.push_back(bed.diffusion.fits[b]);
    dp.D.push_back(bed.diffusion.D[b]);
    dp.D_error.push_back(bed.diffusion.D_error[b]);
    dp.drift_L.push_back(bed.diffusion.drift_L[b]);
    dp.drift_S.push_back(bed.diffusion.drift_S[b]);
    dp.identifiable.push_back(bed.diffusion.identifiable[b]);
    dp.samples.push_back(bed.diffusion.samples[b]);
    g_d.push_back(interpolate_clamped(bed.z, gdot, z));
    T_d.push_back(std::max(interpolate_clamped(bed.z, kp.T, z), 0.0));
    const double c = std::clamp(interpolate_clamped(bed.z, c_mean, z), 0.0, 1.0);
    dbar_d.push_back(c * bed.R * bed.d_S + (1 - c) * bed.d_S);
    c_d.push_back(c);
  }
  if (!dp.z.empty()) cal.diffusion = fit_diffusion_laws(dp, g_d, T_d, dbar_d, c_d, with_composition);
  if (!cal.diffusion.preferred.empty()) {
    cal.diffusion_law = cal.diffusion.preferred;
    cal.diffusion_parameters.clear();
    for (const auto& p : cal.diffusion.of(cal.diffusion_law).parameters) cal.diffusion_parameters.push_back(p.value);
  } else {
    cal.diffusion_law = "shear_rate";
    cal.diffusion_parameters = {default_shear_rate_diffusivity()};  // Utter & Behringer; stated in the report
    cal.diffusion_from_default = true;
  }
  for (const auto& [name, law] : cal.diffusion.all()) {
    if (dp.z.empty()) break;
    // The curve is the continuum's own D of the term (continuum/terms.hpp), at the fitted values;
    // a fit that is not identifiable is drawn as zero.
    const auto& term = continuum::find_diffusion_term(name, "diffusion fit");
    std::vector<double> values(term.parameters.size(), 0.0);
    for (std::size_t k = 0; law->identifiable && k < values.size() && k < law->size(); ++k)
      values[k] = law->parameters[k].value;
    PlottedFit d{"diffusion_" + name, law->model, "z  [d_S]", "D  [d_S sqrt(g d_S)]", false, {}, {}, {}, *law};
    for (std::size_t b = 0; b < dp.z.size(); ++b) {
      if (!dp.identifiable[b]) continue;
      d.x.push_back(dp.z[b]);
      d.y.push_back(dp.D[b]);
      continuum::PointKinematics point;
      point.z = dp.z[b];
      point.gdot = g_d[b];
      point.T = T_d[b];
      d.model.push_back(continuum::diffusion_value(term, values.data(), point, dbar_d[b], c_d[b]));
    }
    if (!d.x.empty()) cal.plotted_fits.push_back(d);
  }
}

// Starting values from the local regressions of omega_L = q (1 - c) (also plotted).
struct LocalStarts {
  double S = 0.0, S_T = 0.0;
};

LocalStarts local_regression_starts(const BedData& bed, const KinematicProfiles& kp, const std::vector<double>& c_mean,
                                    const std::vector<double>& omega_mean, Calibration& cal) {
  const std::size_t nb = bed.bins();
  const auto& gdot = cal.kinematics.shear_rate.value;
  // Local regression of omega_L = q (1 - c) on the shear-rate and temperature laws.
  std::vector<double> x_shear, x_temp, y_omega;
  for (std::size_t k = 0; k < nb; ++k) {
    if (c_mean[k] < 0.02 || c_mean[k] > 0.98) continue;
    x_shear.push_back(gdot[k] * (1 - c_mean[k]));
    x_temp.push_back(std::sqrt(std::max(kp.T[k], 0.0)) * (1 - c_mean[k]));
    y_omega.push_back(omega_mean[k]);
  }
  cal.plotted_fits.push_back(
      proportional_law("omega_L_shear_rate", "omega_L = S gdot (1 - c)", "gdot (1 - c)", x_shear, y_omega, "S", "d_S"));
  cal.plotted_fits.push_back(proportional_law("omega_L_temperature", "omega_L = S_T sqrt(T) (1 - c)", "sqrt(T) (1 - c)",
                                              x_temp, y_omega, "S_T", "1"));
  const auto local = [&](const std::string& name) {
    for (const auto& l : cal.plotted_fits)
      if (l.name == name && l.fit.size() == 1) return l.fit.parameters[0].value;
    return 0.0;
  };
  LocalStarts starts;
  starts.S = local("omega_L_shear_rate") > 0 ? local("omega_L_shear_rate")
                                             : continuum::default_shear_segregation(bed.d_S, bed.R);
  starts.S_T = local("omega_L_temperature");
  if (starts.S_T == 0.0) starts.S_T = 0.1;
  return starts;
}

// The continuum case every candidate shares: the bed, the fit window's kinematic tables and the
// calibrated diffusion.
continuum::ContinuumCase shared_base_case(const BedData& bed, const KinematicProfiles& kp, const Calibration& cal,
                                          const BedCalibrationSettings& settings) {
  const auto& gdot = cal.kinematics.shear_rate.value;
  continuum::ContinuumCase base;
  base.H = bed.H;
  base.R = bed.R;
  base.d_S = bed.d_S;
  base.grid.kind = continuum::GridSpec::Kind::uniform;
  base.grid.cells = settings.cells;
  continuum::ShearRateSpec shear;
  shear.kind = continuum::ShearRateSpec::Kind::table;
  shear.table = bed_table(bed.z, gdot, bed.H, 0.0, 1e300);
  base.kinematics.shear_rate = shear;
  continuum::TemperatureSpec temperature;
  temperature.kind = continuum::TemperatureSpec::Kind::table;
  temperature.table = bed_table(bed.z, kp.T, bed.H, 0.0, 1e300);
  base.kinematics.temperature = temperature;
  continuum::PressureSpec pressure;
  pressure.kind = continuum::PressureSpec::Kind::table;
  pressure.table = bed_table(bed.z, kp.p, bed.H, 0.0, 1e300);
  base.kinematics.pressure = pressure;
  continuum::SolidFractionSpec phi;
  phi.kind = continuum::SolidFractionSpec::Kind::table;
  phi.table = bed_table(bed.z, kp.phi, bed.H, 0.05, 0.95);
  base.kinematics.solid_fraction = phi;
  base.diffusion = {cal.diffusion_law, cal.diffusion_parameters};
  base.solver.rtol = settings.rtol;
  base.solver.atol = settings.atol;
  base.solver.max_wall_seconds = 120;

  return base;
}

// One candidate's inverse fit, and its fitted case as it runs over the whole DEM span from the
// DEM's first profile.
Candidate fit_candidate(const std::string& name, const continuum::ContinuumCase& base, const BedData& bed,
                        const LocalStarts& starts, const Calibration& cal, const BedCalibrationSettings& settings) {
  const std::size_t records = bed.records();
  const continuum::Grid grid = continuum::make_grid(base.grid, base.H);
  const std::size_t cells = grid.size();
  const ObservedProfiles observed{bed.times, bed.z, bed.c};
  const SegregationLaw& law = find_segregation_law(name, "/report/candidates");
  // Start from the local regressions where they give a usable value, else the published one.
  std::vector<double> start = law_start(law, bed.d_S, bed.R);
  for (std::size_t k = 0; k < law.parameters.size(); ++k) {
    const std::string p = law.parameters[k].name;
    if (p == "S" && starts.S > 0) start[k] = starts.S;
    if (p == "S_T" && starts.S_T != 0.0) start[k] = starts.S_T;
  }
  const InverseFit inverse = fit_inverse(base, observed, law, candidate_fit_settings(cal, settings, start));
  const bool usable = inverse.values.size() == start.size() && std::all_of(inverse.values.begin(), inverse.values.end(),
                                                                           [](double v) { return std::isfinite(v); });
  const std::vector<double> values = usable ? inverse.values : start;
  Candidate cand{name, inverse.fit, law.continuum_case(base, values), values, law.help};
  if (!usable) {
    cand.fit.identifiable = false;
    cand.fit.reason = "the inverse fit returned no finite values; the start values are used";
  }
  cand.spec.initial.kind = continuum::InitialSpec::Kind::cells;
  cand.spec.initial.cells = bed_profile_on_cells(bed, 0, grid.centres);
  double mass = 0.0;
  for (std::size_t i = 0; i < cells; ++i) mass += grid.widths[i] * cand.spec.initial.cells[i];
  cand.spec.c_mean = std::clamp(mass / bed.H, 1e-6, 1 - 1e-6);
  cand.spec.time.outputs.clear();
  for (std::size_t k = 1; k < records; ++k) cand.spec.time.outputs.push_back(bed.times[k] - bed.times.front());
  cand.spec.time.t_end = cand.spec.time.outputs.back();
  return cand;
}

// Preferred: the smallest AIC among the identifiable fits; among all finite fits when none is.
std::string preferred_candidate(const Calibration& cal) {
  double best_aic = 1e300;
  std::string preferred;
  for (bool need_identifiable : {true, false}) {
    for (const auto& cand : cal.candidates)
      if ((cand.fit.identifiable || !need_identifiable) && std::isfinite(cand.fit.aic) && cand.fit.aic < best_aic) {
        best_aic = cand.fit.aic;
        preferred = cand.name;
      }
    if (!preferred.empty()) break;
  }
  return preferred.empty() ? cal.candidates.front().name : preferred;
}

}  // namespace

Calibration calibrate(const BedData& bed, const BedCalibrationSettings& settings) {
  Calibration cal;
  const std::size_t nb = bed.bins();
  cal.fit_records = fit_window_records(bed.times, settings.fit_fraction);
  cal.fit_end_time = bed.times[cal.fit_records - 1];

  // Kinematics: averages over the fit window (what is known when the forecast starts).
  KinematicProfiles kp;
  kp.z = bed.z;
  kp.vx = time_average(bed.vx, nb, 0, cal.fit_records);
  kp.T = time_average(bed.T, nb, 0, cal.fit_records);
  kp.p = time_average(bed.p, nb, 0, cal.fit_records);
  kp.phi = time_average(bed.phi, nb, 0, cal.fit_records);
  kp.shear_rate = time_average(bed.shear_rate, nb, 0, cal.fit_records);
  cal.kinematics = fit_kinematics(kp);
  const auto c_mean = time_average(bed.c, nb, 0, cal.fit_records);
  const auto omega_mean = time_average(bed.omega_L, nb, 0, cal.fit_records);
  add_kinematic_law_fits(bed, kp, cal);
  calibrate_diffusion(bed, kp, c_mean, settings.diffusion_composition, cal);
  const LocalStarts starts = local_regression_starts(bed, kp, c_mean, omega_mean, cal);
  const continuum::ContinuumCase base = shared_base_case(bed, kp, cal, settings);
  const auto& wanted = settings.candidates.empty() ? segregation_law_names() : settings.candidates;
  for (const auto& name : wanted) cal.candidates.push_back(fit_candidate(name, base, bed, starts, cal, settings));
  add_realisation_errors(base, bed, settings, cal);
  cal.preferred = preferred_candidate(cal);
  return cal;
}

void add_realisation_errors(const continuum::ContinuumCase& base, const BedData& bed,
                            const BedCalibrationSettings& settings, Calibration& cal) {
  const std::size_t members = bed.member_c.size();
  if (members < 3) return;
  std::vector<std::vector<double>> others;
  for (std::size_t j = 0; j < members; ++j) others.push_back(leave_one_out_c(bed, j));
  for (auto& cand : cal.candidates) {
    if (!cand.fit.identifiable) continue;
    const SegregationLaw& law = find_segregation_law(cand.name, "/report/candidates");
    const InverseFitSettings fit_settings = candidate_fit_settings(cal, settings, cand.values);
    std::vector<std::vector<double>> refits(cand.values.size());
    bool complete = true;
    for (std::size_t j = 0; j < members && complete; ++j) {
      const InverseFit refit = fit_inverse(base, ObservedProfiles{bed.times, bed.z, others[j]}, law, fit_settings);
      complete = refit.values.size() == cand.values.size();
      for (std::size_t k = 0; complete && k < refit.values.size(); ++k) {
        complete = std::isfinite(refit.values[k]);
        refits[k].push_back(refit.values[k]);
      }
    }
    if (!complete) continue;
    for (std::size_t k = 0; k < cand.fit.parameters.size(); ++k)
      cand.fit.parameters[k].realisation_error = jackknife_standard_error(refits[k]);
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
  Json diffusion = {{"term", spec.diffusion.name}};
  for (std::size_t p = 0; p < d_info.parameters.size(); ++p)
    diffusion[d_info.parameters[p].name] = spec.diffusion.parameters.at(p);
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

const Candidate* Calibration::candidate(const std::string& law) const {
  for (const auto& cand : candidates)
    if (cand.name == law) return &cand;
  return nullptr;
}

Json closure_json(const BedData& bed, const Calibration& cal, const Json& resolved_settings) {
  const Candidate* best = cal.candidate(cal.preferred);
  if (!best) throw RunError("no fitted candidate named '" + cal.preferred + "'");
  ClosureContent content;
  content.d_S = bed.d_S;
  content.R = bed.R;
  content.H = bed.H;
  content.segregation_law = best->name;
  content.segregation = best->fit;
  content.diffusion_law = cal.diffusion_law;
  content.diffusion = cal.diffusion.of(cal.diffusion_law);
  if (cal.diffusion_from_default) {
    if (content.diffusion.parameters.empty()) {  // no MSD fit at all: the closure still names the A used
      content.diffusion.model = "D = A gdot dbar^2";
      content.diffusion.parameters = {
          {"A", "1", cal.diffusion_parameters.front(), std::numeric_limits<double>::quiet_NaN()}};
      content.diffusion.covariance = {std::numeric_limits<double>::quiet_NaN()};
    }
    content.diffusion.identifiable = false;
    content.diffusion.reason =
        bed.diffusion.z.empty()
            ? "no displacement sums written within the fit window; the run used the published " +
                  default_shear_rate_diffusivity_text()
            : "the MSD fits were not identifiable; the run used the published " + default_shear_rate_diffusivity_text();
  }
  const auto& k = best->spec.kinematics;
  const auto table = [](const continuum::Table& t) { return Table1D{t.z, t.value}; };
  if (k.shear_rate) content.shear_rate = table(k.shear_rate->table);
  if (k.temperature) content.temperature = table(k.temperature->table);
  if (k.pressure) content.pressure = table(k.pressure->table);
  if (k.solid_fraction) content.solid_fraction = table(k.solid_fraction->table);
  Json candidates = Json::object();
  for (const auto& cand : cal.candidates) {
    candidates[cand.name] = cand.fit.to_json();
    candidates[cand.name]["law"] = cand.terms;
    // What the prediction runs with: the fitted values, or the start values of a failed fit (so
    // `granseg compare` reruns exactly what `granseg run` compared).
    const SegregationLaw& law = find_segregation_law(cand.name, "/fits/candidates");
    Json used = Json::object();
    for (std::size_t p = 0; p < law.parameters.size() && p < cand.values.size(); ++p)
      used[law.parameters[p].name] = cand.values[p];
    candidates[cand.name]["values_used"] = used;
  }
  Json local = Json::object();
  for (const auto& law : cal.plotted_fits) local[law.name] = law.fit.to_json();
  content.fits = {
      {"fit_window", {{"records", cal.fit_records}, {"t_start", bed.times.front()}, {"t_end", cal.fit_end_time}}},
      {"bed", {{"z_offset_in_dem", bed.z_offset}, {"U", bed.U}}},
      {"velocity", cal.kinematics.velocity.to_json()},
      {"velocity_with_floor", cal.kinematics.velocity_floor.to_json()},
      {"temperature_law", cal.kinematics.temperature_law.to_json()},
      {"candidates", candidates},
      {"local_segregation", local},
      {"continuum", continuum_block(best->spec)}};
  content.fits.update(cal.diffusion.to_json());
  content.data_hash = bed.data_hash;
  content.settings = resolved_settings;
  return make_closure_json(content);
}

}  // namespace granseg::calibration
