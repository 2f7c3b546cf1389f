// The kinematic inputs at given heights (continuum/kinematics.cpp): hydrostatic pressure from a
// constant or tabulated solid fraction, the pressure head, and tables interpolated by monotone
// (Steffen) splines, linear for two points.
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "continuum/kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

namespace granseg::continuum {
namespace {

std::vector<double> heights(double H, std::size_t n) {
  std::vector<double> z(n);
  for (std::size_t i = 0; i < n; ++i) z[i] = H * static_cast<double>(i) / static_cast<double>(n - 1);
  return z;
}

FieldNeeds pressure_and_head() {
  FieldNeeds needs;
  needs.pressure = true;
  needs.solid_fraction = true;
  return needs;
}

// p(z) = load + rho g phi (H - z) and l_p = p / (phi rho g): a few operations per point, so
// round-off of the largest value (p(0) = 31.6) is all the error there may be.
TEST(Kinematics, HydrostaticPressureWithAConstantSolidFraction) {
  ContinuumCase spec = testing::anchor_case(20);
  spec.kinematics.pressure = PressureSpec{};
  spec.kinematics.pressure->load = 3.0;
  spec.kinematics.pressure->g = 2.0;
  spec.kinematics.solid_fraction = SolidFractionSpec{SolidFractionSpec::Kind::constant, 0.58, {}};
  const double rho = spec.kinematics.pressure->rho;
  for (const PointKinematics& p : evaluate_kinematics(spec, pressure_and_head(), heights(25.0, 11))) {
    const double expected = 3.0 + rho * 2.0 * 0.58 * (25.0 - p.z);
    EXPECT_NEAR(p.p, expected, 4e-15 * 32.0) << "z = " << p.z;
    EXPECT_EQ(p.phi, 0.58);
    EXPECT_NEAR(p.head, 3.0 / (0.58 * rho * 2.0) + (25.0 - p.z), 4e-15 * 30.0) << "z = " << p.z;
  }
}

// The inertial number from the case's own gdot, p and phi, with the bed's fixed mean diameter
// (d_mean, else the mixture at c_mean): a few operations per point.
TEST(Kinematics, TheInertialNumberUsesTheBedsMeanDiameter) {
  ContinuumCase spec = testing::anchor_case(20);
  spec.kinematics.pressure = PressureSpec{};
  spec.kinematics.pressure->load = 3.0;
  spec.kinematics.solid_fraction = SolidFractionSpec{SolidFractionSpec::Kind::constant, 0.58, {}};
  spec.segregation = {{"inertial", {0.1, 0.05}}};
  const FieldNeeds needs = required_fields(spec);
  ASSERT_TRUE(needs.inertial_number && needs.shear_rate && needs.pressure && needs.solid_fraction);
  const double rho = spec.kinematics.pressure->rho;
  for (const std::optional<double> d_mean : {std::optional<double>{}, std::optional<double>{1.1}}) {
    spec.d_mean = d_mean;
    const double dbar = d_mean ? *d_mean : spec.c_mean * spec.d_L() + (1.0 - spec.c_mean) * spec.d_S;
    for (const PointKinematics& p : evaluate_kinematics(spec, needs, heights(25.0, 6))) {
      EXPECT_NEAR(p.I, p.gdot * dbar / std::sqrt(p.p / (0.58 * rho)), 1e-14 * p.I) << "z = " << p.z;
      EXPECT_GT(p.I, 0.0);
    }
  }
}

// With a tabulated phi the weight above z is the spline's integral: a two-point table is the
// straight line phi = 0.55 + 0.002 z, whose integral is exact (to round-off); with three
// points dp/dz = -rho g phi(z) holds up to the O(dz^2) of a central difference (phi'' dz^2 / 6
// < 1e-9 here).
TEST(Kinematics, HydrostaticPressureIntegratesATabulatedSolidFraction) {
  ContinuumCase spec = testing::anchor_case(20);
  spec.kinematics.pressure = PressureSpec{};
  spec.kinematics.pressure->load = 1.5;
  spec.kinematics.solid_fraction = SolidFractionSpec{SolidFractionSpec::Kind::table, 0.6, {{0, 25}, {0.55, 0.6}}};
  const double w = spec.kinematics.pressure->rho * spec.kinematics.pressure->g;
  for (const PointKinematics& p : evaluate_kinematics(spec, pressure_and_head(), heights(25.0, 11))) {
    const double integral = 0.55 * (25.0 - p.z) + 0.001 * (25.0 * 25.0 - p.z * p.z);
    EXPECT_NEAR(p.p, 1.5 + w * integral, 1e-14 * 30.0) << "z = " << p.z;
    EXPECT_NEAR(p.phi, 0.55 + 0.002 * p.z, 1e-15) << "z = " << p.z;
    EXPECT_NEAR(p.head, p.p / (p.phi * w), 1e-15 * p.head) << "z = " << p.z;
  }

  spec.kinematics.solid_fraction->table = {{0, 10, 25}, {0.55, 0.6, 0.58}};
  const double dz = 1e-3;
  for (const double z : {0.5, 4.0, 9.0, 12.0, 20.0, 24.5}) {
    const auto p = evaluate_kinematics(spec, pressure_and_head(), {z - dz, z, z + dz});
    EXPECT_NEAR((p[2].p - p[0].p) / (2 * dz), -w * p[1].phi, 1e-8) << "z = " << z;
  }
  EXPECT_NEAR(evaluate_kinematics(spec, pressure_and_head(), {25.0})[0].p, 1.5, 1e-14);  // the load alone on top
}

// A pressure table is read as given (no hydrostatic part, no solid fraction needed) and, like
// every table, passes through its nodes and does not overshoot between them.
TEST(Kinematics, APressureTableIsInterpolatedMonotonically) {
  ContinuumCase spec = testing::anchor_case(20);
  spec.kinematics.pressure = PressureSpec{PressureSpec::Kind::table, 99.0, {{0, 5, 6, 25}, {20, 18, 2, 0}}};
  FieldNeeds needs;
  needs.pressure = true;
  const auto nodes = evaluate_kinematics(spec, needs, {0, 5, 6, 25});
  const std::vector<double> expected{20, 18, 2, 0};
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(nodes[k].p, expected[k], 1e-14 * 20) << "node " << k;
  double previous = 21.0;
  for (const PointKinematics& p : evaluate_kinematics(spec, needs, heights(25.0, 501))) {
    EXPECT_LE(p.p, previous) << "z = " << p.z;  // monotone data, monotone interpolant
    EXPECT_GE(p.p, 0.0) << "z = " << p.z;
    previous = p.p;
  }
}

// A shear-rate table: Steffen between three or more nodes (no overshoot past a sharp drop,
// where a cubic spline would go negative or above the plateau), linear between two, and the
// gradient only when a term needs it.
TEST(Kinematics, AShearRateTableAndItsGradient) {
  ContinuumCase spec = testing::anchor_case(20);
  spec.kinematics.shear_rate = ShearRateSpec{ShearRateSpec::Kind::table, 0, 1, 0, {{0, 4, 5, 25}, {1, 1, 0, 0}}};
  FieldNeeds needs;
  needs.shear_rate = true;
  needs.shear_rate_gradient = true;
  double previous = 1.0;
  for (const PointKinematics& p : evaluate_kinematics(spec, needs, heights(25.0, 501))) {
    EXPECT_LE(p.gdot, previous) << "z = " << p.z;
    EXPECT_LE(p.gdot, 1.0) << "z = " << p.z;
    EXPECT_GE(p.gdot, 0.0) << "z = " << p.z;
    EXPECT_LE(p.dgdot_dz, 0.0) << "z = " << p.z;
    if (p.z <= 4.0 || p.z >= 5.0) {
      EXPECT_EQ(p.gdot, p.z <= 4.0 ? 1.0 : 0.0) << "z = " << p.z;  // flat data, flat interpolant
      EXPECT_EQ(p.dgdot_dz, 0.0) << "z = " << p.z;
    }
    previous = p.gdot;
  }
  // Two points: the straight line and its slope.
  spec.kinematics.shear_rate->table = {{0, 25}, {0.5, 0.0}};
  for (const PointKinematics& p : evaluate_kinematics(spec, needs, heights(25.0, 11))) {
    EXPECT_NEAR(p.gdot, 0.5 * (1.0 - p.z / 25.0), 1e-16) << "z = " << p.z;
    EXPECT_NEAR(p.dgdot_dz, -0.02, 1e-17) << "z = " << p.z;
  }
  needs.shear_rate_gradient = false;
  for (const PointKinematics& p : evaluate_kinematics(spec, needs, heights(25.0, 5))) EXPECT_EQ(p.dgdot_dz, 0.0);
}

TEST(Kinematics, AMissingFieldIsNamed) {
  ContinuumCase spec = testing::anchor_case(20);
  FieldNeeds needs;
  needs.pressure = true;
  try {
    evaluate_kinematics(spec, needs, {1.0});
    FAIL() << "no pressure given";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/continuum/kinematics/pressure: required key is missing"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace granseg::continuum
