#pragma once
// The study folder's top-level outputs (calibration/study.hpp):
//   report.md   the paper's statements mixture by mixture (paper, predicted +- band half-width,
//               distance from the paper's range, within the stated tolerances or not), the
//               counts against issue 14's goal (every feature within 0.1 for at least 5 of the
//               6 mixtures), the trend table, and what the study changed in each case;
//   study.json  the same numbers, with the provenance, the settings and each mixture's record;
//   study.h5    per mixture /study/<name>/{z, c, band, dx, SI, COM_L, COM_S, cl_map} and scalars
//               {SI, SI_band, dx95, size_ratio, mass_ratio}, the y-z maps /study/yz/<name>/...,
//               for the figures; stamped with the study's settings and every mixture's
//               calibration case as its resolved case.
// Formats: docs/study.md.
#include "calibration/study.hpp"
#include "common/json_input.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

// The figures scripts/plot_study.py draws, in the order report.md shows them (the y-z maps only
// when some mixture has them).
std::vector<std::string> study_plots(const StudyOutcome& outcome);

std::string study_markdown(const StudyOutcome& outcome, const std::vector<std::string>& plots);

Json study_json(const StudyOutcome& outcome);

void write_study_h5(const std::string& path, const StudyOutcome& outcome);

}  // namespace granseg::calibration
