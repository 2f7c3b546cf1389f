// `granseg study CASE.json... -o DIR [--calibration-shear DX] [--stiffness K] [--threads N] [--dem FILE...]`: the
// seed paper's mixtures, each calibrated on a short DEM run and predicted to the paper's length,
// held against the paper (calibration/study.hpp). This file parses the arguments.
#include "app/cli_paths.hpp"
#include "app/commands.hpp"
#include "calibration/study.hpp"
#include "common/errors.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace granseg::app {

namespace fs = std::filesystem;

namespace {

struct StudyOptions {
  std::vector<std::string> cases;
  std::vector<std::string> dem_files;
  std::string joint_law;
  bool plots = true;
  std::string output;
  calibration::StudySettings settings;
  int threads = 0;
};

void run_study_command(const StudyOptions& options) {
  calibration::StudyRequest request;
  request.case_paths = options.cases;
  request.dem_files = options.dem_files;
  request.joint_law = options.joint_law;
  request.settings = options.settings;
  if (options.plots) {
    request.plot_script = source_tree_file(fs::path("scripts") / "plot_study.py");
    if (!fs::is_regular_file(request.plot_script))
      throw InputError("study: the plot script " + request.plot_script.string() + " is missing (or give --no-plots)");
    request.plot = [](const calibration::PlotRequest& p) { run_plot_script(p.python, p.script, p.folder); };
  }
  request.threads = options.threads;
  // The folder's parent must exist and the folder must not be a file: checked before any DEM run.
  const fs::path target = checked_output_file(options.output, "study");
  request.output = target;
  const fs::path folder = calibration::run_study(request);
  std::cout << folder.string() << "/report.md\n";
}

}  // namespace

void add_study_command(CLI::App& parent) {
  const auto [cmd, options] = add_command<StudyOptions>(
      parent, "study",
      "The seed paper's mixtures: a short calibration DEM run of each (mixed start), the fitted closure's steady "
      "profile and transient to the paper's length, held against the paper's statements (DIR/report.md, "
      "study.json, study.h5, a report folder per mixture)",
      run_study_command);
  cmd->add_option("cases", options->cases, "case files of one scene, e.g. cases/paper/*.json")->required();
  cmd->add_option("-o,--output", options->output, "study folder (default: study); written atomically");
  cmd->add_option("--calibration-shear", options->settings.calibration_shear,
                  "d_S of shear of each calibration run (default 250: 10 minutes a paper mixture on 2 cores)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--stiffness", options->settings.stiffness,
                  "k_n/(P d) of the calibration runs instead of the case's (e.g. 1e4 for the paper's 1e5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--prediction-shear", options->settings.prediction_shear,
                  "d_S the predicted transient runs from the inverse start (default 2.5e5, the paper's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", options->threads, "DEM threads (overrides dem/threads)")->check(CLI::Range(1, 1024));
  cmd->add_option("--dem", options->dem_files,
                  "existing granseg DEM files of the same scenes, one per case in the same order, instead of the "
                  "calibration runs");
  cmd->add_option("--joint-law", options->joint_law,
                  "segregation law the joint fit pools (default: the one most mixtures prefer)");
  cmd->add_flag("!--no-plots", options->plots, "skip the figures (scripts/plot_study.py)");
}

}  // namespace granseg::app
