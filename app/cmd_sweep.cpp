// `granseg sweep CASE.json --set POINTER=VALUES ...`: many continuum runs of one base case with
// numeric keys varied, combined as a grid or a list, run in parallel by continuum::run_sweep and
// written to one HDF5 table. This file turns the --set texts into (pointer, values) pairs and
// checks them against the base case, so a typo is reported before any run starts.
#include "app/commands.hpp"
#include "calibration/closure_case.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "continuum/case.hpp"
#include "continuum/sweep.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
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

// Far beyond any useful sweep, and small enough that the result table always fits in memory.
constexpr double max_points = 1e7;
constexpr long max_values_per_set = 1000000;

const char* const value_syntax =
    "VALUES is START:STOP:COUNT (COUNT evenly spaced values, both ends included), "
    "log:START:STOP:COUNT (COUNT log-spaced values, START and STOP > 0), or V1,V2,... (the values listed)";

struct SweepOptions {
  std::string case_path;
  std::vector<std::string> sets;
  bool list = false;
  bool profiles = false;
  std::string output;
  std::string closure;
  int threads = 0;
};

[[noreturn]] void bad_set(const std::string& set, const std::string& why) {
  throw InputError("--set '" + set + "': " + why);
}

double parse_number(const std::string& set, const std::string& token) {
  double value = 0.0;
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (!token.empty() && *first == '+') ++first;
  const auto [end, error] = std::from_chars(first, last, value);
  if (token.empty() || error != std::errc() || end != last) bad_set(set, "'" + token + "' is not a number");
  if (!std::isfinite(value)) bad_set(set, "'" + token + "' is not a finite number");
  return value;
}

long parse_count(const std::string& set, const std::string& token) {
  long count = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), count);
  if (token.empty() || error != std::errc() || end != token.data() + token.size() || count < 1 ||
      count > max_values_per_set) {
    bad_set(set, "COUNT must be an integer in [1, " + std::to_string(max_values_per_set) + "], got '" + token + "'");
  }
  return count;
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

std::vector<double> parse_values(const std::string& set, const std::string& text) {
  if (text.empty()) bad_set(set, "no values after '='; " + std::string(value_syntax));
  std::vector<std::string> parts = split(text, ':');
  const bool log_spacing = parts.size() == 4 && parts[0] == "log";
  if (log_spacing) parts.erase(parts.begin());
  if (parts.size() == 3) {
    const double start = parse_number(set, parts[0]);
    const double stop = parse_number(set, parts[1]);
    const long count = parse_count(set, parts[2]);
    if (log_spacing && !(start > 0.0 && stop > 0.0)) bad_set(set, "log spacing needs START > 0 and STOP > 0");
    if (count == 1 && start != stop) bad_set(set, "COUNT 1 needs START == STOP (or give the one value alone)");
    std::vector<double> values(static_cast<std::size_t>(count));
    for (long k = 0; k < count; ++k) {
      const double s = count == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(count - 1);
      values[static_cast<std::size_t>(k)] =
          log_spacing ? std::exp(std::log(start) + s * (std::log(stop) - std::log(start))) : start + s * (stop - start);
    }
    values.back() = stop;  // the end point exactly as written, free of rounding in the spacing
    return values;
  }
  if (parts.size() != 1) bad_set(set, "cannot read '" + text + "'; " + std::string(value_syntax));
  std::vector<double> values;
  for (const auto& token : split(text, ',')) values.push_back(parse_number(set, token));
  return values;
}

// A pointer the sweep may vary: inside /continuum (the only block a sweep runs) and naming a
// number, either written in the case or filled in as a default (then its resolved value is copied
// into the base case, so that every point starts from the same document the base run read).
void check_pointer(const std::string& set, const std::string& pointer, Json& base, const Json& resolved) {
  Json::json_pointer parsed;
  try {
    parsed = Json::json_pointer(pointer);
  } catch (const Json::exception&) {
    bad_set(set, "'" + pointer + "' is not a JSON pointer (it starts with '/', e.g. /continuum/segregation/0/S)");
  }
  if (pointer.rfind("/continuum/", 0) != 0) {
    bad_set(set, "a sweep varies keys of the continuum block; '" + pointer + "' does not start with /continuum/");
  }
  if (!base.contains(parsed)) {
    if (!resolved.contains(parsed)) {
      std::string hint;
      const Json::json_pointer parent = parsed.parent_pointer();
      if (resolved.contains(parent) && resolved.at(parent).is_object()) {
        std::vector<std::string> keys;
        for (const auto& item : resolved.at(parent).items()) keys.push_back(item.key());
        const std::string close = closest_name(parsed.back(), keys);
        if (!close.empty()) hint = " (did you mean " + (parent / close).to_string() + "?)";
      }
      bad_set(set, pointer + " is not a key of the case" + hint);
    }
    base[parsed] = resolved.at(parsed);
  }
  const Json& value = base.at(parsed);
  if (!value.is_number()) bad_set(set, pointer + " holds " + describe_value(value) + " in the case, not a number");
}

continuum::SweepParameter parse_set(const std::string& set, Json& base, const Json& resolved) {
  const std::size_t equals = set.find('=');
  if (equals == std::string::npos) bad_set(set, "expected POINTER=VALUES; " + std::string(value_syntax));
  continuum::SweepParameter parameter;
  parameter.pointer = set.substr(0, equals);
  check_pointer(set, parameter.pointer, base, resolved);
  parameter.values = parse_values(set, set.substr(equals + 1));
  return parameter;
}

void check_combination(const std::vector<continuum::SweepParameter>& parameters, bool list) {
  if (parameters.empty()) throw InputError("sweep: give at least one --set POINTER=VALUES");
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (parameters[i].pointer == parameters[j].pointer) {
        throw InputError("--set " + parameters[i].pointer + ": given twice");
      }
    }
  }
  if (list) {
    for (const auto& p : parameters) {
      if (p.values.size() != parameters.front().values.size()) {
        throw InputError("--list: every --set needs the same number of values; " + parameters.front().pointer +
                         " has " + std::to_string(parameters.front().values.size()) + ", " + p.pointer + " has " +
                         std::to_string(p.values.size()));
      }
    }
    return;
  }
  double points = 1.0;
  for (const auto& p : parameters) points *= static_cast<double>(p.values.size());
  if (points > max_points) {
    throw InputError("sweep: the grid has " + std::to_string(static_cast<long long>(points)) +
                     " points, more than the limit of 1e7; use fewer values or --list");
  }
}

fs::path checked_output_path(const std::string& requested, const std::string& case_name) {
  const fs::path target = requested.empty() ? fs::path(case_name + "_sweep.h5") : fs::path(requested);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(folder)) {
    throw InputError("-o " + target.string() + ": output folder '" + folder.string() + "' does not exist");
  }
  if (fs::is_directory(target)) throw InputError("-o " + target.string() + ": is a folder; give a file name");
  return target;
}

void print_summary(const continuum::SweepResult& result, int threads, double wall, const fs::path& output) {
  const auto [lo, hi] = std::minmax_element(result.final_SI.begin(), result.final_SI.end());
  std::ostringstream line;
  line.precision(6);
  line << "sweep: " << result.points() << " " << (result.steady ? "steady" : "transient") << " points over "
       << result.pointers.size() << " parameter(s) on " << (threads > 0 ? std::to_string(threads) : "all")
       << " thread(s) in " << wall << " s\n  final SI in [" << *lo << ", " << *hi << "]\n  wrote "
       << output.string() << "\n";
  std::cout << line.str();
}

void run_sweep_command(const SweepOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Json closure;
  CaseDocument doc = calibration::load_case_with_closure(options.case_path, options.closure, closure);
  // The base case itself must be valid: its errors are clearer than those of a varied point.
  continuum::parse_continuum_case(doc.block("continuum"));
  continuum::SweepSpec spec;
  spec.base_case = doc.source();
  for (const auto& set : options.sets) spec.parameters.push_back(parse_set(set, spec.base_case, doc.resolved()));
  check_combination(spec.parameters, options.list);
  spec.combine = options.list ? continuum::SweepSpec::Combine::list : continuum::SweepSpec::Combine::grid;
  spec.keep_profiles = options.profiles;
  spec.threads = options.threads;
  const fs::path output = checked_output_path(options.output, doc.name());
  continuum::SweepResult result = continuum::run_sweep(spec);
  if (!options.closure.empty())
    result.resolved_base["closure"] = calibration::closure_provenance(closure, options.closure);
  continuum::write_sweep_output(output.string(), result, doc.seed());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  print_summary(result, options.threads, wall, output);
}

}  // namespace

void add_sweep_command(CLI::App& parent) {
  auto options = std::make_shared<SweepOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "sweep",
      "Run the continuum block of a case for many values of numeric keys, in parallel; writes one HDF5 table "
      "(/sweep/parameters/{names,values}, /sweep/{final_SI,t95,stop_time,steps}, /sweep/profiles with --profiles)");
  cmd->footer(
      "--set POINTER=VALUES names a numeric key of the case by JSON pointer and the values it takes.\n" +
      std::string(value_syntax) +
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
  cmd->add_option("--closure", options->closure,
                  "closure file (JSON): sweep the case with its fitted law, diffusion, kinematics and mixture (as solve)");
  cmd->add_flag("--list", options->list, "zip the --set values into points instead of taking the grid");
  cmd->add_flag("--profiles", options->profiles, "also store every point's final profile c(z)");
  cmd->add_option("-o,--output", options->output,
                  "output HDF5 file (default: <case name>_sweep.h5 in the current folder); written atomically");
  cmd->add_option("--threads", options->threads, "threads (default: all cores; results do not depend on it)")
      ->check(CLI::Range(1, 1024));
  cmd->callback([options] { run_sweep_command(*options); });
}

}  // namespace granseg::app
