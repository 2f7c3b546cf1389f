// `granseg dem CASE.json [-o out.h5] [--resume CHECKPOINT] [--threads N]`: build the shear cell
// of the case, settle it, shear it for the requested displacement or time, and write what the
// `dem/output` block asks for into one HDF5 file (dem/dem_run.hpp does the work). Ctrl-C or
// SIGTERM (common/interrupt.hpp) stops the run cleanly: checkpoint, complete output up to that
// step, and a --resume hint. A run killed outright (kill -9) leaves only its last checkpoint:
// --resume from it writes the whole run, and a longer /dem/run in the case extends a finished
// run (the checkpoint carries the records so far; dem/dem_run.hpp).
// Sub-commands of `dem` (export-lammps) live in their own files: their entry comes after "dem"
// in main.cpp's command_table and attaches to parent.get_subcommand("dem").
#include "app/cli_paths.hpp"
#include "app/commands.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/interrupt.hpp"
#include "dem/coarse_grain.hpp"
#include "dem/dem_run.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace granseg::app {

namespace fs = std::filesystem;

namespace {

struct DemOptions {
  std::string case_path;
  std::string output;
  std::string resume;
  int threads = -1;
  bool list_fields = false;
};

void list_fields() {
  std::cout << "Coarse-grained fields (dem/output/profiles/fields):\n";
  for (const auto& info : dem::cg_field_table()) {
    const std::string name = info.name;
    std::cout << "  " << name << std::string(name.size() < 11 ? 11 - name.size() : 1, ' ') << info.formula
              << (info.needs_contacts ? "  [needs contacts]" : "") << "\n";
  }
  std::cout << "Kernels (dem/output/kernel):\n";
  for (const auto& kernel : dem::cg_kernel_table()) std::cout << "  " << kernel.name << ": " << kernel.summary << "\n";
}

void run_dem(const DemOptions& options) {
  if (options.list_fields) {
    list_fields();
    return;
  }
  if (options.case_path.empty()) throw InputError("granseg dem: a case file is required (granseg dem CASE.json)");
  CaseDocument doc = CaseDocument::load(options.case_path);
  const JsonReader dem_block = doc.block("dem");
  dem::DemRunRequest request;
  request.scene = dem::parse_scene_config(dem_block);
  request.output = dem::parse_dem_output_config(dem_block);
  dem_block.finish();
  if (options.threads >= 0) request.scene.threads = options.threads;
  request.resolved_case = doc.resolved();
  request.seed = doc.seed();
  request.target = checked_output_file(options.output, doc.name() + ".dem.h5");
  request.resume = options.resume;
  request.log = &std::cerr;
  request.stop = &interrupt_flag();

  InterruptGuard interrupts;
  const dem::DemRunReport report = dem::run_dem_case(request);
  std::cerr << "granseg dem: " << report.particle_steps << " particle-steps in " << report.wall_seconds << " s on "
            << report.threads << " thread(s)\n";
  if (report.interrupted)
    throw RunError("interrupted by " + interrupt_signal_name() + " at step " + std::to_string(report.end_step) +
                   "; the output up to there is in " + request.target.string() + "; continue with --resume " +
                   report.checkpoint);
}

}  // namespace

CLI::App* dem_command(CLI::App& parent) {
  try {
    return parent.get_subcommand("dem");
  } catch (const CLI::OptionNotFound&) {
    CLI::App* dem = parent.add_subcommand("dem", "Embedded DEM of the confined shear cell");
    dem->require_subcommand(1);
    return dem;
  }
}

void add_dem_command(CLI::App& parent) {
  const auto [cmd, options] = add_command<DemOptions>(
      parent, "dem", "Run the DEM shear cell of the case and write particle snapshots and coarse-grained observables",
      run_dem);
  cmd->add_option("case", options->case_path, "case file (JSON, schema 1) with a dem block");
  cmd->add_option("-o,--output", options->output, "output HDF5 file (default: <case name>.dem.h5)");
  cmd->add_option("--resume", options->resume,
                  "continue bit-identically from this checkpoint (same case and thread count; the run length,"
                  " threads, stability levels and outputs may differ); the output holds the whole run");
  cmd->add_option("--threads", options->threads, "OpenMP threads (0: OpenMP default; default: the case's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--list-fields", options->list_fields, "list the coarse-grained fields and kernels, then exit");
}

}  // namespace granseg::app
