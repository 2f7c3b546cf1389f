#pragma once
// The chain behind `granseg run`, as a library: DEM (the case's `dem` block, one or more
// realisations) -> calibration on the early part of the run -> continuum prediction of the
// preferred law from the DEM's own first profile -> comparison of every candidate with the DEM
// -> a report folder (report.md, plots, every intermediate file), written under a temporary name
// and renamed into place only when everything succeeded. Every input (case blocks, plot script,
// interpreter) is checked before the DEM starts, so bad input costs nothing and leaves nothing
// behind. An interrupt (common/interrupt.hpp) stops the DEM at its next chunk, or the pipeline
// at the next stage; the run then fails and the temporary folder is removed. With
// report/realisations = N > 1 the DEM runs N times (realisation_plan) and the later stages use
// the ensemble mean (calibration/bed_ensemble.hpp).
#include "calibration/bed_calibration.hpp"
#include "calibration/comparison.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/dem_stage.hpp"
#include "calibration/report_settings.hpp"
#include "calibration/run_report.hpp"
#include "common/case_document.hpp"
#include "common/stopwatch.hpp"
#include "dem/output_config.hpp"
#include "dem/scene_config.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace granseg::calibration {

// The files of a report folder.
inline constexpr const char* closure_file_name = "closure.json";
inline constexpr const char* continuum_file_name = "continuum.h5";
inline constexpr const char* comparison_file_name = "comparison.h5";
inline constexpr const char* report_file_name = "report.md";
inline constexpr const char* summary_file_name = "summary.json";

// `text` into `path` (a file of the folder being written); RunError when it cannot be written.
void write_text_file(const std::filesystem::path& path, const std::string& text);

// The case as the pipeline reads it: every block checked, with the resolved case it stamps into
// its outputs (the dem and report blocks with their defaults).
struct PipelineCase {
  std::string name;
  std::uint64_t seed = 1;
  dem::SceneConfig scene;
  dem::DemOutputConfig dem_output;
  ReportSettings settings;
  Json resolved;
};
// `threads` > 0 overrides dem/threads (in the scene and in the resolved case).
PipelineCase read_pipeline_case(CaseDocument& doc, int threads = 0);

// One DEM realisation: its seed and its file in the report folder.
struct Realisation {
  std::uint64_t seed = 1;
  std::string file;
};
// Seeds seed, seed + 1, ...; files dem.h5, dem_2.h5, dem_3.h5, ...
std::vector<Realisation> realisation_plan(std::uint64_t seed, long count);

// Times the stages and names each on `log` as it starts ("granseg run: <stage>").
class StageClock {
 public:
  explicit StageClock(std::ostream* log) : log_(log) {}
  void start(const std::string& stage);
  void stop();
  const std::vector<StageTime>& times() const { return times_; }

 private:
  std::ostream* log_;
  std::string stage_;
  Stopwatch stopwatch_;
  std::vector<StageTime> times_;
};

// Everything the stages after the DEM produce, and the report reads.
struct Analysis {
  BedData bed;
  Calibration cal;
  Json closure;
  Comparison cmp;
  SteadyReport steady;
};
// The calibrate, continuum and compare stages on DEM outputs this run wrote (`dem_files`, in
// `folder`), writing closure.json, continuum.h5 and comparison.h5 there. A problem with the DEM
// files is the run's failure (RunError), not the user's input.
Analysis analyse_dem_outputs(const PipelineCase& pc, const std::filesystem::path& folder,
                             const std::vector<Realisation>& dem_files, StageClock& clock);

// The DEM stage and the stages after it into `folder` (a report folder being written), without
// the plots and the report text: what `granseg run` and `granseg study` share.
struct CaseStages {
  DemStageReport dem;
  Analysis analysis;
};
CaseStages run_case_stages(const PipelineCase& pc, const std::filesystem::path& folder, StageClock& clock);

// What the report folder's plots need; the caller runs the script (a subprocess).
struct PlotRequest {
  std::string python;
  std::filesystem::path script;
  std::filesystem::path folder;  // the report folder being written
};
// The plots plot_report.py draws, in the order report.md shows them.
std::vector<std::string> report_plots(bool with_steady);

struct PipelineRequest {
  std::filesystem::path target;               // the report folder; empty: report_<case name>
  int threads = 0;                            // > 0: overrides dem/threads
  std::filesystem::path default_plot_script;  // used when report/plot_script is empty
  // Draws the plots into the report folder; throws RunError when the script fails.
  std::function<void(const PlotRequest&)> plot;
};
// The whole chain; returns the report folder.
std::filesystem::path run_pipeline(CaseDocument& doc, const PipelineRequest& request);

}  // namespace granseg::calibration
