// `granseg run CASE.json [-o REPORT_DIR] [--threads N]`: the whole chain in one command, DEM ->
// calibrate -> continuum -> compare -> a report folder. The chain is library code
// (calibration/pipeline.hpp); this file parses the arguments and runs the plot script.
#include "app/cli_paths.hpp"
#include "app/commands.hpp"
#include "calibration/pipeline.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/interrupt.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <string>

namespace granseg::app {

namespace fs = std::filesystem;

namespace {

struct RunOptions {
  std::string case_path;
  std::string output;
  int threads = 0;
};

void run_command(const RunOptions& options) {
  CaseDocument doc = CaseDocument::load(options.case_path);
  calibration::PipelineRequest request;
  request.target = options.output;
  request.threads = options.threads;
  request.default_plot_script = source_tree_file(fs::path("scripts") / "plot_report.py");
  request.plot = [](const calibration::PlotRequest& p) { run_plot_script(p.python, p.script, p.folder); };
  const fs::path target = calibration::run_pipeline(doc, request);
  std::cout << target.string() << "/" << calibration::report_file_name << "\n";
}

}  // namespace

void add_run_command(CLI::App& parent) {
  const auto [cmd, options] = add_command<RunOptions>(
      parent, "run",
      "DEM -> calibrate -> continuum -> compare, into one report folder (report.md, plots, HDF5, closure.json)",
      run_command);
  cmd->add_option("case", options->case_path, "case file (JSON; blocks dem and, optionally, report)")->required();
  cmd->add_option("-o,--output", options->output, "report folder (default: report_<case name>)");
  cmd->add_option("--threads", options->threads, "DEM threads (overrides dem/threads)")->check(CLI::Range(1, 1024));
}

}  // namespace granseg::app
