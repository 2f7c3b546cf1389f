// `granseg calibrate DATA... -o closure.json`: fitted closures from DEM data, written atomically.
// DATA is either granseg DEM outputs (recognised by their HDF5 signature, whatever their names)
// or LAMMPS dump files (patterns allowed), never both. A thin layer over calibration/:
//  - granseg HDF5: the bed pipeline of `granseg run` (calibration/bed_calibration.hpp): the scene
//    (R, U) comes from the resolved case stored in the (first) file, the report settings
//    (fit_fraction, cells, tolerances, candidates) from its stored report block, or from --case
//    CASE.json's, else the defaults. One file: the closure equals the one `granseg run` writes for
//    the same data. Several files: realisations of one case (different seeds), fitted on their
//    ensemble mean (calibration/bed_ensemble.hpp).
//  - LAMMPS dumps: coarse-grain the frames (calibration/frame_calibration.hpp); --types says which
//    atom types are small, large and wall.
#include "app/commands.hpp"
#include "calibration/bed_calibration.hpp"
#include "calibration/bed_ensemble.hpp"
#include "calibration/closure_file.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/frame_bed.hpp"
#include "calibration/frame_calibration.hpp"
#include "calibration/lammps_dump_reader.hpp"
#include "calibration/report_settings.hpp"
#include "calibration/segregation_laws.hpp"
#include "calibration/start_pooling.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace granseg::app {

namespace {

struct CalibrateOptions {
  std::vector<std::string> data;
  std::string output = "closure.json";
  std::string case_path;
  std::string types;
  double R = 1.5;
  double timestep = 1.0;
  double wall_velocity = 0.0;
  double bin_width = 0.0;          // 0: the method's own (0.25 inverse, as the DEM; 0.5 local)
  std::string method = "inverse";  // LAMMPS: "inverse" (the granseg file's pipeline) or "local"
  bool list_laws = false;
  bool pool_starts = false;                   // granseg files: starts of one mixture, one law fitted to all
  std::vector<const CLI::Option*> dump_only;  // the LAMMPS-only options, for dump_only_given
  std::vector<std::string> dump_only_given;   // those the user gave
};

void print_summary(std::size_t what, const std::string& unit, const std::string& output, const Json& closure) {
  const auto law = [&](const char* block) {
    const Json& b = closure[block];
    return b["law"].get<std::string>() +
           (b["quality"]["identifiable"].get<bool>()
                ? std::string()
                : " (not identifiable: " + b["quality"]["reason"].get<std::string>() + ")");
  };
  std::cout << "calibrate: " << what << " " << unit << " -> " << output << "\n  segregation law " << law("segregation")
            << "\n  diffusion law " << law("diffusion") << "\n";
}

// The report settings of --case's report block when --case is given, else of `fallback` (the
// stored case's block, or none), resolved; the case file or `fallback_origin` prefixes errors.
calibration::ReportSettings report_settings(const CalibrateOptions& o, const Json& fallback,
                                            const std::string& fallback_origin, Json& resolved_report) {
  Json report = fallback;
  std::string origin = fallback_origin;
  if (!o.case_path.empty()) {
    CaseDocument doc = CaseDocument::load(o.case_path);
    report = doc.has_block("report") ? doc.source()["report"] : Json::object();
    origin = o.case_path;
  }
  try {
    return calibration::read_report_settings(report, resolved_report);
  } catch (const InputError& e) {
    throw InputError(origin + ": " + e.what());
  }
}

void calibrate_granseg_files(const CalibrateOptions& o, const std::vector<std::string>& paths) {
  const std::string& path = paths.front();
  for (const auto& option : o.dump_only_given)
    throw InputError("calibrate: " + option + " applies to LAMMPS dumps; " + path +
                     " is a granseg DEM file, whose scene comes from the case it stores");
  const calibration::StoredDemCase stored = calibration::read_stored_dem_case(path);
  Json resolved_report;
  const calibration::ReportSettings settings =
      report_settings(o, stored.resolved.contains("report") ? stored.resolved["report"] : Json::object(),
                      path + ": /parameters/case", resolved_report);
  const calibration::BedData bed =
      calibration::load_bed_ensemble(paths, calibration::bed_scene(stored.scene), settings.calibration.bed_threshold,
                                     settings.calibration.fit_fraction, &std::cerr);
  const calibration::Calibration cal = calibration::calibrate(bed, settings.calibration);
  // The settings are those `granseg run` records (the resolved report block), plus where the data came from.
  Json closure = calibration::closure_json(bed, cal, resolved_report);
  closure["settings"]["data"] = paths;
  if (paths.size() > 1) closure["settings"]["data_seeds"] = bed.seeds;
  calibration::write_closure_file(o.output, closure);
  if (paths.size() > 1)
    print_summary(paths.size(), "realisations (mean of " + std::to_string(bed.records()) + " profile records)",
                  o.output, closure);
  else
    print_summary(bed.records(), "profile records", o.output, closure);
}

// --pool-starts: each file one start of the same mixture, calibrated on its own (its fit window,
// kinematics, diffusion, candidates), then one law fitted to all starts (calibration/start_pooling.hpp).
// The closure is the first file's, with the pooled laws as its candidates and the pooling's
// numbers and verdict under fits/start_pooling.
void calibrate_pooled_starts(const CalibrateOptions& o, const std::vector<std::string>& paths) {
  if (paths.size() < 2)
    throw InputError("calibrate: --pool-starts needs at least two granseg DEM files (starts of one mixture), got " +
                     std::to_string(paths.size()));
  std::vector<calibration::StoredDemCase> stored;
  std::vector<Json> resolved;
  for (const auto& path : paths) {
    stored.push_back(calibration::read_stored_dem_case(path));
    resolved.push_back(stored.back().resolved);
  }
  calibration::require_starts_of_one_case(paths, resolved);
  Json resolved_report;
  const calibration::ReportSettings settings = report_settings(
      o, stored.front().resolved.contains("report") ? stored.front().resolved["report"] : Json::object(),
      paths.front() + ": /parameters/case", resolved_report);
  std::vector<calibration::BedData> beds;
  std::vector<calibration::Calibration> cals;
  beds.reserve(paths.size());
  cals.reserve(paths.size());
  for (std::size_t j = 0; j < paths.size(); ++j) {
    beds.push_back(calibration::load_bed_data(paths[j], calibration::bed_scene(stored[j].scene),
                                              settings.calibration.bed_threshold, settings.calibration.fit_fraction));
    cals.push_back(calibration::calibrate(beds.back(), settings.calibration));
  }
  std::vector<calibration::CalibratedMixture> starts;
  for (std::size_t j = 0; j < paths.size(); ++j) starts.push_back({paths[j], &beds[j], &cals[j], &stored[j].scene});
  const calibration::StartPooling pooling = calibration::pool_starts(starts);
  Json closure =
      calibration::closure_json(beds.front(), calibration::pooled_calibration(pooling, cals.front()), resolved_report);
  closure["fits"]["start_pooling"] = pooling.to_json();
  closure["settings"]["data"] = paths;
  closure["settings"]["pool_starts"] = true;
  calibration::write_closure_file(o.output, closure);
  print_summary(paths.size(), "starts pooled", o.output, closure);
  std::cout << "  " << pooling.verdict << "\n";
}

// Dumps through the granseg file's pipeline: the frames as a bed, the fit window, the inverse
// fits and the law selection of `calibrate dem.h5` (calibration/frame_bed.hpp says what a frame
// cannot give).
void calibrate_dumps_inverse(const CalibrateOptions& o, const std::vector<std::string>& paths,
                             const std::vector<dem::Frame>& frames) {
  Json resolved_report;
  const calibration::ReportSettings settings = report_settings(o, Json::object(), "calibrate", resolved_report);
  calibration::FrameBedSettings fb;
  fb.R = o.R;
  if (o.bin_width > 0.0) fb.bin_width = o.bin_width;
  fb.bed_threshold = settings.calibration.bed_threshold;
  fb.source = calibration::describe_dump_paths(paths);
  const calibration::BedData bed = calibration::bed_from_frames(frames, fb, settings.calibration.fit_fraction);
  const calibration::Calibration cal = calibration::calibrate(bed, settings.calibration);
  Json closure = calibration::closure_json(bed, cal, resolved_report);
  closure["settings"]["data"] = o.data;
  closure["settings"]["types"] = o.types;
  closure["settings"]["timestep"] = o.timestep;
  closure["settings"]["wall_velocity"] = o.wall_velocity;
  closure["settings"]["method"] = o.method;
  closure["settings"]["bin_width"] = fb.bin_width;
  calibration::write_closure_file(o.output, closure);
  print_summary(frames.size(), "frames", o.output, closure);
}

void calibrate_dumps(const CalibrateOptions& o, const std::vector<std::string>& paths) {
  if (o.method != "inverse" && o.method != "local")
    throw InputError("calibrate: --method must be inverse or local, got '" + o.method + "'");
  if (!o.case_path.empty() && o.method == "local")
    throw InputError(
        "calibrate: --case applies to granseg DEM files and to --method inverse; --method local takes "
        "--types, --R, --timestep");
  if (o.types.empty()) throw InputError("calibrate: --types is required, e.g. --types small=1,large=2,wall=3");
  if (!(o.R >= 1.0)) throw InputError("calibrate: --R must be >= 1, got " + std::to_string(o.R));
  if (!(o.timestep > 0.0)) throw InputError("calibrate: --timestep must be > 0, got " + std::to_string(o.timestep));
  const bool bin_width_given =
      std::find(o.dump_only_given.begin(), o.dump_only_given.end(), "--bin-width") != o.dump_only_given.end();
  if (bin_width_given && !(o.bin_width > 0.0 && std::isfinite(o.bin_width)))
    throw InputError("calibrate: --bin-width must be > 0, got " + std::to_string(o.bin_width));
  if (!std::isfinite(o.wall_velocity))
    throw InputError("calibrate: --wall-velocity must be a finite number, got " + std::to_string(o.wall_velocity));
  calibration::DumpReadOptions read;
  read.types = calibration::TypeMap::parse(o.types, "--types");
  read.timestep = o.timestep;
  read.wall_velocity = o.wall_velocity;
  const auto frames = calibration::read_lammps_dumps(paths, read);
  if (o.method == "inverse") return calibrate_dumps_inverse(o, paths, frames);
  calibration::FrameCalibrationSettings settings;
  settings.R = o.R;
  if (o.bin_width > 0.0) settings.bin_width = o.bin_width;
  const calibration::FrameCalibration cal = calibration::calibrate_frames(frames, settings);
  calibration::ClosureContent content = cal.closure;
  content.settings["data"] = o.data;
  content.settings["types"] = o.types;
  content.settings["timestep"] = o.timestep;
  content.settings["wall_velocity"] = o.wall_velocity;
  content.settings["method"] = o.method;
  const Json closure = calibration::make_closure_json(content);
  calibration::write_closure_file(o.output, closure);
  print_summary(frames.size(), "frames", o.output, closure);
}

void run_calibrate(const CalibrateOptions& o) {
  if (o.list_laws) {
    std::cout << calibration::list_segregation_laws();
    return;
  }
  if (o.data.empty())
    throw InputError("calibrate: no DEM data given (a granseg DEM .h5 file, or LAMMPS dump files or patterns)");
  const std::vector<std::string> paths = calibration::expand_dump_paths(o.data);
  std::vector<std::string> granseg_files;
  for (const auto& p : paths)
    if (calibration::is_hdf5_file(p)) granseg_files.push_back(p);
  if (granseg_files.empty()) {
    if (o.pool_starts) throw InputError("calibrate: --pool-starts takes granseg DEM files (.h5), not LAMMPS dumps");
    return calibrate_dumps(o, paths);
  }
  if (granseg_files.size() != paths.size()) {
    std::string dump;
    for (const auto& p : paths)
      if (!calibration::is_hdf5_file(p)) {
        dump = p;
        break;
      }
    std::error_code missing;
    if (!std::filesystem::is_regular_file(dump, missing))
      throw InputError("calibrate: " + dump + ": no such file (the other data files are granseg HDF5 realisations)");
    throw InputError("calibrate: " + granseg_files.front() + " is a granseg HDF5 file but " + dump +
                     " is not: LAMMPS dumps cannot be mixed with granseg DEM files (give only .h5 realisations " +
                     "of one case, or only dumps)");
  }
  if (o.pool_starts) return calibrate_pooled_starts(o, granseg_files);
  calibrate_granseg_files(o, granseg_files);
}

// The command line's entry: which LAMMPS-only options were given, then the calibration.
void run_calibrate_command(CalibrateOptions& o) {
  o.dump_only_given.clear();
  for (const CLI::Option* option : o.dump_only)
    if (option->count() > 0) o.dump_only_given.push_back(option->get_name());
  run_calibrate(o);
}

}  // namespace

void add_calibrate_command(CLI::App& parent) {
  const auto [cmd, options] = add_command<CalibrateOptions>(
      parent, "calibrate", "Fit closures (kinematics, diffusion, segregation laws) from DEM data",
      run_calibrate_command);
  cmd->add_option("data", options->data,
                  "granseg DEM outputs (.h5, recognised by content; several: realisations of one case, fitted "
                  "on their mean), or LAMMPS dump files or patterns "
                  "(dump custom: id type radius x y z vx vy vz)");
  cmd->add_option("-o,--output", options->output, "Closure file to write (JSON)");
  cmd->add_option("--case", options->case_path,
                  "take the report settings from this case (default: the case stored in a granseg DEM file; for LAMMPS "
                  "dumps with --method inverse, the defaults)");
  options->dump_only = {
      cmd->add_option("--types", options->types, "LAMMPS: atom types per role, e.g. small=1,large=2,wall=3"),
      cmd->add_option("--R", options->R, "LAMMPS: size ratio d_L/d_S"),
      cmd->add_option("--timestep", options->timestep,
                      "LAMMPS: time of one timestep (when the dump has no ITEM: TIME)"),
      cmd->add_option("--wall-velocity", options->wall_velocity, "LAMMPS: bottom wall speed U"),
      cmd->add_option("--bin-width", options->bin_width,
                      "LAMMPS: coarse-graining bin width (default 0.25 with --method inverse, as the DEM's; 0.5 "
                      "local)"),
      cmd->add_option("--method", options->method,
                      "LAMMPS: inverse (default: the frames as a bed, through the fit window, inverse fits and "
                      "law selection of a granseg DEM file) or local (regressions of each frame's omega_L)")};
  cmd->add_flag("--pool-starts", options->pool_starts,
                "granseg files: each one start (e.g. mixed, inverse) of one mixture; fit one law to all of them "
                "and say whether the starts agree");
  cmd->add_flag("--list-laws", options->list_laws, "List the candidate segregation laws and exit");
}

}  // namespace granseg::app
