// `granseg compare CASE.json closure.json DEM.h5 [DEM2.h5 ...] [-o comparison.h5] [--per-time]`:
// every segregation law a closure file holds, run by the continuum from the DEM's own profiles,
// held against that DEM output (several files: realisations of one case, against their ensemble
// mean, calibration/bed_ensemble.hpp). A thin layer over calibration/ (dem_profiles, closure_predictions,
// comparison); the same numbers as the comparison of `granseg run`.
//
// What each input supplies:
//  - CASE: the "report" block (cells, fit_fraction, rtol, atol, bed_threshold, candidates; the plot
//    keys are accepted and ignored), the name and the seed stamped into the output. Its "dem"
//    block is optional; when given it must describe the DEM file's mixture and wall speed (R and
//    U), so a case paired with the wrong DEM file is an input error. Other blocks are not read.
//  - closure.json: the kinematic tables, the diffusion and every candidate law with its values.
//  - DEM.h5 (a granseg DEM output): the profiles C_L(z, t), the scene (R, U from its stored case);
//    with several files each is checked against CASE, and the first's scene is used.
// Prints one table line per law to stdout (--per-time adds RMS(t) for every DEM output time) and
// writes comparison.h5 atomically (stamped with the case, its seed and provenance; the inputs
// under /comparison/sources).
#include "app/cli_paths.hpp"
#include "app/commands.hpp"
#include "calibration/bed_calibration.hpp"
#include "calibration/bed_ensemble.hpp"
#include "calibration/closure_file.hpp"
#include "calibration/closure_predictions.hpp"
#include "calibration/comparison.hpp"
#include "calibration/comparison_output.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/dem_steady_state.hpp"
#include "calibration/report_settings.hpp"
#include "calibration/steady_comparison.hpp"
#include "common/atomic_output.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace granseg::app {

namespace {

namespace fs = std::filesystem;
using namespace granseg::calibration;

struct CompareOptions {
  std::string case_path;
  std::string closure_path;
  std::vector<std::string> dem_paths;
  std::string output = "comparison.h5";
  bool per_time = false;
  bool steady = false;
};

std::string cell(double v, int width, int digits = 4) {
  char buf[64];
  if (!std::isfinite(v))
    std::snprintf(buf, sizeof buf, "%*s", width, "n/a");
  else
    std::snprintf(buf, sizeof buf, "%*.*g", width, digits, v);
  return buf;
}

std::string padded(const std::string& text, std::size_t width) {
  return text.size() >= width ? text + " " : text + std::string(width - text.size(), ' ');
}

// The case's dem block, when there is one, must be the DEM file's scene.
void check_case_scene(CaseDocument& doc, const StoredDemCase& stored, const std::string& dem_path) {
  if (!doc.has_block("dem")) return;
  const JsonReader block = doc.block("dem");
  const dem::SceneConfig scene = dem::parse_scene_config(block);
  dem::parse_dem_output_config(block);
  block.finish();
  const auto mismatch = [&](const char* pointer, const char* what, double in_case, double in_file) {
    if (std::abs(in_case - in_file) > 1e-12 * std::max(std::abs(in_case), std::abs(in_file)))
      throw InputError(doc.origin() + ": " + pointer + ": the case has " + what + " = " + format_number(in_case) +
                       ", but " + dem_path + " was run with " + format_number(in_file) + " (another case?)");
  };
  mismatch("/dem/mixture/size_ratio", "R", scene.mixture.size_ratio, stored.scene.mixture.size_ratio);
  mismatch("/dem/walls/velocity", "U", scene.walls.velocity, stored.scene.walls.velocity);
}

void print_table(const BedData& bed, const Comparison& cmp, const ClosurePredictions& preds,
                 const std::string& closure_path, bool per_time) {
  const std::size_t records = bed.records();
  std::cout << "granseg compare: " << bed.source << " (" << records
            << " records, t = " << format_number(bed.times.front(), 4) << " .. " << format_number(bed.times.back(), 4)
            << ", bed H = " << format_number(bed.H, 4) << " d_S) vs " << closure_path << " (laws from "
            << preds.candidates_from << ", preferred " << preds.preferred << ")\n";
  std::cout << "fit window: records 0.." << cmp.fit_records - 1 << " (t <= " << format_number(cmp.fit_end_time, 4)
            << "); held out: " << records - cmp.fit_records << " records; persistence RMS "
            << format_number(cmp.laws.front().persistence_rms, 4)
            << "; DEM bottom peak: " << (cmp.dem_bottom_peak ? "yes" : "no") << "\n";
  std::cout << "noise floor (per-cell straight lines through the held-out DEM records): RMS "
            << format_number(cmp.noise_floor_rms, 4) << ", skill ceiling " << format_number(cmp.skill_ceiling, 3)
            << "; dSI from least-squares lines through SI(t) (DEM endpoints: "
            << format_number(cmp.laws.front().dSI_dem_endpoints, 4) << ")\n";
  const std::string drift = describe_drift(cmp.drift);
  if (!drift.empty())
    std::cout << "kinematic drift (held-out against fit-window mean profiles, relative RMS; the closures use the "
                 "fit window's): "
              << drift << "\n";
  std::size_t w = 6;
  for (const auto& law : cmp.laws) w = std::max(w, law.name.size() + 3);
  std::cout << padded("law", w) << "  RMS last   RMS all    SI RMS    SI max  held-out     skill skill-free"
            << "   dSI DEM dSI model   dSI err  peak\n";
  for (const auto& law : cmp.laws) {
    double all = 0.0;
    for (double r : law.rms) all += r * r;
    all = std::sqrt(all / static_cast<double>(law.rms.size()));
    std::cout << padded(law.name + (law.name == preds.preferred ? " *" : ""), w) << cell(law.rms_last, 10)
              << cell(all, 10) << cell(law.si_rms, 10) << cell(law.si_max, 10) << cell(law.heldout_rms, 10)
              << cell(law.skill, 10, 3) << cell(law.skill_free, 11, 3) << cell(law.dSI_dem, 10)
              << cell(law.dSI_model, 10) << cell(law.dSI_error, 10, 3) << "  " << (law.bottom_peak ? "yes" : "no")
              << "\n";
  }
  for (const auto& s : preds.skipped) std::cout << "skipped " << s << "\n";
  if (std::isfinite(cmp.laws.front().dSI_dem_se)) {
    std::cout << "\nstandard errors over the " << cmp.realisations
              << " realisations (delete-one jackknife, closure held fixed): DEM dSI "
              << format_number(cmp.laws.front().dSI_dem, 4) << " +- " << format_number(cmp.laws.front().dSI_dem_se, 4)
              << "\n"
              << padded("law", w) << "     skill        +-  dSI model        +-   dSI err        +-\n";
    for (const auto& law : cmp.laws)
      std::cout << padded(law.name + (law.name == preds.preferred ? " *" : ""), w) << cell(law.skill, 10, 3)
                << cell(law.skill_se, 10, 3) << cell(law.dSI_model, 11) << cell(law.dSI_model_se, 10)
                << cell(law.dSI_error, 10, 3) << cell(law.dSI_error_se, 10, 3) << "\n";
  }
  if (!per_time) return;
  std::cout << "\nRMS of C_L(z) per DEM output time (free runs from the DEM's first profile):\n"
            << "         t        dx    SI DEM";
  const auto width = [](const LawComparison& law) {
    return static_cast<int>(std::max<std::size_t>(11, law.name.size() + 1));
  };
  for (const auto& law : cmp.laws)
    std::cout << std::string(static_cast<std::size_t>(width(law)) - law.name.size(), ' ') << law.name;
  std::cout << "\n";
  for (std::size_t k = 0; k < records; ++k) {
    std::cout << cell(bed.times[k], 10) << cell(bed.U * bed.times[k], 10) << cell(cmp.dem_SI[k], 10);
    for (const auto& law : cmp.laws) std::cout << cell(law.rms[k], width(law));
    std::cout << (k + 1 == cmp.fit_records ? "  <- end of fit window\n" : "\n");
  }
}

void print_steady_table(const SteadyComparison& s, const std::string& preferred) {
  const SteadyAssessment& a = s.dem.assessment;
  std::cout << "\nsteady state: DEM steady over dx = " << format_number(a.window_start, 5) << " .. "
            << format_number(a.window_end, 5) << " d (" << s.dem.realisations << " realisation"
            << (s.dem.realisations == 1 ? "" : "s") << ", errors from " << s.dem.errors << "); SI "
            << format_number(s.dem_SI, 4) << " +- " << format_number(s.dem_SI_error, 2) << "; dx_95 "
            << (a.dx95_found ? format_number(a.dx95, 4) + " +- " + format_number(a.dx95_error, 2) : "n/a")
            << " d; bottom min " << format_number(s.dem_features.bottom_min, 3) << ", peak "
            << format_number(s.dem_features.peak, 3) << " at z = " << format_number(s.dem_features.peak_z, 3) << "\n";
  std::size_t w = 14;
  for (const auto& law : s.laws) w = std::max(w, law.name.size() + 3);
  // "coverage"/"band +-": the parameter band; "all cov"/"all +-": with the law spread and the
  // kinematic drift (calibration/steady_band.hpp).
  std::cout << padded("law", w) << "       RMS        SI   SI band  SI error  coverage  band +-  bottom min      peak"
            << "    peak z     dx_95   all cov   all +-\n";
  const auto row = [&](const SteadyLawComparison& law, const std::string& name) {
    std::cout << padded(name, w) << cell(law.rms, 10) << cell(law.SI, 10) << cell(law.SI_band, 10)
              << cell(law.SI_error, 10, 3) << cell(law.coverage, 10, 3) << cell(law.band_mean_half_width, 9, 3)
              << cell(law.features.bottom_min, 12, 3) << cell(law.features.peak, 10, 3)
              << cell(law.features.peak_z, 10, 3) << cell(law.dx95, 10) << cell(law.total_coverage, 10, 3)
              << cell(law.total_band_mean_half_width, 9, 3) << "\n";
  };
  for (const auto& law : s.laws) row(law, law.name + (law.name == preferred ? " *" : ""));
  if (s.average) {
    row(*s.average, s.average->name);
    std::string members;
    for (const auto& m : s.average_members) members += (members.empty() ? "" : ", ") + m;
    std::cout << "law_average: equal-weight mean of the identifiable laws (" << members
              << "); drift: " << s.drift_source << "\n";
  }
}

void run_compare(const CompareOptions& o) {
  CaseDocument doc = CaseDocument::load(o.case_path);
  Json resolved_report;
  const ReportSettings settings = read_report_settings(doc, resolved_report);
  const fs::path target = checked_output_file(o.output, "comparison.h5");
  const Json closure = read_closure_file(o.closure_path);
  std::vector<StoredDemCase> stored;
  for (const auto& path : o.dem_paths) {
    stored.push_back(read_stored_dem_case(path));
    check_case_scene(doc, stored.back(), path);
  }
  Json resolved = doc.resolved();
  resolved["report"] = resolved_report;

  const BedCalibrationSettings& cs = settings.calibration;
  const BedData bed =
      load_bed_ensemble(o.dem_paths, bed_scene(stored.front().scene), cs.bed_threshold, cs.fit_fraction, &std::cerr);
  const ClosurePredictions preds = predictions_from_closure(closure, o.closure_path, bed, cs);
  const std::size_t fit_records = fit_window_records(bed.times, cs.fit_fraction);
  const bool same_data = closure["data_hash"].get<std::string>() == bed.data_hash;
  const Json& fits = closure["fits"];
  if (same_data && fits.contains("fit_window") && fits["fit_window"].is_object() &&
      fits["fit_window"].contains("t_end") && fits["fit_window"]["t_end"].is_number() &&
      fits["fit_window"]["t_end"].get<double>() > bed.times[fit_records - 1] * (1 + 1e-12))
    std::cerr << "granseg compare: note: " << o.closure_path << " was fitted to this DEM data up to t = "
              << format_number(fits["fit_window"]["t_end"].get<double>(), 6)
              << ", past this comparison's fit window (t <= " << format_number(bed.times[fit_records - 1], 6)
              << "): the held-out records include fitted data\n";
  const Comparison cmp = compare_predictions(bed, preds.candidates, fit_records);
  std::optional<SteadyComparison> steady;
  if (o.steady) {
    std::vector<DemSteadyState> members;
    for (const auto& path : o.dem_paths)
      members.push_back(dem_file_steady_state(path, bed_scene(stored.front().scene), cs.bed_threshold));
    steady = compare_steady(combine_steady_states(members), bed, closure, preds);
  }

  // One file: its path, case hash and seed as before; an ensemble: the lists, in the files' order.
  Json dem_paths = Json::array(), case_hashes = Json::array(), seeds = Json::array();
  for (std::size_t m = 0; m < o.dem_paths.size(); ++m) {
    dem_paths.push_back(o.dem_paths[m]);
    case_hashes.push_back(stored[m].case_hash);
    seeds.push_back(stored[m].seed);
  }
  const bool one = o.dem_paths.size() == 1;
  Json sources = {{"closure", o.closure_path},
                  {"closure_data_hash", closure["data_hash"]},
                  {"dem", one ? dem_paths.front() : dem_paths},
                  {"dem_case_hash", one ? case_hashes.front() : case_hashes},
                  {"dem_seed", one ? seeds.front() : seeds},
                  {"dem_realisations", o.dem_paths.size()},
                  {"dem_data_hash", bed.data_hash},
                  {"same_data", same_data},
                  {"candidates_from", preds.candidates_from},
                  {"skipped", preds.skipped}};
  AtomicOutput output(target);
  write_comparison_h5(output.temporary().string(), bed, cmp, preds.preferred, resolved, doc.seed(), sources);
  if (steady) {
    H5File file = H5File::open_write(output.temporary().string());
    write_steady_comparison(file, *steady);
  }
  output.commit();
  print_table(bed, cmp, preds, o.closure_path, o.per_time);
  if (steady) print_steady_table(*steady, preds.preferred);
  std::cout << "wrote " << target.string() << "\n";
}

}  // namespace

void add_compare_command(CLI::App& parent) {
  const auto [cmd, options] = add_command<CompareOptions>(
      parent, "compare",
      "Predictions of every law in a closure file against a granseg DEM output (RMS, SI, held-out skill)", run_compare);
  cmd->add_option("case", options->case_path, "case file (JSON): report settings; an optional dem block is checked")
      ->required();
  cmd->add_option("closure", options->closure_path, "closure file (JSON) from granseg calibrate or granseg run")
      ->required();
  cmd->add_option("dem", options->dem_paths,
                  "granseg DEM output (HDF5) with profiles; several: realisations of one case, compared as their mean")
      ->required();
  cmd->add_option("-o,--output", options->output, "comparison file to write (HDF5; default comparison.h5)");
  cmd->add_flag("--per-time", options->per_time, "also print the RMS of every law at every DEM output time");
  cmd->add_flag("--steady", options->steady,
                "also hold every law's steady profile (with its 2-sigma band) against the DEM's steady profile");
}

}  // namespace granseg::app
