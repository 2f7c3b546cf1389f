// The DEM run loop end to end on a tiny cell: the output file holds every requested series,
// a resumed run reproduces the uninterrupted one bit for bit at the steps both sampled, and
// `granseg dem` turns bad input and failures into one message, an exit code and no file.
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "dem/dem_output.hpp"
#include "dem/dem_run.hpp"
#include "run_case_helpers.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <sys/wait.h>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace granseg::dem;
namespace fs = std::filesystem;

namespace {

fs::path scratch_dir() { return granseg::dem::testing::scratch_dir("granseg_test_run_"); }

granseg::Json tiny_case(double run_time) {
  granseg::Json c = granseg::dem::testing::tiny_cell_case("tiny", 3);
  c["dem"]["run"] = granseg::Json::parse(R"({"time": )" + std::to_string(run_time) + "}");
  c["dem"]["output"] = granseg::Json::parse(R"({"profiles": {"interval": 0.2}, "scalars": {"interval": 0.1},
    "width_profiles": {"interval": 0.4}, "map": {"interval": 0.4}, "snapshots": {"interval": 0.4},
    "displacements": {"sample_interval": 0.1, "lags": [1, 2], "interval": 0.4}, "checkpoint": {"interval": 0}})");
  return c;
}

using granseg::dem::testing::run_case;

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

// Every dataset under `group`, as full paths (a member that is no dataset is walked into).
void collect_datasets(const granseg::H5File& file, const std::string& group, std::vector<std::string>& out) {
  for (const std::string& name : file.members(group)) {
    const std::string full = (group == "/" ? "" : group) + "/" + name;
    try {
      file.dims(full);
      out.push_back(full);
    } catch (const std::exception&) {
      collect_datasets(file, full, out);
    }
  }
}

// Every numeric dataset of the two files, bit for bit (provenance and /run/resumed_from aside:
// they say how the file was made). Returns how many were compared.
int expect_same_numbers(const fs::path& path_a, const fs::path& path_b) {
  const auto a = granseg::H5File::open_read(path_a.string());
  const auto b = granseg::H5File::open_read(path_b.string());
  std::vector<std::string> names_a, names_b;
  collect_datasets(a, "/", names_a);
  collect_datasets(b, "/", names_b);
  std::sort(names_a.begin(), names_a.end());
  std::sort(names_b.begin(), names_b.end());
  EXPECT_EQ(names_a, names_b);
  int compared = 0;
  for (const std::string& name : names_a) {
    if (name.rfind("/provenance", 0) == 0 || name == "/run/resumed_from") continue;
    if (!std::binary_search(names_b.begin(), names_b.end(), name)) continue;
    std::vector<double> va, vb;
    try {
      va = a.read_doubles(name);
    } catch (const std::exception&) {
      EXPECT_EQ(a.read_string(name), b.read_string(name)) << name;
      continue;
    }
    vb = b.read_doubles(name);
    EXPECT_EQ(a.dims(name), b.dims(name)) << name;
    EXPECT_TRUE(va == vb) << name << " differs";
    ++compared;
  }
  return compared;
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
  for (const char* series :
       {"/observables/profiles/c/value", "/observables/profiles/sigma_zz/value", "/observables/profiles/Z_L/value",
        "/observables/width_profiles/phi/value", "/observables/map/c/value", "/observables/scalars/SI/value",
        "/observables/scalars/force_top_z/value", "/observables/scalars/overlap_max/value",
        "/observables/scalars/overlap_count_2pct/value", "/observables/displacements/count/value",
        "/particles/flowing/position/value"})
    EXPECT_TRUE(a.exists(series)) << series;
  EXPECT_EQ(a.read_ints("/observables/profiles/c/step").size(), 7u);  // t = 0, 0.2, ..., 1.2
  const auto frames = read_snapshots(full.string());
  ASSERT_EQ(frames.size(), 4u);  // t = 0, 0.4, 0.8, 1.2
  // Every step after t = 0 is in exactly one scalar interval, so the run's largest overlap is the
  // largest interval maximum (the record at t = 0 holds only that step's census).
  const auto overlap_max = a.read_doubles("/observables/scalars/overlap_max/value");
  ASSERT_GE(overlap_max.size(), 2u);
  EXPECT_EQ(*std::max_element(overlap_max.begin() + 1, overlap_max.end()), a.read_doubles("/run/overlap/max").at(0));
  EXPECT_GT(overlap_max.back(), 0.0);
  EXPECT_EQ(a.read_ints("/run/complete").at(0), 1);
  const auto mean = a.read_doubles("/observables/scalars/overlap_mean/value");
  const auto above_1 = a.read_doubles("/observables/scalars/overlap_count_1pct/value");
  const auto above_2 = a.read_doubles("/observables/scalars/overlap_count_2pct/value");
  const auto contacts = a.read_doubles("/observables/scalars/overlap_contacts/value");
  for (std::size_t k = 0; k < overlap_max.size(); ++k) {
    EXPECT_GT(contacts[k], 0.0);
    EXPECT_LT(mean[k], overlap_max[k]);
    EXPECT_LE(above_2[k], above_1[k]);
    EXPECT_LE(above_1[k], contacts[k]);
  }
  EXPECT_EQ(frames.back().size(), report.flowing);

  run_case(tiny_case(0.6), first);
  ASSERT_TRUE(fs::exists(default_checkpoint_path(first)));
  // The finished 0.6 run extended to 1.2 from its last checkpoint (issue 13): the new file
  // holds the whole run, the uninterrupted run's numbers in every dataset (the checkpoint
  // carries the records; issue 15, section 4).
  run_case(tiny_case(1.2), second, default_checkpoint_path(first));
  EXPECT_GE(expect_same_numbers(full, second), 100);
  const auto b = granseg::H5File::open_read(second.string());
  int compared = 0;
  for (const char* group : {"/observables/profiles/c", "/observables/profiles/T", "/observables/profiles/sigma_xz",
                            "/observables/profiles/Z_S", "/observables/width_profiles/c", "/observables/map/phi",
                            "/observables/scalars/SI", "/observables/scalars/kinetic_energy",
                            "/observables/scalars/force_bottom_x", "/observables/scalars/overlap_max",
                            "/observables/scalars/overlap_mean", "/observables/scalars/overlap_warning_steps"})
    expect_same_at_common_steps(a, b, group, &compared);
  EXPECT_GE(compared, 20);
  EXPECT_EQ(a.read_doubles("/run/overlap/max"), b.read_doubles("/run/overlap/max"));
  EXPECT_EQ(a.read_ints("/run/overlap/warning_steps"), b.read_ints("/run/overlap/warning_steps"));
  // The displacement sums too, including the windows that straddle the checkpoint at t = 0.6
  // (samples every 0.1, lags of 1 and 2 samples, records at t = 0.8 and 1.2 continue them).
  int windows_compared = 0;
  for (const char* group :
       {"/observables/displacements/count", "/observables/displacements/sum_dz", "/observables/displacements/sum_dz2"})
    expect_same_at_common_steps(a, b, group, &windows_compared);
  EXPECT_EQ(windows_compared, 9);  // records at t = 0.4, 0.8, 1.2 (the resumed file holds them all), 3 sums each
  EXPECT_EQ(b.read_ints("/run/displacements_continued").at(0), 1);
  const auto resumed = read_snapshots(second.string());
  ASSERT_EQ(resumed.size(), frames.size());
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

TEST(OutputRun, KilledRunsResumeToTheUninterruptedOutput) {
  // kill -9 of `granseg dem` at a few moments (settling, shearing, record and checkpoint writes
  // come every 0.1 time units here, so the kills land among them), then resumes from the last
  // checkpoint until the run is done: never a file under the output name before that, and at the
  // end the uninterrupted run's numbers in every dataset, with no partial file left. The full
  // version with 20 random kill points and re-kills is bench/dem/crash_resume.py.
  const fs::path dir = scratch_dir() / "kills";
  fs::create_directories(dir);
  granseg::Json source = tiny_case(0.8);
  source["dem"]["output"]["checkpoint"]["interval"] = 0.1;
  const fs::path case_path = dir / "case.json", reference = dir / "reference.h5";
  std::ofstream(case_path) << source.dump();
  ASSERT_EQ(run_granseg("dem " + case_path.string() + " -o " + reference.string(), dir / "reference.log"), 0);
  // Kill points tied to the run's progress, not to the clock (a loaded machine runs 3x slower):
  // once the output's temporary file appears (shearing has begun), then 0, 40 or 120 ms later.
  auto partial_file_present = [&] {
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.path().filename().string().find(".partial-") != std::string::npos) return true;
    return false;
  };
  for (const int delay_ms : {0, 40, 120}) {
    const fs::path target = dir / ("killed_" + std::to_string(delay_ms) + ".h5");
    const std::string checkpoint = default_checkpoint_path(target);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      ::freopen("/dev/null", "w", stderr);
      ::execl(GRANSEG_BINARY, GRANSEG_BINARY, "dem", case_path.c_str(), "-o", target.c_str(),
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    while (!partial_file_present() && ::waitpid(child, &status, WNOHANG) == 0) ::usleep(2000);
    ::usleep(static_cast<useconds_t>(delay_ms) * 1000);
    ::kill(child, SIGKILL);
    ::waitpid(child, &status, 0);
    // Under the output name only a complete file (the kill may come after the run's end).
    if (fs::exists(target)) {
      EXPECT_EQ(granseg::H5File::open_read(target.string()).read_ints("/run/complete").at(0), 1) << target;
    }
    for (int attempt = 0; attempt < 3 && !fs::exists(target); ++attempt) {
      const std::string resume = fs::exists(checkpoint) ? " --resume " + checkpoint : "";
      EXPECT_EQ(run_granseg("dem " + case_path.string() + " -o " + target.string() + resume, dir / "resume.log"), 0)
          << read_text(dir / "resume.log");
    }
    ASSERT_TRUE(fs::exists(target));
    EXPECT_GE(expect_same_numbers(reference, target), 100) << "killed after " << delay_ms << " ms";
    for (const auto& entry : fs::directory_iterator(dir))
      EXPECT_EQ(entry.path().filename().string().find(".partial-"), std::string::npos) << entry.path();
  }
  fs::remove_all(dir);
}

TEST(OutputRun, ResumeRefusesOtherPhysics) {
  const fs::path dir = scratch_dir();
  const fs::path first = dir / "first.h5";
  run_case(tiny_case(0.2), first);
  granseg::Json stiffer = tiny_case(0.4);
  stiffer["dem"]["contact"]["stiffness"] = 20000;
  try {
    run_case(stiffer, dir / "stiffer.h5", default_checkpoint_path(first));
    FAIL() << "a checkpoint continued other physics";
  } catch (const granseg::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/dem/contact/stiffness = 20000"), std::string::npos) << message;
    EXPECT_NE(message.find("10000"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(dir / "stiffer.h5"));
  fs::remove_all(dir);
}

TEST(OutputRun, AnInstabilityKeepsTheRecordsAndTheCheckpoint) {
  // The continuation of a sound run with an abort level below the overlaps it meets: the run
  // stops with the reason, and what was recorded is committed, marked incomplete.
  const fs::path dir = scratch_dir();
  const fs::path first = dir / "sound.h5", broken = dir / "broken.h5";
  run_case(tiny_case(0.6), first);
  const double largest = granseg::H5File::open_read(first.string()).read_doubles("/run/overlap/max").at(0);
  granseg::Json strict = tiny_case(1.2);
  strict["dem"]["stability"] = {{"overlap_warning", 0.5 * largest}, {"overlap_abort", 0.5 * largest}};
  const std::string checkpoint = default_checkpoint_path(first);
  try {
    run_case(strict, broken, checkpoint);
    FAIL() << "the run did not stop";
  } catch (const granseg::RunError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("DEM unstable at step"), std::string::npos) << message;
    EXPECT_NE(message.find("marked incomplete"), std::string::npos) << message;
    EXPECT_NE(message.find(checkpoint + " (step"), std::string::npos) << message;
  }
  ASSERT_TRUE(fs::exists(broken));
  const auto file = granseg::H5File::open_read(broken.string());
  EXPECT_EQ(file.read_ints("/run/complete").at(0), 0);
  EXPECT_NE(file.read_string("/run/stop_reason").find("overlap_abort"), std::string::npos);
  // The records of the sound part (restored from the checkpoint) and those up to the stop.
  const auto kept = file.read_ints("/observables/scalars/SI/step");
  const auto sound = granseg::H5File::open_read(first.string()).read_ints("/observables/scalars/SI/step");
  ASSERT_GE(kept.size(), sound.size());
  EXPECT_TRUE(std::equal(sound.begin(), sound.end(), kept.begin()));
  // The checkpoint it started from is untouched and still resumes.
  EXPECT_NO_THROW(run_case(tiny_case(0.7), dir / "again.h5", checkpoint));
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
  const int code =
      run_granseg("dem " + case_path.string() + " -o " + target.string() + " --resume " + fake.string(), log);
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
