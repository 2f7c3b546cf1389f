// The calibration's candidates are rows over the continuum's term table: these tests hold every
// candidate's q against the continuum's own closure evaluation, check that every parameter
// flagged linear in the table is linear (the sensitivities and the band rest on it) and that the
// nonlinear ones are differentiated to second order, and that a wrong parameter count throws.
#include "calibration/segregation_laws.hpp"
#include "continuum/closures.hpp"
#include "continuum/kinematics.hpp"
#include "continuum/model.hpp"
#include "shear_band_bed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace granseg::calibration {
namespace {

// A bed with every kinematic field the terms read, 20 d deep under a load of 5.
continuum::ContinuumCase bed_case() { return testing::shear_band_bed(20.0, 20, 5.0); }

// Distinct values per parameter, inside each one's domain, so that a swapped slot shows.
std::vector<double> trial_values(const SegregationLaw& law) {
  std::vector<double> v;
  for (std::size_t k = 0; k < law.parameters.size(); ++k) {
    const double x = 0.11 + 0.07 * static_cast<double>(k);
    v.push_back(law.parameters[k].domain == ParameterDomain::any ? -x : x);
  }
  return v;
}

const std::vector<double> heights = {0.3, 2.0, 5.5, 9.0, 14.0, 19.5};

TEST(ClosureTable, EveryCandidateQIsTheContinuumQ) {
  for (const SegregationLaw& law : segregation_laws()) {
    const std::vector<double> values = trial_values(law);
    const continuum::ContinuumCase spec = law.continuum_case(bed_case(), values);
    const continuum::ClosureScales scales = continuum::closure_scales(spec, heights);
    const auto points = continuum::evaluate_kinematics(spec, continuum::required_fields(spec), heights);
    for (double c : {0.0, 0.3, 0.9}) {
      for (std::size_t j = 0; j < heights.size(); ++j) {
        LocalState state{c, points[j]};
        // The continuum applies the asymmetry factor at the face, to the c-free scale q0.
        const double expected = scales.q0[j] * continuum::asymmetry_factor(spec.factors.asymmetry_alpha, c);
        EXPECT_EQ(law.q(values.data(), state), expected) << law.name << " at z = " << heights[j] << ", c = " << c;
      }
    }
  }
}

TEST(ClosureTable, EveryCandidateNamesItsTermsParametersAndFields) {
  for (const SegregationLaw& law : segregation_laws()) {
    std::size_t count = law.asymmetry ? 1 : 0;
    for (const auto* term : law.terms) count += term->parameters.size();
    EXPECT_EQ(law.parameters.size(), count) << law.name;
    EXPECT_EQ(law_start(law, 1.0, 1.5).size(), count) << law.name;
    const continuum::ContinuumCase spec = law.continuum_case(bed_case(), trial_values(law));
    const continuum::FieldNeeds needs = continuum::required_fields(spec);
    EXPECT_EQ(law.needs.temperature, needs.temperature) << law.name;
    EXPECT_EQ(law.needs.shear_rate_gradient, needs.shear_rate_gradient) << law.name;
  }
}

TEST(ClosureTable, AWrongNumberOfValuesThrows) {
  const SegregationLaw& law = find_segregation_law("kinematic_asymmetric", "/");
  EXPECT_THROW(law.continuum_case(bed_case(), {0.1, 0.2}), std::invalid_argument);
  EXPECT_THROW(law.continuum_case(bed_case(), {0.1, 0.2, 0.3, 0.4}), std::invalid_argument);
  EXPECT_NO_THROW(law.continuum_case(bed_case(), {0.1, 0.2, 0.3}));
}

// q(x + h) - 2 q(x) + q(x - h) over the bed, relative to |q|: zero to round-off for a parameter
// that q is linear in.
double second_difference(const SegregationLaw& law, std::vector<double> values, std::size_t k, double h, double c) {
  const auto q_at = [&](double x) {
    values[k] = x;
    const continuum::ContinuumCase spec = law.continuum_case(bed_case(), values);
    const auto points = continuum::evaluate_kinematics(spec, continuum::required_fields(spec), heights);
    double sum = 0.0;
    for (const auto& point : points) sum += law.q(values.data(), LocalState{c, point});
    return sum;
  };
  const double x = values[k];
  const double mid = q_at(x);
  return std::fabs(q_at(x + h) - 2.0 * mid + q_at(x - h)) / std::max(std::fabs(mid), 1e-300);
}

TEST(ClosureTable, ParametersFlaggedLinearAreLinearAndTheOthersAreNot) {
  for (const SegregationLaw& law : segregation_laws()) {
    const std::vector<double> values = trial_values(law);
    for (std::size_t k = 0; k < values.size(); ++k) {
      const double h = 0.05 * std::fabs(values[k]);
      const double curvature = second_difference(law, values, k, h, 0.4);
      // Linear: a few ulps of the sum of six terms; a nonlinear parameter at a 5 % step shows a
      // relative curvature many orders above that.
      if (law.parameters[k].linear) {
        EXPECT_LT(curvature, 1e-13) << law.name << "/" << law.parameters[k].name;
      } else {
        EXPECT_GT(curvature, 1e-8) << law.name << "/" << law.parameters[k].name;
      }
    }
  }
}

TEST(ClosureTable, DiffusionParametersFlaggedLinearAreLinear) {
  for (const auto& term : continuum::diffusion_terms()) {
    continuum::ContinuumCase spec = bed_case();
    for (std::size_t k = 0; k < term.parameters.size(); ++k) {
      spec.diffusion = {term.name, std::vector<double>(term.parameters.size(), 0.05)};
      const auto K_at = [&](double x) {
        spec.diffusion.parameters[k] = x;
        double sum = 0.0;
        for (double K : continuum::closure_scales(spec, heights).K) sum += K;
        return sum;
      };
      const double mid = K_at(0.05);
      const double curvature = std::fabs(K_at(0.06) - 2.0 * mid + K_at(0.04)) / mid;
      if (term.parameters[k].linear) {
        EXPECT_LT(curvature, 1e-13) << term.name << "/" << term.parameters[k].name;
      } else {
        EXPECT_GT(curvature, 1e-8) << term.name << "/" << term.parameters[k].name;
      }
    }
  }
}

}  // namespace
}  // namespace granseg::calibration
