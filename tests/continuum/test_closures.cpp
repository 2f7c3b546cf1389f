// Unit tests of the pure closure and flux functions.
#include "common/errors.hpp"
#include "continuum/closures.hpp"
#include "continuum/flux.hpp"
#include "continuum/terms.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace granseg::continuum {
namespace {

TEST(Closures, JingFactorsMatchPublishedValues) {
  EXPECT_NEAR(jing_f_g(1.5), 2.25, 0.01);
  EXPECT_NEAR(jing_f_k(1.5), 0.49, 0.01);
  EXPECT_NEAR(jing_f_g(2.0), 2.34, 0.01);
  EXPECT_NEAR(jing_f_k(2.0), 0.63, 0.01);
  EXPECT_EQ(jing_f_k(1.0), 0.0);
}

// With gdot = exp(-z/lambda) and hydrostatic p the kinematic q changes sign exactly where the
// pressure head l_p equals (f_g/f_k) lambda: large particles are pushed down below that depth.
TEST(Closures, KinematicTermPushesLargeDownWhereTheHeadExceedsTheThreshold) {
  const double R = 1.5, lambda = 3.0, S = 0.1, kappa = jing_f_k(R) / jing_f_g(R);
  const double threshold = lambda / kappa;  // (f_g / f_k) lambda = 4.6 lambda at R = 1.5
  const double gdot = 0.7 * std::exp(-1.0 / lambda);
  for (const double head : {0.5 * threshold, 0.99 * threshold, 1.01 * threshold, 3.0 * threshold}) {
    const double q = kinematic_segregation(S, kappa, gdot, -gdot / lambda, head);
    EXPECT_EQ(q<0.0, head> threshold) << "head " << head;
    // q = S gdot (1 - head / threshold): a few round-offs of S gdot.
    EXPECT_NEAR(q, S * gdot * (1.0 - head / threshold), 4e-16 * S * gdot) << "head " << head;
  }
  EXPECT_EQ(kinematic_segregation(S, kappa, gdot, -gdot / lambda, 0.0), S * gdot);  // no head: the shear-rate law
  EXPECT_NEAR(kinematic_segregation(S, kappa, gdot, -gdot / lambda, threshold), 0.0, 4e-16 * S * gdot);
}

// q = S gdot I / (I + I_0): the shear-rate law for I >> I_0, proportional to I for I << I_0.
TEST(Closures, InertialTermIsTheShearRateLawInInertialFlowAndFallsAsIBelowI0) {
  const double S = 0.1, gdot = 0.3, I_0 = 0.05;
  EXPECT_NEAR(inertial_segregation(S, I_0, gdot, 1e3) / shear_rate_segregation(S, gdot), 1.0, 1e-4);
  EXPECT_NEAR(inertial_segregation(S, I_0, gdot, 1e-6) / (S * gdot * 1e-6 / I_0), 1.0, 1e-4);
  EXPECT_DOUBLE_EQ(inertial_segregation(S, I_0, gdot, I_0), 0.5 * S * gdot);
  // I = |gdot| dbar / sqrt(p / (phi rho)); no pressure, no I.
  EXPECT_DOUBLE_EQ(inertial_number(-0.2, 1.25, 4.0, 0.6, 2.0), 0.2 * 1.25 / std::sqrt(4.0 / 1.2));
  EXPECT_EQ(inertial_number(0.2, 1.25, 0.0, 0.6, 2.0), 0.0);
}

TEST(Closures, BernoulliIsAccurateAndFiniteEverywhere) {
  EXPECT_EQ(bernoulli(0.0), 1.0);
  EXPECT_NEAR(bernoulli(1e-12), 1.0 - 0.5e-12, 1e-16);
  EXPECT_NEAR(bernoulli(1.0), 1.0 / (std::exp(1.0) - 1.0), 1e-15);
  EXPECT_NEAR(bernoulli(-1.0), -1.0 / (std::exp(-1.0) - 1.0), 1e-15);
  EXPECT_EQ(bernoulli(1000.0), 0.0);
  EXPECT_NEAR(bernoulli(-1000.0), 1000.0, 1e-12);
  for (const double x : {-800.0, -30.0, -1e-4, 1e-4, 0.3, 30.0, 800.0}) {
    EXPECT_NEAR(bernoulli(-x) - bernoulli(x), x, 1e-12 * std::max(1.0, std::fabs(x))) << x;
    double Bp, Bm;
    bernoulli_pair(x, Bp, Bm);
    EXPECT_NEAR(Bp, bernoulli(x), 1e-14 * std::max(1.0, std::fabs(x)));
    EXPECT_NEAR(Bm, bernoulli(-x), 1e-14 * std::max(1.0, std::fabs(x)));
    // Central difference with h = 1e-5 max(1, |x|): truncation h^2 |B'''| / 6 < 1e-11, round-off
    // eps |B| / h < 2e-11 (|B| <= 1 + |x|); 6e-12 measured.
    const double h = 1e-5 * std::max(1.0, std::fabs(x));
    EXPECT_NEAR(bernoulli_derivative(x), (bernoulli(x + h) - bernoulli(x - h)) / (2 * h), 3e-11) << x;
  }
}

// No flux into a full cell or out of an empty one, at any Peclet number; zero flux exactly at
// the discrete logistic logit(c_j) - logit(c_i) = P.
TEST(Flux, RespectsBoundsAndVanishesAtTheDiscreteLogistic) {
  for (const double P : {-1e4, -30.0, -1.0, 0.0, 1e-3, 1.0, 30.0, 1e4}) {
    const double D = 0.2, h = 0.5, q = P * D / h;
    const FaceCoefficients k = face_coefficients(q, 0.0, D, 0.0, h);
    EXPECT_GE(k.a, 0.0);
    EXPECT_GE(k.b, 0.0);
    EXPECT_LE(face_flux(k, 0.3, 1.0), 0.0);  // nothing enters the full cell above
    EXPECT_GE(face_flux(k, 1.0, 0.3), 0.0);  // nothing enters the full cell below
    EXPECT_GE(face_flux(k, 0.3, 0.0), 0.0);  // the empty cell above loses nothing
    EXPECT_LE(face_flux(k, 0.0, 0.3), 0.0);  // the empty cell below loses nothing
    if (std::fabs(P) < 30.0) {
      const double ci = 0.3, u = std::log(ci / (1 - ci)) + P, cj = 1.0 / (1.0 + std::exp(-u));
      // Two terms of size up to (D/h)(1 + |P|)/4 = |q|/4 + 0.1 cancel: a few eps of that (4e-17 measured).
      EXPECT_NEAR(face_flux(k, ci, cj), 0.0, 2e-16 * std::max(1.0, std::fabs(q)));
    }
  }
  const FaceCoefficients upwind = face_coefficients(0.4, 0.0, 0.0, 0.0, 0.5);
  EXPECT_DOUBLE_EQ(face_flux(upwind, 0.5, 0.25), 0.4 * 0.5 * 0.75);
}

// Consistency: for a smooth profile the face flux approaches q c (1-c) - D dc/dz at second order.
TEST(Flux, IsSecondOrderConsistent) {
  const double q = 0.8, D = 0.3;
  const auto c = [](double z) { return 0.5 + 0.3 * std::sin(z); };
  const auto exact = [&](double z) { return q * c(z) * (1 - c(z)) - D * 0.3 * std::cos(z); };
  double previous = 0.0;
  for (int level = 0; level < 4; ++level) {
    const double h = 0.2 / std::pow(2.0, level);
    const FaceCoefficients k = face_coefficients(q, 0.0, D, 0.0, h);
    const double error = std::fabs(face_flux(k, c(1.0 - h / 2), c(1.0 + h / 2)) - exact(1.0));
    if (level > 0) {
      // The next term of the error is O(h^4): the ratio is 4 (1 + O(h^2)); 0.003-0.042 off measured.
      EXPECT_NEAR(previous / error, 4.0, 0.1) << "h = " << h;
    }
    previous = error;
  }
}

TEST(Registry, UnknownTermSuggestsTheClosestName) {
  try {
    find_segregation_term("shear_rat", "/continuum/segregation/0/term");
    FAIL();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/continuum/segregation/0/term"), std::string::npos) << message;
    EXPECT_NE(message.find("unknown segregation term 'shear_rat'"), std::string::npos) << message;
    EXPECT_NE(message.find("did you mean 'shear_rate'"), std::string::npos) << message;
  }
  const std::string listing = list_terms();
  for (const auto& info : segregation_terms()) EXPECT_NE(listing.find(info.name), std::string::npos);
  for (const auto& info : diffusion_terms()) EXPECT_NE(listing.find(info.name), std::string::npos);
  EXPECT_NE(listing.find("kappa"), std::string::npos);
}

}  // namespace
}  // namespace granseg::continuum
