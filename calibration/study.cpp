#include "calibration/study.hpp"

#include "calibration/closure_predictions.hpp"
#include "calibration/run_report.hpp"
#include "calibration/segregation_laws.hpp"
#include "calibration/steady_band.hpp"
#include "calibration/steady_comparison.hpp"
#include "calibration/study_report.hpp"
#include "common/atomic_output.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/interrupt.hpp"
#include "continuum/model.hpp"
#include "continuum/solver.hpp"
#include "dem/dem_run.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>

namespace granseg::calibration {

namespace fs = std::filesystem;

namespace {

// The predicted transient's records: dx from 1 d to the study's length, 20 per decade (the
// paper's figures use a log dx axis).
std::vector<double> log_dx_axis(double dx_end) {
  std::vector<double> dx;
  const int n = std::max(2, static_cast<int>(std::ceil(20.0 * std::log10(dx_end))));
  for (int j = 0; j <= n; ++j) dx.push_back(std::pow(dx_end, static_cast<double>(j) / n));
  return dx;
}

// One law's transient from the paper's inverse start (large grains below, the mixture's mass),
// on `dx`: SI, COM_L and COM_S per record.
continuum::ContinuumResult inverse_start_transient(const PredictionCandidate& law, const std::vector<double>& dx,
                                                   double U) {
  continuum::ContinuumCase spec = law.spec;
  spec.mode = continuum::ContinuumCase::Mode::transient;
  spec.initial = {};
  spec.initial.kind = continuum::InitialSpec::Kind::inverse;
  spec.time.outputs.clear();
  for (double x : dx) spec.time.outputs.push_back(x / U);
  spec.time.t_end = spec.time.outputs.back();
  spec.time.stop_tolerance = 0.0;
  return continuum::solve_transient(spec);
}

std::vector<double> mean_over(const std::vector<std::vector<double>>& series) {
  return weighted_spread(series, std::vector<double>(series.size(), 1.0)).mean;
}

}  // namespace

MixturePrediction predict_mixture(const StudyMixture& mixture, const PipelineCase& pc, const Analysis& a,
                                  const StudySettings& settings) {
  const ClosurePredictions preds =
      predictions_from_closure(a.closure, closure_file_name, a.bed, pc.settings.calibration);
  if (preds.candidates.empty()) throw RunError(mixture.name + ": the calibration holds no runnable law");
  MixturePrediction out;
  out.mixture = mixture;
  out.preferred = preds.preferred;
  const continuum::Grid grid =
      continuum::make_grid(preds.candidates.front().spec.grid, preds.candidates.front().spec.H);
  out.z = grid.centres;
  const std::vector<double> dx = log_dx_axis(settings.prediction_shear);
  std::vector<double> record_dx = {0.0};  // record 0: the start
  record_dx.insert(record_dx.end(), dx.begin(), dx.end());
  std::vector<SteadyLawComparison> laws;
  std::vector<std::vector<double>> com_L, com_S, maps;
  for (const PredictionCandidate& law : preds.candidates) {
    SteadyLawComparison lc = steady_law(law, a.closure, law.spec.c_mean, grid, std::nullopt);
    lc.dx = record_dx;  // law_average takes the axis of the first law, identifiable or not
    if (lc.identifiable) {
      const continuum::ContinuumResult tr = inverse_start_transient(law, dx, a.bed.U);
      lc.SI_series = tr.SI;
      com_L.push_back(tr.COM_L);
      com_S.push_back(tr.COM_S);
      if (tr.cells() != grid.centres.size() || tr.records() != record_dx.size())
        throw RunError(mixture.name + ": law " + law.name + "'s transient is not on the study's grid and records");
      maps.push_back(tr.profiles);
    }
    laws.push_back(std::move(lc));
  }
  std::optional<SteadyLawComparison> avg = law_average(grid, laws, out.members);
  if (!avg) throw RunError(mixture.name + ": no candidate law of the calibration is identifiable; nothing to predict");
  out.c = avg->c;
  out.band = avg->total_band;
  out.SI = avg->SI;
  out.SI_band = avg->SI_band;
  out.dx = avg->dx;
  out.SI_series = avg->SI_series;
  out.COM_L = mean_over(com_L);
  out.COM_S = mean_over(com_S);
  out.cl_map = mean_over(maps);
  out.dx95 = avg->dx95;
  std::vector<double> lower(out.c.size()), upper(out.c.size());
  for (std::size_t i = 0; i < out.c.size(); ++i) lower[i] = out.c[i] - out.band[i], upper[i] = out.c[i] + out.band[i];
  out.features = measure_paper_features(mixture.mass_ratio, out.z, out.c, lower, upper);
  return out;
}

std::vector<TrendCheck> paper_trends(const std::vector<MixturePrediction>& predictions) {
  std::vector<TrendCheck> out;
  for (const auto& a : predictions)
    for (const auto& b : predictions) {
      const StudyMixture &ma = a.mixture, &mb = b.mixture;
      const bool by_M = same_ratio(ma.size_ratio, mb.size_ratio) && ma.mass_ratio < mb.mass_ratio;
      const bool by_R = same_ratio(ma.mass_ratio, mb.mass_ratio) && ma.size_ratio < mb.size_ratio;
      if (!by_M && !by_R) continue;
      out.push_back({"final SI", ma.name, mb.name, a.SI, b.SI, b.SI > a.SI});
      out.push_back({"dx_95", ma.name, mb.name, a.dx95, b.dx95, b.dx95 < a.dx95});
    }
  return out;
}

namespace {

// The mixture's calibration: its DEM run, or the DEM file given for it, then `granseg run`'s
// stages after the DEM, into the mixture's folder `sub`.
Analysis calibrate_mixture(const StudyMixture& m, const PipelineCase& pc, std::uint64_t file_seed, const fs::path& sub,
                           StageClock& clock, DemStageReport& dem_report) {
  if (m.dem_file.empty()) {
    CaseStages stages = run_case_stages(pc, sub, clock);
    dem_report = stages.dem;
    return std::move(stages.analysis);
  }
  // A copy, so that the mixture's folder holds what its report and closure were made from.
  fs::copy_file(m.dem_file, sub / "dem.h5");
  return analyse_dem_outputs(pc, sub, {Realisation{file_seed, "dem.h5"}}, clock);
}

}  // namespace

fs::path run_study(const StudyRequest& request) {
  std::vector<StudyMixture> mixtures;
  for (const auto& path : request.case_paths) {
    const CaseDocument doc = CaseDocument::load(path);
    mixtures.push_back(study_mixture(doc.source(), path, request.settings));
  }
  check_study_poolable(mixtures);
  if (!request.dem_files.empty() && request.dem_files.size() != mixtures.size())
    throw InputError("study: --dem gives " + std::to_string(request.dem_files.size()) + " DEM file(s) for " +
                     std::to_string(mixtures.size()) + " case(s); give one per case, in the same order");
  if (!request.joint_law.empty()) find_segregation_law(request.joint_law, "--joint-law");
  // Every calibration case read, every block checked, every DEM file matched, before the first DEM run.
  std::vector<PipelineCase> cases;
  std::vector<std::uint64_t> file_seeds(mixtures.size(), 0);
  for (std::size_t k = 0; k < mixtures.size(); ++k) {
    StudyMixture& m = mixtures[k];
    CaseDocument doc = CaseDocument::from_json(m.calibration_case, m.origin + " (as the study runs it)");
    PipelineCase pc = read_pipeline_case(doc, request.threads);
    pc.settings.plots = false;  // the study draws its own figures from study.h5
    if (!request.dem_files.empty()) {
      if (pc.settings.realisations != 1)
        throw InputError(m.origin + ": /report/realisations is " + std::to_string(pc.settings.realisations) +
                         "; a study given DEM files takes one file per mixture");
      m.dem_file = request.dem_files[k];
      file_seeds[k] = check_study_dem_file(m.dem_file, pc.resolved["dem"], m.origin);
      m.substitutions.push_back("DEM: " + m.dem_file + " instead of the run");
    }
    cases.push_back(std::move(pc));
  }
  if (request.output.empty()) throw InputError("study: give the study folder (-o DIR)");
  InterruptGuard interrupts;
  AtomicOutput folder(request.output, /*is_directory=*/true);
  const fs::path dir = folder.temporary();
  StudyOutcome outcome;
  outcome.settings = request.settings;
  std::vector<Analysis> analyses;
  analyses.reserve(mixtures.size());  // the joint fit keeps pointers into them
  for (std::size_t k = 0; k < mixtures.size(); ++k) {
    const StudyMixture& m = mixtures[k];
    const PipelineCase& pc = cases[k];
    std::cerr << "granseg study: mixture " << k + 1 << " of " << mixtures.size() << ": " << m.name << "\n";
    const fs::path sub = dir / m.name;
    fs::create_directories(sub);
    write_text_file(sub / "study_case.json", study_record(m).dump(2) + "\n");
    StageClock clock(&std::cerr);
    DemStageReport dem_report;
    analyses.push_back(calibrate_mixture(m, pc, file_seeds[k], sub, clock, dem_report));
    const Analysis& a = analyses.back();
    throw_if_interrupted("after a mixture's calibration; no study folder was written");
    write_text_file(sub / report_file_name,
                    report_markdown(pc.name, dem_report, a.bed, a.cal, a.cmp, a.steady, clock.times(), {}));
    write_text_file(sub / summary_file_name, summary_json(a.bed, a.cal, a.cmp, a.steady, clock.times()).dump(2) + "\n");
    MixturePrediction prediction = predict_mixture(m, pc, a, request.settings);
    prediction.horizontal = measure_horizontal(
        (sub / "dem.h5").string(), m.dem_file.empty() ? (request.output / m.name / "dem.h5").string() : m.dem_file);
    outcome.predictions.push_back(std::move(prediction));
  }
  outcome.trends = paper_trends(outcome.predictions);
  std::vector<CalibratedMixture> calibrated;
  for (std::size_t k = 0; k < mixtures.size(); ++k)
    calibrated.push_back({mixtures[k].name, &analyses[k].bed, &analyses[k].cal, &cases[k].scene});
  std::cerr << "granseg study: the joint fit across " << mixtures.size() << " mixtures\n";
  outcome.joint = study_joint_fit(calibrated, pooled_law(calibrated, request.joint_law));
  throw_if_interrupted("after the joint fit; no study folder was written");
  write_study_h5((dir / "study.h5").string(), outcome);
  write_text_file(dir / "study.json", study_json(outcome).dump(2) + "\n");
  std::vector<std::string> plots;
  if (request.plot) {
    request.plot({cases.front().settings.python, request.plot_script, dir});
    throw_if_interrupted("while plotting; no study folder was written");
    plots = study_plots(outcome);
  }
  write_text_file(dir / "report.md", study_markdown(outcome, plots));
  folder.commit();
  dem::remove_stale_partials(request.output, &std::cerr);
  return request.output;
}

}  // namespace granseg::calibration
