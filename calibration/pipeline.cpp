#include "calibration/pipeline.hpp"

#include "calibration/bed_ensemble.hpp"
#include "calibration/closure_file.hpp"
#include "calibration/closure_predictions.hpp"
#include "calibration/comparison_output.hpp"
#include "calibration/dem_steady_state.hpp"
#include "calibration/steady_comparison.hpp"
#include "common/atomic_output.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/interrupt.hpp"
#include "continuum/output.hpp"
#include "dem/dem_run.hpp"

#include <fstream>
#include <iostream>

namespace granseg::calibration {

namespace fs = std::filesystem;

void write_text_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw RunError(path.string() + ": cannot write");
}

namespace {

// The DEM outputs this run just wrote: a problem with them is the run's failure (exit 3), not the
// user's input, as it would be for `granseg calibrate` or `granseg compare`.
BedData bed_of_own_run(const std::vector<std::string>& dem_paths, const dem::SceneConfig& scene,
                       const BedCalibrationSettings& settings) {
  try {
    return load_bed_ensemble(dem_paths, bed_scene(scene), settings.bed_threshold, settings.fit_fraction, &std::cerr);
  } catch (const InputError& e) {
    throw RunError(e.what());
  }
}

std::vector<std::string> paths_in(const fs::path& folder, const std::vector<Realisation>& plan) {
  std::vector<std::string> paths;
  for (const auto& r : plan) paths.push_back((folder / r.file).string());
  return paths;
}

// The continuum stage: the preferred law's free run from the DEM's first profile.
void write_preferred_prediction(const PipelineCase& pc, const fs::path& folder, const BedData& bed,
                                const Calibration& cal) {
  const Candidate* preferred = cal.candidate(cal.preferred);
  if (!preferred) return;
  const continuum::ContinuumResult result = predict(preferred->spec, bed, 0, bed.records() - 1);
  Json stamped = pc.resolved;
  stamped["continuum"] = continuum_block(preferred->spec);
  continuum::write_continuum_output((folder / continuum_file_name).string(), result, stamped, pc.seed);
}

// The headline: the steady profile, when the DEM reached it.
SteadyReport steady_report(const PipelineCase& pc, const std::vector<std::string>& dem_paths, const BedData& bed,
                           const Json& closure) {
  const BedCalibrationSettings& cs = pc.settings.calibration;
  std::vector<DemSteadyState> members;
  for (const auto& path : dem_paths) {
    try {
      members.push_back(dem_file_steady_state(path, bed_scene(pc.scene), cs.bed_threshold));
    } catch (const InputError& e) {
      throw RunError(e.what());
    }
  }
  SteadyReport steady;
  steady.dem = combine_steady_states(members);
  if (steady.dem.assessment.steady)
    steady.comparison =
        compare_steady(steady.dem, bed, closure, predictions_from_closure(closure, closure_file_name, bed, cs));
  else
    steady.not_compared =
        "the DEM run has not reached steady state (run it longer, or with dem/run/until_steady; "
        "docs/steady_state.md).";
  return steady;
}

// The compare stage: every candidate against the DEM, into comparison.h5.
void compare_stage(const PipelineCase& pc, const fs::path& folder, const std::vector<Realisation>& dem_files,
                   Analysis& a) {
  a.cmp = compare_predictions(a.bed, prediction_candidates(a.cal), a.cal.fit_records);
  const std::string comparison_path = (folder / comparison_file_name).string();
  // An ensemble's comparison names its DEM files and seeds (one run: its dem.h5 and the case's seed).
  Json names = Json::array(), seeds = Json::array();
  for (const auto& r : dem_files) names.push_back(r.file), seeds.push_back(r.seed);
  const long realisations = pc.settings.realisations;
  const Json sources =
      realisations > 1 ? Json{{"dem", names}, {"dem_seed", seeds}, {"dem_realisations", realisations}} : Json::object();
  write_comparison_h5(comparison_path, a.bed, a.cmp, a.cal.preferred, pc.resolved, pc.seed, sources);
  a.steady = steady_report(pc, paths_in(folder, dem_files), a.bed, a.closure);
  H5File file = H5File::open_write(comparison_path);
  write_plotted_fits(file, a.cal.plotted_fits);
  if (a.steady.comparison) write_steady_comparison(file, *a.steady.comparison);
}

// report/plot_script, else the default; checked (with the interpreter) before anything runs.
fs::path checked_plot_script(const ReportSettings& settings, const fs::path& default_script) {
  const fs::path script = settings.plot_script.empty() ? default_script : fs::path(settings.plot_script);
  if (settings.plots) {
    if (!fs::is_regular_file(script))
      throw InputError("/report/plot_script: plot script '" + script.string() +
                       "' not found (give its path, or set /report/plots to false)");
    if (!fs::is_regular_file(settings.python))
      throw InputError("/report/python: interpreter '" + settings.python + "' not found");
  }
  return script;
}

// The DEM stage: every realisation into `folder`; the report of the first (the report's DEM line).
DemStageReport dem_stage(const PipelineCase& pc, const fs::path& folder, const std::vector<Realisation>& plan) {
  DemStageReport first;
  for (std::size_t r = 0; r < plan.size(); ++r) {
    Json member = pc.resolved;
    member["seed"] = plan[r].seed;
    if (plan.size() > 1)
      std::cerr << "granseg run: DEM realisation " << r + 1 << " of " << plan.size() << " (seed " << plan[r].seed
                << ") -> " << plan[r].file << "\n";
    const DemStageReport report =
        run_dem_stage(pc.scene, pc.dem_output, member, plan[r].seed, folder / plan[r].file, &interrupt_flag());
    if (r == 0) first = report;
    if (r + 1 < plan.size())  // between realisations; after the last, the caller's check
      throw_if_interrupted("during the DEM stage; no report folder was written");
  }
  return first;
}

}  // namespace

PipelineCase read_pipeline_case(CaseDocument& doc, int threads) {
  PipelineCase pc;
  pc.name = doc.name();
  pc.seed = doc.seed();
  const JsonReader dem_block = doc.block("dem");
  pc.scene = dem::parse_scene_config(dem_block);
  pc.dem_output = dem::parse_dem_output_config(dem_block);
  dem_block.finish();
  Json resolved_report;
  pc.settings = read_report_settings(doc, resolved_report);
  pc.resolved = doc.resolved();
  pc.resolved["report"] = resolved_report;
  if (threads > 0) {
    pc.scene.threads = threads;
    pc.resolved["dem"]["threads"] = threads;
  }
  return pc;
}

std::vector<Realisation> realisation_plan(std::uint64_t seed, long count) {
  std::vector<Realisation> plan;
  for (long r = 0; r < count; ++r)
    plan.push_back({seed + static_cast<std::uint64_t>(r), r == 0 ? "dem.h5" : "dem_" + std::to_string(r + 1) + ".h5"});
  return plan;
}

void StageClock::start(const std::string& stage) {
  if (log_) *log_ << "granseg run: " << stage << "\n";
  stage_ = stage;
  stopwatch_.restart();
}

void StageClock::stop() { times_.push_back({stage_, stopwatch_.seconds()}); }

Analysis analyse_dem_outputs(const PipelineCase& pc, const fs::path& folder, const std::vector<Realisation>& dem_files,
                             StageClock& clock) {
  Analysis a;
  clock.start("calibrate");
  a.bed = bed_of_own_run(paths_in(folder, dem_files), pc.scene, pc.settings.calibration);
  a.cal = calibrate(a.bed, pc.settings.calibration);
  a.closure = closure_json(a.bed, a.cal, pc.resolved["report"]);
  write_closure_file((folder / closure_file_name).string(), a.closure);
  clock.stop();

  throw_if_interrupted("after the calibration; no report folder was written");
  clock.start("continuum");
  write_preferred_prediction(pc, folder, a.bed, a.cal);
  clock.stop();

  throw_if_interrupted("after the continuum stage; no report folder was written");
  clock.start("compare");
  compare_stage(pc, folder, dem_files, a);
  clock.stop();
  return a;
}

CaseStages run_case_stages(const PipelineCase& pc, const fs::path& folder, StageClock& clock) {
  CaseStages out;
  clock.start("dem");
  const std::vector<Realisation> plan = realisation_plan(pc.seed, pc.settings.realisations);
  out.dem = dem_stage(pc, folder, plan);
  clock.stop();

  throw_if_interrupted("after the DEM stage; no report folder was written");
  out.analysis = analyse_dem_outputs(pc, folder, plan, clock);
  return out;
}

std::vector<std::string> report_plots(bool with_steady) {
  std::vector<std::string> plots = {"cl_maps.png", "si.png", "final_profiles.png", "kinematics.png", "fits.png"};
  if (with_steady) plots.insert(plots.begin(), "steady.png");
  return plots;
}

fs::path run_pipeline(CaseDocument& doc, const PipelineRequest& request) {
  const PipelineCase pc = read_pipeline_case(doc, request.threads);
  const fs::path script = checked_plot_script(pc.settings, request.default_plot_script);
  const fs::path target = request.target.empty() ? fs::path("report_" + pc.name) : request.target;
  InterruptGuard interrupts;
  AtomicOutput folder(target, /*is_directory=*/true);
  const fs::path dir = folder.temporary();
  StageClock clock(&std::cerr);

  const CaseStages stages = run_case_stages(pc, dir, clock);
  const DemStageReport& dem = stages.dem;
  const Analysis& a = stages.analysis;

  std::vector<std::string> plots;
  throw_if_interrupted("after the comparison; no report folder was written");
  if (pc.settings.plots) {
    clock.start("plots");
    if (!request.plot) throw RunError("report/plots is on, but this caller cannot draw plots");
    request.plot({pc.settings.python, script, dir});
    throw_if_interrupted("while plotting; no report folder was written");
    plots = report_plots(a.steady.comparison.has_value());
    clock.stop();
  }
  write_text_file(dir / report_file_name,
                  report_markdown(pc.name, dem, a.bed, a.cal, a.cmp, a.steady, clock.times(), plots));
  write_text_file(dir / summary_file_name, summary_json(a.bed, a.cal, a.cmp, a.steady, clock.times()).dump(2) + "\n");
  folder.commit();
  // Report folders of killed runs (their DEM checkpoints were taken over by run_dem_stage).
  dem::remove_stale_partials(target, &std::cerr);
  return target;
}

}  // namespace granseg::calibration
