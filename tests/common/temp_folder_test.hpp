#pragma once
// A fixture that gives each test its own empty folder, removed afterwards. One folder per test,
// named after the test and the process, because CTest runs the tests of one fixture concurrently
// (and suites of other checkouts may run beside this one).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

namespace granseg::testing {

class TempFolderTest : public ::testing::Test {
 protected:
  explicit TempFolderTest(std::string prefix) : prefix_(std::move(prefix)) {}
  void SetUp() override {
    dir = std::filesystem::temp_directory_path() /
          (prefix_ + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
           std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }

  std::filesystem::path dir;

 private:
  std::string prefix_;
};

}  // namespace granseg::testing
