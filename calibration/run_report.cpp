#include "calibration/run_report.hpp"

#include "calibration/default_diffusivity.hpp"
#include "continuum/terms.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace granseg::calibration {

namespace {

std::string num(double v, int digits = 4) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

void parameter_rows(std::ostringstream& md, const std::string& what, const FitResult& fit) {
  for (const auto& p : fit.parameters)
    md << "| " << what << " | " << p.name << " | " << num(p.value) << " | " << num(p.standard_error)
       << (std::isfinite(p.realisation_error) ? " (over realisations: " + num(p.realisation_error) + ")"
                                              : std::string())
       << " | " << (p.unit.empty() ? "-" : p.unit) << " | " << (fit.identifiable ? "yes" : "no: " + fit.reason)
       << " |\n";
  if (fit.parameters.empty())
    md << "| " << what << " | - | - | - | - | " << (fit.reason.empty() ? "not fitted" : fit.reason) << " |\n";
}

Json law_scores_json(const LawComparison& law) {
  Json scores = {{"rms", law.rms}, {"bottom_peak", law.bottom_peak}};
  for (const auto& [name, value] : scalar_scores(law)) scores[name] = std::isfinite(value) ? Json(value) : Json();
  return scores;
}

Json drift_json(const KinematicDrift& drift) {
  Json out = Json::object();
  for (const auto& [name, value] : drift_entries(drift)) out[name] = std::isfinite(value) ? Json(value) : Json();
  return out;
}

// The seeds of an ensemble's realisations, "1, 2, 3".
std::string seeds_text(const BedData& bed) {
  std::string text;
  for (std::size_t m = 0; m < bed.seeds.size(); ++m) text += (m ? ", " : "") + std::to_string(bed.seeds[m]);
  return text;
}

// "" for one DEM run; "3 realisations (seeds 1, 2, 3); the first: " for an ensemble.
std::string realisations_text(const BedData& bed) {
  if (bed.seeds.size() < 2) return "";
  return std::to_string(bed.seeds.size()) + " realisations (seeds " + seeds_text(bed) + "); the first: ";
}

}  // namespace

namespace {

// "a, b, c" of the entries of `list` that start (or, with keep = false, do not start) with `prefix`,
// the prefix removed.
std::string joined(const std::vector<std::string>& list, const std::string& prefix, bool keep) {
  std::string text;
  for (const auto& item : list)
    if ((item.rfind(prefix, 0) == 0) == keep)
      text += (text.empty() ? "" : ", ") + (keep ? item.substr(prefix.size()) : item);
  while (!text.empty() && text.back() == ' ') text.pop_back();  // "mean parameter band of: a b "
  return text;
}

// What each band holds, in one sentence each, from the comparison's own records of it.
void band_sentences(std::ostringstream& md, const SteadyComparison& s, const SteadyLawComparison* preferred) {
  const std::string skipped = "not in band: ";
  md << "- **Parameter band** (2 sigma): the closure's parameter covariance pushed through the steady "
        "profile's parameter derivatives";
  if (preferred) {
    const std::string in = joined(preferred->band_parameters, skipped, false);
    const std::string out = joined(preferred->band_parameters, skipped, true);
    md << "; for " << preferred->name << " it holds " << (in.empty() ? std::string("no parameter") : in)
       << (out.empty() ? std::string() : " (left out: " + out + ")");
  }
  md << ".\n- **Whole band**: the parameter band, ";
  if (s.average)
    md << "twice the standard deviation of the steady profiles of the " << s.average_members.size()
       << " identifiable laws (" << joined(s.average_members, skipped, false) << ")";
  else
    md << "no law-choice spread (no identifiable law)";
  if (s.drift_source.rfind(skipped, 0) == 0)
    md << "; the kinematic drift is left out (" << s.drift_source.substr(skipped.size()) << ")";
  else
    md << " and the kinematic drift (the law's steady profile on the " << s.drift_source << " minus the fit window's)";
  md << ", added in quadrature cell by cell.\n";
  if (s.average)
    md << "- **Law average**: the equal-weight mean of those laws' steady profiles; its parameter band is the "
       << joined(s.average->band_parameters, skipped, false) << ".\n";
  md << "\n";
}

// One row of the steady table: a prediction's scores against the DEM, both bands side by side.
void steady_row(std::ostringstream& md, const std::string& label, const SteadyLawComparison& law) {
  md << "| " << label << " | " << num(law.rms, 3) << " | " << num(law.SI, 3) << " +-" << num(law.SI_band, 2) << " | "
     << num(100.0 * law.SI_error, 3) << " % | " << num(law.features.bottom_min, 3) << " | " << num(law.features.peak, 3)
     << " | " << num(law.features.peak_z, 3) << " | " << num(100.0 * law.coverage, 3) << " % | "
     << num(law.band_mean_half_width, 2) << " | " << num(100.0 * law.total_coverage, 3) << " % | "
     << num(law.total_band_mean_half_width, 2) << " | " << num(law.dx95) << " |\n";
}

// The table: the DEM's own row, the preferred law and the law average (the headline), then the
// other candidates.
void steady_table(std::ostringstream& md, const SteadyComparison& s, const SteadyLawComparison* preferred) {
  const SteadyAssessment& a = s.dem.assessment;
  md << "| prediction | steady RMS | SI | SI error | bottom min | peak | peak z | parameter band coverage | "
        "parameter band half-width | whole band coverage | whole band half-width | dx_95 |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  md << "| DEM (steady window) | - | " << num(s.dem_SI, 3) << " +-" << num(s.dem_SI_error, 2) << " | - | "
     << num(s.dem_features.bottom_min, 3) << " | " << num(s.dem_features.peak, 3) << " | "
     << num(s.dem_features.peak_z, 3) << " | - | - | - | - | "
     << (a.dx95_found ? num(a.dx95) + " +- " + num(a.dx95_error, 2) : std::string("n/a")) << " |\n";
  if (preferred) steady_row(md, "**" + preferred->name + "** (preferred)", *preferred);
  if (s.average) steady_row(md, "**" + s.average->name + "**", *s.average);
  for (const auto& law : s.laws)
    if (&law != preferred) steady_row(md, law.name + (law.identifiable ? "" : " (not identifiable)"), law);
  md << "\n";
}

// The headline: the DEM's steady state, and the preferred law's and the law average's steady
// predictions against it with both bands.
void steady_section(std::ostringstream& md, const SteadyReport& steady, const std::string& preferred) {
  const SteadyAssessment& a = steady.dem.assessment;
  md << "## Steady state\n\n";
  md << "The DEM's steady state, judged from its own SI(dx) series (docs/steady_state.md): **" << describe_steady(a)
     << "**";
  if (a.dx95_found) md << "; dx_95 = " << num(a.dx95) << " +- " << num(a.dx95_error, 2) << " d_S";
  md << ".\n\n";
  if (!steady.comparison) {
    md << "No steady comparison: " << steady.not_compared << "\n\n";
    return;
  }
  const SteadyComparison& s = *steady.comparison;
  const SteadyLawComparison* pref = nullptr;
  for (const auto& law : s.laws)
    if (law.name == preferred) pref = &law;
  md << "Each law's steady profile (continuum steady mode, the DEM's steady mass of large grains) and the law "
        "average against the DEM's steady profile (mean over the window, "
     << (s.dem.errors == "realisations"
             ? "errors over " + std::to_string(s.dem.realisations) + " realisations"
             : "batch-mean errors" + (s.dem.realisations > 1
                                          ? ", " + std::to_string(s.dem.realisations) + " realisations"
                                          : std::string()))
     << "). dx_95: where SI first completes 95 % of its change to the steady value, the model's from its transient "
        "from the DEM's first profile. Coverage: the share of cells where the DEM's steady C_L lies inside the "
        "band; half-width: the band's mean over the cells.\n\n";
  band_sentences(md, s, pref);
  steady_table(md, s, pref);
}

Json steady_json(const SteadyReport& steady) {
  const SteadyAssessment& a = steady.dem.assessment;
  Json out = {{"dem_steady", a.steady},
              {"window", {a.window_start, a.window_end}},
              {"trend", a.trend},
              {"trend_error", a.trend_error},
              {"profile_chi2", a.profile_chi2}};
  if (steady.comparison) {
    out["comparison"] = steady_comparison_json(*steady.comparison);
    // What the law average's parameter band is, as every law's entry says of its own.
    if (steady.comparison->average)
      out["comparison"]["law_average"]["band_parameters"] = steady.comparison->average->band_parameters;
  } else
    out["not_compared"] = steady.not_compared;
  return out;
}

}  // namespace

namespace {

// What each stage did, for the wall-time table.
std::string stage_description(const std::string& stage, const DemStageReport& dem, const BedData& bed,
                              const Calibration& cal) {
  if (stage == "dem")
    return realisations_text(bed) + std::to_string(dem.flowing) + " flowing grains, settled in " +
           num(dem.settle.time) + " time units, sheared to t = " + num(dem.end_time) +
           " (dx = " + num(dem.end_time * bed.U) + " d_S), " + num(static_cast<double>(dem.particle_steps)) +
           " particle-steps on " + std::to_string(dem.threads) + " thread(s)";
  if (stage == "calibrate")
    return "kinematics, diffusion (MSD), local regressions, inverse fit of " + std::to_string(cal.candidates.size()) +
           " candidate laws on the fit window";
  if (stage == "continuum")
    return "free run of the preferred law from the DEM's first profile over the DEM's time span";
  if (stage == "compare") return "free runs and held-out forecasts of every candidate";
  if (stage == "plots") return "scripts/plot_report.py";
  return "";
}

void stages_section(std::ostringstream& md, const DemStageReport& dem, const BedData& bed, const Calibration& cal,
                    const std::vector<StageTime>& times) {
  md << "## Stages and wall time\n\n| stage | wall time [s] | what |\n|---|---|---|\n";
  for (const auto& t : times)
    md << "| " << t.stage << " | " << num(t.seconds, 3) << " | " << stage_description(t.stage, dem, bed, cal) << " |\n";
}

void data_section(std::ostringstream& md, const BedData& bed, const Calibration& cal) {
  md << "\n## Data\n\n";
  if (bed.seeds.size() > 1)
    md << "The mean of " << bed.seeds.size() << " DEM realisations of this case (`dem.h5`, `dem_2.h5`, ...; seeds "
       << seeds_text(bed) << "), record by record on the first one's bed grid; the diffusion from their pooled "
       << "displacement sums. ";
  md << "Bed: H = " << num(bed.H) << " d_S (DEM z = " << num(bed.z_offset) << " is z = 0 here), R = " << num(bed.R)
     << ", U = " << num(bed.U) << ". " << bed.records() << " DEM profile records from t = " << num(bed.times.front())
     << " to " << num(bed.times.back()) << ". Fit window: records 0.." << cal.fit_records - 1
     << " (t <= " << num(cal.fit_end_time) << ", dx <= " << num(cal.fit_end_time * bed.U) << "); held-out window: the "
     << bed.records() - cal.fit_records << " later records. Data hash " << bed.data_hash << ".\n\n";
}

// Where the diffusion coefficient every candidate uses came from.
std::string diffusion_source(const BedData& bed, const Calibration& cal) {
  if (!cal.diffusion_from_default) return " (MSD fit)";
  const std::string published = "published " + default_shear_rate_diffusivity_text() + " used)";
  return bed.diffusion.z.empty() ? " (no displacement sums written within the fit window: " + published
                                 : " (the MSD fits were not identifiable: " + published;
}

void parameters_section(std::ostringstream& md, const BedData& bed, const Calibration& cal) {
  md << "## Fitted parameters\n\nStandard errors from the Jacobian (J^T J)^-1 s^2; the residuals of "
        "profiles are correlated, so they are lower bounds. With 3 or more realisations the inverse fits' "
        "parameters also carry the delete-one jackknife error over the realisations (each refitted on the "
        "mean of the others), an honest measure of how far another ensemble's fit would land.\n\n";
  md << "| fit | parameter | value | std. error | unit | identifiable |\n|---|---|---|---|---|---|\n";
  parameter_rows(md, "v_x exponential",
                 cal.kinematics.floor_preferred ? cal.kinematics.velocity_floor : cal.kinematics.velocity);
  parameter_rows(md, "T = a gdot^n", cal.kinematics.temperature_law);
  for (const auto& [name, law] : cal.diffusion.all()) parameter_rows(md, "diffusion " + law->model, *law);
  for (const auto& law : cal.plotted_fits)
    if (law.name.rfind(local_segregation_prefix, 0) == 0) parameter_rows(md, "local " + law.title, law.fit);
  for (const auto& cand : cal.candidates) parameter_rows(md, "inverse " + cand.name + ": " + cand.terms, cand.fit);
  md << "\nDiffusion used in every candidate (smallest corrected AIC among the MSD fits): " << cal.diffusion_law
     << " law,";
  const auto& terms = continuum::find_diffusion_term(cal.diffusion_law, "/diffusion/law").parameters;
  for (std::size_t k = 0; k < terms.size() && k < cal.diffusion_parameters.size(); ++k)
    md << " " << terms[k].name << " = " << num(cal.diffusion_parameters[k]);
  md << diffusion_source(bed, cal)
     << ". Preferred segregation law (smallest AIC on the fit window among the identifiable inverse fits): **"
     << cal.preferred << "**.\n\n";
}

void jackknife_table(std::ostringstream& md, const Comparison& cmp) {
  if (!std::isfinite(cmp.laws.front().dSI_dem_se)) return;
  md << "\nThe DEM data are the mean of " << cmp.realisations
     << " realisations. Standard errors over them (delete-one jackknife: every score recomputed on the mean "
        "of the other realisations, closure held fixed): the DEM's dSI is "
     << num(cmp.laws.front().dSI_dem) << " +- " << num(cmp.laws.front().dSI_dem_se) << ".\n\n"
     << "| law | skill | +- | dSI model | +- | dSI rel. err | +- |\n|---|---|---|---|---|---|---|\n";
  for (const auto& law : cmp.laws)
    md << "| " << law.name << " | " << num(law.skill, 3) << " | " << num(law.skill_se, 3) << " | " << num(law.dSI_model)
       << " | " << num(law.dSI_model_se) << " | " << num(law.dSI_error, 3) << " | " << num(law.dSI_error_se, 3)
       << " |\n";
}

void transient_section(std::ostringstream& md, const Comparison& cmp) {
  md << "## Transient comparison per candidate law (secondary: held-out window)\n\nRMS of C_L(z) on the continuum "
        "cells. Free run: from the DEM's first "
        "profile over the whole run. Held-out forecast: from the DEM's profile at the end of the fit window. "
        "Persistence: the DEM's profile at the end of the fit window, kept. Skill = 1 - RMS_model / "
        "RMS_persistence. dSI: change of SI over the held-out window from the least-squares line "
        "through SI(t) from the fit-window end on, for DEM and forecast alike; "
        "the last-minus-first differences of single snapshots are in summary.json (dSI_*_endpoints).\n\n";
  md << "Noise floor: fitting every cell's DEM C_L with its own straight line in time over the held-out records "
        "leaves an RMS of "
     << num(cmp.noise_floor_rms) << ", so no smooth forecast scores a skill above about " << num(cmp.skill_ceiling, 3)
     << " against this persistence (a diagnostic; it uses the held-out data).\n\n";
  const std::string drift = describe_drift(cmp.drift);
  if (!drift.empty())
    md << "Kinematic drift: the DEM's mean profiles over the held-out records differ from the fit window's, "
          "on which every closure's kinematics rest, by (relative RMS over the bed) "
       << drift << ".\n\n";
  md << "| law | AIC (fit) | RMS last | SI RMS | SI max err | held-out RMS | persistence RMS | skill | skill (free "
        "run) | "
        "dSI DEM | dSI model | dSI rel. err | bottom peak |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& law : cmp.laws)
    md << "| " << law.name << " | " << num(law.aic) << " | " << num(law.rms_last) << " | " << num(law.si_rms) << " | "
       << num(law.si_max) << " | " << num(law.heldout_rms) << " | " << num(law.persistence_rms) << " | "
       << num(law.skill, 3) << " | " << num(law.skill_free, 3) << " | " << num(law.dSI_dem) << " | "
       << num(law.dSI_model) << " | " << num(law.dSI_error, 3) << " | " << (law.bottom_peak ? "yes" : "no") << " |\n";
  jackknife_table(md, cmp);
}

void bottom_peak_section(std::ostringstream& md, const Calibration& cal, const Comparison& cmp) {
  const std::string rise = num(bottom_peak_rise);
  md << "\n## Large-particle peak near the bottom\n\nThe DEM's last profile "
     << (cmp.dem_bottom_peak ? "has" : "does not have")
     << " a large-particle peak in the lowest quarter of the bed (a local maximum standing " << rise
     << " above the minimum between it and mid-height, with C_L rising again by " << rise << " above that minimum).";
  for (const auto& law : cmp.laws)
    if (law.name == kinematic_law_name) {
      md << " The kinematic inverse term " << (law.bottom_peak ? "reproduces" : "does not reproduce")
         << " such a peak in its prediction";
      if (const Candidate* kinematic = cal.candidate(kinematic_law_name); kinematic && kinematic->fit.size() == 2)
        md << " (fitted kappa = " << num(kinematic->fit.value(kinematic_law_kappa)) << " +- "
           << num(kinematic->fit.error(kinematic_law_kappa)) << ")";
      md << (law.bottom_peak == cmp.dem_bottom_peak ? ", in agreement with the DEM." : ", unlike the DEM.");
    }
}

}  // namespace

std::string steady_markdown(const SteadyReport& steady, const std::string& preferred) {
  std::ostringstream md;
  steady_section(md, steady, preferred);
  return md.str();
}

std::string report_markdown(const std::string& case_name, const DemStageReport& dem, const BedData& bed,
                            const Calibration& cal, const Comparison& cmp, const SteadyReport& steady,
                            const std::vector<StageTime>& times, const std::vector<std::string>& plots) {
  std::ostringstream md;
  md << "# granseg run: " << case_name << "\n\n";
  md << "DEM -> calibrate -> continuum -> compare, all from one case file. Files in this folder: `dem.h5` "
        "(DEM output), `closure.json` (fitted closures), `continuum.h5` (prediction of the preferred law), "
        "`comparison.h5` (every candidate on the continuum cells at the DEM output times), `summary.json`, "
        "and the plots below.\n\n";
  md << steady_markdown(steady, cal.preferred);
  stages_section(md, dem, bed, cal, times);
  data_section(md, bed, cal);
  parameters_section(md, bed, cal);
  transient_section(md, cmp);
  bottom_peak_section(md, cal, cmp);
  md << "\n\n## Plots\n\n";
  for (const auto& p : plots) md << "![" << p << "](" << p << ")\n\n";
  if (plots.empty()) md << "Plots were switched off (report/plots = false).\n";
  return md.str();
}

Json summary_json(const BedData& bed, const Calibration& cal, const Comparison& cmp, const SteadyReport& steady,
                  const std::vector<StageTime>& times) {
  Json stages = Json::object();
  for (const auto& t : times) stages[t.stage] = t.seconds;
  Json laws = Json::object();
  for (const auto& law : cmp.laws) {
    laws[law.name] = law_scores_json(law);
    if (const Candidate* cand = cal.candidate(law.name)) laws[law.name]["fit"] = cand->fit.to_json();
  }
  Json out = {
      {"stage_seconds", stages},
      {"bed", {{"H", bed.H}, {"records", bed.records()}, {"t_start", bed.times.front()}, {"t_end", bed.times.back()}}},
      {"fit_records", cal.fit_records},
      {"fit_end_time", cal.fit_end_time},
      {"preferred", cal.preferred},
      {"dem_bottom_peak", cmp.dem_bottom_peak},
      {"heldout_noise_floor_rms", cmp.noise_floor_rms},
      {"skill_ceiling", cmp.skill_ceiling},
      {"kinematic_drift", drift_json(cmp.drift)},
      {"diffusion",
       {{"law", cal.diffusion_law},
        {"coefficient", cal.diffusion_parameters.front()},
        {"parameters", cal.diffusion_parameters},
        {"from_default", cal.diffusion_from_default}}},
      {"kinematics",
       {{"velocity", cal.kinematics.velocity.to_json()},
        {"temperature_law", cal.kinematics.temperature_law.to_json()}}},
      {"laws", laws},
      {"realisations", std::max<std::size_t>(1, bed.seeds.size())},
      {"steady", steady_json(steady)}};
  if (bed.seeds.size() > 1) out["dem_seeds"] = bed.seeds;
  return out;
}

}  // namespace granseg::calibration
