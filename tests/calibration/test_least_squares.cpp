#include "calibration/least_squares.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace granseg::calibration {
namespace {

TEST(LinearFit, RecoversALineWithinItsErrors) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<double> X, y;
  for (int i = 0; i < 200; ++i) {
    const double x = 0.05 * i;
    X.push_back(1.0);
    X.push_back(x);
    y.push_back(2.0 - 0.7 * x + noise(rng));
  }
  const FitResult fit = linear_fit(X, y, {}, {"a", "b"}, {"", ""}, "y = a + b x");
  ASSERT_TRUE(fit.identifiable) << fit.reason;
  EXPECT_NEAR(fit.value("a"), 2.0, 3 * fit.error("a"));
  EXPECT_NEAR(fit.value("b"), -0.7, 3 * fit.error("b"));
  // Ordinary least squares: se(b) = sigma / sqrt(sum (x - xbar)^2) with sigma = 0.1.
  double xbar = 0, sxx = 0;
  for (int i = 0; i < 200; ++i) xbar += 0.05 * i / 200.0;
  for (int i = 0; i < 200; ++i) sxx += (0.05 * i - xbar) * (0.05 * i - xbar);
  EXPECT_NEAR(fit.error("b"), 0.1 / std::sqrt(sxx), 0.15 * 0.1 / std::sqrt(sxx));
  EXPECT_GT(fit.r_squared, 0.95);
  EXPECT_EQ(fit.n, 200u);
  EXPECT_EQ(fit.covariance.size(), 4u);
  EXPECT_LT(fit.covariance[1], 0.0);  // intercept and slope anti-correlated for x > 0
}

TEST(LinearFit, TooFewSamplesIsNotIdentifiable) {
  const FitResult fit = linear_fit({1, 0, 1, 1}, {1, 2}, {}, {"a", "b"}, {"", ""}, "y = a + b x");
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.reason.find("too few samples"), std::string::npos) << fit.reason;
}

TEST(LinearFit, CollinearRegressorsGiveAFlatResidual) {
  std::vector<double> X, y;
  for (int i = 0; i < 20; ++i) {
    X.push_back(i);
    X.push_back(2.0 * i);  // the same direction twice
    y.push_back(3.0 * i + 0.01 * (i % 3));
  }
  const FitResult fit = linear_fit(X, y, {}, {"a", "b"}, {"", ""}, "y = a x + b 2x");
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.reason.find("flat residual"), std::string::npos) << fit.reason;
}

TEST(LinearFit, PureNoiseSlopeHasAHugeError) {
  // Data that alternate about zero: k ~ -0.004 with a standard error ~ 0.16.
  std::vector<double> X, y;
  for (int i = 0; i < 30; ++i) {
    X.push_back(1.0 + 0.01 * i);
    y.push_back(i % 2 ? -1.0 : 1.0);
  }
  const FitResult fit = linear_fit(X, y, {}, {"k"}, {""}, "y = k x");
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.reason.find("huge error"), std::string::npos) << fit.reason;
}

TEST(NonlinearFit, RecoversAnExponential) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> z, v;
  for (int i = 0; i < 60; ++i) {
    z.push_back(0.25 * i);
    v.push_back(1.6 * std::exp(-z.back() / 3.0) + noise(rng));
  }
  const auto residual = [&](const std::vector<double>& b, std::vector<double>& r) {
    for (std::size_t k = 0; k < z.size(); ++k) r[k] = v[k] - b[0] * std::exp(-z[k] / b[1]);
  };
  const FitResult fit = nonlinear_fit(residual, z.size(), {1.0, 1.0}, {"v0", "lambda"}, {"", ""}, "exp");
  ASSERT_TRUE(fit.identifiable) << fit.reason;
  EXPECT_NEAR(fit.value("v0"), 1.6, 3 * fit.error("v0"));
  EXPECT_NEAR(fit.value("lambda"), 3.0, 3 * fit.error("lambda"));
  EXPECT_LT(fit.error("lambda"), 0.05);
}

TEST(NonlinearFit, AModelBlindToAParameterIsNotIdentifiable) {
  std::vector<double> z(30);
  for (int i = 0; i < 30; ++i) z[i] = i;
  const auto residual = [&](const std::vector<double>& b, std::vector<double>& r) {
    for (std::size_t k = 0; k < z.size(); ++k) r[k] = 1.0 + 0.1 * std::sin(z[k]) - b[0] * b[1];
  };
  const FitResult fit = nonlinear_fit(residual, z.size(), {2.0, 2.0}, {"a", "b"}, {"", ""}, "a b");
  EXPECT_FALSE(fit.identifiable);
  EXPECT_FALSE(fit.reason.empty());
}

TEST(NonlinearFit, AFailingModelSaysSo) {
  const auto residual = [](const std::vector<double>& b, std::vector<double>& r) {
    if (b[0] > 1.5) throw std::runtime_error("solver refused");
    for (auto& x : r) x = 10.0 - b[0];
  };
  const FitResult fit = nonlinear_fit(residual, 5, {1.0}, {"a"}, {""}, "const");
  EXPECT_FALSE(fit.identifiable);
  EXPECT_NE(fit.reason.find("solver refused"), std::string::npos) << fit.reason;
}

TEST(Akaike, PenalisesParameters) {
  EXPECT_LT(akaike(1.0, 100, 1), akaike(1.0, 100, 2));
  EXPECT_LT(akaike(0.5, 100, 2), akaike(1.0, 100, 2));
}

}  // namespace
}  // namespace granseg::calibration
