// `granseg calibrate DUMP... --types small=1,large=2,wall=3 -o closure.json`: fitted closures
// from LAMMPS dump files (patterns allowed). A thin layer over calibration/: read the frames,
// calibrate them, write the closure file atomically.
#include "app/commands.hpp"
#include "calibration/closure_file.hpp"
#include "calibration/frame_calibration.hpp"
#include "calibration/lammps_dump_reader.hpp"
#include "calibration/segregation_laws.hpp"
#include "common/errors.hpp"

#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace granseg::app {

namespace {

struct CalibrateOptions {
  std::vector<std::string> data;
  std::string output = "closure.json";
  std::string types;
  double R = 1.5;
  double timestep = 1.0;
  double wall_velocity = 0.0;
  double bin_width = 0.5;
  bool list_laws = false;
};

void run_calibrate(const CalibrateOptions& o) {
  if (o.list_laws) {
    std::cout << calibration::list_segregation_laws();
    return;
  }
  if (o.data.empty()) throw InputError("calibrate: no DEM data given (LAMMPS dump files or patterns)");
  if (o.types.empty()) throw InputError("calibrate: --types is required, e.g. --types small=1,large=2,wall=3");
  if (!(o.R >= 1.0)) throw InputError("calibrate: --R must be >= 1, got " + std::to_string(o.R));
  if (!(o.timestep > 0.0)) throw InputError("calibrate: --timestep must be > 0, got " + std::to_string(o.timestep));
  if (!(o.bin_width > 0.0)) throw InputError("calibrate: --bin-width must be > 0, got " + std::to_string(o.bin_width));
  calibration::DumpReadOptions read;
  read.types = calibration::TypeMap::parse(o.types, "--types");
  read.timestep = o.timestep;
  read.wall_velocity = o.wall_velocity;
  const auto frames = calibration::read_lammps_dumps(calibration::expand_dump_paths(o.data), read);
  calibration::FrameCalibrationSettings settings;
  settings.R = o.R;
  settings.bin_width = o.bin_width;
  const calibration::FrameCalibration cal = calibration::calibrate_frames(frames, settings);
  calibration::ClosureContent content = cal.closure;
  content.settings["data"] = o.data;
  content.settings["types"] = o.types;
  content.settings["timestep"] = o.timestep;
  calibration::write_closure_file(o.output, calibration::make_closure_json(content));
  std::cout << "calibrate: " << frames.size() << " frames -> " << o.output << "\n"
            << "  segregation law " << content.segregation_law
            << (content.segregation.identifiable ? "" : " (not identifiable: " + content.segregation.reason + ")")
            << "\n  diffusion law " << content.diffusion_law
            << (content.diffusion.identifiable ? "" : " (not identifiable: " + content.diffusion.reason + ")") << "\n";
}

}  // namespace

void add_calibrate_command(CLI::App& parent) {
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* cmd = parent.add_subcommand("calibrate", "Fit closures (kinematics, diffusion, segregation laws) from DEM data");
  cmd->add_option("data", options->data, "LAMMPS dump files or patterns (dump custom: id type radius x y z vx vy vz)");
  cmd->add_option("-o,--output", options->output, "Closure file to write (JSON)");
  cmd->add_option("--types", options->types, "Atom types per role, e.g. small=1,large=2,wall=3");
  cmd->add_option("--R", options->R, "Size ratio d_L/d_S");
  cmd->add_option("--timestep", options->timestep, "Time of one LAMMPS timestep (when the dump has no ITEM: TIME)");
  cmd->add_option("--wall-velocity", options->wall_velocity, "Bottom wall speed U");
  cmd->add_option("--bin-width", options->bin_width, "Coarse-graining bin width");
  cmd->add_flag("--list-laws", options->list_laws, "List the candidate segregation laws and exit");
  cmd->callback([options] { run_calibrate(*options); });
}

}  // namespace granseg::app
