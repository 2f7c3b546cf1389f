#include "calibration/realisation_spread.hpp"

#include "calibration/bed_calibration.hpp"
#include "calibration/comparison.hpp"
#include "calibration/inverse_fit.hpp"
#include "calibration/jackknife.hpp"
#include "calibration/segregation_laws.hpp"
#include "calibration/trend_statistics.hpp"
#include "continuum/model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace granseg::calibration {
namespace {

constexpr std::size_t bins = 25, records = 11, fit_records = 6;
constexpr double H = 25.0;

// A shear band over a 25 d bed on 25 cells of width 1 whose centres are the DEM bins, so that
// the comparison's interpolation onto the cells is the identity.
PredictionCandidate shear_law() {
  continuum::ContinuumCase spec;
  spec.H = H;
  spec.R = 1.5;
  spec.c_mean = 0.5;
  spec.grid.cells = bins;
  continuum::ShearRateSpec shear;
  shear.gamma0 = 0.5;
  shear.length = 3.0;
  shear.floor = 1e-3;
  spec.kinematics.shear_rate = shear;
  spec.segregation = {{"shear_rate", {0.05}}};
  spec.diffusion = {"shear_rate", {0.042}};
  spec.solver.rtol = 1e-8;
  spec.solver.atol = 1e-12;
  return {"shear_rate", spec, 0.0};
}

// Realisation m of a slowly segregating bed: a common trend plus the member's own trend and
// record-to-record scatter, both along cosine/sine modes that sum to zero over the cells, so every
// member holds the same mass of large grains (and SI is linear in the members).
std::vector<double> member_history(std::size_t m, double spread) {
  std::vector<double> c(records * bins);
  for (std::size_t k = 0; k < records; ++k) {
    const double t = 10.0 * static_cast<double>(k);
    const double own_rate = spread * std::sin(1.7 * static_cast<double>(m) + 0.3);
    const double scatter = spread * std::cos(2.3 * static_cast<double>(m * records + k));
    for (std::size_t i = 0; i < bins; ++i) {
      const double z = 0.5 + static_cast<double>(i);
      const double mode1 = std::cos(2 * std::numbers::pi * z / H), mode2 = std::sin(4 * std::numbers::pi * z / H);
      c[k * bins + i] =
          0.5 + 0.04 * std::sin(z) - 2e-4 * t * mode1 + 1e-4 * own_rate * t * mode1 + 0.01 * scatter * mode2;
    }
  }
  return c;
}

BedData ensemble(std::size_t members, double spread) {
  BedData bed;
  bed.source = "synthetic ensemble";
  bed.H = H;
  for (std::size_t i = 0; i < bins; ++i) bed.z.push_back(0.5 + static_cast<double>(i));
  for (std::size_t k = 0; k < records; ++k) bed.times.push_back(10.0 * static_cast<double>(k));
  bed.c.assign(records * bins, 0.0);
  for (std::size_t m = 0; m < members; ++m) {
    bed.member_c.push_back(member_history(m, spread));
    for (std::size_t v = 0; v < bed.c.size(); ++v) bed.c[v] += bed.member_c.back()[v] / static_cast<double>(members);
  }
  return bed;
}

TEST(RealisationSpread, JackknifeOfAMeanIsTheClassicalStandardError) {
  const std::vector<double> x{1.0, 4.0, 2.0, 8.0, 5.0};
  const double N = static_cast<double>(x.size());
  double mean = 0.0, ss = 0.0;
  for (double v : x) mean += v / N;
  for (double v : x) ss += (v - mean) * (v - mean);
  std::vector<double> leave_one_out;
  for (double v : x) leave_one_out.push_back((N * mean - v) / (N - 1));
  EXPECT_NEAR(jackknife_standard_error(leave_one_out), std::sqrt(ss / (N - 1) / N), 1e-12);
  EXPECT_TRUE(std::isnan(jackknife_standard_error({1.0})));
}

TEST(RealisationSpread, TheDemTrendErrorIsTheStandardErrorOfTheMembersTrends) {
  const std::size_t members = 5;
  const BedData bed = ensemble(members, 1.0);
  const Comparison cmp = compare_predictions(bed, {shear_law()}, fit_records);
  ASSERT_EQ(cmp.realisations, members);
  const continuum::Grid grid = continuum::make_grid(shear_law().spec.grid, H);
  const std::vector<double> held_times(bed.times.begin() + fit_records - 1, bed.times.end());
  std::vector<double> trends;
  for (const auto& c : bed.member_c) {
    std::vector<double> SI;
    for (std::size_t k = fit_records - 1; k < records; ++k)
      SI.push_back(continuum::segregation_index(grid, c.data() + k * bins).SI);
    trends.push_back(trend_change(held_times, SI));
  }
  double mean = 0.0, ss = 0.0;
  for (double v : trends) mean += v / members;
  for (double v : trends) ss += (v - mean) * (v - mean);
  const double classical = std::sqrt(ss / (members - 1) / members);
  const LawComparison& law = cmp.laws.front();
  EXPECT_NEAR(law.dSI_dem, mean, 1e-12);
  ASSERT_GT(classical, 1e-5);
  EXPECT_NEAR(law.dSI_dem_se, classical, 1e-9 * classical);
  // The nonlinear scores get a spread too: each leave-one-out forecast starts elsewhere.
  EXPECT_GT(law.skill_se, 0.0);
  EXPECT_GT(law.dSI_model_se, 0.0);
  EXPECT_GT(law.dSI_error_se, 0.0);
}

TEST(RealisationSpread, IdenticalRealisationsHaveNoSpreadAndTwoGiveNone) {
  const Comparison same = compare_predictions(ensemble(4, 0.0), {shear_law()}, fit_records);
  const LawComparison& law = same.laws.front();
  EXPECT_EQ(same.realisations, 4u);
  EXPECT_NEAR(law.skill_se, 0.0, 1e-12);
  EXPECT_NEAR(law.dSI_dem_se, 0.0, 1e-15);
  EXPECT_NEAR(law.dSI_model_se, 0.0, 1e-15);

  const Comparison two = compare_predictions(ensemble(2, 1.0), {shear_law()}, fit_records);
  EXPECT_EQ(two.realisations, 2u);
  EXPECT_TRUE(std::isnan(two.laws.front().skill_se));
  EXPECT_TRUE(std::isnan(two.laws.front().dSI_dem_se));

  BedData one = ensemble(1, 1.0);
  one.member_c.clear();
  EXPECT_EQ(compare_predictions(one, {shear_law()}, fit_records).realisations, 1u);
}

// Realisations that differ only by white noise: the inverse fit's residual-based error on the
// ensemble mean is then a fair error, and the jackknife over the realisations must agree with it
// (within its own sampling scatter, about 27 % for 8 realisations). A jackknife that kept the
// left-out member would give zero; one without the (N-1)/N factor, sqrt(N-1) = 2.6 times too much.
TEST(RealisationErrors, AgreeWithTheFitsErrorWhenRealisationsDifferByWhiteNoise) {
  const SegregationLaw& law = find_segregation_law("shear_rate", "/");
  continuum::ContinuumCase base = shear_law().spec;
  base.segregation.clear();
  ObservedProfiles start;
  for (std::size_t i = 0; i < bins; ++i) start.z.push_back(0.5 + static_cast<double>(i));
  for (std::size_t k = 0; k < records; ++k) start.times.push_back(40.0 * static_cast<double>(k));
  start.c.assign(records * bins, 0.0);
  for (std::size_t i = 0; i < bins; ++i) start.c[i] = 0.5 + 0.05 * std::sin(start.z[i]);
  const std::vector<double> clean = predict_observed(law.continuum_case(base, {0.1}), start, records - 1);

  const std::size_t members = 8;
  BedData bed;
  bed.source = "synthetic ensemble";
  bed.H = H;
  bed.z = start.z;
  bed.times = start.times;
  bed.c.assign(clean.size(), 0.0);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (std::size_t m = 0; m < members; ++m) {
    std::vector<double> c = clean;
    for (std::size_t v = bins; v < c.size(); ++v) c[v] += noise(rng);  // one shared start profile
    for (std::size_t v = 0; v < c.size(); ++v) bed.c[v] += c[v] / static_cast<double>(members);
    bed.member_c.push_back(std::move(c));
  }

  BedCalibrationSettings settings;
  Calibration cal;
  cal.fit_records = records;
  InverseFitSettings fit_settings;
  fit_settings.fit_records = records;
  fit_settings.start = std::vector<double>{0.05};
  const InverseFit mean_fit = fit_inverse(base, ObservedProfiles{bed.times, bed.z, bed.c}, law, fit_settings);
  ASSERT_TRUE(mean_fit.fit.identifiable) << mean_fit.fit.reason;
  cal.candidates.push_back(
      {"shear_rate", mean_fit.fit, law.continuum_case(base, mean_fit.values), mean_fit.values, ""});
  add_realisation_errors(base, bed, settings, cal);

  const FittedParameter& S = cal.candidates.front().fit.parameters.front();
  ASSERT_TRUE(std::isfinite(S.realisation_error));
  EXPECT_GT(S.realisation_error / S.standard_error, 0.5) << S.realisation_error << " vs " << S.standard_error;
  EXPECT_LT(S.realisation_error / S.standard_error, 2.0) << S.realisation_error << " vs " << S.standard_error;
  EXPECT_NEAR(S.value, 0.1, 3 * S.standard_error);
  // Written to the closure's parameter entry when known, and only then.
  EXPECT_EQ(cal.candidates.front().fit.to_json()["parameters"]["S"]["realisation_standard_error"], S.realisation_error);
  EXPECT_FALSE(mean_fit.fit.to_json()["parameters"]["S"].contains("realisation_standard_error"));
}

}  // namespace
}  // namespace granseg::calibration
