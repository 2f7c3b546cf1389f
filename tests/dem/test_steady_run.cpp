// The run's own steady judgement: the monitor on synthetic series, and `run/until_steady` on a
// tiny cell, whose output must hold every /steady dataset and stop no later than its maximum.
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "dem/dem_output.hpp"
#include "dem/dem_run.hpp"
#include "dem/steady_monitor.hpp"
#include "run_case_helpers.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

using namespace granseg::dem;
namespace fs = std::filesystem;

namespace {

fs::path scratch_dir() { return granseg::dem::testing::scratch_dir("granseg_test_steady_"); }

CgProfile profile_of(const std::vector<double>& c, const std::vector<double>& vx) {
  CgProfile p;
  p.grid = CgGrid{0.0, static_cast<double>(c.size()), c.size()};
  p.fields.set(static_cast<std::size_t>(CgField::c));
  p.fields.set(static_cast<std::size_t>(CgField::vx));
  p.values[static_cast<std::size_t>(CgField::c)] = c;
  p.values[static_cast<std::size_t>(CgField::vx)] = vx;
  return p;
}

TEST(SteadyMonitor, WritesTheWindowAndTheSteadyProfiles) {
  // SI relaxing to 0.5 with tau = 20 time units (40 d at U = 2) plus small noise, 600 samples;
  // the profiles relax the same way with their own noise, one record per two samples.
  SteadyMonitor monitor(2.0);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int k = 0; k < 600; ++k) {
    const double t = 0.5 * k, relax = 1.0 - std::exp(-t / 20.0);
    monitor.add_si(t, 0.5 * relax + noise(rng));
    if (k % 2 == 0) {
      std::vector<double> c(8), vx(8);
      for (std::size_t j = 0; j < 8; ++j) {
        c[j] = 0.5 + (static_cast<double>(j) / 7.0 - 0.5) * 0.8 * relax + noise(rng);
        vx[j] = 2.0 * std::exp(-static_cast<double>(j)) + noise(rng);
      }
      monitor.add_profile(t, profile_of(c, vx));
    }
  }
  const granseg::SteadyAssessment a = monitor.assess();
  EXPECT_TRUE(a.steady) << a.trend << " +- " << a.trend_error << ", chi2 " << a.profile_chi2;
  EXPECT_NEAR(a.value, 0.5, 4.0 * a.value_error + 1e-4);
  EXPECT_GE(a.window_start, 2.0 * 2.0 * 20.0);  // after two relaxation times (in dx = U t)

  const fs::path path = scratch_dir() / "monitor.h5";
  {
    DemOutputWriter writer(path, granseg::Json::object(), 1);
    monitor.write(writer);
    writer.commit();
  }
  const granseg::H5File file = granseg::H5File::open_read(path.string());
  EXPECT_EQ(file.read_ints("/steady/steady").at(0), 1);
  EXPECT_DOUBLE_EQ(file.read_doubles("/steady/window_start").at(0), a.window_start);
  EXPECT_DOUBLE_EQ(file.read_doubles("/steady/SI").at(0), a.value);
  const std::vector<double> c = file.read_doubles("/steady/profiles/c/mean");
  const std::vector<double> se = file.read_doubles("/steady/profiles/c/standard_error");
  const std::vector<double> vx = file.read_doubles("/steady/profiles/vx/mean");
  ASSERT_EQ(c.size(), 8u);
  ASSERT_EQ(vx.size(), 8u);
  for (std::size_t j = 0; j < 8; ++j) {
    // The steady profile is the relaxed one within a few of its own standard errors (the window
    // still holds exp(-window_start / 40) of the relaxation, under 1e-3 here).
    EXPECT_NEAR(c[j], 0.5 + (static_cast<double>(j) / 7.0 - 0.5) * 0.8, 4.0 * se[j] + 2e-3) << j;
    EXPECT_GT(se[j], 0.0);
    EXPECT_NEAR(vx[j], 2.0 * std::exp(-static_cast<double>(j)), 5e-3);
  }
  fs::remove_all(path.parent_path());
}

TEST(SteadyMonitor, ARisingSeriesIsNotSteady) {
  SteadyMonitor monitor(2.0);
  for (int k = 0; k < 400; ++k) monitor.add_si(0.5 * k, 1e-3 * k + 0.01 * std::sin(0.7 * k));
  EXPECT_FALSE(monitor.assess().steady);
}

// A tiny bed that truly reaches its plateau within the test: R = 2 sorts fast (SI 0.09 -> about
// 0.58 by 150 d, measured). The R = 1.5 bed of tiny_cell_case still rises at 120 d (SI 0.27);
// before the steady test's length rule it was judged steady at about 30 d, on a pause.
granseg::Json tiny_steady_case(bool until_steady) {
  granseg::Json c = granseg::dem::testing::tiny_cell_case("tiny_steady", 3);
  c["dem"]["box"]["length_x"] = 8;  // 3 x (largest diameter + skin) at R = 2
  c["dem"]["mixture"]["size_ratio"] = 2.0;
  c["dem"]["mixture"]["total_mass"] = 220;
  c["dem"]["run"] = granseg::Json::parse(R"({"shear_displacement": 450, "until_steady": )" +
                                         std::string(until_steady ? "true" : "false") + R"(, "steady_check": 10})");
  c["dem"]["output"] = granseg::Json::parse(R"({"profiles": {"interval": 0.25, "fields": "c,vx,phi"},
    "scalars": {"interval": 0.125}, "width_profiles": {"interval": 0}, "snapshots": {"interval": 0},
    "displacements": {"sample_interval": 0}, "checkpoint": {"interval": 0}})");
  return c;
}

using granseg::dem::testing::run_case;

TEST(UntilSteady, TheOutputHoldsTheVerdictAndStopsNoLaterThanTheMaximum) {
  const fs::path dir = scratch_dir();
  const fs::path target = dir / "steady.h5";
  const DemRunReport report = run_case(tiny_steady_case(true), target);
  const granseg::H5File file = granseg::H5File::open_read(target.string());
  for (const char* name :
       {"/steady/steady", "/steady/window_start", "/steady/window_end", "/steady/SI", "/steady/SI_error",
        "/steady/trend", "/steady/trend_error", "/steady/profile_chi2", "/run/stopped_steady"})
    EXPECT_TRUE(file.exists(name)) << name;
  const bool steady = file.read_ints("/steady/steady").at(0) == 1;
  EXPECT_EQ(file.read_ints("/run/stopped_steady").at(0), report.stopped_steady ? 1 : 0);
  // The tiny R = 2 bed is judged steady at about 370 d of the 450 d allowed (measured), so the
  // run stops early, on a check (every 10 d = 5 time units), and its file says steady.
  ASSERT_TRUE(report.stopped_steady);
  EXPECT_TRUE(steady);
  const double dt = file.read_doubles("/run/dt").at(0);
  EXPECT_LT(static_cast<double>(report.end_step) * dt, 225.0);
  const double t_end = static_cast<double>(report.end_step) * dt;
  EXPECT_NEAR(std::remainder(t_end, 5.0), 0.0, 2.0 * dt) << t_end;
  EXPECT_TRUE(file.exists("/steady/profiles/c/mean"));
  EXPECT_TRUE(file.exists("/steady/profiles/vx/standard_error"));
  // The same case without until_steady runs to the end, and its file is judged the same way.
  const fs::path full = dir / "full.h5";
  const DemRunReport whole = run_case(tiny_steady_case(false), full);
  EXPECT_FALSE(whole.stopped_steady);
  EXPECT_GE(whole.end_step, report.end_step);
  EXPECT_TRUE(granseg::H5File::open_read(full.string()).exists("/steady/window_start"));
  fs::remove_all(dir);
}

TEST(UntilSteady, NeedsScalarsAndConcentrationProfiles) {
  granseg::Json source = tiny_steady_case(true);
  source["dem"]["output"]["profiles"]["fields"] = "vx,phi";
  const fs::path dir = scratch_dir();
  try {
    run_case(source, dir / "never.h5");
    ADD_FAILURE() << "no InputError";
  } catch (const granseg::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dem/run/until_steady"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "never.h5"));
  fs::remove_all(dir);
}

}  // namespace
