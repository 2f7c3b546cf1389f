// Throughput driver (disabled: a measurement, not a test). Run it with
//   OMP_NUM_THREADS=1 test_dem --gtest_also_run_disabled_tests --gtest_filter='*Throughput*'
// The paper cell (R = 1.5, M_L/M_S = 1) at k_n/(P d) = 1e4 and dt = t_c/50, settled, then sheared;
// prints particle-steps per second counting every sphere, walls included.
#include "engine_test_scenes.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>

namespace granseg::dem {
namespace {

TEST(EngineThroughput, DISABLED_PaperCell) {
  const char* env_threads = std::getenv("GRANSEG_THREADS");
  const int threads = env_threads ? std::atoi(env_threads) : 1;
  SceneConfig config = testing::config_from(Json{
      {"mixture", {{"size_ratio", 1.5}, {"mass_ratio", 1.0}}},
      {"contact", {{"stiffness", 1e4}, {"dt_fraction", 0.02}}},
      {"settle", {{"max_time", 20.0}, {"speed_tolerance", 0.05}}},
      {"threads", threads}});
  Simulation sim(config, 7);
  const auto t0 = std::chrono::steady_clock::now();
  const SettleReport settled = sim.settle();
  const auto t1 = std::chrono::steady_clock::now();
  sim.step(200);
  const std::int64_t steps = 3000;
  const auto builds0 = sim.neighbours().build_count();
  const auto t2 = std::chrono::steady_clock::now();
  const std::clock_t c2 = std::clock();
  sim.step(steps);
  const std::clock_t c3 = std::clock();
  const auto t3 = std::chrono::steady_clock::now();
  // On a shared machine the wall clock includes waiting for a core; CPU time per thread does not.
  const double cpu_seconds = static_cast<double>(c3 - c2) / CLOCKS_PER_SEC / sim.threads();
  const double seconds = std::chrono::duration<double>(t3 - t2).count();
  const double rate = static_cast<double>(sim.state().size()) * steps / seconds;
  std::printf("spheres %zu (grains %zu), threads %d, settle %.1f time units in %.1f s (max speed %.3g)\n",
              sim.state().size(), sim.state().n_flowing, sim.threads(), settled.time,
              std::chrono::duration<double>(t1 - t0).count(), settled.max_speed);
  std::printf("pairs in list %zu, rebuilds %lld in %lld steps, lid at %.2f\n", sim.neighbours().pair_count(),
              static_cast<long long>(sim.neighbours().build_count() - builds0), static_cast<long long>(steps),
              sim.lid().z);
  std::printf("throughput %.2f M particle-steps/s (wall clock), %.2f M per CPU-second per thread x %d threads\n",
              rate * 1e-6, static_cast<double>(sim.state().size()) * steps / cpu_seconds * 1e-6, sim.threads());
  EXPECT_GT(rate, 0.0);
}

}  // namespace
}  // namespace granseg::dem
