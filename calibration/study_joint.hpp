#pragma once
// The study's joint fit: one segregation law pooled over every mixture of the study, with its
// velocity scale a function of R and of the composition (joint_fit.hpp's three models, compared by
// AIC and by leave-one-mixture-out scores), and the transfer between the two size ratios: fitted
// on the mixtures at one R, each model predicts those at the other.
//
// The law pooled is the one the most mixtures' calibrations prefer (ties: the earlier mixture's),
// unless the study names one. A joint fit that cannot run (one mixture, a law some calibration
// lacks, a pooling check that fails) is not the study's failure: the DEM runs behind it took an
// hour. It is reported as skipped, with the reason.
#include "calibration/bed_calibration.hpp"
#include "calibration/joint_fit.hpp"
#include "common/json_input.hpp"
#include "dem/scene_config.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

// One mixture as the study calibrated it; the pointers stay owned by the caller.
struct CalibratedMixture {
  std::string name;
  const BedData* bed = nullptr;
  const Calibration* cal = nullptr;
  const dem::SceneConfig* scene = nullptr;
};

struct StudyJoint {
  std::string law;
  std::string skipped;  // why no joint fit ran (empty: it ran)
  std::vector<JointFit> models;
  std::vector<JointTransfer> transfers;  // R_a -> R_b for each model, each way; empty with one R
  // {"law", "models": [...], "transfer": [...]} or {"law", "skipped"}; no NaN.
  Json to_json() const;
};

// The law pooled: `requested` when given, else the most preferred (see above). Empty without mixtures.
std::string pooled_law(const std::vector<CalibratedMixture>& mixtures, const std::string& requested);

// The joint models and the transfers of `law` over `mixtures`.
StudyJoint study_joint_fit(const std::vector<CalibratedMixture>& mixtures, const std::string& law,
                           const JointFitSettings& settings = {});

}  // namespace granseg::calibration
