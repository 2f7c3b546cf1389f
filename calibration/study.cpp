#include "calibration/study.hpp"

#include "calibration/closure_predictions.hpp"
#include "calibration/run_report.hpp"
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
#include <fstream>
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

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw RunError(path.string() + ": cannot write");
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
  std::vector<std::vector<double>> com_L, com_S;
  for (const PredictionCandidate& law : preds.candidates) {
    SteadyLawComparison lc = steady_law(law, a.closure, law.spec.c_mean, grid, std::nullopt);
    lc.dx = record_dx;  // law_average takes the axis of the first law, identifiable or not
    if (lc.identifiable) {
      const continuum::ContinuumResult tr = inverse_start_transient(law, dx, a.bed.U);
      lc.SI_series = tr.SI;
      com_L.push_back(tr.COM_L);
      com_S.push_back(tr.COM_S);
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
  out.dx95 = avg->dx95;
  std::vector<double> lower(out.c.size()), upper(out.c.size());
  for (std::size_t i = 0; i < out.c.size(); ++i) lower[i] = out.c[i] - out.band[i], upper[i] = out.c[i] + out.band[i];
  out.features = measure_paper_features(mixture.mass_ratio, out.z, out.c, lower, upper);
  return out;
}

std::vector<TrendCheck> paper_trends(const std::vector<MixturePrediction>& predictions) {
  std::vector<TrendCheck> out;
  auto same = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); };
  for (const auto& a : predictions)
    for (const auto& b : predictions) {
      const StudyMixture &ma = a.mixture, &mb = b.mixture;
      const bool by_M = same(ma.size_ratio, mb.size_ratio) && ma.mass_ratio < mb.mass_ratio;
      const bool by_R = same(ma.mass_ratio, mb.mass_ratio) && ma.size_ratio < mb.size_ratio;
      if (!by_M && !by_R) continue;
      out.push_back({"final SI", ma.name, mb.name, a.SI, b.SI, b.SI > a.SI});
      out.push_back({"dx_95", ma.name, mb.name, a.dx95, b.dx95, b.dx95 < a.dx95});
    }
  return out;
}

fs::path run_study(const StudyRequest& request) {
  std::vector<StudyMixture> mixtures;
  for (const auto& path : request.case_paths) {
    const CaseDocument doc = CaseDocument::load(path);
    mixtures.push_back(study_mixture(doc.source(), path, request.settings));
  }
  check_study_poolable(mixtures);
  // Every calibration case read, every block checked, before the first DEM run.
  std::vector<PipelineCase> cases;
  for (const StudyMixture& m : mixtures) {
    CaseDocument doc = CaseDocument::from_json(m.calibration_case, m.origin + " (as the study runs it)");
    PipelineCase pc = read_pipeline_case(doc, request.threads);
    pc.settings.plots = false;  // the study draws its own figures from study.h5
    cases.push_back(std::move(pc));
  }
  if (request.output.empty()) throw InputError("study: give the study folder (-o DIR)");
  InterruptGuard interrupts;
  AtomicOutput folder(request.output, /*is_directory=*/true);
  const fs::path dir = folder.temporary();
  std::vector<MixturePrediction> predictions;
  for (std::size_t k = 0; k < mixtures.size(); ++k) {
    const StudyMixture& m = mixtures[k];
    const PipelineCase& pc = cases[k];
    std::cerr << "granseg study: mixture " << k + 1 << " of " << mixtures.size() << ": " << m.name << "\n";
    const fs::path sub = dir / m.name;
    fs::create_directories(sub);
    write_text(sub / "study_case.json", study_record(m).dump(2) + "\n");
    StageClock clock(&std::cerr);
    const CaseStages stages = run_case_stages(pc, sub, clock);
    const Analysis& a = stages.analysis;
    throw_if_interrupted("after a mixture's calibration; no study folder was written");
    write_text(sub / report_file_name,
               report_markdown(pc.name, stages.dem, a.bed, a.cal, a.cmp, a.steady, clock.times(), {}));
    write_text(sub / summary_file_name, summary_json(a.bed, a.cal, a.cmp, a.steady, clock.times()).dump(2) + "\n");
    predictions.push_back(predict_mixture(m, pc, a, request.settings));
  }
  const std::vector<TrendCheck> trends = paper_trends(predictions);
  write_study_h5((dir / "study.h5").string(), predictions, request.settings);
  write_text(dir / "study.json", study_json(predictions, trends, request.settings).dump(2) + "\n");
  write_text(dir / "report.md", study_markdown(predictions, trends, request.settings));
  folder.commit();
  dem::remove_stale_partials(request.output, &std::cerr);
  return request.output;
}

}  // namespace granseg::calibration
