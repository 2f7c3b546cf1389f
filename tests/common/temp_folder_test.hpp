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

class TempFolderTest : public ::testing::Test {
 protected:
  explicit TempFolderTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir = fresh_temp_dir(prefix_ + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
                         std::to_string(::getpid()));
  }
  void TearDown() override { std::filesystem::remove_all(dir); }

  std::filesystem::path dir;

 private:
  std::string prefix_;
};

}  // namespace granseg::testing
