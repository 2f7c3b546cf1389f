// Stage 2 of `granseg run`: closures from the DEM data of the fit window (the first part of the
// run). Kinematics and diffusion come from the calibration library's fits; each candidate
// segregation law is then fitted twice: by local regression of omega_L on the law (a start value
// and a plot), and by the inverse fit that matters, in which the continuum, started from the
// DEM's own first profile with the fitted kinematics, is matched to the DEM's C_L(z, t) over the
// fit window (calibration/inverse_fit.hpp, the laws of calibration/segregation_laws.hpp).
#include "app/run_pipeline.hpp"
#include "common/errors.hpp"
#include "calibration/inverse_fit.hpp"
#include "calibration/segregation_laws.hpp"
#include "continuum/model.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::app::pipeline {

namespace {

double interpolate(const std::vector<double>& zs, const std::vector<double>& vs, double z) {
  if (z <= zs.front()) return vs.front();
  if (z >= zs.back()) return vs.back();
  const auto it = std::upper_bound(zs.begin(), zs.end(), z);
  const std::size_t b = static_cast<std::size_t>(it - zs.begin()), a = b - 1;
  return vs[a] + (vs[b] - vs[a]) * (z - zs[a]) / (zs[b] - zs[a]);
}

// A table covering [0, H] exactly (the continuum requires it), values clamped to [lo, hi].
continuum::Table bed_table(const std::vector<double>& zs, const std::vector<double>& vs, double H, double lo,
                           double hi) {
  continuum::Table t;
  t.z.push_back(0.0);
  for (double z : zs)
    if (z > 1e-9 && z < H - 1e-9) t.z.push_back(z);
  t.z.push_back(H);
  for (double z : t.z) t.value.push_back(std::clamp(interpolate(zs, vs, z), lo, hi));
  return t;
}

LawFit proportional_law(const std::string& name, const std::string& title, const std::string& x_label,
                        const std::vector<double>& x, const std::vector<double>& y, const std::string& parameter,
                        const std::string& unit) {
  LawFit law{name, title, x_label, "omega_L  [sqrt(g d_S)]", false, x, y, {}, {}};
  if (x.size() >= 3) {
    law.fit = calibration::linear_fit(x, y, {}, {parameter}, {unit}, title);
    const double b = law.fit.size() == 1 ? law.fit.parameters[0].value : 0.0;
    for (double v : x) law.model.push_back(b * v);
  } else {
    law.fit.model = title;
    law.fit.reason = "fewer than 3 bins inside the mixture";
    law.model.assign(x.size(), 0.0);
  }
  return law;
}

}  // namespace

const std::vector<std::string>& candidate_law_names() {
  static const std::vector<std::string> names = calibration::segregation_law_names();
  return names;
}

std::vector<double> bed_profile_on_cells(const BedData& bed, std::size_t record, const std::vector<double>& centres) {
  const std::size_t nb = bed.bins();
  const std::vector<double> row(bed.c.begin() + static_cast<std::ptrdiff_t>(record * nb),
                                bed.c.begin() + static_cast<std::ptrdiff_t>((record + 1) * nb));
  std::vector<double> out;
  for (double z : centres) out.push_back(std::clamp(interpolate(bed.z, row, z), 0.0, 1.0));
  return out;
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

Calibration calibrate(const BedData& bed, const RunSettings& settings) {
  Calibration cal;
  const std::size_t records = bed.records(), nb = bed.bins();
  const double fit_end = bed.times.front() + settings.fit_fraction * (bed.times.back() - bed.times.front());
  while (cal.fit_records < records && bed.times[cal.fit_records] <= fit_end * (1 + 1e-12)) ++cal.fit_records;
  cal.fit_records = std::clamp<std::size_t>(cal.fit_records, 2, records - 1);
  cal.fit_end_time = bed.times[cal.fit_records - 1];

  // Kinematics: averages over the fit window (what is known when the forecast starts).
  calibration::KinematicProfiles kp;
  kp.z = bed.z;
  kp.vx = time_average(bed.vx, nb, 0, cal.fit_records);
  kp.T = time_average(bed.T, nb, 0, cal.fit_records);
  kp.p = time_average(bed.p, nb, 0, cal.fit_records);
  kp.phi = time_average(bed.phi, nb, 0, cal.fit_records);
  kp.shear_rate = time_average(bed.shear_rate, nb, 0, cal.fit_records);
  cal.kinematics = calibration::fit_kinematics(kp);
  const auto& gdot = cal.kinematics.shear_rate.value;
  const auto c_mean = time_average(bed.c, nb, 0, cal.fit_records);
  const auto omega_mean = time_average(bed.omega_L, nb, 0, cal.fit_records);

  {
    const calibration::FitResult& chosen =
        cal.kinematics.floor_preferred ? cal.kinematics.velocity_floor : cal.kinematics.velocity;
    LawFit v{"velocity", chosen.model, "z  [d_S]", "v_x / U", false, bed.z, {}, {}, chosen};
    const bool floor = cal.kinematics.floor_preferred;
    for (std::size_t k = 0; k < nb; ++k) {
      v.y.push_back(kp.vx[k] / bed.U);
      double m = 0.0;
      if (v.fit.size() >= 2 && v.fit.identifiable)
        m = v.fit.value("v_slip") * std::exp(-bed.z[k] / v.fit.value("lambda")) + (floor ? v.fit.value("v_floor") : 0.0);
      v.model.push_back(m / bed.U);
    }
    cal.laws.push_back(v);
    LawFit t{"temperature_law", cal.kinematics.temperature_law.model, "shear rate gdot", "T  [g d_S]", true,
             gdot, kp.T, {}, cal.kinematics.temperature_law};
    for (double g : gdot)
      t.model.push_back(t.fit.identifiable && t.fit.size() == 2 ? t.fit.value("a") * std::pow(g, t.fit.value("n")) : 0.0);
    cal.laws.push_back(t);
  }

  // Diffusion: the MSD profile on the bed, then the two laws.
  calibration::DiffusionProfile dp;
  std::vector<double> g_d, T_d, dbar_d;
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
    g_d.push_back(interpolate(bed.z, gdot, z));
    T_d.push_back(std::max(interpolate(bed.z, kp.T, z), 0.0));
    const double c = std::clamp(interpolate(bed.z, c_mean, z), 0.0, 1.0);
    dbar_d.push_back(c * bed.R * bed.d_S + (1 - c) * bed.d_S);
  }
  if (!dp.z.empty()) cal.diffusion = calibration::fit_diffusion_laws(dp, g_d, T_d, dbar_d);
  if (cal.diffusion.preferred == "temperature") {
    cal.diffusion_law = "temperature";
    cal.diffusion_coefficient = cal.diffusion.temperature.value("B");
  } else if (cal.diffusion.preferred == "shear_rate") {
    cal.diffusion_law = "shear_rate";
    cal.diffusion_coefficient = cal.diffusion.shear_rate.value("A");
  } else {
    cal.diffusion_law = "shear_rate";
    cal.diffusion_coefficient = 0.042;  // Utter & Behringer; stated in the report
    cal.diffusion_from_default = true;
  }
  for (const auto* law : {&cal.diffusion.shear_rate, &cal.diffusion.temperature}) {
    if (dp.z.empty()) break;
    const bool shear = law == &cal.diffusion.shear_rate;
    LawFit d{shear ? "diffusion_shear_rate" : "diffusion_temperature", law->model, "z  [d_S]", "D  [d_S sqrt(g d_S)]",
             false, {}, {}, {}, *law};
    for (std::size_t b = 0; b < dp.z.size(); ++b) {
      if (!dp.identifiable[b]) continue;
      d.x.push_back(dp.z[b]);
      d.y.push_back(dp.D[b]);
      const double coef = law->identifiable && law->size() == 1 ? law->parameters[0].value : 0.0;
      d.model.push_back(shear ? coef * g_d[b] * dbar_d[b] * dbar_d[b] : coef * dbar_d[b] * std::sqrt(T_d[b]));
    }
    if (!d.x.empty()) cal.laws.push_back(d);
  }

  // Local regression of omega_L = q (1 - c) on the shear-rate and temperature laws.
  std::vector<double> x_shear, x_temp, y_omega;
  for (std::size_t k = 0; k < nb; ++k) {
    if (c_mean[k] < 0.02 || c_mean[k] > 0.98) continue;
    x_shear.push_back(gdot[k] * (1 - c_mean[k]));
    x_temp.push_back(std::sqrt(std::max(kp.T[k], 0.0)) * (1 - c_mean[k]));
    y_omega.push_back(omega_mean[k]);
  }
  cal.laws.push_back(proportional_law("omega_L_shear_rate", "omega_L = S gdot (1 - c)", "gdot (1 - c)", x_shear,
                                      y_omega, "S", "d_S"));
  cal.laws.push_back(proportional_law("omega_L_temperature", "omega_L = S_T sqrt(T) (1 - c)", "sqrt(T) (1 - c)",
                                      x_temp, y_omega, "S_T", "1"));
  const auto local = [&](const std::string& name) {
    for (const auto& l : cal.laws)
      if (l.name == name && l.fit.size() == 1) return l.fit.parameters[0].value;
    return 0.0;
  };
  const double S0 = local("omega_L_shear_rate") > 0 ? local("omega_L_shear_rate") : 0.26 * bed.d_S * std::log(bed.R);
  double ST0 = local("omega_L_temperature");
  if (ST0 == 0.0) ST0 = 0.1;

  // The continuum case every candidate shares.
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
  base.diffusion = {cal.diffusion_law, {cal.diffusion_coefficient}};
  base.solver.rtol = settings.rtol;
  base.solver.atol = settings.atol;
  base.solver.max_wall_seconds = 120;

  const continuum::Grid grid = continuum::make_grid(base.grid, base.H);
  const std::size_t cells = grid.size();
  const calibration::ObservedProfiles observed{bed.times, bed.z, bed.c};
  const auto& wanted = settings.candidates.empty() ? candidate_law_names() : settings.candidates;
  double best_aic = 1e300;
  for (const auto& name : wanted) {
    const calibration::SegregationLaw& law = calibration::find_segregation_law(name, "/report/candidates");
    // Start from the local regressions where they give a usable value, else the published one.
    std::vector<double> start = calibration::law_start(law, bed.d_S, bed.R);
    for (std::size_t k = 0; k < law.parameters.size(); ++k) {
      const std::string p = law.parameters[k].name;
      if (p == "S" && S0 > 0) start[k] = S0;
      if (p == "S_T" && ST0 != 0.0) start[k] = ST0;
    }
    calibration::InverseFitSettings fit_settings;
    fit_settings.fit_records = cal.fit_records;
    fit_settings.solver.max_iterations = 100;
    fit_settings.start = start;
    const calibration::InverseFit inverse = calibration::fit_inverse(base, observed, law, fit_settings);
    const bool usable = inverse.values.size() == start.size() &&
                        std::all_of(inverse.values.begin(), inverse.values.end(), [](double v) { return std::isfinite(v); });
    Candidate cand{name, inverse.fit, calibration::apply_law(base, law, usable ? inverse.values : start), law.help};
    if (!usable) {
      cand.fit.identifiable = false;
      cand.fit.reason = "the inverse fit returned no finite values; the start values are used";
    }
    // The fitted case as it runs over the whole DEM span, from the DEM's first profile.
    cand.spec.initial.kind = continuum::InitialSpec::Kind::cells;
    cand.spec.initial.cells = bed_profile_on_cells(bed, 0, grid.centres);
    double mass = 0.0;
    for (std::size_t i = 0; i < cells; ++i) mass += grid.widths[i] * cand.spec.initial.cells[i];
    cand.spec.c_mean = std::clamp(mass / bed.H, 1e-6, 1 - 1e-6);
    cand.spec.time.outputs.clear();
    for (std::size_t k = 1; k < records; ++k) cand.spec.time.outputs.push_back(bed.times[k] - bed.times.front());
    cand.spec.time.t_end = cand.spec.time.outputs.back();
    cal.candidates.push_back(std::move(cand));
  }
  // Preferred: the smallest AIC among the identifiable fits; among all finite fits when none is.
  for (bool need_identifiable : {true, false}) {
    for (const auto& cand : cal.candidates)
      if ((cand.fit.identifiable || !need_identifiable) && std::isfinite(cand.fit.aic) && cand.fit.aic < best_aic) {
        best_aic = cand.fit.aic;
        cal.preferred = cand.name;
      }
    if (!cal.preferred.empty()) break;
  }
  if (cal.preferred.empty()) cal.preferred = cal.candidates.front().name;
  return cal;
}

}  // namespace granseg::app::pipeline
