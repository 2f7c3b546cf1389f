#include "calibration/joint_fit.hpp"

#include "common/errors.hpp"
#include "shear_band_case.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace granseg::calibration {
namespace {

continuum::ContinuumCase base_case(double R) { return testing::shear_band_case(R); }

// A mixture of the kinematic law at (S, kappa): C_L(z, t) from the continuum on 25 bins at 11
// times over 400 time units, from a start at the composition's mean C_L with a small ripple, plus
// Gaussian noise of 0.005.
JointMixture synthetic_mixture(const std::string& name, double R, double M, double S, double kappa, unsigned seed) {
  const auto& law = find_segregation_law("kinematic", "/");
  JointMixture m;
  m.name = name;
  m.law = "kinematic";
  m.R = R;
  m.mass_ratio = M;
  m.base = base_case(R);
  const std::size_t records = 11, bins = 25;
  const double c0 = M / (1.0 + M);  // mass fraction of large grains
  for (std::size_t b = 0; b < bins; ++b) m.observed.z.push_back(0.5 + static_cast<double>(b));
  for (std::size_t k = 0; k < records; ++k) m.observed.times.push_back(40.0 * static_cast<double>(k));
  m.observed.c.assign(records * bins, 0.0);
  for (std::size_t b = 0; b < bins; ++b) m.observed.c[b] = c0 + 0.03 * std::sin(m.observed.z[b]);
  const auto clean = predict_observed(law.continuum_case(m.base, {S, kappa}), m.observed, records - 1);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.005);
  for (std::size_t i = bins; i < m.observed.c.size(); ++i) {
    // Noise cut symmetrically where the profile is near 0 or 1, so that it stays unbiased (a
    // clamp would pull the saturated top of the M = 3 mixtures down and fake a composition effect).
    const double room = std::min(clean[i], 1.0 - clean[i]);
    double e = noise(rng);
    while (std::abs(e) > room) e = noise(rng);
    m.observed.c[i] = clean[i] + e;
  }
  return m;
}

// Four mixtures (R = 1.5 and 2, M = 1/3 and 3) with S = s ln R, s = 0.25, kappa = 0.3.
std::vector<JointMixture> log_ratio_mixtures(const std::function<double(double)>& S_of_R) {
  std::vector<JointMixture> out;
  unsigned seed = 1;
  for (double R : {1.5, 2.0})
    for (double M : {1.0 / 3.0, 3.0})
      out.push_back(synthetic_mixture("R" + std::to_string(R).substr(0, 3) + "_M" + std::to_string(M).substr(0, 4), R,
                                      M, S_of_R(R), 0.3, seed++));
  return out;
}

const FittedParameter& parameter(const JointFit& fit, const std::string& name) { return fit.fit[name]; }

TEST(JointFit, RecoversSAsSLnRAndOneKappaWithinThreeErrors) {
  const auto mixtures = log_ratio_mixtures([](double R) { return 0.25 * std::log(R); });
  const auto fits = fit_joint_models(mixtures);
  ASSERT_EQ(fits.size(), 3u);
  const JointFit& log_ratio = fits[0];
  const JointFit& per_ratio = fits[1];
  const JointFit& with_M = fits[2];
  for (const auto* f : {&log_ratio, &per_ratio, &with_M}) {
    ASSERT_TRUE(f->fit.identifiable) << joint_model_name(f->model) << ": " << f->fit.reason;
    EXPECT_NEAR(parameter(*f, "kappa").value, 0.3, 3 * parameter(*f, "kappa").standard_error);
    EXPECT_NEAR(f->rms, 0.005, 0.001);  // the residual is the noise
    // Every mixture is predicted from the other three about as well as the noise allows.
    EXPECT_EQ(f->held_out_count, 4u) << joint_model_name(f->model);
    EXPECT_LT(f->held_out_rms, 0.0065) << joint_model_name(f->model);
    std::cout << joint_model_name(f->model) << ": aic " << f->fit.aic << ", rms " << f->rms << ", held-out rms "
              << f->held_out_rms;
    for (const auto& p : f->fit.parameters) std::cout << ", " << p.name << " " << p.value << " +- " << p.standard_error;
    std::cout << "\n";
  }
  EXPECT_NEAR(parameter(log_ratio, "s").value, 0.25, 3 * parameter(log_ratio, "s").standard_error);
  EXPECT_NEAR(parameter(per_ratio, "S(R=1.5)").value, 0.25 * std::log(1.5),
              3 * parameter(per_ratio, "S(R=1.5)").standard_error);
  EXPECT_NEAR(parameter(per_ratio, "S(R=2)").value, 0.25 * std::log(2.0),
              3 * parameter(per_ratio, "S(R=2)").standard_error);
  EXPECT_NEAR(parameter(with_M, "b").value, 0.0, 3 * parameter(with_M, "b").standard_error);
  // Each mixture runs with its own S = s ln R.
  EXPECT_DOUBLE_EQ(log_ratio.mixture_values[2][0], parameter(log_ratio, "s").value * std::log(2.0));
  // The true model has the fewest parameters; each other model adds one free value, which lowers
  // the AIC by more than 4 below the true model's only when chi^2_1 > 6 (1.4 %).
  EXPECT_LT(log_ratio.delta_aic, 4.0);
  const Json j = log_ratio.to_json();
  EXPECT_EQ(j["model"], "s_ln_R");
  EXPECT_EQ(j["held_out"]["count"], 4);
  EXPECT_EQ(j["mixtures"].size(), 4u);
}

// Data whose S does not grow with R: S_per_R fits them and s ln R cannot, by AIC and held out.
TEST(JointFit, AicAndHeldOutRejectSLnRWhenSDoesNotGrowWithR) {
  const auto mixtures = log_ratio_mixtures([](double) { return 0.12; });
  JointFitSettings settings;
  const JointFit log_ratio = fit_joint(mixtures, JointModel::s_ln_R, settings);
  const JointFit per_ratio = fit_joint(mixtures, JointModel::S_per_R, settings);
  ASSERT_TRUE(per_ratio.fit.identifiable) << per_ratio.fit.reason;
  EXPECT_LT(per_ratio.fit.aic, log_ratio.fit.aic - 10.0);
  EXPECT_NEAR(parameter(per_ratio, "S(R=2)").value, 0.12, 3 * parameter(per_ratio, "S(R=2)").standard_error);
  EXPECT_GT(log_ratio.held_out_rms, 1.5 * per_ratio.held_out_rms);
}

// A mixture alone at its R cannot be predicted by one S per R; it is reported, not scored.
TEST(JointFit, PerRatioModelSaysWhichMixtureItCannotPredict) {
  auto mixtures = log_ratio_mixtures([](double R) { return 0.25 * std::log(R); });
  mixtures.erase(mixtures.begin() + 3);  // R = 2 keeps one mixture
  JointFitSettings settings;
  settings.solver.max_iterations = 30;
  const JointFit fit = fit_joint(mixtures, JointModel::S_per_R, settings);
  ASSERT_TRUE(fit.fit.identifiable) << fit.fit.reason;
  ASSERT_EQ(fit.held_out.size(), 3u);
  EXPECT_FALSE(fit.held_out[2].predicted);
  EXPECT_NE(fit.held_out[2].reason.find("no other mixture at R = 2"), std::string::npos) << fit.held_out[2].reason;
  EXPECT_EQ(fit.held_out_count, 2u);
  const Json j = fit.to_json();
  EXPECT_FALSE(j["held_out"]["mixtures"][2]["predicted"].get<bool>());
  EXPECT_FALSE(j["held_out"]["mixtures"][2].contains("rms"));
}

// Trained on the two R = 1.5 mixtures, s ln R predicts the two R = 2 ones about as well as the
// noise allows; one S per R has nothing to say about R = 2.
TEST(JointFit, TransferFromROneAndAHalfToTwo) {
  const auto mixtures = log_ratio_mixtures([](double R) { return 0.25 * std::log(R); });
  const std::vector<JointMixture> train(mixtures.begin(), mixtures.begin() + 2),
      test(mixtures.begin() + 2, mixtures.end());
  ASSERT_EQ(train[1].R, 1.5);
  ASSERT_EQ(test[0].R, 2.0);
  const JointTransfer log_ratio = transfer_joint(train, test, JointModel::s_ln_R);
  ASSERT_TRUE(log_ratio.fit.identifiable) << log_ratio.fit.reason;
  EXPECT_EQ(log_ratio.count, 2u);
  EXPECT_LT(log_ratio.rms, 0.0065);  // the noise is 0.005
  EXPECT_NEAR(log_ratio.predictions[0].values[0], 0.25 * std::log(2.0), 3 * log_ratio.fit.error("s") * std::log(2.0));
  std::cout << "transfer R = 1.5 -> 2, s_ln_R: rms " << log_ratio.rms << ", s " << log_ratio.fit.value("s") << " +- "
            << log_ratio.fit.error("s") << "\n";
  const JointTransfer per_ratio = transfer_joint(train, test, JointModel::S_per_R);
  EXPECT_EQ(per_ratio.count, 0u);
  EXPECT_NE(per_ratio.predictions[1].reason.find("no training mixture at R = 2"), std::string::npos);
  EXPECT_TRUE(per_ratio.to_json()["rms"].is_null());
  EXPECT_THROW(transfer_joint(train, {}, JointModel::s_ln_R), InputError);
}

}  // namespace
}  // namespace granseg::calibration
