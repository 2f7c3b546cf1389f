// `granseg --version` through the real executable: exit 0, nothing on stderr, and one
// "name: value" line each for the version (the project's, read from CMakeLists.txt), the git
// commit, the compiler and every library, with the values of this build's provenance.
#include "common/provenance.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

namespace granseg {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(VersionCommand, PrintsVersionCommitCompilerAndLibraries) {
  const fs::path dir = fs::temp_directory_path() / ("granseg_test_version_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string command = "'" + std::string(GRANSEG_BINARY) + "' --version > '" + (dir / "out").string() +
                              "' 2> '" + (dir / "err").string() + "'";
  const int raw = std::system(command.c_str());
  const std::string out = read_text(dir / "out"), err = read_text(dir / "err");
  fs::remove_all(dir);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 0) << err;
  EXPECT_EQ(err, "");

  // The project version, as CMakeLists.txt declares it.
  const std::string cmake = read_text(fs::path(GRANSEG_SOURCE_DIR) / "CMakeLists.txt");
  std::smatch declared;
  ASSERT_TRUE(std::regex_search(cmake, declared, std::regex(R"(project\(granseg VERSION ([0-9.]+))")));

  std::istringstream lines(out);
  std::string first;
  std::getline(lines, first);
  EXPECT_EQ(first, "granseg " + declared[1].str());
  std::map<std::string, std::string> fields;
  for (std::string line; std::getline(lines, line);) {
    const auto colon = line.find(": ");
    ASSERT_NE(colon, std::string::npos) << "not a 'name: value' line: " << line;
    EXPECT_TRUE(fields.emplace(line.substr(0, colon), line.substr(colon + 2)).second) << "twice: " << line;
  }
  EXPECT_TRUE(std::regex_match(fields["git commit"], std::regex("([0-9a-f]{12}|unknown)(-dirty)?")))
      << fields["git commit"];
  EXPECT_EQ(fields["git commit"], git_commit());
  EXPECT_NE(fields["compiler"].find("GNU"), std::string::npos) << fields["compiler"];
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  EXPECT_EQ(fields["hdf5"], std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release));
  const nlohmann::json provenance = provenance_json();
  for (const auto& [name, version] : provenance["libraries"].items()) {
    ASSERT_TRUE(fields.count(name)) << name << " missing from:\n" << out;
    EXPECT_EQ(fields[name], version.get<std::string>()) << name;
    EXPECT_TRUE(std::regex_search(fields[name], std::regex("^[0-9]+"))) << name << ": " << fields[name];
  }
  for (const char* library : {"sundials", "hdf5", "gsl", "eigen", "nlohmann_json", "openmp"})
    EXPECT_TRUE(fields.count(library)) << library;
  EXPECT_EQ(fields.size(), 2 + provenance["libraries"].size()) << out;
}

}  // namespace
}  // namespace granseg
