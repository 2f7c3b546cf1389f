#include "calibration/study_joint.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace granseg::calibration {

namespace {

// The mixtures grouped by size ratio (to 1e-9 relative), in the order the ratios first appear.
std::vector<std::vector<JointMixture>> by_size_ratio(const std::vector<JointMixture>& mixtures) {
  std::vector<std::vector<JointMixture>> groups;
  for (const JointMixture& m : mixtures) {
    auto same_R = [&](const std::vector<JointMixture>& g) { return same_ratio(g.front().R, m.R); };
    const auto it = std::find_if(groups.begin(), groups.end(), same_R);
    if (it == groups.end())
      groups.push_back({m});
    else
      it->push_back(m);
  }
  return groups;
}

}  // namespace

std::string pooled_law(const std::vector<CalibratedMixture>& mixtures, const std::string& requested) {
  if (!requested.empty() || mixtures.empty()) return requested;
  std::map<std::string, int> votes;
  for (const auto& m : mixtures) ++votes[m.cal->preferred];
  std::string best;
  int most = 0;
  for (const auto& m : mixtures)  // in mixture order, so that a tie goes to the earlier mixture
    if (votes[m.cal->preferred] > most) most = votes[m.cal->preferred], best = m.cal->preferred;
  return best;
}

StudyJoint study_joint_fit(const std::vector<CalibratedMixture>& mixtures, const std::string& law,
                           const JointFitSettings& settings) {
  StudyJoint out;
  out.law = law;
  if (mixtures.size() < 2) {
    out.skipped = "a joint fit needs at least 2 mixtures; this study has " + std::to_string(mixtures.size());
    return out;
  }
  try {
    std::vector<JointMixture> pooled;
    for (const auto& m : mixtures) pooled.push_back(joint_mixture(m.name, law, *m.bed, *m.cal, *m.scene));
    out.models = fit_joint_models(pooled, settings);
    const auto groups = by_size_ratio(pooled);
    if (groups.size() == 2) {
      JointFitSettings transfer_settings = settings;
      transfer_settings.held_out = false;
      for (int way = 0; way < 2; ++way)
        for (JointModel model : joint_models())
          out.transfers.push_back(transfer_joint(groups[way], groups[1 - way], model, transfer_settings));
    }
  } catch (const std::runtime_error& e) {  // InputError (a pooling check) or RunError (a solver)
    out.models.clear();
    out.transfers.clear();
    out.skipped = e.what();
  }
  return out;
}

Json StudyJoint::to_json() const {
  Json out{{"law", law}};
  if (!skipped.empty()) {
    out["skipped"] = skipped;
    return out;
  }
  out["models"] = Json::array();
  for (const auto& m : models) out["models"].push_back(m.to_json());
  out["transfer"] = Json::array();
  for (const auto& t : transfers) out["transfer"].push_back(t.to_json());
  return out;
}

}  // namespace granseg::calibration
