// DEM throughput driver (run by bench/dem/throughput.sh). Builds the case's scene, settles it,
// shears it for --preshear d_S of bottom displacement (so that the timing sees the steady shear
// flow, not the quiet settled bed or the transient after it), optionally writes that state as a
// LAMMPS deck (so LAMMPS times the very same state), then times `repeats` chunks of `steps`
// shearing steps and prints one line per chunk and a summary line:
//   RESULT threads T spheres N median R (M particle-steps/s, walls included).
//
//   OMP_NUM_THREADS=2 bench_dem CASE.json --steps 2000 --repeats 5 [--preshear DX] [--export FOLDER]
//                                        [--state FILE]
//
// Why pre-shear: after settling the contact network is static and the bed dilates when the
// shear starts (the contacts drop to a third, then recover over about 3 d_S): chunks timed in
// that transient ran up to twice as fast as in the steady flow.
// --state FILE keeps the pre-sheared state as a checkpoint: the first run settles, pre-shears
// and writes it; later runs (same case and --preshear) resume from it, for the second thread
// count and for profiling rounds.
// --preshear 0 times the bed right after settling (the measurement the suite once held as a
// disabled test):  OMP_NUM_THREADS=1 bench_dem bench/dem/paper_cell_k1e4.json --preshear 0
// --steps 3000 --repeats 1. Each chunk also gives its CPU time per thread: on a shared machine
// the wall clock includes the time spent waiting for a core, the CPU time does not.
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "dem/lammps_export.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

namespace {

struct Arguments {
  std::string case_path;
  std::int64_t steps = 2000;
  int repeats = 5;
  std::string export_folder;
  std::string state_cache;
  double preshear = 10.0;
};

// The whole of `text` as a number, or an InputError naming the option.
double number_of(const std::string& option, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw granseg::InputError(option + ": expected a number, got '" + text + "'");
  return v;
}

std::int64_t count_of(const std::string& option, const std::string& text) {
  const double v = number_of(option, text);
  if (v != std::floor(v) || std::abs(v) > 1e15)
    throw granseg::InputError(option + ": expected an integer, got '" + text + "'");
  return static_cast<std::int64_t>(v);
}

Arguments parse_arguments(int argc, char** argv) {
  Arguments a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw granseg::InputError(arg + ": needs a value");
      return argv[++i];
    };
    if (arg == "--steps")
      a.steps = count_of(arg, value());
    else if (arg == "--repeats") {
      const std::int64_t r = count_of(arg, value());
      if (r > 1000000) throw granseg::InputError("--repeats: at most 1000000, got " + std::to_string(r));
      a.repeats = static_cast<int>(r);
    } else if (arg == "--export")
      a.export_folder = value();
    else if (arg == "--state")
      a.state_cache = value();
    else if (arg == "--preshear")
      a.preshear = number_of(arg, value());
    else if (!arg.empty() && arg[0] == '-')
      throw granseg::InputError(arg + ": unknown option");
    else
      a.case_path = arg;
  }
  if (a.case_path.empty())
    throw granseg::InputError(
        "usage: bench_dem CASE.json [--steps N] [--repeats K] [--preshear DX] [--export FOLDER] [--state FILE]");
  if (a.steps <= 0 || a.repeats <= 0) throw granseg::InputError("--steps and --repeats must be positive");
  if (!(a.preshear >= 0.0)) throw granseg::InputError("--preshear must be a shear displacement >= 0");
  return a;
}

int run(const Arguments& args) {
  granseg::CaseDocument doc = granseg::CaseDocument::load(args.case_path);
  const granseg::dem::SceneConfig config = granseg::dem::parse_scene_config(doc.block("dem"));
  const bool cached = !args.state_cache.empty() && std::filesystem::exists(args.state_cache);
  granseg::dem::Simulation sim = cached ? granseg::dem::Simulation::resume(args.state_cache, config)
                                        : granseg::dem::Simulation(config, doc.seed());
  if (cached) {
    std::printf("pre-sheared state read from %s (dx = %.2f d_S)\n", args.state_cache.c_str(), sim.shear_displacement());
  } else {
    const granseg::Stopwatch settle_clock;
    const auto settled = sim.settle();
    std::printf("settled: t = %.2f in %.1f s wall (%lld steps, max speed %.3g%s)\n", settled.time,
                settle_clock.seconds(), static_cast<long long>(settled.steps), settled.max_speed,
                settled.converged ? "" : ", NOT converged");
    const granseg::Stopwatch shear_clock;
    sim.advance_to_shear(args.preshear);
    std::printf("pre-sheared to dx = %.2f d_S in %.1f s wall\n", sim.shear_displacement(), shear_clock.seconds());
    if (!args.state_cache.empty()) sim.save_checkpoint(args.state_cache, doc.resolved());
  }
  if (!args.export_folder.empty()) {
    granseg::dem::LammpsScene scene = granseg::dem::lammps_scene_of(sim);
    scene.case_name = doc.name();
    granseg::dem::LammpsExportOptions options;
    options.run_steps = args.steps;
    options.thermo_every = args.steps;
    granseg::dem::export_lammps(scene, args.export_folder, options);
    std::printf("exported the pre-sheared scene to %s\n", args.export_folder.c_str());
  }
  sim.step(200);  // warm-up: lists, caches and pages of this process

  const double spheres = static_cast<double>(sim.state().size());
  std::vector<double> rates;
  for (int r = 0; r < args.repeats; ++r) {
    const auto builds_before = sim.neighbours().build_count();
    const granseg::Stopwatch wall;
    const std::clock_t cpu_start = std::clock();
    sim.step(args.steps);
    const double cpu_per_thread = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC / sim.threads();
    const double seconds = wall.seconds();
    rates.push_back(spheres * static_cast<double>(args.steps) / seconds * 1e-6);
    std::printf(
        "chunk %d: %lld steps in %.3f s: %.3f M particle-steps/s (%lld list builds, %zu listed pairs; "
        "%.3f CPU-s per thread: %.3f M per CPU-second per thread)\n",
        r, static_cast<long long>(args.steps), seconds, rates.back(),
        static_cast<long long>(sim.neighbours().build_count() - builds_before), sim.neighbours().pair_count(),
        cpu_per_thread, spheres * static_cast<double>(args.steps) / cpu_per_thread * 1e-6);
  }
  std::vector<double> sorted = rates;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  std::printf("RESULT threads %d spheres %.0f grains %zu dt %.6g median %.4f\n", sim.threads(), spheres,
              sim.state().n_flowing, sim.dt(), median);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(parse_arguments(argc, argv));
  } catch (const granseg::InputError& e) {
    std::fprintf(stderr, "bench_dem: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dem: run failed: %s\n", e.what());
    return 3;
  }
}
