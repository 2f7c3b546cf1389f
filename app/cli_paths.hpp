#pragma once
// The file-system and shell pieces the commands share: the check of an -o output file before a
// possibly long run starts, quoting for std::system, and finding the scripts of the source tree
// that built this executable (plot scripts live there, not beside the binary).
#include <filesystem>
#include <string>

namespace granseg::app {

// The output file `requested` (empty: `default_name`), checked before the run: its folder must
// exist and it must not be a folder. InputError "-o <path>: ..." otherwise.
std::filesystem::path checked_output_file(const std::string& requested, const std::string& default_name);

// `text` as one word for /bin/sh, in single quotes.
std::string shell_quote(const std::string& text);

// The source tree of this build, from the CMakeCache.txt next to the executable; empty when there
// is none (an installed binary).
std::filesystem::path source_tree_of_build();
// `relative` (e.g. scripts/plot_report.py) in the source tree of this build, else in the tree
// this file was compiled from.
std::filesystem::path source_tree_file(const std::filesystem::path& relative);

// A plot script on a folder being written (`python script folder`), its output kept in
// folder/plots.log only when it fails: RunError with the script's output then.
void run_plot_script(const std::string& python, const std::filesystem::path& script,
                     const std::filesystem::path& folder);

}  // namespace granseg::app
