#pragma once
// The case's "report" block, read one way by `granseg run`, `granseg compare` and
// `granseg calibrate`: the calibration and comparison settings, and how the plots are made.
// Every key has a default, so an absent block reads as {}.
#include "calibration/bed_calibration.hpp"
#include "common/case_document.hpp"
#include "common/json_input.hpp"

#include <string>

namespace granseg::calibration {

// The interpreter `granseg run` plots with when the case names none.
inline constexpr const char* default_plot_python = "/usr/bin/python3";
// The largest report/realisations a case may ask for.
inline constexpr long max_realisations = 100;

struct ReportSettings {
  BedCalibrationSettings calibration;
  bool plots = true;
  std::string python = default_plot_python;
  std::string plot_script;  // empty: scripts/plot_report.py of the source tree
  // `granseg run`: DEM realisations with seeds seed, seed + 1, ... (dem.h5, dem_2.h5, ...),
  // calibrated and compared on their ensemble mean (calibration/bed_ensemble.hpp). calibrate and
  // compare accept the key and ignore it: they take the files they are given.
  long realisations = 1;
};

// Reads `block` (the block's JSON; {} for an absent block) at /report, every key checked;
// `resolved` receives the block with its defaults filled in (what the closure file records).
// Bad input: InputError naming the key, e.g. "/report/fit_fraction: ...".
ReportSettings read_report_settings(const Json& block, Json& resolved);
// The report block of a case document (an absent block reads as {}).
ReportSettings read_report_settings(const CaseDocument& doc, Json& resolved);

}  // namespace granseg::calibration
