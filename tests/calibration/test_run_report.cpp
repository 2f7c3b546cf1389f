// The physics report.md states comes from the code that applies it: the bottom-peak criterion
// is has_bottom_peak's, the kinematic law and its parameter are the law table's, and the
// published diffusivity is the continuum term table's default of A.
#include "calibration/comparison.hpp"
#include "calibration/default_diffusivity.hpp"
#include "calibration/run_report.hpp"
#include "calibration/segregation_laws.hpp"
#include "continuum/terms.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace granseg::calibration {
namespace {

// A bed of height 10 on 20 cells: a bottom peak of `height` above a flat 0.5, and the top layer
// as high again (so only the peak's height decides).
bool peak_found(double height) {
  std::vector<double> z, c;
  for (int i = 0; i < 20; ++i) {
    z.push_back(0.25 + 0.5 * i);
    c.push_back(i == 0 || i >= 18 ? 0.5 + height : 0.5);
  }
  return has_bottom_peak(z, c, 10.0);
}

TEST(RunReport, ThePeakRiseItStatesIsTheOneHasBottomPeakApplies) {
  EXPECT_TRUE(peak_found(bottom_peak_rise * 1.02));
  EXPECT_FALSE(peak_found(bottom_peak_rise * 0.98));
}

TEST(RunReport, TheKinematicLawItDiscussesIsInTheLawTable) {
  const SegregationLaw& law = find_segregation_law(kinematic_law_name, "/report/candidates/0");
  bool has_kappa = false;
  for (const auto& p : law.parameters) has_kappa = has_kappa || std::string(p.name) == kinematic_law_kappa;
  EXPECT_TRUE(has_kappa) << "the kinematic law has no parameter " << kinematic_law_kappa;
}

TEST(RunReport, ThePublishedDiffusivityIsTheContinuumDefault) {
  const auto& term = continuum::find_diffusion_term(shear_rate_diffusion_term, "/continuum/diffusion/term");
  ASSERT_FALSE(term.parameters.empty());
  EXPECT_STREQ(term.parameters.front().name, shear_rate_diffusivity);
  ASSERT_NE(term.parameters.front().default_value, nullptr);
  EXPECT_EQ(default_shear_rate_diffusivity(), term.parameters.front().default_value(1.0, 1.5));
  // The text the closure file and report.md have always carried.
  EXPECT_EQ(default_shear_rate_diffusivity_text(), "A = 0.042");
}

}  // namespace
}  // namespace granseg::calibration
