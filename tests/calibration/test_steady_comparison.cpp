// The steady comparison on synthetic DEM data made by the continuum itself: a bed that relaxes to
// the steady profile of a known law, with noise. The law's own prediction must then match the
// DEM's steady profile to within the DEM's errors, its band must be the covariance pushed through
// the steady derivatives, and the DEM's verdict and dx_95 must follow the relaxation.
#include "calibration/dem_steady_state.hpp"
#include "calibration/steady_comparison.hpp"
#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::calibration {
namespace {

continuum::ContinuumCase law_case(double S, double A) {
  continuum::ContinuumCase spec;
  spec.H = 8.0;
  spec.c_mean = 0.5;
  spec.R = 1.5;
  spec.grid.cells = 40;
  spec.kinematics.shear_rate = continuum::ShearRateSpec{};
  spec.kinematics.shear_rate->gamma0 = 0.5;
  spec.kinematics.shear_rate->length = 3.0;
  spec.segregation = {{"shear_rate", {S}}};
  spec.diffusion = {"shear_rate", {A}};
  spec.mode = continuum::ContinuumCase::Mode::steady;
  return spec;
}

// Relaxation time of the synthetic bed (time units). The bed's SI is nearly noise-free (40 bins of
// independent noise), so the detector sees a relaxation until its tail is below about 1e-4: tau
// must be short against the half of the run that MSER may cut (500 time units).
constexpr double tau = 15.0;
constexpr double noise = 0.01;  // per-bin noise of a record (independent between records)

// 400 records every 2.5 time units (dx = 5 d at U = 2) on the 40 cell centres of law_case.
BedData synthetic_bed(const continuum::ContinuumCase& truth, std::uint64_t seed, double relaxation = tau) {
  const continuum::ContinuumResult steady = continuum::solve_steady(truth);
  BedData bed;
  bed.source = "synthetic";
  bed.H = truth.H;
  bed.R = truth.R;
  bed.U = 2.0;
  bed.z = steady.z;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> w(0.0, noise);
  for (int k = 0; k < 400; ++k) {
    const double t = 2.5 * k;
    bed.times.push_back(t);
    for (std::size_t j = 0; j < bed.z.size(); ++j) {
      const double c = steady.profiles[j] + (0.5 - steady.profiles[j]) * std::exp(-t / relaxation) + w(rng);
      bed.c.push_back(std::clamp(c, 0.0, 1.0));
    }
  }
  return bed;
}

Json closure_with_errors(double S, double se_S, double A, double se_A) {
  return Json{{"segregation", {{"law", "shear_rate"}}},
              {"diffusion", {{"law", "shear_rate"}, {"parameters", {{"A", {{"value", A}, {"standard_error", se_A}}}}}}},
              {"fits",
               {{"candidates",
                 {{"shear_rate",
                   {{"parameter_order", {"S"}},
                    {"parameters", {{"S", {{"value", S}, {"standard_error", se_S}}}}},
                    {"covariance", {{se_S * se_S}}},
                    {"values_used", {{"S", S}}}}}}}}}};
}

TEST(DemSteadyState, FindsTheRelaxationAndItsSteadyProfile) {
  const continuum::ContinuumCase truth = law_case(0.03, 0.042);
  const BedData bed = synthetic_bed(truth, 1);
  const DemSteadyState s = dem_steady_state(bed);
  ASSERT_TRUE(s.assessment.steady) << s.assessment.trend << " +- " << s.assessment.trend_error;
  // After 5 tau the relaxation is below 1 % of its amplitude: the window must start later than
  // 2 tau (dx = 240 d) and MSER may cut up to half the run.
  EXPECT_GE(s.assessment.window_start, 2.0 * 2.0 * tau);
  EXPECT_LE(s.assessment.window_start, 0.5 * 2.0 * bed.times.back() + 10.0);
  const SteadyField& c = s.field("c");
  const continuum::ContinuumResult steady = continuum::solve_steady(truth);
  // The noise is independent between records, so a window mean's true error is noise / sqrt(m)
  // for the m records of the window: every bin within 4 of them (40 bins: a false alarm about
  // once in 400 seeds), and the batch-mean estimates right on average (40 estimates of 9
  // degrees of freedom each: their mean is good to about 4 %).
  const double m = static_cast<double>(bed.records() - s.assessment.profile_first);
  const double true_error = noise / std::sqrt(m);
  double mean_error = 0.0;
  for (std::size_t j = 0; j < c.mean.size(); ++j) {
    EXPECT_NEAR(c.mean[j], steady.profiles[j], 4.0 * true_error) << j;
    mean_error += c.standard_error[j] / static_cast<double>(c.mean.size());
  }
  EXPECT_NEAR(mean_error, true_error, 0.2 * true_error);
  // dx_95 of SI(t) = SI* (1 - exp(-t / tau)): U tau ln 20 = 359 d_S.
  ASSERT_TRUE(s.assessment.dx95_found);
  EXPECT_NEAR(s.assessment.dx95, 2.0 * tau * std::log(20.0), 3.0 * s.assessment.dx95_error + 10.0);
}

TEST(SteadyComparison, TheTrueLawMatchesWithinTheDemErrorsAndItsBandIsTheCovariancePushedThrough) {
  const continuum::ContinuumCase truth = law_case(0.03, 0.042);
  const BedData bed = synthetic_bed(truth, 2);
  const DemSteadyState dem = dem_steady_state(bed);
  ClosurePredictions preds;
  preds.preferred = "shear_rate";
  preds.candidates = {{"shear_rate", law_case(0.03, 0.042)}};
  preds.candidates.front().spec.mode = continuum::ContinuumCase::Mode::transient;
  const SteadyComparison cmp = compare_steady(dem, bed, closure_with_errors(0.03, 0.002, 0.042, 0.002), preds);
  ASSERT_EQ(cmp.laws.size(), 1u);
  const SteadyLawComparison& law = cmp.laws.front();
  double se2 = 0.0;
  for (double e : cmp.dem_c_error) se2 += e * e;
  const double dem_se = std::sqrt(se2 / static_cast<double>(cmp.dem_c_error.size()));
  EXPECT_LT(law.rms, 3.0 * dem_se) << "DEM error " << dem_se;  // the truth differs by noise only
  EXPECT_LT(std::fabs(law.SI_error), 0.02);
  // The law relaxes from the DEM's first profile on its own time scale (not the synthetic tau).
  EXPECT_TRUE(std::isfinite(law.dx95) && law.dx95 > 0.0) << law.dx95;

  // The band by hand: the steady derivatives by central differences, times the standard errors.
  // On the DEM's steady mass, as compare_steady takes it (uniform cells of 0.2).
  double mass = 0.0;
  for (double c : cmp.dem_c) mass += 0.2 * c;
  const auto steady_with = [&](double S, double A) {
    continuum::ContinuumCase spec = law_case(S, A);
    spec.c_mean = mass / spec.H;
    return continuum::solve_steady(spec).profiles;
  };
  const std::vector<double> sp = steady_with(0.03 + 1e-6, 0.042), sm = steady_with(0.03 - 1e-6, 0.042);
  const std::vector<double> ap = steady_with(0.03, 0.042 + 1e-6), am = steady_with(0.03, 0.042 - 1e-6);
  for (std::size_t i = 0; i < law.band.size(); ++i) {
    const double dS = (sp[i] - sm[i]) / 2e-6, dA = (ap[i] - am[i]) / 2e-6;
    const double band = 2.0 * std::sqrt(dS * dS * 0.002 * 0.002 + dA * dA * 0.002 * 0.002);
    EXPECT_NEAR(law.band[i], band, 1e-6 * (band + 1e-3)) << i;  // differences: about 1e-8 relative
  }
  EXPECT_GE(law.coverage, 0.0);
  EXPECT_LE(law.coverage, 1.0);
  EXPECT_GT(law.band_mean_half_width, 0.0);
  EXPECT_GT(law.SI_band, 0.0);

  // A realisation error larger than the fit's replaces it: the band grows by their ratio.
  Json closure = closure_with_errors(0.03, 0.002, 0.042, 0.0);
  closure["diffusion"]["parameters"]["A"]["standard_error"] = nullptr;  // no diffusion error: S alone
  const SteadyComparison fit_only = compare_steady(dem, bed, closure, preds);
  closure["fits"]["candidates"]["shear_rate"]["parameters"]["S"]["realisation_standard_error"] = 0.008;
  const SteadyComparison with_realisations = compare_steady(dem, bed, closure, preds);
  for (std::size_t i = 0; i < law.band.size(); ++i)
    EXPECT_NEAR(with_realisations.laws.front().band[i], 4.0 * fit_only.laws.front().band[i],
                1e-12 + 1e-9 * fit_only.laws.front().band[i]);
}

TEST(SteadyComparison, TheWholeBandAddsTheLawSpreadAndTheAverageIsTheMeanOfTheIdentifiableLaws) {
  const continuum::ContinuumCase truth = law_case(0.03, 0.042);
  const BedData bed = synthetic_bed(truth, 2);
  const DemSteadyState dem = dem_steady_state(bed);
  ClosurePredictions preds;
  preds.candidates = {{"shear_rate", law_case(0.03, 0.042)},
                      {"temperature", law_case(0.045, 0.042)},
                      {"kinematic", law_case(0.06, 0.042)}};
  // Two identifiable laws with known steady profiles (the second one's S 1.5 times the truth's),
  // and one the closure marks as not identifiable, which must stay out of the spread.
  Json closure = closure_with_errors(0.03, 0.002, 0.042, 0.002);
  // (Their fits carry no parameter errors: their bands are the diffusion coefficient's alone.)
  const auto fit = [](bool identifiable) {
    return Json{{"parameter_order", Json::array()},
                {"parameters", Json::object()},
                {"covariance", Json::array()},
                {"quality", {{"identifiable", identifiable}}}};
  };
  closure["fits"]["candidates"]["temperature"] = fit(true);
  closure["fits"]["candidates"]["kinematic"] = fit(false);
  const SteadyComparison cmp = compare_steady(dem, bed, closure, preds);
  ASSERT_EQ(cmp.laws.size(), 3u);
  ASSERT_TRUE(cmp.average);
  EXPECT_EQ(cmp.average_members, (std::vector<std::string>{"shear_rate", "temperature"}));
  const SteadyLawComparison &a = cmp.laws[0], &b = cmp.laws[1];
  EXPECT_TRUE(cmp.laws[0].drift.empty());  // the synthetic steady state has no kinematic fields
  for (std::size_t i = 0; i < a.c.size(); ++i) {
    const double mean = 0.5 * (a.c[i] + b.c[i]), sd = 0.5 * std::fabs(a.c[i] - b.c[i]);
    EXPECT_NEAR(cmp.average->c[i], mean, 1e-15) << i;  // rounding only
    EXPECT_NEAR(a.law_sd[i], sd, 1e-15) << i;
    EXPECT_NEAR(a.total_band[i], std::sqrt(a.band[i] * a.band[i] + 4.0 * sd * sd), 1e-15) << i;
    EXPECT_GE(a.total_band[i], a.band[i]);
  }
  EXPECT_GT(a.total_band_mean_half_width, a.band_mean_half_width);
  EXPECT_GE(a.total_coverage, a.coverage);
}

TEST(SteadyComparison, AnUnsteadyDemIsRefusedWithItsVerdict) {
  const continuum::ContinuumCase truth = law_case(0.03, 0.042);
  // A relaxation time longer than the run: still relaxing at its end.
  const BedData bed = synthetic_bed(truth, 3, 400.0);
  const DemSteadyState dem = dem_steady_state(bed);
  EXPECT_FALSE(dem.assessment.steady);
  ClosurePredictions preds;
  preds.candidates = {{"shear_rate", truth}};
  try {
    compare_steady(dem, bed, closure_with_errors(0.03, 0.002, 0.042, 0.002), preds);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("has not reached steady state"), std::string::npos) << e.what();
  }
}

TEST(ProfileFeatures, BottomMinimumAndPeak) {
  const std::vector<double> z{0.5, 1.5, 2.5, 3.5, 4.5, 5.5, 6.5, 7.5};
  const std::vector<double> c{0.3, 0.1, 0.6, 0.4, 0.2, 0.5, 0.8, 0.9};
  const ProfileFeatures f = profile_features(z, c, 8.0);
  EXPECT_DOUBLE_EQ(f.bottom_min, 0.1);
  EXPECT_DOUBLE_EQ(f.bottom_min_z, 1.5);
  EXPECT_DOUBLE_EQ(f.peak, 0.6);  // lower half only: 0.8 at z = 6.5 is not the peak
  EXPECT_DOUBLE_EQ(f.peak_z, 2.5);
}

}  // namespace
}  // namespace granseg::calibration
