#pragma once
// The last stage of `granseg run`: report.md (the steady comparison as its headline, fitted
// parameters with errors and units, the comparison per candidate law, the bottom-peak verdict,
// stage wall times) and summary.json (the same numbers for scripts such as
// bench/pipeline/accuracy.sh). The physics the text names (the published diffusivity, the peak
// criterion, the law names) comes from named constants checked against the code that uses them
// (tests/calibration/test_run_report.cpp), not retyped literals; the steady numbers and what each
// band holds come from the SteadyComparison (tests/calibration/test_run_report_steady.cpp).
#include "calibration/bed_calibration.hpp"
#include "calibration/comparison.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/dem_stage.hpp"
#include "calibration/dem_steady_state.hpp"
#include "calibration/profile_peak.hpp"
#include "calibration/steady_comparison.hpp"
#include "common/json_input.hpp"

#include <optional>
#include <string>
#include <vector>

namespace granseg::calibration {

// The candidate whose bottom-peak verdict the report discusses (the inverse, Jing et al. term),
// and its parameter; both are names of calibration/segregation_laws.cpp's table (tested).
inline constexpr const char* kinematic_law_name = "kinematic";
inline constexpr const char* kinematic_law_kappa = "kappa";
// The local regressions (Calibration::laws) of the segregation velocity start with this name.
inline constexpr const char* local_segregation_prefix = "omega_L";

struct StageTime {
  std::string stage;
  double seconds = 0.0;
};

// The steady-state part of a run: the DEM's own verdict, and the comparison when it is steady.
struct SteadyReport {
  DemSteadyState dem;
  std::optional<SteadyComparison> comparison;
  std::string not_compared;  // why there is no comparison (the DEM's verdict), when there is none
};

// report.md's steady section: the DEM's verdict and, when compared, what each band holds and the
// table of the DEM, the preferred law, the law average and the other candidates (steady RMS, SI
// error, bottom minimum, peak, both bands' coverage and half-width, dx_95).
std::string steady_markdown(const SteadyReport& steady, const std::string& preferred);
std::string report_markdown(const std::string& case_name, const DemStageReport& dem, const BedData& bed,
                            const Calibration& cal, const Comparison& cmp, const SteadyReport& steady,
                            const std::vector<StageTime>& times, const std::vector<std::string>& plots);
Json summary_json(const BedData& bed, const Calibration& cal, const Comparison& cmp, const SteadyReport& steady,
                  const std::vector<StageTime>& times);

}  // namespace granseg::calibration
