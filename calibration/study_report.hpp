#pragma once
// The study folder's top-level outputs (calibration/study.hpp):
//   report.md   the paper's statements mixture by mixture (paper, predicted +- band half-width,
//               distance from the paper's range, within the stated tolerances or not), the
//               counts against issue 14's goal (every feature within 0.1 for at least 5 of the
//               6 mixtures), the trend table, and what the study changed in each case;
//   study.json  the same numbers, with the provenance, the settings and each mixture's record;
//   study.h5    per mixture /study/<name>/{z, c, band, dx, SI, COM_L, COM_S} and scalars
//               {SI, SI_band, dx95, size_ratio, mass_ratio}, for the figures; stamped with the
//               study's settings and every mixture's calibration case as its resolved case.
// Formats: docs/study.md.
#include "calibration/study.hpp"
#include "common/json_input.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

std::string study_markdown(const std::vector<MixturePrediction>& predictions, const std::vector<TrendCheck>& trends,
                           const StudySettings& settings);

Json study_json(const std::vector<MixturePrediction>& predictions, const std::vector<TrendCheck>& trends,
                const StudySettings& settings);

void write_study_h5(const std::string& path, const std::vector<MixturePrediction>& predictions,
                    const StudySettings& settings);

}  // namespace granseg::calibration
