// `granseg sweep CASE.json --set POINTER=VALUES ...`: many continuum runs of one base case with
// numeric keys varied, combined as a grid or a list, run in parallel by continuum::run_sweep and
// written to one HDF5 table. This file turns the --set texts into (pointer, values) pairs and
// checks them against the base case, so a typo is reported before any run starts.
#include "app/cli_paths.hpp"
#include "app/commands.hpp"
#include "calibration/closure_case.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "continuum/case.hpp"
#include "continuum/sweep.hpp"
#include "continuum/sweep_set.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace granseg::app {

namespace fs = std::filesystem;

namespace {

struct SweepOptions {
  std::string case_path;
  std::vector<std::string> sets;
  bool list = false;
  bool profiles = false;
  std::string output;
  std::string closure;
  int threads = 0;
};

void print_summary(const continuum::SweepResult& result, int threads, double wall, const fs::path& output) {
  const auto [lo, hi] = std::minmax_element(result.final_SI.begin(), result.final_SI.end());
  std::ostringstream line;
  line.precision(6);
  line << "sweep: " << result.points() << " " << (result.steady ? "steady" : "transient") << " points over "
       << result.pointers.size() << " parameter(s) on " << (threads > 0 ? std::to_string(threads) : "all")
       << " thread(s) in " << wall << " s\n  final SI in [" << *lo << ", " << *hi << "]\n  wrote " << output.string()
       << "\n";
  std::cout << line.str();
}

void run_sweep_command(const SweepOptions& options) {
  const Stopwatch stopwatch;
  Json closure;
  CaseDocument doc = calibration::load_case_with_closure(options.case_path, options.closure, closure);
  // The base case itself must be valid: its errors are clearer than those of a varied point.
  continuum::parse_continuum_case(doc.block("continuum"));
  continuum::SweepSpec spec;
  spec.base_case = doc.source();
  for (const auto& set : options.sets)
    spec.parameters.push_back(continuum::parse_sweep_set(set, spec.base_case, doc.resolved()));
  continuum::check_sweep_combination(spec.parameters, options.list);
  spec.combine = options.list ? continuum::SweepSpec::Combine::list : continuum::SweepSpec::Combine::grid;
  spec.keep_profiles = options.profiles;
  spec.threads = options.threads;
  const fs::path output = checked_output_file(options.output, doc.name() + "_sweep.h5");
  continuum::SweepResult result = continuum::run_sweep(spec);
  if (!options.closure.empty())
    result.resolved_base["closure"] = calibration::closure_provenance(closure, options.closure);
  continuum::write_sweep_output(output.string(), result, doc.seed());
  print_summary(result, options.threads, stopwatch.seconds(), output);
}

}  // namespace

void add_sweep_command(CLI::App& parent) {
  const auto [cmd, options] = add_command<SweepOptions>(
      parent, "sweep",
      "Run the continuum block of a case for many values of numeric keys, in parallel; writes one HDF5 table "
      "(/sweep/parameters/{names,values}, /sweep/{final_SI,t95,stop_time,steps}, /sweep/profiles with --profiles)",
      run_sweep_command);
  cmd->footer("--set POINTER=VALUES names a numeric key of the case by JSON pointer and the values it takes.\n" +
              std::string(continuum::sweep_value_syntax) +
              ".\nExamples:\n"
              "  --set /continuum/segregation/0/S=0.05:0.2:16     16 values 0.05, 0.06, ..., 0.2\n"
              "  --set /continuum/diffusion/A=log:1e-3:1e-1:9      9 values, 3 per decade\n"
              "  --set /continuum/R=1.5,2                           the two values listed\n"
              "Without --list the points are the grid of all combinations (the first --set varies slowest); with\n"
              "--list the i-th values of every --set form point i (all --set must have the same count). A key\n"
              "not written in the case but filled in by a default (e.g. /continuum/diffusion/A) may be set too.\n"
              "A steady case (\"mode\": \"steady\") sweeps without time stepping; t95 is then 0.");
  cmd->add_option("case", options->case_path, "base case file (JSON, schema 1)")->required();
  cmd->add_option("--set", options->sets, "POINTER=VALUES (repeatable; syntax below)")
      ->required()
      ->allow_extra_args(false);
  cmd->add_option(
      "--closure", options->closure,
      "closure file (JSON): sweep the case with its fitted law, diffusion, kinematics and mixture (as solve)");
  cmd->add_flag("--list", options->list, "zip the --set values into points instead of taking the grid");
  cmd->add_flag("--profiles", options->profiles, "also store every point's final profile c(z)");
  cmd->add_option("-o,--output", options->output,
                  "output HDF5 file (default: <case name>_sweep.h5 in the current folder); written atomically");
  cmd->add_option("--threads", options->threads, "threads (default: all cores; results do not depend on it)")
      ->check(CLI::Range(1, 1024));
}

}  // namespace granseg::app
