#pragma once
// Closures from the bed data of a granseg DEM output (dem_profiles.hpp), on the fit window (the
// first part of the run): kinematics and diffusion from their fits, and each candidate
// segregation law fitted twice: by local regression of omega_L on the law (a start value and a
// plot), and by the inverse fit that matters, in which the continuum, started from the DEM's own
// first profile with the fitted kinematics, is matched to the DEM's C_L(z, t) over the fit window
// (inverse_fit.hpp, the laws of segregation_laws.hpp). The preferred law has the smallest AIC
// among the identifiable inverse fits. This is what `granseg run` and `granseg calibrate` on a
// granseg HDF5 file share; closure_json() turns it into the closure file.
#include "calibration/dem_profiles.hpp"
#include "calibration/inverse_fit.hpp"
#include "calibration/kinematics_fit.hpp"
#include "calibration/least_squares.hpp"
#include "calibration/prediction.hpp"
#include "common/h5file.hpp"
#include "common/json_input.hpp"
#include "continuum/case.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

// The calibration and comparison keys of a case's "report" block (all have defaults).
struct BedCalibrationSettings {
  double fit_fraction = 0.5;  // the fit window is the first fraction of the DEM's shear time
  long cells = 100;           // continuum cells over the bed
  double rtol = 1e-6, atol = 1e-10;
  double bed_threshold = 0.5;           // bed edges: where the mean solid fraction crosses this share of its peak
  std::vector<std::string> candidates;  // subset of segregation_law_names(), default all
  // Whether the composition-dependent diffusion laws (D *= 1 - beta c) compete in the MSD fits'
  // selection. Off by default: on the 8 d ladder they made the law average's steady prediction
  // worse in 7 of 36 case-fractions and better in 5 (bench/steady/results/README.md).
  bool diffusion_composition = false;
  // The inverse fit's Jacobian: "sensitivities" (CVODES forward sensitivities) or
  // "finite_differences" (central differences of whole runs).
  InverseFitSettings::Gradients gradients = InverseFitSettings::Gradients::sensitivities;
};
// Reads those keys; leaves the reader unfinished (the app reads its own keys of the block).
BedCalibrationSettings parse_bed_calibration_settings(const JsonReader& report);

// One law fitted to data, with the data, for the report and its plot.
struct PlottedFit {
  std::string name;  // e.g. "velocity", "omega_L_shear_rate"
  std::string title;
  std::string x_label, y_label;
  bool log_x = false;
  std::vector<double> x, y, model;
  FitResult fit;
};

struct Candidate {
  std::string name;
  FitResult fit;                  // inverse fit on the fit window
  continuum::ContinuumCase spec;  // with the fitted parameters (time span: the whole run)
  std::vector<double> values;     // the parameter values spec runs with (the start values when the fit failed)
  std::string terms;              // human-readable law
};

struct Calibration {
  std::size_t fit_records = 0;  // DEM records 0..fit_records-1 form the fit window
  double fit_end_time = 0.0;
  KinematicsFit kinematics;
  DiffusionLawFits diffusion;
  std::string diffusion_law;                 // the law used in every candidate
  std::vector<double> diffusion_parameters;  // its parameters, in the term table's order
  bool diffusion_from_default = false;       // the MSD fit was not identifiable; the published A is used
  std::vector<PlottedFit> plotted_fits;      // kinematic, diffusion and local fits with their data, for the plots
  std::vector<Candidate> candidates;
  std::string preferred;  // smallest AIC on the fit window
  // The candidate of this law name, or nullptr.
  const Candidate* candidate(const std::string& law) const;
};

// The number of records [0, n) of the fit window: those up to the first fit_fraction of the
// time span, at least 2 and leaving at least one held-out record.
std::size_t fit_window_records(const std::vector<double>& times, double fit_fraction);

Calibration calibrate(const BedData& bed, const BedCalibrationSettings& settings);

// The inverse fits' reported errors come from the residuals of one data set, taken as
// independent; single realisations of one case differ by many of them (the default case's S
// from 0.054 to 0.085, each +- 0.0006). With 3 or more realisations in bed.member_c, every
// identifiable candidate is refitted on the mean of the other N-1 (kinematics and diffusion held
// at the ensemble's: `base` is the candidates' case without their terms; each refit starts from
// the ensemble's values), and each parameter gets the delete-one jackknife error of those refits
// (FittedParameter::realisation_error, "realisation_standard_error" in the closure file). A
// refit that fails leaves its candidate without it. calibrate() calls it.
void add_realisation_errors(const continuum::ContinuumCase& base, const BedData& bed,
                            const BedCalibrationSettings& settings, Calibration& cal);

// The candidates as the comparison runs them.
std::vector<PredictionCandidate> prediction_candidates(const Calibration& cal);

// The closure file (closure_file.hpp) of the preferred law; every candidate (with the values its
// prediction runs with), the local regressions, the fit window, the bed and the preferred law's
// runnable continuum block go under "fits".
Json closure_json(const BedData& bed, const Calibration& cal, const Json& resolved_settings);
// A table covering [0, H] exactly (the continuum requires it) from values on heights zs, clamped
// to [lo, hi]: how a fitted kinematic profile becomes a continuum input table.
continuum::Table bed_table(const std::vector<double>& zs, const std::vector<double>& vs, double H, double lo,
                           double hi);
// A continuum block (continuum/CASE.md) for a candidate: the closure as a runnable case.
Json continuum_block(const continuum::ContinuumCase& spec);

// The local fits with their data under /fits/<name>/{x,y,model} (for the report's plots).
void write_plotted_fits(H5File& file, const std::vector<PlottedFit>& fits);

}  // namespace granseg::calibration
