#pragma once
// Each `granseg` subcommand lives in its own app/cmd_<name>.cpp and adds itself to the CLI here.
// A command's callback throws granseg::InputError or granseg::RunError; main() turns those into
// one message on stderr and the exit codes below.
#include <CLI/CLI.hpp>

namespace granseg::app {

constexpr int exit_input_error = 2;  // bad case file, key, value, dump line or closure file
constexpr int exit_run_error = 3;    // the run failed (solver, instability, I/O)

// The `dem` command, for the subcommands that attach to it (export-lammps, import-lammps): the one
// app/cmd_dem.cpp added, or a bare one when the table did not add it first (app/cmd_dem.cpp).
CLI::App* dem_command(CLI::App& parent);

// The one table of subcommands (defined in main.cpp).
struct CommandEntry {
  const char* name;
  void (*add)(CLI::App& parent);
};

}  // namespace granseg::app
