// `granseg dem import-lammps DUMP... --case CASE.json --types small=1,large=2,wall=3 -o dem.h5`:
// LAMMPS dumps of a case's scene (e.g. of its exported deck, run on a cluster) as a granseg DEM
// file, which calibrate, compare --steady and study --dem then read as they read granseg's own
// runs. A thin layer over calibration/dump_import.hpp: the scene (R, U, the box) and the
// coarse-graining (bin width, kernel, displacement bins) come from the case, the dumps' box must
// be the case's, and the output is written atomically (nothing under its name on an error).
#include "app/cli_paths.hpp"
#include "app/commands.hpp"
#include "calibration/dump_import.hpp"
#include "calibration/lammps_dump_reader.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace granseg::app {

namespace {

struct ImportOptions {
  std::vector<std::string> dumps;
  std::string case_path;
  std::string types;
  std::string output;
  double timestep = 1.0;
  std::size_t snapshot_every = 1;
};

void run_import(const ImportOptions& o) {
  const std::filesystem::path output = checked_output_file(o.output, "dem.h5");
  CaseDocument doc = CaseDocument::load(o.case_path);
  const JsonReader dem_block = doc.block("dem");
  const dem::SceneConfig scene = dem::parse_scene_config(dem_block);
  const dem::DemOutputConfig out = dem::parse_dem_output_config(dem_block);
  dem_block.finish();
  if (o.types.empty()) throw InputError("dem import-lammps: --types is required, e.g. --types small=1,large=2,wall=3");
  if (!(o.timestep > 0.0))
    throw InputError("dem import-lammps: --timestep must be > 0, got " + std::to_string(o.timestep));
  if (o.snapshot_every < 1) throw InputError("dem import-lammps: --snapshot-every must be at least 1");
  calibration::DumpReadOptions read;
  read.types = calibration::TypeMap::parse(o.types, "--types");
  read.timestep = o.timestep;
  read.wall_velocity = scene.walls.velocity;
  read.expected_length_x = scene.box.length_x;  // dumps of another cell are refused line by line
  read.expected_width = scene.box.width;
  const std::vector<std::string> paths = calibration::expand_dump_paths(o.dumps);
  const std::vector<dem::Frame> frames = calibration::read_lammps_dumps(paths, read);
  calibration::DumpImportSettings settings;
  settings.R = scene.mixture.size_ratio;
  settings.bin_width = out.bin_width;
  settings.cg = out.cg;
  settings.diffusion_bin_width = out.displacements.bin_width;
  settings.snapshot_every = o.snapshot_every;
  settings.source = calibration::describe_dump_paths(paths);
  const calibration::DumpImportSummary summary =
      calibration::import_frames(frames, doc.resolved(), doc.seed(), settings, output);
  std::string lags;
  for (int lag : summary.lags) lags += (lags.empty() ? "" : ", ") + std::to_string(lag);
  std::cout << "dem import-lammps: " << summary.frames << " frames of " << settings.source << " -> " << o.output
            << "\n  profiles and scalars at every frame, " << summary.snapshots
            << " snapshots, displacement sums over lags of " << lags << " frames\n";
}

}  // namespace

void add_dem_import_command(CLI::App& parent) {
  CLI::App* dem = dem_command(parent);
  const auto [cmd, options] =
      add_command<ImportOptions>(*dem, "import-lammps",
                                 "Write LAMMPS dumps of a case's scene as a granseg DEM file (profiles, scalars, "
                                 "displacement sums, snapshots), for calibrate, compare and study --dem",
                                 run_import);
  cmd->add_option("dumps", options->dumps, "LAMMPS dump custom files or patterns (id type radius x y z vx vy vz)")
      ->required();
  cmd->add_option("--case", options->case_path, "the case the dumps are a run of (its dem block: R, U, box)")
      ->required();
  cmd->add_option("--types", options->types, "atom types per role, e.g. small=1,large=2,wall=3");
  cmd->add_option("--timestep", options->timestep, "time of one timestep (when the dump has no ITEM: TIME)");
  cmd->add_option("--snapshot-every", options->snapshot_every, "keep every N-th frame as a particle snapshot");
  cmd->add_option("-o,--output", options->output, "the granseg DEM file to write (.h5)")->required();
}

}  // namespace granseg::app
