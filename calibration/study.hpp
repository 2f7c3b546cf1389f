#pragma once
// `granseg study`: the seed paper's mixtures predicted from short DEM runs, held against the paper.
//
// For every mixture (study_case.hpp): its calibration DEM run, the calibration and comparison of
// `granseg run` on it (a full report folder per mixture), then the prediction for the paper's
// cell and runs from the fitted closure:
//   - the steady profile: every identifiable candidate law in steady mode at the mixture's mean
//     concentration, and their equal-weight average, with the whole band (parameter covariance and
//     law-choice spread, steady_band.hpp; no kinematic drift, since no run here reaches steady
//     state in the paper's cell);
//   - SI(dx), COM_L(dx) and COM_S(dx) from the paper's inverse start to prediction_shear, each law's
//     transient on a log dx axis, averaged over the laws, and the average's dx_95;
//   - the paper's statements on the steady profile (paper_features.hpp) read off the law average
//     and its band.
// Then the paper's trends: final SI and dx_95 ordered over M at each R and over R at each M.
// The study folder (DIR/report.md, DIR/study.json, DIR/study.h5, DIR/<mixture>/...) is written
// under a temporary name and renamed into place when everything succeeded; every case is checked
// before the first DEM run starts.
#include "calibration/paper_features.hpp"
#include "calibration/pipeline.hpp"
#include "calibration/study_case.hpp"
#include "calibration/study_horizontal.hpp"
#include "calibration/study_joint.hpp"

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace granseg::calibration {

struct MixturePrediction {
  StudyMixture mixture;
  std::string preferred;             // the closure's preferred law
  std::vector<std::string> members;  // the laws averaged
  std::vector<double> z, c, band;    // steady law average and its whole band (2 sigma), per cell
  double SI = 0.0, SI_band = 0.0;
  std::vector<double> dx, SI_series, COM_L, COM_S;  // the transient from the inverse start
  std::vector<double> cl_map;                       // its C_L, [dx.size()][z.size()] row-major
  double dx95 = 0.0;
  std::vector<MeasuredFeature> features;
  MixtureHorizontal horizontal;  // the y-z map and wall enrichment of the calibration DEM run
};

// The paper's trend statements checked on the predictions: "higher M and R segregate faster and
// reach a higher SI". One row per ordered pair of mixtures that differ in one ratio only.
struct TrendCheck {
  std::string quantity;       // "final SI" or "dx_95"
  std::string lower, higher;  // the mixtures, lower M (or R) first
  double lower_value = 0.0, higher_value = 0.0;
  bool as_paper = false;  // SI rises, dx_95 falls
};
std::vector<TrendCheck> paper_trends(const std::vector<MixturePrediction>& predictions);

// The steady and transient prediction of one mixture from its calibration (an Analysis of the
// pipeline on its calibration run).
MixturePrediction predict_mixture(const StudyMixture& mixture, const PipelineCase& pc, const Analysis& analysis,
                                  const StudySettings& settings);

// Everything the study folder's top-level files hold (study_report.hpp).
struct StudyOutcome {
  StudySettings settings;
  std::vector<MixturePrediction> predictions;
  std::vector<TrendCheck> trends;
  StudyJoint joint;
};

struct StudyRequest {
  std::vector<std::string> case_paths;
  // Existing granseg DEM files, one per case in the same order, used instead of the calibration
  // runs (e.g. from an earlier study, or a longer run of the same scene); empty: the study runs them.
  std::vector<std::string> dem_files;
  std::string joint_law;         // the law the joint fit pools; empty: the most preferred
  std::filesystem::path output;  // the study folder
  StudySettings settings;
  int threads = 0;  // > 0: overrides dem/threads
  // Draws the figures into the study folder being written (folder = it, script and python as
  // given); throws RunError when the script fails. Unset: no figures.
  std::filesystem::path plot_script;
  std::function<void(const PlotRequest&)> plot;
};

// The whole study; returns the study folder.
std::filesystem::path run_study(const StudyRequest& request);

}  // namespace granseg::calibration
