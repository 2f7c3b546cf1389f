// The DEM run loop end to end on a tiny cell: the output file holds every requested series,
// a resumed run reproduces the uninterrupted one bit for bit at the steps both sampled, and
// `granseg dem` turns bad input and failures into one message, an exit code and no file.
#include "common/case_document.hpp"
#include "common/h5file.hpp"
#include "dem/dem_output.hpp"
#include "dem/dem_run.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

using namespace granseg::dem;
namespace fs = std::filesystem;

namespace {

fs::path scratch_dir() {
  const fs::path dir = fs::temp_directory_path() / ("granseg_test_run_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

granseg::Json tiny_case(double run_time) {
  return granseg::Json::parse(R"({"schema": 1, "name": "tiny", "seed": 3,
    "dem": {"box": {"length_x": 6, "width": 5},
            "mixture": {"size_ratio": 1.5, "mass_ratio": 1, "total_mass": 150, "start": "mixed"},
            "contact": {"stiffness": 10000, "dt_fraction": 0.02},
            "settle": {"min_time": 1, "max_time": 2},
            "run": {"time": )" + std::to_string(run_time) + R"(}, "threads": 1,
            "output": {"profiles": {"interval": 0.2}, "scalars": {"interval": 0.1},
                       "width_profiles": {"interval": 0.4}, "map": {"interval": 0.4},
                       "snapshots": {"interval": 0.4},
                       "displacements": {"sample_interval": 0.1, "lags": [1, 2], "interval": 0.4},
                       "checkpoint": {"interval": 0}}}})");
}

DemRunReport run_case(const granseg::Json& source, const fs::path& target, const std::string& resume = "") {
  auto doc = granseg::CaseDocument::from_json(source, "tiny");
  const granseg::JsonReader dem = doc.block("dem");
  DemRunRequest request;
  request.scene = parse_scene_config(dem);
  request.output = parse_dem_output_config(dem);
  dem.finish();
  request.resolved_case = doc.resolved();
  request.seed = doc.seed();
  request.target = target;
  request.resume = resume;
  return run_dem_case(request);
}

// Values of `dataset` at the steps both files sampled.
void expect_same_at_common_steps(const granseg::H5File& a, const granseg::H5File& b, const std::string& group,
                                 int* compared) {
  const auto steps_a = a.read_ints(group + "/step"), steps_b = b.read_ints(group + "/step");
  std::vector<std::size_t> dims;
  const auto values_a = a.read_doubles(group + "/value", &dims);
  const auto values_b = b.read_doubles(group + "/value");
  const std::size_t row = values_a.size() / steps_a.size();
  for (std::size_t j = 0; j < steps_b.size(); ++j) {
    for (std::size_t i = 0; i < steps_a.size(); ++i) {
      if (steps_a[i] != steps_b[j]) continue;
      for (std::size_t k = 0; k < row; ++k)
        ASSERT_EQ(values_a[i * row + k], values_b[j * row + k]) << group << " step " << steps_a[i];
      ++*compared;
    }
  }
}

int run_granseg(const std::string& arguments, const fs::path& log) {
  const std::string command = std::string(GRANSEG_BINARY) + " " + arguments + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(OutputRun, WritesEverySeriesAndResumesBitIdentically) {
  const fs::path dir = scratch_dir();
  const fs::path full = dir / "full.h5", first = dir / "first.h5", second = dir / "second.h5";
  const DemRunReport report = run_case(tiny_case(1.2), full);
  EXPECT_FALSE(report.interrupted);
  ASSERT_TRUE(fs::exists(full));
  const auto a = granseg::H5File::open_read(full.string());
  for (const char* series : {"/observables/profiles/c/value", "/observables/profiles/sigma_zz/value",
                             "/observables/profiles/Z_L/value", "/observables/width_profiles/phi/value",
                             "/observables/map/c/value", "/observables/scalars/SI/value",
                             "/observables/scalars/force_top_z/value", "/observables/displacements/count/value",
                             "/particles/flowing/position/value"})
    EXPECT_TRUE(a.exists(series)) << series;
  EXPECT_EQ(a.read_ints("/observables/profiles/c/step").size(), 7u);  // t = 0, 0.2, ..., 1.2
  const auto frames = read_snapshots(full.string());
  ASSERT_EQ(frames.size(), 4u);  // t = 0, 0.4, 0.8, 1.2
  EXPECT_EQ(frames.back().size(), report.flowing);

  run_case(tiny_case(0.6), first);
  ASSERT_TRUE(fs::exists(default_checkpoint_path(first)));
  run_case(tiny_case(1.2), second, default_checkpoint_path(first));
  const auto b = granseg::H5File::open_read(second.string());
  int compared = 0;
  for (const char* group : {"/observables/profiles/c", "/observables/profiles/T", "/observables/profiles/sigma_xz",
                            "/observables/profiles/Z_S", "/observables/width_profiles/c", "/observables/map/phi",
                            "/observables/scalars/SI", "/observables/scalars/kinetic_energy",
                            "/observables/scalars/force_bottom_x"})
    expect_same_at_common_steps(a, b, group, &compared);
  EXPECT_GE(compared, 20);
  // The displacement sums too, including the windows that straddle the checkpoint at t = 0.6
  // (samples every 0.1, lags of 1 and 2 samples, records at t = 0.8 and 1.2).
  int windows_compared = 0;
  for (const char* group : {"/observables/displacements/count", "/observables/displacements/sum_dz",
                            "/observables/displacements/sum_dz2"})
    expect_same_at_common_steps(a, b, group, &windows_compared);
  EXPECT_EQ(windows_compared, 6);
  EXPECT_EQ(b.read_ints("/run/displacements_continued").at(0), 1);
  const auto resumed = read_snapshots(second.string());
  ASSERT_FALSE(resumed.empty());
  EXPECT_EQ(resumed.back().step, frames.back().step);
  EXPECT_EQ(resumed.back().x, frames.back().x);
  EXPECT_EQ(resumed.back().vz, frames.back().vz);

  // A checkpoint without the tracker (here: of a run without displacement output; so are those
  // of earlier granseg versions) still resumes, with the windows restarted and said so: its
  // first record then misses the straddling windows.
  granseg::Json no_windows = tiny_case(0.6);
  no_windows["dem"]["output"]["displacements"]["interval"] = 0;
  const fs::path bare = dir / "bare.h5", restarted = dir / "restarted.h5";
  run_case(no_windows, bare);
  run_case(tiny_case(1.2), restarted, default_checkpoint_path(bare));
  const auto c = granseg::H5File::open_read(restarted.string());
  EXPECT_EQ(c.read_ints("/run/displacements_continued").at(0), 0);
  const auto counts_full = a.read_doubles("/observables/displacements/count/value");
  const auto counts_restarted = c.read_doubles("/observables/displacements/count/value");
  const auto steps_full = a.read_ints("/observables/displacements/count/step");
  const auto steps_restarted = c.read_ints("/observables/displacements/count/step");
  ASSERT_FALSE(steps_restarted.empty());
  const std::size_t row = counts_full.size() / steps_full.size();
  const auto at_full = std::find(steps_full.begin(), steps_full.end(), steps_restarted.front()) - steps_full.begin();
  ASSERT_LT(static_cast<std::size_t>(at_full), steps_full.size());
  double windows_full = 0.0, windows_restarted = 0.0;
  for (std::size_t k = 0; k < row; ++k) {
    windows_full += counts_full[at_full * row + k];
    windows_restarted += counts_restarted[k];
  }
  EXPECT_LT(windows_restarted, windows_full);
  fs::remove_all(dir);
}

TEST(OutputRun, CommandRefusesBadOutputKeysWithOneMessageAndNoFile) {
  const fs::path dir = scratch_dir();
  granseg::Json source = tiny_case(0.2);
  source["dem"]["output"]["profiles"]["feilds"] = "c";
  const fs::path case_path = dir / "bad.json", target = dir / "bad.h5", log = dir / "bad.log";
  std::ofstream(case_path) << source.dump();
  EXPECT_EQ(run_granseg("dem " + case_path.string() + " -o " + target.string(), log), 2);
  const std::string message = read_text(log);
  EXPECT_NE(message.find("/dem/output/profiles/feilds"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'fields'"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(run_granseg("dem " + case_path.string() + " -o " + (dir / "missing" / "x.h5").string(), log), 2);
}

TEST(OutputRun, CommandLeavesNoOutputWhenTheRunFails) {
  // A checkpoint that is not one fails before any step; the output must not appear.
  const fs::path dir = scratch_dir();
  const fs::path case_path = dir / "ok.json", target = dir / "never.h5", log = dir / "never.log";
  std::ofstream(case_path) << tiny_case(0.2).dump();
  const fs::path fake = dir / "fake_checkpoint.h5";
  std::ofstream(fake) << "not a checkpoint\n";
  const int code = run_granseg("dem " + case_path.string() + " -o " + target.string() + " --resume " + fake.string(), log);
  EXPECT_NE(code, 0) << read_text(log);
  EXPECT_FALSE(fs::exists(target));
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find("never.h5"), std::string::npos) << entry.path();

  // A failure after the output file was opened (the LAMMPS dump's folder is missing): one
  // message, and the half-written HDF5 file is removed.
  granseg::Json source = tiny_case(0.2);
  source["dem"]["output"]["lammps_dump"] = {{"interval", 0.1}, {"path", (dir / "no" / "dump.lammpstrj").string()}};
  const fs::path late_case = dir / "late.json", late_target = dir / "late.h5";
  std::ofstream(late_case) << source.dump();
  EXPECT_EQ(run_granseg("dem " + late_case.string() + " -o " + late_target.string(), log), 2) << read_text(log);
  EXPECT_NE(read_text(log).find("does not exist"), std::string::npos) << read_text(log);
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find("late.h5"), std::string::npos) << entry.path();
  fs::remove_all(dir);
}
