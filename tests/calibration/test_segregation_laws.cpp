#include "calibration/segregation_laws.hpp"

#include "common/errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::calibration {
namespace {

// Samples over the bed with concentrations spread over (0.1, 0.9), so that the asymmetry factor
// is visible, and velocities from `law` at `truth` plus noise.
std::vector<SegregationSample> synthetic_samples(const SegregationLaw& law, const std::vector<double>& truth,
                                                 double noise_level, std::size_t count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_level);
  std::vector<SegregationSample> out;
  for (std::size_t k = 0; k < count; ++k) {
    const double z = 25.0 * (static_cast<double>(k % 50) + 0.5) / 50.0;
    SegregationSample s;
    s.state.c = 0.1 + 0.8 * static_cast<double>((k * 7) % 23) / 22.0;
    s.state.kinematics.gdot = 0.5 * std::exp(-z / 3.0) + 1e-3;
    s.state.kinematics.dgdot_dz = -0.5 / 3.0 * std::exp(-z / 3.0);
    s.state.kinematics.head = (10.0 + 1.1 * (25.0 - z)) / (0.6 * 6.0 / M_PI);
    s.state.kinematics.T = 0.2 * std::pow(s.state.kinematics.gdot, 1.6);
    // I = gdot dbar / sqrt(g l_p) with dbar = 1.25, g = 1: from about 0.1 at the bottom to 1e-4.
    s.state.kinematics.I = s.state.kinematics.gdot * 1.25 / std::sqrt(s.state.kinematics.head);
    const double q = law.q(truth.data(), s.state);
    s.omega_L = q * (1.0 - s.state.c) + noise(rng);
    s.omega_S = -q * s.state.c + noise(rng);
    out.push_back(s);
  }
  return out;
}

TEST(SegregationLaws, TableNamesAreFoundAndUnknownOnesGetAHint) {
  EXPECT_EQ(segregation_law_names().size(), segregation_laws().size());
  EXPECT_STREQ(find_segregation_law("inertial", "/x").name, "inertial");
  EXPECT_STREQ(find_segregation_law("kinematic", "/x").name, "kinematic");
  try {
    find_segregation_law("kinematik", "/calibration/laws/0");
    FAIL();
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("/calibration/laws/0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'kinematic'"), std::string::npos) << msg;
  }
  EXPECT_NE(list_segregation_laws().find("temperature_asymmetric"), std::string::npos);
}

TEST(SegregationLaws, ContinuumTermsCarryTheValues) {
  const Json terms = law_continuum_terms(find_segregation_law("kinematic_asymmetric", "/"), {0.1, 0.3, 0.25});
  EXPECT_EQ(terms["segregation"][0]["term"], "kinematic");
  EXPECT_DOUBLE_EQ(terms["segregation"][0]["kappa"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(terms["factors"]["asymmetry"]["alpha"].get<double>(), 0.25);
}

TEST(LocalRegression, RecoversKinematicAsymmetricParametersAndRanksItFirst) {
  const auto& truth_law = find_segregation_law("kinematic_asymmetric", "/");
  const std::vector<double> truth{0.1, 0.3, 0.3};
  const auto samples = synthetic_samples(truth_law, truth, 1e-3, 1000, 1);
  const auto fits = fit_local_laws(samples, 1.0, 1.5);
  ASSERT_EQ(fits.size(), segregation_laws().size());
  const LocalLawFit* best = nullptr;
  for (const auto& f : fits)
    if (f.fit.identifiable && f.delta_aic == 0.0) best = &f;
  ASSERT_NE(best, nullptr);
  EXPECT_EQ(best->law, "kinematic_asymmetric");
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(best->fit.parameters[k].value, truth[k], 3 * best->fit.parameters[k].standard_error)
        << best->fit.parameters[k].name;
  for (const auto& f : fits) {
    if (f.law == "shear_rate") {
      EXPECT_GT(f.delta_aic, 10.0);
    }
  }
}

// The nonlinear I_0 of the inertial-number law is recovered with S, and the plain shear-rate law
// (I_0 -> 0) is far behind by AIC.
TEST(LocalRegression, InertialLawIsRecoveredWithItsNonlinearParameter) {
  const auto& law = find_segregation_law("inertial", "/");
  const std::vector<double> truth{0.1, 0.02};
  const auto samples = synthetic_samples(law, truth, 1e-4, 1000, 3);
  const auto fits = fit_local_laws(samples, 1.0, 1.5, {"inertial", "shear_rate"});
  ASSERT_EQ(fits.size(), 2u);
  const LocalLawFit& inertial = fits[0].law == "inertial" ? fits[0] : fits[1];
  const LocalLawFit& shear = fits[0].law == "inertial" ? fits[1] : fits[0];
  ASSERT_TRUE(inertial.fit.identifiable) << inertial.fit.reason;
  EXPECT_FALSE(law.parameters[1].linear);
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_NEAR(inertial.fit.parameters[k].value, truth[k], 3 * inertial.fit.parameters[k].standard_error)
        << inertial.fit.parameters[k].name;
  EXPECT_EQ(inertial.delta_aic, 0.0);
  EXPECT_GT(shear.delta_aic, 10.0);
}

TEST(LocalRegression, TemperatureLawIsRecoveredWithItsSign) {
  const auto& law = find_segregation_law("temperature", "/");
  const auto samples = synthetic_samples(law, {-0.4}, 1e-3, 400, 2);
  const FitResult fit = fit_local_segregation(samples, law, 1.0, 1.5);
  ASSERT_TRUE(fit.identifiable) << fit.reason;
  EXPECT_NEAR(fit.value("S_T"), -0.4, 3 * fit.error("S_T"));
}

TEST(LocalRegression, TwoTermLawRecoversANegativeTemperaturePart) {
  // q = S gdot + S_T sqrt(T) with S_T < 0: large grains pushed down where the flow is agitated
  // but slow. sqrt(T) ~ gdot^0.8 here, so the two parts are far from collinear only over the
  // decades of gdot the synthetic bed spans; both must still come back within 3 errors.
  const auto& law = find_segregation_law("shear_rate_temperature", "/");
  const std::vector<double> truth{0.2, -0.05};
  const FitResult fit = fit_local_segregation(synthetic_samples(law, truth, 1e-3, 1000, 5), law, 1.0, 1.5);
  ASSERT_TRUE(fit.identifiable) << fit.reason;
  EXPECT_NEAR(fit.value("S"), truth[0], 3 * fit.error("S"));
  EXPECT_NEAR(fit.value("S_T"), truth[1], 3 * fit.error("S_T"));
  EXPECT_LT(fit.value("S_T"), 0.0);
  const Json terms = law_continuum_terms(law, {fit.value("S"), fit.value("S_T")});
  ASSERT_EQ(terms["segregation"].size(), 2u);
  EXPECT_EQ(terms["segregation"][0]["term"], "shear_rate");
  EXPECT_EQ(terms["segregation"][1]["term"], "temperature");
  EXPECT_DOUBLE_EQ(terms["segregation"][1]["S_T"].get<double>(), fit.value("S_T"));
}

TEST(LocalRegression, NoShearMeansNoShearRateLaw) {
  const auto& law = find_segregation_law("shear_rate", "/");
  auto samples = synthetic_samples(law, {0.1}, 1e-3, 200, 3);
  for (auto& s : samples) s.state.kinematics.gdot = 0.0;
  const FitResult fit = fit_local_segregation(samples, law, 1.0, 1.5);
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.reason.find("flat residual"), std::string::npos) << fit.reason;
}

TEST(LocalRegression, NoSegregationGivesAScaleConsistentWithZero) {
  const auto& law = find_segregation_law("shear_rate", "/");
  const FitResult fit = fit_local_segregation(synthetic_samples(law, {0.0}, 1e-3, 200, 3), law, 1.0, 1.5);
  EXPECT_LT(std::abs(fit.value("S")), 3 * fit.error("S"));
}

TEST(LocalRegression, TemperatureLawsAreSkippedWithoutTemperature) {
  const auto& law = find_segregation_law("shear_rate", "/");
  auto samples = synthetic_samples(law, {0.1}, 1e-3, 200, 4);
  for (auto& s : samples) s.state.kinematics.T = 0.0;
  const auto fits = fit_local_laws(samples, 1.0, 1.5, {"temperature", "shear_rate"});
  ASSERT_EQ(fits.size(), 2u);  // the two laws asked for, in the table's order
  EXPECT_EQ(fits[0].law, "shear_rate");
  EXPECT_EQ(fits[1].law, "temperature");
  for (const auto& f : fits) {
    if (f.law == "temperature") {
      EXPECT_FALSE(f.fit.identifiable);
      EXPECT_EQ(f.fit.reason, "no temperature in the data");
    } else {
      EXPECT_TRUE(f.fit.identifiable) << f.fit.reason;
    }
  }
}

}  // namespace
}  // namespace granseg::calibration
