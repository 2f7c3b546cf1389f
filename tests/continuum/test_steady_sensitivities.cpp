// The steady profile's derivatives by closure parameters (forward mode through the steady solve)
// against central differences of whole steady solves, on both of the steady solver's paths.
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace granseg::continuum {
namespace {

struct Knob {
  const char* name;
  std::function<double&(ContinuumCase&)> at;
};

ClosurePerturbation perturb(const ContinuumCase& spec, const Knob& knob, double h) {
  ClosurePerturbation p{spec, spec, 2 * h};
  knob.at(p.plus) += h;
  knob.at(p.minus) -= h;
  return p;
}

// The largest |forward-mode - central difference| over cells and knobs, relative to the largest
// derivative of that knob.
double worst_relative_gap(ContinuumCase spec, const std::vector<Knob>& knobs) {
  std::vector<ClosurePerturbation> perturbations;
  for (const Knob& k : knobs) perturbations.push_back(perturb(spec, k, 1e-3 * std::fabs(k.at(spec))));
  const ContinuumResult r = solve_steady(spec, perturbations);
  EXPECT_EQ(r.sensitivity_count, knobs.size());
  EXPECT_EQ(r.sensitivities.size(), knobs.size() * r.cells());
  // The profile itself is solve_steady's, bit for bit.
  const ContinuumResult plain = solve_steady(spec);
  EXPECT_EQ(r.profiles, plain.profiles);
  double worst = 0.0;
  for (std::size_t k = 0; k < knobs.size(); ++k) {
    // Central differences at relative steps 1e-3 and 5e-4, Richardson-extrapolated: truncation
    // error O(h^4), about 1e-11 of the derivative; the solves' own tolerance (1e-14 in the mass
    // shift) adds about 1e-14 / 5e-4 = 2e-11.
    const auto difference = [&](double relative) {
      const double h = relative * std::fabs(knobs[k].at(spec));
      ContinuumCase up = spec, down = spec;
      knobs[k].at(up) += h;
      knobs[k].at(down) -= h;
      const std::vector<double> cu = solve_steady(up).profiles, cd = solve_steady(down).profiles;
      std::vector<double> d(cu.size());
      for (std::size_t i = 0; i < cu.size(); ++i) d[i] = (cu[i] - cd[i]) / (2 * h);
      return d;
    };
    const std::vector<double> coarse = difference(1e-3), fine = difference(5e-4);
    double scale = 0.0, gap = 0.0;
    for (std::size_t i = 0; i < r.cells(); ++i) {
      const double fd = (4.0 * fine[i] - coarse[i]) / 3.0;
      const double ad = r.sensitivities[k * r.cells() + i];
      scale = std::max(scale, std::fabs(fd));
      gap = std::max(gap, std::fabs(fd - ad));
    }
    EXPECT_GT(scale, 0.0) << knobs[k].name;
    worst = std::max(worst, gap / scale);
  }
  return worst;
}

std::vector<Knob> kinematic_knobs() {
  return {{"S", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[0]; }},
          {"kappa", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[1]; }},
          {"A", [](ContinuumCase& c) -> double& { return c.diffusion.parameters[0]; }}};
}

// The reference's own error times a few: measured gaps are 2e-12 to 9e-11 on the quadrature
// path and up to 1.4e-9 on the shooting path (kappa), whose mass root is found to 1e-14 in s and
// so moves each difference by about 1e-14 / 5e-4.
constexpr double tolerance = 5e-9;

TEST(SteadySensitivities, QuadraturePathMatchesDifferencesOfTheSolve) {
  ContinuumCase spec = testing::rich_case(100);  // fixed dbar: q/D independent of c
  spec.segregation = {{"kinematic", {0.1, 0.2}}};
  EXPECT_LT(worst_relative_gap(spec, kinematic_knobs()), tolerance);
}

TEST(SteadySensitivities, ShootingPathMatchesDifferencesOfTheSolve) {
  ContinuumCase spec = testing::rich_case(100);
  spec.segregation = {{"kinematic", {0.1, 0.2}}};
  spec.d_mean.reset();  // concentration-weighted dbar and asymmetry: q/D depends on c
  spec.factors.asymmetry_alpha = 0.3;
  std::vector<Knob> knobs = kinematic_knobs();
  knobs.push_back({"alpha", [](ContinuumCase& c) -> double& { return c.factors.asymmetry_alpha; }});
  EXPECT_LT(worst_relative_gap(spec, knobs), tolerance);
}

TEST(SteadySensitivities, TemperatureDrivenLawAndDiffusion) {
  ContinuumCase spec = testing::rich_case(60);  // stretched grid, every kinematic field
  spec.segregation = {{"temperature", {0.05}}};
  spec.diffusion = {"temperature", {0.3}};
  spec.d_mean.reset();
  std::vector<Knob> knobs{{"S_T", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[0]; }},
                          {"B", [](ContinuumCase& c) -> double& { return c.diffusion.parameters[0]; }}};
  EXPECT_LT(worst_relative_gap(spec, knobs), tolerance);
}

// D = B dbar sqrt(T) (1 - beta c): the composition factor moves the solve onto the shooting path
// even at a fixed dbar, and beta is differentiated like alpha.
TEST(SteadySensitivities, CompositionDependentDiffusion) {
  for (const bool fixed_dbar : {true, false}) {
    ContinuumCase spec = testing::rich_case(60);
    spec.segregation = {{"shear_rate", {0.08}}};
    spec.diffusion = {"temperature_composition", {0.3, 0.6}};
    if (!fixed_dbar) spec.d_mean.reset();
    std::vector<Knob> knobs{{"S", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[0]; }},
                            {"B", [](ContinuumCase& c) -> double& { return c.diffusion.parameters[0]; }},
                            {"beta", [](ContinuumCase& c) -> double& { return c.diffusion.parameters[1]; }}};
    EXPECT_LT(worst_relative_gap(spec, knobs), tolerance) << (fixed_dbar ? "fixed dbar" : "dbar(c)");
  }
}

TEST(SteadySensitivities, MassIsHeld) {
  ContinuumCase spec = testing::anchor_case(80);
  spec.d_mean.reset();
  const ContinuumResult r = solve_steady(spec, {perturb(spec, kinematic_knobs()[0], 1e-4)});
  double dm = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < r.cells(); ++i) {
    dm += r.widths[i] * r.sensitivities[i];
    scale += r.widths[i] * std::fabs(r.sensitivities[i]);
  }
  EXPECT_LT(std::fabs(dm), 1e-12 * scale);  // a sum of 80 terms of either sign: round-off
}

TEST(SteadySensitivities, APerturbationOfAnotherScaleIsRefused) {
  ContinuumCase spec = testing::anchor_case(40);
  ClosurePerturbation p = perturb(spec, kinematic_knobs()[0], 1e-4);
  p.plus.H = 20.0;
  EXPECT_THROW(solve_steady(spec, {p}), InputError);
}

}  // namespace
}  // namespace granseg::continuum
