// `granseg solve CASE.json`: one continuum run (transient or steady, as the case says) written
// to one HDF5 file, optionally plotted. A thin layer over continuum/: read, solve, write, report.
#include "app/cli_paths.hpp"
#include "app/commands.hpp"
#include "calibration/closure_case.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "continuum/case.hpp"
#include "continuum/output.hpp"
#include "continuum/solver.hpp"
#include "continuum/terms.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace granseg::app {

namespace fs = std::filesystem;

namespace {

struct SolveOptions {
  std::string case_path;
  std::string output;
  std::string closure;
  bool list_terms = false;
  bool plot = false;
};

fs::path executable_folder() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : self.parent_path();
}

fs::path find_plot_script() {
  if (const char* env = std::getenv("GRANSEG_PLOT_SCRIPT")) return fs::path(env);
  const fs::path relative = fs::path("scripts") / "plot_continuum.py";
  for (const fs::path& root : {source_tree_of_build(), executable_folder().parent_path(), fs::current_path()}) {
    if (!root.empty() && fs::is_regular_file(root / relative)) return root / relative;
  }
  throw RunError("--plot: cannot find scripts/plot_continuum.py (set GRANSEG_PLOT_SCRIPT to its path)");
}

void run_plot_script(const fs::path& output) {
  const fs::path script = find_plot_script();
  const std::string command = "/usr/bin/python3 " + shell_quote(script.string()) + " " + shell_quote(output.string());
  std::cout.flush();
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw RunError("--plot: '" + command + "' failed (the HDF5 output " + output.string() + " is complete)");
  }
}

std::string format_seconds(double seconds) {
  std::ostringstream out;
  out.precision(3);
  if (seconds < 1.0) {
    out << seconds * 1e3 << " ms";
  } else {
    out << seconds << " s";
  }
  return out.str();
}

void print_summary(const std::string& name, const continuum::ContinuumCase& spec,
                   const continuum::ContinuumResult& result, double wall, const fs::path& output) {
  std::ostringstream line;
  line.precision(6);
  line << "solve " << name << ": " << (result.steady ? "steady" : "transient") << ", " << result.cells() << " cells";
  if (!result.steady) {
    line << ", t_end " << spec.time.t_end;
    if (result.stopped_early) line << " (stopped early at t = " << result.stop_time << ")";
  }
  line << "\n  final SI " << result.SI.back() << ", COM_L " << result.COM_L.back() << ", COM_S " << result.COM_S.back()
       << "\n  " << result.stats.steps << " steps, " << result.stats.rhs_evaluations << " rhs evaluations, solver "
       << format_seconds(result.stats.wall_seconds) << ", total " << format_seconds(wall) << "\n  wrote "
       << output.string() << "\n";
  std::cout << line.str();
}

void run_solve(const SolveOptions& options) {
  if (options.list_terms) {
    std::cout << continuum::list_terms();
    if (options.case_path.empty()) return;
  }
  if (options.case_path.empty()) throw InputError("solve: give a case file (granseg solve CASE.json)");
  const Stopwatch stopwatch;
  Json closure;
  CaseDocument doc = calibration::load_case_with_closure(options.case_path, options.closure, closure);
  const continuum::ContinuumCase spec = continuum::parse_continuum_case(doc.block("continuum"));
  const fs::path output = checked_output_file(options.output, doc.name() + ".h5");
  const continuum::ContinuumResult result = continuum::solve(spec);
  Json resolved = doc.resolved();
  if (!options.closure.empty()) resolved["closure"] = calibration::closure_provenance(closure, options.closure);
  continuum::write_continuum_output(output.string(), result, resolved, doc.seed());
  print_summary(doc.name(), spec, result, stopwatch.seconds(), output);
  if (options.plot) run_plot_script(output);
}

}  // namespace

void add_solve_command(CLI::App& parent) {
  const auto [cmd, options] = add_command<SolveOptions>(
      parent, "solve",
      "Solve the continuum block of a case: c(z,t) by CVODE (\"mode\": \"transient\") or the steady profile "
      "(\"mode\": \"steady\"); writes one HDF5 file (schema: continuum/CASE.md)",
      run_solve);
  cmd->add_option("case", options->case_path, "case file (JSON, schema 1)");
  cmd->add_option("-o,--output", options->output,
                  "output HDF5 file (default: <case name>.h5 in the current folder); written atomically");
  cmd->add_option("--closure", options->closure,
                  "closure file (JSON) from granseg calibrate or run: its law, diffusion, kinematics and mixture; the "
                  "case's continuum block may override only H, c_mean, grid, initial, mode, time and solver");
  cmd->add_flag("--list-terms", options->list_terms,
                "print the segregation and diffusion terms, their parameters and defaults");
  cmd->add_flag("--plot", options->plot,
                "after writing, run /usr/bin/python3 scripts/plot_continuum.py on the output "
                "(c(z,t) map, SI(t), final profile PNGs next to it)");
}

}  // namespace granseg::app
