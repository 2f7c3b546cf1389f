// `granseg study CASE.json... -o DIR [--calibration-shear DX] [--stiffness K] [--threads N]`: the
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
  std::string output;
  calibration::StudySettings settings;
  int threads = 0;
};

void run_study_command(const StudyOptions& options) {
  calibration::StudyRequest request;
  request.case_paths = options.cases;
  request.settings = options.settings;
  request.threads = options.threads;
  // The folder's parent must exist and the folder must not be a file: checked before any DEM run.
  const fs::path target = checked_output_file(options.output, "study");
  request.output = target;
  const fs::path folder = calibration::run_study(request);
  std::cout << folder.string() << "/report.md\n";
}

}  // namespace

void add_study_command(CLI::App& parent) {
  auto options = std::make_shared<StudyOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "study",
      "The seed paper's mixtures: a short calibration DEM run of each (mixed start), the fitted closure's steady "
      "profile and transient to the paper's length, held against the paper's statements (DIR/report.md, "
      "study.json, study.h5, a report folder per mixture)");
  cmd->add_option("cases", options->cases, "case files of one scene, e.g. cases/paper/*.json")->required();
  cmd->add_option("-o,--output", options->output, "study folder (default: study); written atomically");
  cmd->add_option("--calibration-shear", options->settings.calibration_shear,
                  "d_S of shear of each calibration run (default 400)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--stiffness", options->settings.stiffness,
                  "k_n/(P d) of the calibration runs instead of the case's (e.g. 1e4 for the paper's 1e5)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--prediction-shear", options->settings.prediction_shear,
                  "d_S the predicted transient runs from the inverse start (default 2.5e5, the paper's)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", options->threads, "DEM threads (overrides dem/threads)")->check(CLI::Range(1, 1024));
  cmd->callback([options] { run_study_command(*options); });
}

}  // namespace granseg::app
