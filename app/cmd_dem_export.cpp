// `granseg dem export-lammps CASE.json [-o FOLDER]`: the case's DEM scene as a LAMMPS deck
// (in.granseg + data.granseg), settled by granseg first unless --unsettled. A thin layer over
// dem/lammps_export.hpp. It attaches to the `dem` command that app/cmd_dem.cpp defines (its
// table entry comes after `dem`'s), and creates a bare `dem` only when that command is absent.
#include "app/commands.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/provenance.hpp"
#include "dem/lammps_export.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace granseg::app {

namespace fs = std::filesystem;

namespace {

struct ExportOptions {
  std::string case_path;
  std::string folder;
  bool unsettled = false;
  std::int64_t steps = 0;
  std::int64_t thermo_every = 1000;
  std::int64_t dump_every = 0;
  int threads = 0;
};

void run_export(const ExportOptions& options) {
  CaseDocument doc = CaseDocument::load(options.case_path);
  const JsonReader dem_block = doc.block("dem");
  dem::SceneConfig config = dem::parse_scene_config(dem_block);
  // The output keys are read only so that a typo anywhere in the block is reported here too.
  (void)dem::parse_dem_output_config(dem_block);
  dem_block.finish();
  if (options.threads > 0) config.threads = options.threads;

  const fs::path folder = options.folder.empty() ? fs::path("lammps_" + doc.name()) : fs::path(options.folder);
  if (fs::exists(folder) && !fs::is_directory(folder)) {
    throw InputError("-o " + folder.string() + ": exists and is not a folder");
  }

  dem::Simulation sim(config, doc.seed());
  if (!options.unsettled) {
    const dem::SettleReport report = sim.settle();
    std::cerr << "granseg: settled in t = " << report.time << " (" << report.steps << " steps, max speed "
              << report.max_speed << (report.converged ? ")" : ", NOT converged within max_time)") << "\n";
  }
  dem::LammpsScene scene = dem::lammps_scene_of(sim);
  scene.case_name = doc.name();
  scene.case_hash = hash_text(doc.resolved().dump());

  dem::LammpsExportOptions export_options;
  export_options.run_steps = options.steps;
  export_options.thermo_every = options.thermo_every;
  export_options.dump_every = options.dump_every;
  const dem::LammpsExportResult result = dem::export_lammps(scene, folder, export_options);
  std::cout << "wrote " << result.input.string() << " and " << result.data.string() << " (" << result.atoms
            << " spheres, " << result.run_steps << " steps of dt = " << scene.constants.dt << ", "
            << (options.unsettled ? "unsettled fill" : "settled") << ")\n"
            << "run: cd " << folder.string() << " && lmp -in in.granseg   (or mpirun -np 2 lmp -in in.granseg)\n";
}

}  // namespace

void add_dem_export_command(CLI::App& parent) {
  CLI::App* dem = dem_command(parent);
  const auto [cmd, options] = add_command<ExportOptions>(
      *dem, "export-lammps",
      "Write the case's DEM scene as a LAMMPS input deck and data file (in.granseg, data.granseg)", run_export);
  cmd->add_option("case", options->case_path, "case file (JSON, schema 1)")->required();
  cmd->add_option("-o,--output", options->folder, "output folder (default: lammps_<case name>)");
  cmd->add_flag("--unsettled", options->unsettled,
                "export the initial fill instead of the state settled by granseg (no settling run)");
  cmd->add_option("--steps", options->steps, "steps of the run in the deck (default: the case's run length)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--thermo-every", options->thermo_every, "LAMMPS thermo output interval in steps")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--dump-every", options->dump_every, "add a dump custom every N steps (0: none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", options->threads, "OpenMP threads for the settling run (default: the case's)")
      ->check(CLI::NonNegativeNumber);
}

}  // namespace granseg::app
