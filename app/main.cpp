// granseg: the command line. A thin layer: parse arguments, call the libraries, report errors.
#include "app/commands.hpp"
#include "common/errors.hpp"
#include "common/provenance.hpp"

#include <iostream>
#include <vector>

namespace granseg::app {
// Each is defined in its own cmd_<name>.cpp.
void add_solve_command(CLI::App& parent);
void add_sweep_command(CLI::App& parent);
void add_run_command(CLI::App& parent);
void add_study_command(CLI::App& parent);
void add_calibrate_command(CLI::App& parent);
void add_compare_command(CLI::App& parent);
void add_dem_command(CLI::App& parent);
void add_dem_export_command(CLI::App& parent);  // attaches to `dem`: keep its entry after dem's
void add_dem_import_command(CLI::App& parent);  // attaches to `dem`: keep its entry after dem's
}  // namespace granseg::app

namespace {

using granseg::app::CommandEntry;

// One place lists every subcommand, in the order `granseg --help` shows them.
const std::vector<CommandEntry> command_table = {
    {"solve", granseg::app::add_solve_command},
    {"sweep", granseg::app::add_sweep_command},
    {"run", granseg::app::add_run_command},
    {"study", granseg::app::add_study_command},
    {"calibrate", granseg::app::add_calibrate_command},
    {"compare", granseg::app::add_compare_command},
    {"dem", granseg::app::add_dem_command},
    {"dem export-lammps", granseg::app::add_dem_export_command},  // after "dem": attaches to it
    {"dem import-lammps", granseg::app::add_dem_import_command},  // after "dem": attaches to it
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"granseg: size segregation in confined, non-uniformly sheared granular flows"};
  app.require_subcommand(0, 1);
  bool show_version = false;
  app.add_flag("--version", show_version, "Print version, git commit, compiler and library versions");
  for (const auto& command : command_table) command.add(app);
  try {
    app.parse(argc, argv);
    if (show_version) {
      std::cout << granseg::version_report();
      return 0;
    }
    if (app.get_subcommands().empty()) {
      std::cout << app.help();
      return 0;
    }
  } catch (const CLI::ParseError& e) {
    // --help is a request, not an error; every other parse error is bad input: one message and
    // exit 2, as for a bad case file (CLI11's own exit codes are 100 and more, on two lines).
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::cerr << "granseg: error: " << e.what() << " (see --help)\n";
    return granseg::app::exit_input_error;
  } catch (const granseg::InputError& e) {
    std::cerr << "granseg: error: " << e.what() << "\n";
    return granseg::app::exit_input_error;
  } catch (const granseg::RunError& e) {
    std::cerr << "granseg: run failed: " << e.what() << "\n";
    return granseg::app::exit_run_error;
  } catch (const std::exception& e) {
    std::cerr << "granseg: internal error: " << e.what() << "\n";
    return 4;
  }
  return 0;
}
