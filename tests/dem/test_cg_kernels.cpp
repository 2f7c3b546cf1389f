// Kernel properties every coarse-graining result relies on: unit integral, compact support,
// cumulative consistent with the density, and the registry's error messages.
#include "common/errors.hpp"
#include "dem/cg_kernel.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace granseg::dem;

namespace {

// Composite Simpson rule on [a, b] with n (even) intervals.
template <class F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * f(a + k * h);
  return sum * h / 3.0;
}

}  // namespace

TEST(CgKernel, LucyMatchesThePublishedPolynomial) {
  const double w = 2.0;
  for (double s : {0.0, 0.3, -0.7, 1.1, 1.9}) {
    const double r = std::abs(s) / w;
    const double expected = 5.0 / (4.0 * w) * (1 - 6 * r * r + 8 * r * r * r - 3 * r * r * r * r);
    EXPECT_NEAR(lucy_density(s, w), expected, 1e-14) << s;
  }
  EXPECT_EQ(lucy_density(2.0, w), 0.0);
  EXPECT_EQ(lucy_density(-2.5, w), 0.0);
}

TEST(CgKernel, EveryKernelIntegratesToOneAndVanishesOutsideItsSupport) {
  for (const auto& kernel : cg_kernel_table()) {
    for (double w : {0.5, 2.0, 3.7}) {
      // Midpoint rule: never samples the support's end, where the Heaviside kernel jumps.
      const int n = 20000;
      double integral = 0.0;
      for (int k = 0; k < n; ++k) integral += kernel.density(-w + (k + 0.5) * 2 * w / n, w) * 2 * w / n;
      EXPECT_NEAR(integral, 1.0, 1e-8) << kernel.name << " w=" << w;
      EXPECT_EQ(kernel.density(w * 1.0001, w), 0.0) << kernel.name;
      EXPECT_EQ(kernel.density(-w * 1.0001, w), 0.0) << kernel.name;
      EXPECT_GE(kernel.density(0.0, w), kernel.density(0.5 * w, w)) << kernel.name;
    }
  }
}

TEST(CgKernel, CumulativeIsTheIntegralOfTheDensity) {
  const double w = 2.0;
  for (const auto& kernel : cg_kernel_table()) {
    EXPECT_DOUBLE_EQ(kernel.cumulative(-w, w), 0.0) << kernel.name;
    EXPECT_DOUBLE_EQ(kernel.cumulative(w, w), 1.0) << kernel.name;
    EXPECT_NEAR(kernel.cumulative(0.0, w), 0.5, 1e-14) << kernel.name;
    for (double s : {-1.7, -0.9, -0.2, 0.4, 1.3}) {
      const auto f = [&](double t) { return kernel.density(t, w); };
      const double lower = std::min(0.0, s), upper = std::max(0.0, s);
      const double piece = simpson(f, lower, upper, 2000);
      const double expected = s < 0.0 ? 0.5 - piece : 0.5 + piece;
      EXPECT_NEAR(kernel.cumulative(s, w), expected, 1e-10) << kernel.name << " s=" << s;
    }
  }
}

TEST(CgKernel, SegmentAverageIsTheMeanOfTheDensityAlongTheSegment) {
  const double w = 2.0;
  const auto& lucy = find_cg_kernel("lucy", "/dem/output/kernel");
  const double a = 0.3, b = 1.4, s = 0.9;
  const double mean = simpson([&](double t) { return lucy.density(s - t, w); }, a, b, 2000) / (b - a);
  EXPECT_NEAR(lucy.segment_average(s, a, b, w), mean, 1e-12);
  EXPECT_NEAR(lucy.segment_average(s, b, a, w), mean, 1e-12);
  EXPECT_NEAR(lucy.segment_average(s, a, a, w), lucy.density(s - a, w), 1e-12);
}

TEST(CgKernel, UnknownNameNamesThePointerAndSuggests) {
  try {
    find_cg_kernel("lucky", "/dem/output/kernel");
    FAIL() << "no error";
  } catch (const granseg::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/dem/output/kernel"), std::string::npos) << message;
    EXPECT_NE(message.find("did you mean 'lucy'"), std::string::npos) << message;
  }
}
