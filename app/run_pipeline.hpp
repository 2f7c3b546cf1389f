#pragma once
// The stages of `granseg run`: DEM -> DEM data on the bed -> calibration (kinematics, diffusion,
// segregation laws by local regression and by inverse fit on the early part of the run) ->
// continuum predictions -> comparison -> report folder. Each stage is a function of the previous
// stage's result; app/cmd_run.cpp strings them together and times them.
//
// Several pieces here are adapters that belong in the libraries once they offer them (the DEM
// run loop, diffusion from stored displacement sums, the segregation-law fits, the closure file);
// the final report of the pipeline engineer lists them.
#include "calibration/diffusion_fit.hpp"
#include "calibration/kinematics_fit.hpp"
#include "calibration/least_squares.hpp"
#include "common/json_input.hpp"
#include "continuum/case.hpp"
#include "continuum/solver.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granseg::app::pipeline {

// The candidate segregation laws, each a set of continuum terms with its free parameters.
const std::vector<std::string>& candidate_law_names();

// The case's "report" block (all keys have defaults).
struct RunSettings {
  double fit_fraction = 0.5;     // the fit window is the first fraction of the DEM's shear time
  long cells = 100;              // continuum cells over the bed
  double rtol = 1e-6, atol = 1e-10;
  double bed_threshold = 0.5;    // bed edges: where the mean solid fraction crosses this share of its peak
  std::vector<std::string> candidates;  // subset of candidate_law_names(), default all
  bool plots = true;
  std::string python = "/usr/bin/python3";
  std::string plot_script;       // empty: scripts/plot_report.py of the source tree
};
RunSettings parse_run_settings(const JsonReader& report);

// ---- stage 1: DEM ----
struct DemStageReport {
  dem::SettleReport settle;
  std::int64_t particle_steps = 0;
  std::size_t flowing = 0;
  double end_time = 0.0;
  int threads = 1;
};
// Builds, settles and shears the scene, writing the DEM output (profiles of every field the
// calibration needs, scalars, displacement sums, snapshots) to `target` atomically. Progress
// lines go to stderr.
DemStageReport run_dem_stage(const dem::SceneConfig& scene, dem::DemOutputConfig output, const Json& resolved_case,
                             std::uint64_t seed, const std::filesystem::path& target);

// ---- DEM data on the bed (the continuum's coordinates: z = 0 at the bottom of the bed) ----
struct BedData {
  double z_offset = 0.0;  // continuum z = DEM z - z_offset
  double H = 0.0;
  double R = 1.5, d_S = 1.0, U = 2.0;
  std::vector<double> times;  // DEM profile times of the shearing phase
  std::vector<double> z;      // DEM bin centres inside the bed, continuum coordinates
  // [times][z] row-major
  std::vector<double> c, phi, vx, shear_rate, T, p, I, omega_L, omega_S;
  // Vertical diffusion from the displacement sums, per DEM displacement bin (continuum z).
  calibration::DiffusionProfile diffusion;
  std::string data_hash;  // of the profile data used
  std::size_t records() const { return times.size(); }
  std::size_t bins() const { return z.size(); }
};
BedData load_bed_data(const std::string& dem_path, const dem::SceneConfig& scene, const RunSettings& settings);

// Time average of field rows [first, last) of a [records][bins] array.
std::vector<double> time_average(const std::vector<double>& field, std::size_t bins, std::size_t first,
                                 std::size_t last);

// ---- stage 2: calibration ----
// One law fitted to data, with the data, for the report and its plot.
struct LawFit {
  std::string name;       // e.g. "velocity", "omega_L_shear_rate"
  std::string title;
  std::string x_label, y_label;
  bool log_x = false;
  std::vector<double> x, y, model;
  calibration::FitResult fit;
};

struct Candidate {
  std::string name;
  calibration::FitResult fit;          // inverse fit on the fit window
  continuum::ContinuumCase spec;       // with the fitted parameters (time span: the whole run)
  std::string terms;                   // human-readable law
};

struct Calibration {
  std::size_t fit_records = 0;         // DEM records 0..fit_records-1 form the fit window
  double fit_end_time = 0.0;
  calibration::KinematicsFit kinematics;
  calibration::DiffusionLawFits diffusion;
  std::string diffusion_law;           // the law used in every candidate
  double diffusion_coefficient = 0.0;
  bool diffusion_from_default = false; // the MSD fit was not identifiable; the published A is used
  std::vector<LawFit> laws;            // local fits with their data
  std::vector<Candidate> candidates;
  std::string preferred;               // smallest AIC on the fit window
};
Calibration calibrate(const BedData& bed, const RunSettings& settings);

// The closure file (calibration/closure_file.hpp) of the preferred law; every candidate, the
// local regressions and the preferred law's runnable continuum block go under "fits".
Json closure_json(const BedData& bed, const Calibration& cal, const Json& resolved_settings);
// A continuum block (continuum/CASE.md) for a candidate: the closure as a runnable case.
Json continuum_block(const continuum::ContinuumCase& spec);

// ---- stage 3: continuum ----
// The DEM's C_L at record k on the continuum cells of `spec`.
std::vector<double> bed_profile_on_cells(const BedData& bed, std::size_t record, const std::vector<double>& centres);
// Runs `spec` from the DEM profile at record `from` and records the DEM's later output times.
continuum::ContinuumResult predict(const continuum::ContinuumCase& spec, const BedData& bed, std::size_t from,
                                   std::size_t to);

// ---- stage 4: comparison ----
struct LawComparison {
  std::string name;
  std::vector<double> rms;             // C_L(z) RMS at every DEM record (free run from the start)
  std::vector<double> SI;              // predicted SI at every DEM record
  std::vector<double> c;               // predicted profiles [records][cells]
  double rms_last = 0.0;
  double si_rms = 0.0, si_max = 0.0;   // SI(t) error over all records
  double heldout_rms = 0.0;            // forecast from the DEM state at the end of the fit window
  double heldout_rms_free = 0.0;       // the free run over the same records
  double persistence_rms = 0.0;
  double skill = 0.0, skill_free = 0.0;
  double dSI_dem = 0.0, dSI_model = 0.0, dSI_error = 0.0;  // change over the held-out window
  bool bottom_peak = false;            // the predicted final profile has a large peak near the bottom
  double aic = 0.0;
};
struct Comparison {
  std::vector<double> z;               // continuum cell centres
  std::vector<double> dem_c;           // [records][cells]
  std::vector<double> dem_SI;
  bool dem_bottom_peak = false;
  std::vector<LawComparison> laws;
};
Comparison compare(const BedData& bed, const Calibration& cal);

// Whether a profile c(z) has a large-particle peak near the bottom: a local maximum in the lowest
// quarter standing 0.05 above the minimum between it and mid-height, with c rising again by 0.05
// somewhere above that minimum (so a monotone, inversely segregated profile is not a peak).
bool has_bottom_peak(const std::vector<double>& z, const std::vector<double>& c, double H);

void write_comparison_h5(const std::string& path, const BedData& bed, const Calibration& cal, const Comparison& cmp,
                         const Json& resolved_case, std::uint64_t seed);

// ---- stage 5: report ----
struct StageTime {
  std::string stage;
  double seconds = 0.0;
};
std::string report_markdown(const std::string& case_name, const DemStageReport& dem, const BedData& bed,
                            const Calibration& cal, const Comparison& cmp, const std::vector<StageTime>& times,
                            const std::vector<std::string>& plots);
Json summary_json(const BedData& bed, const Calibration& cal, const Comparison& cmp,
                  const std::vector<StageTime>& times);

}  // namespace granseg::app::pipeline
