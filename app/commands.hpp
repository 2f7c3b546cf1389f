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

// A new subcommand of `parent`, its options, and the callback that runs `run(options)` once they
// are parsed, unless a subcommand of it ran instead (dem export-lammps). The callback owns the
// options, so they live as long as CLI11 keeps the command; the caller binds its CLI options to
// them through the returned pointer, and captures nothing itself.
template <class Options>
struct NewCommand {
  CLI::App* cmd;
  Options* options;
};
template <class Options, class Run>
NewCommand<Options> add_command(CLI::App& parent, const std::string& name, const std::string& description, Run run) {
  CLI::App* cmd = parent.add_subcommand(name, description);
  auto options = std::make_shared<Options>();
  cmd->callback([cmd, options, run] {
    if (cmd->get_subcommands().empty()) run(*options);
  });
  return {cmd, options.get()};
}

// The one table of subcommands (defined in main.cpp).
struct CommandEntry {
  const char* name;
  void (*add)(CLI::App& parent);
};

}  // namespace granseg::app
