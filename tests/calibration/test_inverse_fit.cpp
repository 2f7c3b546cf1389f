#include "calibration/inverse_fit.hpp"

#include "calibration/held_out.hpp"
#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "shear_band_bed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::calibration {
namespace {

// The shear band over a 25 d bed under a load of 10, 40 cells, c_mean = 0.5 (the default), solved
// tightly so that the synthetic data's own error is far below the noise.
continuum::ContinuumCase base_case() {
  continuum::ContinuumCase spec = testing::shear_band_bed(25.0, 40, 10.0);
  spec.solver.rtol = 1e-7;
  spec.solver.atol = 1e-10;
  return spec;
}

// C_L(z,t) from the continuum at known parameters, sampled on 25 bins at `records` times from a
// mixed start with a small ripple (as a DEM start has), plus Gaussian noise.
ObservedProfiles synthetic_data(const SegregationLaw& law, const std::vector<double>& truth, std::size_t records,
                                double noise_level, unsigned seed) {
  ObservedProfiles data;
  for (std::size_t b = 0; b < 25; ++b) data.z.push_back(0.5 + static_cast<double>(b));
  for (std::size_t k = 0; k < records; ++k) data.times.push_back(400.0 * static_cast<double>(k) / (records - 1));
  data.c.assign(records * 25, 0.0);
  for (std::size_t b = 0; b < 25; ++b) data.c[b] = 0.5 + 0.05 * std::sin(data.z[b]);
  const auto clean = predict_observed(law.continuum_case(base_case(), truth), data, records - 1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_level);
  for (std::size_t i = 25; i < data.c.size(); ++i) data.c[i] = std::clamp(clean[i] + noise(rng), 0.0, 1.0);
  return data;
}

// The equal cells of [0, H] whose centres are the observed bins.
continuum::Grid bins_as_cells(const ObservedProfiles& data, double H) {
  continuum::GridSpec spec;
  spec.cells = static_cast<long>(data.bins());
  return continuum::make_grid(spec, H);
}

// Rows [records][bins] on those cells from record `from` on, as the forecast the held-out scores take.
continuum::ContinuumResult as_forecast(const continuum::Grid& grid, const ObservedProfiles& data,
                                       const std::vector<double>& rows, std::size_t from) {
  continuum::ContinuumResult r;
  r.z = grid.centres;
  for (std::size_t k = from; k < data.records(); ++k) {
    r.times.push_back(data.times[k] - data.times[from]);
    r.profiles.insert(r.profiles.end(), rows.begin() + k * data.bins(), rows.begin() + (k + 1) * data.bins());
    r.SI.push_back(continuum::segregation_index(grid, rows.data() + k * data.bins()).SI);
  }
  return r;
}

TEST(InverseFit, RecoversTheShearRateLawWithinThreeErrorsAndErrorsShrinkWithData) {
  const auto& law = find_segregation_law("shear_rate", "/");
  const std::vector<double> truth{0.12};
  InverseFitSettings settings;
  settings.start = std::vector<double>{0.05};
  const InverseFit small = fit_inverse(base_case(), synthetic_data(law, truth, 6, 0.01, 1), law, settings);
  const InverseFit large = fit_inverse(base_case(), synthetic_data(law, truth, 21, 0.01, 2), law, settings);
  for (const auto* fit : {&small, &large}) {
    ASSERT_TRUE(fit->fit.identifiable) << fit->fit.reason;
    EXPECT_NEAR(fit->fit.value("S"), 0.12, 3 * fit->fit.error("S"));
    EXPECT_NEAR(fit->rms, 0.01, 0.002);  // the residual is the noise
  }
  EXPECT_LT(large.fit.error("S"), 0.75 * small.fit.error("S"));
}

TEST(InverseFit, RecoversTheKinematicLawsTwoParameters) {
  const auto& law = find_segregation_law("kinematic", "/");
  const std::vector<double> truth{0.1, 0.25};
  InverseFitSettings settings;
  settings.start = std::vector<double>{0.06, 0.15};
  const InverseFit fit = fit_inverse(base_case(), synthetic_data(law, truth, 21, 0.005, 3), law, settings);
  ASSERT_TRUE(fit.fit.identifiable) << fit.fit.reason;
  EXPECT_NEAR(fit.fit.value("S"), 0.1, 3 * fit.fit.error("S"));
  EXPECT_NEAR(fit.fit.value("kappa"), 0.25, 3 * fit.fit.error("kappa"));
  EXPECT_EQ(fit.fit.covariance.size(), 4u);
}

TEST(InverseFit, AicPrefersTheTrueLawAndHeldOutSkillBeatsPersistence) {
  const auto& truth_law = find_segregation_law("kinematic", "/");
  const auto data = synthetic_data(truth_law, {0.1, 0.3}, 21, 0.005, 4);
  InverseFitSettings settings;
  settings.fit_records = 11;  // fit on the first half, predict the rest
  settings.start = std::vector<double>{0.06, 0.2};
  const InverseFit kin = fit_inverse(base_case(), data, truth_law, settings);
  settings.start = std::vector<double>{0.06};
  const auto& shear_law = find_segregation_law("shear_rate", "/");
  const InverseFit shear = fit_inverse(base_case(), data, shear_law, settings);
  ASSERT_TRUE(kin.fit.identifiable) << kin.fit.reason;
  EXPECT_LT(kin.fit.aic, shear.fit.aic - 10.0);
  const auto predicted = predict_observed(truth_law.continuum_case(base_case(), kin.values), data, data.records() - 1);
  // Held out: records 11.. against the fit-window end, record 10.
  const continuum::Grid grid = bins_as_cells(data, 25.0);
  const HeldOutScores score =
      held_out_scores(held_out_target(grid, data.times, data.c, 10), as_forecast(grid, data, predicted, 10));
  EXPECT_GT(score.skill, 0.0);
  EXPECT_LT(score.forecast_rms, 0.0075);  // about the noise
  EXPECT_LT(score.dSI_error, 0.1);        // 0.047 measured (trends; the endpoints gave 0.03)
}

// The Jacobian from CVODES sensitivities (the default) and from central differences of whole runs
// lead to the same optimum and the same standard errors (the covariance is (J^T J)^-1 s^2, so
// this compares the two Jacobians), for laws with positive, any-sign and unit-interval parameters.
TEST(InverseFit, SensitivityAndDifferenceGradientsAgree) {
  struct Case {
    const char* law;
    std::vector<double> truth, start;
  };
  for (const Case& c : {Case{"kinematic_asymmetric", {0.1, 0.25, 0.3}, {0.07, 0.2, 0.2}},
                        Case{"shear_rate_temperature", {0.1, -0.03}, {0.08, 0.0}}}) {
    const auto& law = find_segregation_law(c.law, "/");
    const auto data = synthetic_data(law, c.truth, 21, 0.005, 6);
    // Tight tolerances, so that the difference steps (30 sqrt(rtol) in the fit variable) are
    // small enough for the differences to be the accurate reference.
    continuum::ContinuumCase base = base_case();
    base.solver.rtol = 1e-10;
    base.solver.atol = 1e-13;
    InverseFitSettings settings;
    settings.start = c.start;
    ASSERT_EQ(settings.gradients, InverseFitSettings::Gradients::sensitivities);
    const InverseFit sens = fit_inverse(base, data, law, settings);
    settings.gradients = InverseFitSettings::Gradients::finite_differences;
    const InverseFit diff = fit_inverse(base, data, law, settings);
    ASSERT_TRUE(sens.fit.identifiable) << c.law << ": " << sens.fit.reason;
    ASSERT_TRUE(diff.fit.identifiable) << c.law << ": " << diff.fit.reason;
    for (std::size_t k = 0; k < law.parameters.size(); ++k) {
      const std::string name = law.parameters[k].name;
      // The two gradients differ by the differences' O(step^2) and the fits' stopping test:
      // values within 6e-5 and errors within 2.5e-5 of an error measured.
      EXPECT_NEAR(sens.fit.value(name), diff.fit.value(name), 3e-4 * diff.fit.error(name)) << c.law << " " << name;
      EXPECT_NEAR(sens.fit.error(name), diff.fit.error(name), 1e-4 * diff.fit.error(name)) << c.law << " " << name;
      EXPECT_NEAR(sens.fit.value(name), c.truth[k], 3 * sens.fit.error(name)) << c.law << " " << name;
    }
  }
}

TEST(InverseFit, DataWithoutSegregationSignalIsNotIdentifiable) {
  // A uniform mixture under uniform shear does not segregate in the bulk; with rough noise
  // and only the start plus one early record the law's scale is not determined.
  const auto& law = find_segregation_law("shear_rate", "/");
  ObservedProfiles data;
  for (std::size_t b = 0; b < 10; ++b) data.z.push_back(1.25 + 2.5 * static_cast<double>(b));
  data.times = {0.0, 1e-3};
  data.c.assign(20, 0.5);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (std::size_t i = 10; i < 20; ++i) data.c[i] = 0.5 + noise(rng);
  InverseFitSettings settings;
  settings.start = std::vector<double>{0.1};
  const InverseFit fit = fit_inverse(base_case(), data, law, settings);
  EXPECT_FALSE(fit.fit.identifiable);
  EXPECT_FALSE(fit.fit.reason.empty());
}

TEST(InverseFit, BadObservationsAreInputErrors) {
  ObservedProfiles data;
  data.z = {1, 2};
  data.times = {0, 1};
  data.c = {0.5, 0.5, 0.5};
  EXPECT_THROW(check_observed(data, 25.0), InputError);
  data.c = {0.5, 0.5, 0.5, 1.5};
  EXPECT_THROW(check_observed(data, 25.0), InputError);
  data.c = {0.5, 0.5, 0.5, 0.5};
  data.times = {1, 1};
  EXPECT_THROW(check_observed(data, 25.0), InputError);
}

TEST(HeldOut, PersistenceScoresZeroSkillAndSIIsAntisymmetric) {
  ObservedProfiles data;
  data.z = {0.5, 1.5, 2.5, 3.5};
  data.times = {0, 1, 2};
  data.c = {0.2, 0.4, 0.6, 0.8, 0.3, 0.4, 0.6, 0.7, 0.4, 0.5, 0.5, 0.6};
  // Predicting persistence from record 1 gives skill 0 exactly.
  std::vector<double> persistence = data.c;
  for (std::size_t b = 0; b < 4; ++b) persistence[8 + b] = data.c[4 + b];
  const continuum::Grid grid = bins_as_cells(data, 4.0);
  const HeldOutScores s =
      held_out_scores(held_out_target(grid, data.times, data.c, 1), as_forecast(grid, data, persistence, 1));
  EXPECT_NEAR(s.skill, 0.0, 1e-14);
  EXPECT_NEAR(s.dSI_model, 0.0, 1e-14);
  const double si = continuum::segregation_index(grid, data.c.data()).SI;
  std::vector<double> flipped{0.8, 0.6, 0.4, 0.2};
  EXPECT_GT(si, 0.0);  // large on top
  EXPECT_NEAR(continuum::segregation_index(grid, flipped.data()).SI, -si, 1e-14);
}

}  // namespace
}  // namespace granseg::calibration
