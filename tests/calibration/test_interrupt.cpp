// Ctrl-C and SIGTERM through the real executable (common/interrupt.hpp): the signal is sent
// while the DEM shears; `granseg run` must then fail (exit 3, "interrupted by SIGINT") and leave
// neither its report folder nor the hidden `.partial-*` temporary behind; `granseg dem` must stop
// cleanly, keep its checkpoint, and continue from it with --resume.
#include "common/h5file.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The tiny scene with a short shear and a progress line every 0.2 s, so a signal sent after the
// first progress line lands while the DEM shears.
Json quick_case(double shear_displacement) {
  Json c = testing::tiny_case();
  c["dem"]["run"]["shear_displacement"] = shear_displacement;
  c["dem"]["output"]["progress"]["seconds"] = 0.2;
  c["report"]["plots"] = false;
  return c;
}

class Interrupt : public granseg::testing::TempFolderTest {
 protected:
  // Starts granseg with stdout/stderr in files of `dir`; returns its pid.
  pid_t start(const std::vector<std::string>& args) {
    std::vector<std::string> argv_text{GRANSEG_BINARY};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_text) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, (dir / "stdout.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, (dir / "stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addchdir_np(&actions, dir.c_str());  // relative output names land in dir
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    return rc == 0 ? pid : -1;
  }

  // Waits (up to `limit`) until stderr holds `text`; false when the process ended first.
  bool wait_for_stderr(pid_t pid, const std::string& text, std::chrono::seconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (testing::read_text(dir / "stderr.txt").find(text) != std::string::npos) return true;
      int status = 0;
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        finished_early = status;
        return false;
      }
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }

  // Exit status, or -signal when it was killed.
  int finish(pid_t pid) {
    int status = 0;
    if (finished_early >= 0)
      status = finished_early;
    else
      ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
  }

  // Starts granseg with `args` and sends it `signal` once the DEM has printed its first progress
  // line; the exit status as finish() gives it, or nothing when the run never got that far.
  std::optional<int> interrupted(const std::vector<std::string>& args, int signal) {
    const pid_t pid = start(args);
    if (pid <= 0 || !wait_for_stderr(pid, "particle-steps/s", 120s) || ::kill(pid, signal) != 0) return std::nullopt;
    return finish(pid);
  }

  std::vector<std::string> partial_entries() const {
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(dir))
      if (entry.path().filename().string().find(".partial") != std::string::npos)
        found.push_back(entry.path().filename().string());
    return found;
  }

  int finished_early = -1;
};

TEST_F(Interrupt, CtrlCDuringRunLeavesNoReportAndNoPartialFolder) {
  std::ofstream(dir / "case.json") << quick_case(30).dump(2);
  const std::optional<int> status = interrupted({"run", "case.json", "-o", "report", "--threads", "1"}, SIGINT);
  ASSERT_TRUE(status) << testing::read_text(dir / "stderr.txt");
  EXPECT_EQ(*status, 3) << testing::read_text(dir / "stderr.txt");
  const std::string err = testing::read_text(dir / "stderr.txt");
  EXPECT_NE(err.find("interrupted by SIGINT during the DEM stage"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "report"));
  EXPECT_TRUE(partial_entries().empty()) << partial_entries().front();
}

TEST_F(Interrupt, SigtermDuringDemKeepsTheCheckpointAndResumes) {
  std::ofstream(dir / "case.json") << quick_case(8).dump(2);
  const std::optional<int> status = interrupted({"dem", "case.json", "-o", "out.h5", "--threads", "1"}, SIGTERM);
  ASSERT_TRUE(status) << testing::read_text(dir / "stderr.txt");
  EXPECT_EQ(*status, 3) << testing::read_text(dir / "stderr.txt");
  const std::string err = testing::read_text(dir / "stderr.txt");
  EXPECT_NE(err.find("interrupted by SIGTERM"), std::string::npos) << err;
  EXPECT_NE(err.find("--resume"), std::string::npos) << err;
  EXPECT_TRUE(partial_entries().empty()) << partial_entries().front();
  const fs::path checkpoint = dir / "out.h5.checkpoint.h5";
  ASSERT_TRUE(fs::is_regular_file(checkpoint));
  {
    const H5File out = H5File::open_read((dir / "out.h5").string());
    EXPECT_EQ(out.read_ints("/run/interrupted").at(0), 1);
  }

  finished_early = -1;
  const pid_t resumed =
      start({"dem", "case.json", "-o", "resumed.h5", "--threads", "1", "--resume", checkpoint.string()});
  ASSERT_GT(resumed, 0);
  EXPECT_EQ(finish(resumed), 0) << testing::read_text(dir / "stderr.txt");
  const H5File out = H5File::open_read((dir / "resumed.h5").string());
  EXPECT_EQ(out.read_ints("/run/interrupted").at(0), 0);
  EXPECT_EQ(out.read_string("/run/resumed_from"), checkpoint.string());
  EXPECT_TRUE(partial_entries().empty());
}

}  // namespace
}  // namespace granseg::calibration
