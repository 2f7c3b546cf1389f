#pragma once
// Scratch folders for tests: a fixture that gives each test its own empty folder, removed
// afterwards, and the emptied folder it is made with. One folder per test, named after the test
// and the process, because CTest runs the tests of one fixture concurrently (and suites of other
// checkouts may run beside this one).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace granseg::testing {

// The folder `name` under the system's temporary folder, emptied (or made) now.
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The folder is granseg_<suite>_<test>_<pid>, so a fixture needs no constructor of its own.
class TempFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = fresh_temp_dir("granseg_" + std::string(test->test_suite_name()) + "_" + test->name() + "_" +
                         std::to_string(::getpid()));
  }
  void TearDown() override { std::filesystem::remove_all(dir); }

  std::filesystem::path dir;
};

}  // namespace granseg::testing
