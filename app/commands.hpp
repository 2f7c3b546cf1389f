#pragma once
// Each `granseg` subcommand lives in its own app/cmd_<name>.cpp and adds itself to the CLI here.
// A command's callback throws granseg::InputError or granseg::RunError; main() turns those into
// one message on stderr and the exit codes below.
#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace granseg::app {

constexpr int exit_input_error = 2;  // bad case file, key, value, dump line or closure file
constexpr int exit_run_error = 3;    // the run failed (solver, instability, I/O)

// The `dem` command, for the subcommands that attach to it (export-lammps, import-lammps): the one
// app/cmd_dem.cpp added, or a bare one when the table did not add it first (app/cmd_dem.cpp).
CLI::App* dem_command(CLI::App& parent);

// A new subcommand of `parent` and the options its callback reads. The callback holds the
// shared pointer, so the options live as long as CLI11 keeps the command. Taken as
// `const auto [cmd, options] = add_command<...>(...)`, the callback captures them by
// initialiser (`[options = options]`): clang 14, which builds the fuzzing and ThreadSanitizer
// trees, cannot capture structured bindings by name.
template <class Options>
struct NewCommand {
  CLI::App* cmd;
  std::shared_ptr<Options> options;
};
template <class Options>
NewCommand<Options> add_command(CLI::App& parent, const std::string& name, const std::string& description) {
  return {parent.add_subcommand(name, description), std::make_shared<Options>()};
}

// The one table of subcommands (defined in main.cpp).
struct CommandEntry {
  const char* name;
  void (*add)(CLI::App& parent);
};

}  // namespace granseg::app
