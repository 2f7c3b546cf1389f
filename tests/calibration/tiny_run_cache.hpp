#pragma once
// One `granseg run` of a tiny DEM scene, shared by the test programs that need real DEM data
// (the smoke test, the calibrate and compare command tests). CTest runs every test in its own
// process, so the report folder is cached on disk beside the executable under test, keyed by
// the executable's size and time stamp (a rebuilt binary runs it again), the text of the plot
// script the run calls (an edited plot is drawn again) and the scene. A file lock makes
// concurrent tests (ctest -j2) wait for the one run instead of starting their own.
#include "common/json_input.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

namespace granseg::calibration::testing {

namespace fs = std::filesystem;

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

inline std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct CliResult {
  int status = -1;  // -1: killed by a signal
  std::string out, err;
};

// `granseg <args>` in `dir` (args are passed to the shell as written).
inline CliResult run_granseg(const fs::path& dir, const std::string& args) {
  const std::string command = "cd " + shell_quote(dir.string()) + " && " + shell_quote(GRANSEG_BINARY) + " " + args +
                              " > " + shell_quote((dir / "stdout.txt").string()) + " 2> " +
                              shell_quote((dir / "stderr.txt").string());
  const int raw = std::system(command.c_str());
  CliResult run;
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = read_text(dir / "stdout.txt");
  run.err = read_text(dir / "stderr.txt");
  return run;
}

// Tiny scene: 8 x 5 box, 220 mass units of grains (a bed of about 5.5 d), stiffness 1000, a short
// settle and a shear of 30 d from the inverse start. Profiles every 1 time unit give 16 records.
// (At stiffness 500 the impacts of the fill reach overlaps of 5 % of a diameter, the engine's
// stability limit: whether a run stopped depended on rounding.)
inline Json tiny_case() {
  return Json::parse(R"({
    "schema": 1, "name": "tiny", "seed": 7,
    "dem": {
      "box": {"length_x": 8, "width": 5, "max_fill_height": 80},
      "mixture": {"size_ratio": 1.5, "mass_ratio": 1, "total_mass": 220, "start": "inverse"},
      "contact": {"stiffness": 1000, "dt_fraction": 0.02},
      "settle": {"max_time": 6, "speed_tolerance": 0.05},
      "run": {"shear_displacement": 30},
      "output": {
        "profiles": {"interval": 1.0},
        "width_profiles": {"interval": 0},
        "scalars": {"interval": 0.5},
        "snapshots": {"interval": 10},
        "displacements": {"sample_interval": 0.25, "lags": [1, 2, 4], "interval": 5},
        "checkpoint": {"interval": 0},
        "progress": {"seconds": 5}
      }
    },
    "report": {"fit_fraction": 0.5, "cells": 40}
  })");
}

struct TinyRun {
  fs::path folder;  // holds case.json, report/ (the run's report folder), stderr.txt
  fs::path report;  // folder / "report"
  CliResult run;    // of the run that made it (status 0 when it came from the cache)
  bool ok() const { return run.status == 0 && fs::is_regular_file(report / "summary.json"); }
};

// The plot script `granseg run` calls: scripts/plot_report.py of the build's source tree.
inline fs::path plot_script() { return fs::path(GRANSEG_SOURCE_DIR) / "scripts" / "plot_report.py"; }

// The cache key of a run: the executable (size and time stamp), the plot script's text and the
// scene, so that a rebuilt binary, an edited plot or an edited tiny_case() makes a new run.
inline std::string tiny_run_key(const fs::path& binary, const fs::path& script, const Json& scene) {
  const auto stamp = fs::last_write_time(binary).time_since_epoch().count();
  return std::to_string(fs::file_size(binary)) + "_" + std::to_string(stamp) + "_" +
         std::to_string(std::hash<std::string>{}(read_text(script))) + "_" +
         std::to_string(std::hash<std::string>{}(scene.dump()));
}

// The cached run, made now if needed. Every failure is reported through TinyRun::run.
inline TinyRun tiny_run() {
  const fs::path binary(GRANSEG_BINARY);
  const fs::path cache = binary.parent_path() / "test_cache";
  fs::create_directories(cache);
  const std::string key = tiny_run_key(binary, plot_script(), tiny_case());
  TinyRun out;
  out.folder = cache / ("tiny_run_" + key);
  out.report = out.folder / "report";

  const int lock = ::open((cache / "tiny_run.lock").c_str(), O_CREAT | O_RDWR, 0644);
  if (lock < 0 || ::flock(lock, LOCK_EX) != 0) {
    out.run.err = "cannot lock " + (cache / "tiny_run.lock").string();
    if (lock >= 0) ::close(lock);
    return out;
  }
  if (fs::is_regular_file(out.report / "summary.json")) {
    out.run.status = 0;
  } else {
    // Older keys belong to older builds of this folder's executable: nobody needs them now.
    for (const auto& entry : fs::directory_iterator(cache))
      if (entry.is_directory() && entry.path().filename().string().rfind("tiny_run_", 0) == 0)
        fs::remove_all(entry.path());
    const fs::path work = cache / ("tiny_run_" + key + ".tmp");
    fs::create_directories(work);
    std::ofstream(work / "case.json") << tiny_case().dump(2);
    out.run = run_granseg(work, "run case.json -o report --threads 2");
    if (out.run.status == 0) fs::rename(work, out.folder);
  }
  ::flock(lock, LOCK_UN);
  ::close(lock);
  return out;
}

}  // namespace granseg::calibration::testing
