// `granseg run CASE.json [-o REPORT_DIR] [--threads N]`: the whole chain in one command. DEM (the
// case's `dem` block) -> calibration on the early part of the run -> continuum predictions with
// the fitted closures from the DEM's own first profile -> comparison with the DEM -> a report
// folder (report.md, plots, every intermediate file), written under a temporary name and renamed
// into place only when everything succeeded. Every input (case blocks, plot script, interpreter)
// is checked before the DEM starts, so bad input costs nothing and leaves nothing behind.
// Ctrl-C (or SIGTERM) stops the DEM at its next chunk, or the pipeline at the next stage; the
// command then fails and the temporary report folder is removed. With report/realisations = N > 1
// the DEM runs N times, seeds seed, seed + 1, ... (dem.h5, dem_2.h5, ...; each stores its own seed
// in its resolved case), and the later stages use the ensemble mean (calibration/bed_ensemble.hpp).
#include "app/commands.hpp"
#include "app/run_pipeline.hpp"
#include "calibration/bed_ensemble.hpp"
#include "calibration/closure_file.hpp"
#include "calibration/closure_predictions.hpp"
#include "calibration/comparison_output.hpp"
#include "calibration/dem_steady_state.hpp"
#include "calibration/steady_comparison.hpp"
#include "common/atomic_output.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/interrupt.hpp"
#include "continuum/output.hpp"
#include "dem/dem_run.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

namespace granseg::app {

namespace fs = std::filesystem;
using namespace granseg::app::pipeline;
using namespace granseg::calibration;

namespace {

struct RunOptions {
  std::string case_path;
  std::string output;
  int threads = 0;
};

std::string quoted(const std::string& text) {
  std::string q = "'";
  for (char ch : text) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

// The source tree of this build (from the CMake cache next to the executable), else the tree
// this file was compiled from: the plot script lives there, not beside the binary.
fs::path default_plot_script() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::ifstream cache(exe.parent_path() / "CMakeCache.txt");
  const std::string key = "CMAKE_HOME_DIRECTORY:INTERNAL=";
  for (std::string line; std::getline(cache, line);)
    if (line.rfind(key, 0) == 0) return fs::path(line.substr(key.size())) / "scripts" / "plot_report.py";
  return fs::path(__FILE__).parent_path().parent_path() / "scripts" / "plot_report.py";
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw RunError(path.string() + ": cannot write");
}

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

class StageClock {
 public:
  void start(const std::string& stage) {
    std::cerr << "granseg run: " << stage << "\n";
    stage_ = stage;
    t0_ = std::chrono::steady_clock::now();
  }
  void stop() {
    times_.push_back({stage_, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count()});
  }
  const std::vector<StageTime>& times() const { return times_; }

 private:
  std::string stage_;
  std::chrono::steady_clock::time_point t0_;
  std::vector<StageTime> times_;
};

void run_pipeline(const RunOptions& options) {
  CaseDocument doc = CaseDocument::load(options.case_path);
  const JsonReader dem_block = doc.block("dem");
  dem::SceneConfig scene = dem::parse_scene_config(dem_block);
  const dem::DemOutputConfig dem_output = dem::parse_dem_output_config(dem_block);
  dem_block.finish();
  Json empty_report = Json::object();
  Json resolved_report = Json::object();
  const RunSettings settings =
      doc.has_block("report") ? parse_run_settings(doc.block("report"))
                              : parse_run_settings(JsonReader(empty_report, "/report", resolved_report));
  Json resolved = doc.resolved();
  if (!doc.has_block("report")) resolved["report"] = resolved_report;
  if (options.threads > 0) {
    scene.threads = options.threads;
    resolved["dem"]["threads"] = options.threads;
  }
  const fs::path script = settings.plot_script.empty() ? default_plot_script() : fs::path(settings.plot_script);
  if (settings.plots) {
    if (!fs::is_regular_file(script))
      throw InputError("/report/plot_script: plot script '" + script.string() +
                       "' not found (give its path, or set /report/plots to false)");
    if (!fs::is_regular_file(settings.python))
      throw InputError("/report/python: interpreter '" + settings.python + "' not found");
  }
  const fs::path target = options.output.empty() ? fs::path("report_" + doc.name()) : fs::path(options.output);
  InterruptGuard interrupts;
  AtomicOutput folder(target, /*is_directory=*/true);
  const fs::path dir = folder.temporary();
  StageClock clock;

  clock.start("dem");
  DemStageReport dem;  // of the first realisation (the report's DEM line)
  std::vector<std::string> dem_paths;
  Json dem_names = Json::array(), dem_seeds = Json::array();
  for (long r = 0; r < settings.realisations; ++r) {
    const std::uint64_t seed = doc.seed() + static_cast<std::uint64_t>(r);
    const std::string name = r == 0 ? "dem.h5" : "dem_" + std::to_string(r + 1) + ".h5";
    Json member = resolved;
    member["seed"] = seed;
    if (settings.realisations > 1)
      std::cerr << "granseg run: DEM realisation " << r + 1 << " of " << settings.realisations << " (seed " << seed
                << ") -> " << name << "\n";
    const DemStageReport report = run_dem_stage(scene, dem_output, member, seed, dir / name, &interrupt_flag());
    if (r == 0) dem = report;
    dem_paths.push_back((dir / name).string());
    dem_names.push_back(name);
    dem_seeds.push_back(seed);
    if (r + 1 < settings.realisations)  // between realisations; after the last, the check below
      throw_if_interrupted("during the DEM stage; no report folder was written");
  }
  clock.stop();

  throw_if_interrupted("after the DEM stage; no report folder was written");
  clock.start("calibrate");
  const BedData bed = bed_of_own_run(dem_paths, scene, settings.calibration);
  const Calibration cal = calibrate(bed, settings.calibration);
  const Json closure = closure_json(bed, cal, resolved["report"]);
  write_closure_file((dir / "closure.json").string(), closure);
  clock.stop();

  throw_if_interrupted("after the calibration; no report folder was written");
  clock.start("continuum");
  for (const auto& cand : cal.candidates) {
    if (cand.name != cal.preferred) continue;
    const continuum::ContinuumResult result = predict(cand.spec, bed, 0, bed.records() - 1);
    Json stamped = resolved;
    stamped["continuum"] = continuum_block(cand.spec);
    continuum::write_continuum_output((dir / "continuum.h5").string(), result, stamped, doc.seed());
  }
  clock.stop();

  throw_if_interrupted("after the continuum stage; no report folder was written");
  clock.start("compare");
  const Comparison cmp = compare_predictions(bed, prediction_laws(cal), cal.fit_records);
  const std::string comparison_path = (dir / "comparison.h5").string();
  // An ensemble's comparison names its DEM files and seeds (one run: its dem.h5 and the case's seed).
  const Json sources = settings.realisations > 1
                           ? Json{{"dem", dem_names}, {"dem_seed", dem_seeds}, {"dem_realisations", settings.realisations}}
                           : Json::object();
  write_comparison_h5(comparison_path, bed, cmp, cal.preferred, resolved, doc.seed(), sources);
  // The headline: the steady profile, when the DEM reached it.
  SteadyReport steady;
  {
    std::vector<DemSteadyState> members;
    for (const auto& path : dem_paths) {
      try {
        members.push_back(dem_file_steady_state(path, bed_scene(scene), settings.calibration.bed_threshold));
      } catch (const InputError& e) {
        throw RunError(e.what());
      }
    }
    steady.dem = combine_steady_states(members);
    if (steady.dem.assessment.steady)
      steady.comparison = compare_steady(steady.dem, bed, closure,
                                         predictions_from_closure(closure, "closure.json", bed, settings.calibration));
    else
      steady.not_compared = "the DEM run has not reached steady state (run it longer, or with dem/run/until_steady; "
                            "docs/steady_state.md).";
  }
  {
    H5File file = H5File::open_write(comparison_path);
    write_law_fits(file, cal.laws);
    if (steady.comparison) write_steady_comparison(file, *steady.comparison);
  }
  clock.stop();

  std::vector<std::string> plots;
  throw_if_interrupted("after the comparison; no report folder was written");
  if (settings.plots) {
    clock.start("plots");
    const std::string command = quoted(settings.python) + " " + quoted(script.string()) + " " + quoted(dir.string()) +
                                " > " + quoted((dir / "plots.log").string()) + " 2>&1";
    if (std::system(command.c_str()) != 0) {
      throw_if_interrupted("while plotting; no report folder was written");  // Ctrl-C reaches the script too
      std::ifstream log(dir / "plots.log");
      std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
      throw RunError("plot script failed: " + script.string() + "\n" + text);
    }
    fs::remove(dir / "plots.log");
    throw_if_interrupted("while plotting; no report folder was written");
    plots = {"cl_maps.png", "si.png", "final_profiles.png", "kinematics.png", "fits.png"};
    if (steady.comparison) plots.insert(plots.begin(), "steady.png");
    clock.stop();
  }
  write_text(dir / "report.md", report_markdown(doc.name(), dem, bed, cal, cmp, steady, clock.times(), plots));
  write_text(dir / "summary.json", summary_json(bed, cal, cmp, steady, clock.times()).dump(2) + "\n");
  folder.commit();
  // Report folders of killed runs (their DEM checkpoints were taken over by run_dem_stage).
  dem::remove_stale_partials(target, &std::cerr);
  std::cout << target.string() << "/report.md\n";
}

}  // namespace

void add_run_command(CLI::App& parent) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "run", "DEM -> calibrate -> continuum -> compare, into one report folder (report.md, plots, HDF5, closure.json)");
  cmd->add_option("case", options->case_path, "case file (JSON; blocks dem and, optionally, report)")->required();
  cmd->add_option("-o,--output", options->output, "report folder (default: report_<case name>)");
  cmd->add_option("--threads", options->threads, "DEM threads (overrides dem/threads)")->check(CLI::Range(1, 1024));
  cmd->callback([options] { run_pipeline(*options); });
}

}  // namespace granseg::app
