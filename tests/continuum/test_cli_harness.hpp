#pragma once
// Runs the real granseg executable (GRANSEG_BINARY) in a fresh temporary folder, so the CLI tests
// see exactly what a user sees: exit status, stderr text, and which files are left behind.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace granseg::test {

struct CliRun {
  int exit_status = -1;  // -1: killed by a signal or not started
  std::string out;
  std::string err;
};

// A folder under the system temp dir, emptied first; removed again by the destructor.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // Every entry in the folder (hidden temporaries included), sorted.
  std::vector<std::string> entries() const;
  void write_text(const std::string& name, const std::string& text) const;
  void write_json(const std::string& name, const nlohmann::json& value) const;

 private:
  std::filesystem::path path_;
};

// `granseg <args>` with the working directory `dir`; arguments are shell-quoted here.
CliRun run_granseg(const std::vector<std::string>& args, const std::filesystem::path& dir);

// The example case of cases/continuum/ that the tests start from (small and fast).
nlohmann::json example_case(const std::string& name);

}  // namespace granseg::test
