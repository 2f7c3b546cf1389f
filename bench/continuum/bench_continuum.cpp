// Timing driver for bench/continuum/work_precision.py: runs one continuum case (with numeric keys
// overridden by JSON pointer) several times in this process and prints one JSON object with the
// wall and CPU times of every repeat, the solver counters, and the final profile, from which the
// Python side computes the error against the exact solution (one error formula for granseg and
// SciPy alike). Timing covers continuum::solve() only: parsing and output are one-off costs.
//
//   bench_continuum CASE.json [--set POINTER=VALUE ...] [--repeats N] [--records]
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "continuum/case.hpp"
#include "continuum/model.hpp"
#include "continuum/solver.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

namespace {

using nlohmann::json;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// POINTER=VALUE with VALUE a JSON literal (number or string), e.g. /continuum/mode="steady".
void apply_override(json& document, const std::string& set) {
  const std::size_t equals = set.find('=');
  if (equals == std::string::npos) throw granseg::InputError("--set '" + set + "': expected POINTER=VALUE");
  json value;
  try {
    value = json::parse(set.substr(equals + 1));
  } catch (const json::exception&) {
    value = set.substr(equals + 1);  // a bare word is a string
  }
  document[json::json_pointer(set.substr(0, equals))] = value;
}

int run(int argc, char** argv) {
  CLI::App app{"granseg continuum timing driver (bench/continuum/work_precision.py)"};
  std::string case_path;
  std::vector<std::string> sets;
  int repeats = 5;
  bool records = false;
  app.add_option("case", case_path, "case file")->required();
  app.add_flag("--records", records, "print every output record's profile (times, profiles) as well");
  app.add_option("--set", sets, "POINTER=VALUE override (JSON literal)")->allow_extra_args(false);
  app.add_option("--repeats", repeats, "timed repeats")->check(CLI::Range(1, 1000));
  CLI11_PARSE(app, argc, argv);

  json document = granseg::read_json_file(case_path);
  for (const auto& set : sets) apply_override(document, set);
  granseg::CaseDocument doc = granseg::CaseDocument::from_json(document, case_path);
  const granseg::continuum::ContinuumCase spec = granseg::continuum::parse_continuum_case(doc.block("continuum"));

  std::vector<double> walls, cpus;
  granseg::continuum::ContinuumResult result;
  for (int k = 0; k < repeats; ++k) {
    const double cpu_start = thread_cpu_seconds();
    const granseg::Stopwatch wall;
    result = granseg::continuum::solve(spec);
    walls.push_back(wall.seconds());
    cpus.push_back(thread_cpu_seconds() - cpu_start);
  }

  const std::vector<double> c = result.final_profile();
  const granseg::continuum::DiscreteModel model(spec);
  const double mass = model.mass(c.data());
  const auto [lo, hi] = std::minmax_element(c.begin(), c.end());
  json out = {{"cells", result.cells()},
              {"mode", result.steady ? "steady" : "transient"},
              {"rtol", spec.solver.rtol},
              {"atol", spec.solver.atol},
              {"repeats", repeats},
              {"wall", walls},
              {"cpu", cpus},
              {"wall_median", median(walls)},
              {"cpu_median", median(cpus)},
              {"steps", result.stats.steps},
              {"rhs_evaluations", result.stats.rhs_evaluations},
              {"jacobian_evaluations", result.stats.jacobian_evaluations},
              {"nonlinear_failures", result.stats.nonlinear_failures},
              {"error_test_failures", result.stats.error_test_failures},
              {"final_time", result.times.back()},
              {"mass_drift", std::fabs(mass - spec.c_mean * spec.H) / (spec.c_mean * spec.H)},
              {"c_min", *lo},
              {"c_max", *hi},
              {"final_SI", result.SI.back()},
              {"z", result.z},
              {"c", c}};
  if (records) {
    json profiles = json::array();
    for (std::size_t k = 0; k < result.records(); ++k)
      profiles.push_back(std::vector<double>(result.profile(k), result.profile(k) + result.cells()));
    out["times"] = result.times;
    out["profiles"] = profiles;
    out["widths"] = result.widths;
  }
  std::cout << out.dump() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const granseg::InputError& e) {
    std::cerr << "bench_continuum: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_continuum: run failed: " << e.what() << "\n";
    return 3;
  }
}
