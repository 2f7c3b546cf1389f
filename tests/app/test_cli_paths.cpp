// The app's one helper (app/cli_paths.hpp): output-file checks, shell quoting, source-tree lookup.
#include "app/cli_paths.hpp"
#include "common/errors.hpp"
#include "tests/common/input_error_of.hpp"
#include "tests/common/temp_folder_test.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace granseg::app {
namespace {

namespace fs = std::filesystem;

class CliPaths : public granseg::testing::TempFolderTest {};

std::string error_of(const std::string& requested, const std::string& default_name) {
  return testing::input_error_of([&] { checked_output_file(requested, default_name); });
}

TEST_F(CliPaths, AnOutputFileNeedsAnExistingFolderAndMustNotBeAFolder) {
  EXPECT_EQ(checked_output_file("", "case.h5"), fs::path("case.h5"));
  EXPECT_EQ(checked_output_file((dir / "out.h5").string(), "case.h5"), dir / "out.h5");
  const std::string missing = (dir / "no_such_folder" / "out.h5").string();
  EXPECT_EQ(error_of(missing, "case.h5"),
            "-o " + missing + ": output folder '" + (dir / "no_such_folder").string() + "' does not exist");
  EXPECT_EQ(error_of(dir.string(), "case.h5"),
            "-o " + dir.string() + ": is a folder; give a file name such as " + (dir / "case.h5").string());
}

// What /bin/sh makes of the quoted text: the text itself, quotes, spaces and $ included.
std::string through_shell(const std::string& text) {
  const std::string command = "printf '%s' " + shell_quote(text);
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string out;
  char buf[256];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  ::pclose(pipe);
  return out;
}

TEST(ShellQuote, TheShellGetsTheTextBack) {
  for (const std::string text : {"plain", "with space", "it's", "'", "$HOME `id` \"x\"", "a''b\\"})
    EXPECT_EQ(through_shell(text), text);
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

TEST(SourceTree, FindsTheScriptsOfTheSourceTree) {
  // The test program's folder has no CMakeCache.txt: the tree this file was compiled from.
  EXPECT_TRUE(source_tree_of_build().empty());
  const fs::path script = source_tree_file(fs::path("scripts") / "plot_report.py");
  EXPECT_TRUE(fs::is_regular_file(script)) << script;
  EXPECT_TRUE(fs::equivalent(script, fs::path(GRANSEG_SOURCE_DIR) / "scripts" / "plot_report.py")) << script;
}

}  // namespace
}  // namespace granseg::app
