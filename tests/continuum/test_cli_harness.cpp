#include "tests/continuum/test_cli_harness.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace granseg::test {

namespace fs = std::filesystem;

namespace {

std::string shell_quote(const std::string& text) {
  std::string quoted = "'";
  for (char ch : text) {
    if (ch == '\'') {
      quoted += "'\\''";
    } else {
      quoted += ch;
    }
  }
  return quoted + "'";
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

ScratchDir::ScratchDir(const std::string& name)
    // The process id keeps concurrent test runs (other build folders, ctest -j) apart.
    : path_(fs::temp_directory_path() / ("granseg_test_cli_" + std::to_string(::getpid()) + "_" + name)) {
  fs::remove_all(path_);
  fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::vector<std::string> ScratchDir::entries() const {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(path_)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void ScratchDir::write_text(const std::string& name, const std::string& text) const {
  std::ofstream(path_ / name) << text;
}

void ScratchDir::write_json(const std::string& name, const nlohmann::json& value) const {
  write_text(name, value.dump(2));
}

CliRun run_granseg(const std::vector<std::string>& args, const fs::path& dir) {
  // stdout and stderr go to files outside `dir`, so they never count as left-behind output.
  static int counter = 0;
  const fs::path capture = fs::temp_directory_path() /
                           ("granseg_test_cli_capture_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const fs::path out_path = capture.string() + ".out";
  const fs::path err_path = capture.string() + ".err";
  std::string command = "cd " + shell_quote(dir.string()) + " && " + shell_quote(GRANSEG_BINARY);
  for (const auto& arg : args) command += " " + shell_quote(arg);
  command += " >" + shell_quote(out_path.string()) + " 2>" + shell_quote(err_path.string()) + " </dev/null";
  const int status = std::system(command.c_str());
  CliRun run;
  if (status != -1 && WIFEXITED(status)) run.exit_status = WEXITSTATUS(status);
  run.out = slurp(out_path);
  run.err = slurp(err_path);
  std::error_code ec;
  fs::remove(out_path, ec);
  fs::remove(err_path, ec);
  return run;
}

nlohmann::json example_case(const std::string& name) {
  const fs::path path = fs::path(GRANSEG_SOURCE_DIR) / "cases" / "continuum" / (name + ".json");
  std::ifstream in(path);
  if (!in) throw std::runtime_error("test case file missing: " + path.string());
  return nlohmann::json::parse(in);
}

}  // namespace granseg::test
