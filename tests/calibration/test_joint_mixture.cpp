#include "calibration/joint_mixture.hpp"

#include "calibration/joint_fit.hpp"
#include "common/errors.hpp"

#include <gtest/gtest.h>

#include <functional>

namespace granseg::calibration {
namespace {

// A mixture that passes every check: 3 records on 3 bins of a 3 d bed (no run is made).
JointMixture valid_mixture(const std::string& name, double R) {
  JointMixture m;
  m.name = name;
  m.law = "kinematic";
  m.R = R;
  m.mass_ratio = 1.0;
  m.base.H = 3.0;
  m.observed.times = {0.0, 1.0, 2.0};
  m.observed.z = {0.5, 1.5, 2.5};
  m.observed.c.assign(9, 0.5);
  return m;
}

std::string refusal(std::vector<JointMixture> mixtures) {
  try {
    check_poolable(mixtures);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(JointMixture, PoolableMixturesPass) { EXPECT_EQ(refusal({valid_mixture("a", 1.5), valid_mixture("b", 2.0)}), ""); }

// Each way a set of mixtures cannot be pooled: one InputError naming the mixture and the reason,
// before any fit runs (fit_joint refuses the same way).
TEST(JointMixture, UnpoolableMixturesAreRefusedNamingTheMixtureAndTheReason) {
  struct Case {
    const char* what;
    std::function<void(JointMixture&)> spoil;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"another law", [](JointMixture& m) { m.law = std::string("shear_rate"); },
       "law 'shear_rate' differs from mixture 'a'"},
      {"unknown law", [](JointMixture& m) { m.law = std::string("kinematik"); }, "did you mean 'kinematic'"},
      {"no law", [](JointMixture& m) { m.law.clear(); }, "no segregation law"},
      {"wider cell", [](JointMixture& m) { m.geometry.width = 12.0; }, "scene geometry differs"},
      {"other shear", [](JointMixture& m) { m.geometry.wall_velocity = 1.0; }, "wall velocity 1 vs 2"},
      {"R = 1", [](JointMixture& m) { m.R = 1.0; }, "size ratio R = 1"},
      {"no M", [](JointMixture& m) { m.mass_ratio = 0.0; }, "mass ratio M = 0"},
      {"no data", [](JointMixture& m) { m.observed.c.clear(); }, "0 values for 3 records"},
      {"no times", [](JointMixture& m) { m.observed.times.clear(); }, "need at least 2 records"},
      {"window", [](JointMixture& m) { m.fit_records = 5; }, "fit window of 5 records"},
      {"start", [](JointMixture& m) { m.start = std::vector<double>{0.1}; }, "1 start values for the 2 parameters"},
      {"same name", [](JointMixture& m) { m.name = std::string("a"); }, "the name is given twice"},
  };
  for (const auto& c : cases) {
    std::vector<JointMixture> mixtures{valid_mixture("a", 1.5), valid_mixture("b", 2.0)};
    c.spoil(mixtures[1]);
    const std::string msg = refusal(mixtures);
    EXPECT_NE(msg.find("mixture '"), std::string::npos) << c.what << ": " << msg;
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.what << ": " << msg;
    if (c.spoil && std::string(c.what) != "same name") {
      EXPECT_NE(msg.find("mixture 'b'"), std::string::npos) << c.what << ": " << msg;
    }
    EXPECT_THROW(fit_joint(mixtures, JointModel::s_ln_R), InputError) << c.what;
  }
  EXPECT_NE(refusal({valid_mixture("a", 1.5)}).find("at least 2 mixtures"), std::string::npos);
}

TEST(JointMixture, ComesFromACalibrationCandidate) {
  Calibration cal;
  cal.fit_records = 2;
  Candidate cand;
  cand.name = "kinematic";
  cand.spec.H = 3.0;
  cand.values = {0.1, 0.3};
  cand.fit.identifiable = true;
  cal.candidates.push_back(cand);
  BedData bed;
  bed.R = 2.0;
  bed.times = {0.0, 1.0, 2.0};
  bed.z = {0.5, 1.5, 2.5};
  bed.c.assign(9, 0.5);
  dem::SceneConfig scene;
  scene.mixture.mass_ratio = 3.0;
  scene.box.width = 9.0;
  const JointMixture m = joint_mixture("R2_M3", "kinematic", bed, cal, scene);
  EXPECT_EQ(m.R, 2.0);
  EXPECT_EQ(m.mass_ratio, 3.0);
  EXPECT_EQ(m.geometry.width, 9.0);
  EXPECT_EQ(m.window_records(), 2u);
  ASSERT_TRUE(m.start.has_value());
  EXPECT_EQ((*m.start)[1], 0.3);
  EXPECT_EQ(m.observed.c.size(), 9u);
  try {
    joint_mixture("R2_M3", "shear_rate", bed, cal, scene);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mixture 'R2_M3': its calibration has no candidate 'shear_rate'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace granseg::calibration
