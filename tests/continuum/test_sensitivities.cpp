// CVODES forward sensitivities of the transient solve with respect to closure parameters:
// the parameter derivative of the right-hand side against differences of the right-hand side,
// and whole sensitivity trajectories against central differences of two whole runs.
#include "case_helpers.hpp"
#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "continuum/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace granseg::continuum {
namespace {

// Kinematic plus temperature segregation, shear-rate diffusion, all fields non-trivial, on a
// stretched grid (testing::rich_case); concentration-weighted dbar and the asymmetry factor
// make the face coefficients depend on c (the general path of the flux).
ContinuumCase coupled_case(long cells) {
  ContinuumCase spec = testing::rich_case(cells);
  spec.segregation = {{"kinematic", {0.1, 0.2}}, {"temperature", {-0.02}}};
  spec.d_mean.reset();
  spec.factors.asymmetry_alpha = 0.3;
  return spec;
}

// One closure parameter of a case, by where it lives.
struct Knob {
  const char* name;
  std::function<double&(ContinuumCase&)> at;
};

std::vector<Knob> knobs() {
  return {{"S", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[0]; }},
          {"kappa", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[1]; }},
          {"S_T", [](ContinuumCase& c) -> double& { return c.segregation[1].parameters[0]; }},
          {"A", [](ContinuumCase& c) -> double& { return c.diffusion.parameters[0]; }},
          {"alpha", [](ContinuumCase& c) -> double& { return c.factors.asymmetry_alpha; }}};
}

// Pressure weakening q *= (1 + p/p_ref)^-beta on the coupled case: the one closure part that is
// not linear in its parameters, so its closure derivative is a central difference of q0
// (second order in the span) rather than exact.
ContinuumCase weakened_case(long cells) {
  ContinuumCase spec = coupled_case(cells);
  spec.factors.pressure_reference = 4.0;
  spec.factors.pressure_exponent = 0.8;
  return spec;
}

std::vector<Knob> weakening_knobs() {
  return {{"p_ref", [](ContinuumCase& c) -> double& { return *c.factors.pressure_reference; }},
          {"beta", [](ContinuumCase& c) -> double& { return c.factors.pressure_exponent; }},
          {"S", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[0]; }}};
}

ClosurePerturbation perturb(const ContinuumCase& spec, const Knob& knob, double h) {
  ClosurePerturbation p{spec, spec, 2 * h};
  knob.at(p.plus) += h;
  knob.at(p.minus) -= h;
  return p;
}

// d(dc/dt)/dx of the model against central differences of the right-hand side, at a random
// state. The difference quotient with h = 1e-4 of the parameter is exact to O(h^2) and its
// round-off is eps / 1e-4 = 1e-12 of the rhs; the derivative of pressure weakening is itself a
// central difference of q0 (second order). 1.6e-11 to 6e-10 measured: 3e-9 is a few times that.
void expect_rhs_derivatives_match(const ContinuumCase& spec, const std::vector<Knob>& knob_list,
                                  const std::string& label) {
  const DiscreteModel model(spec);
  const std::size_t n = model.size();
  std::mt19937 random(5);
  std::uniform_real_distribution<double> uniform(0.02, 0.98);
  std::vector<double> c(n), analytic(n), up(n), down(n);
  for (auto& x : c) x = uniform(random);
  for (const Knob& knob : knob_list) {
    ContinuumCase base = spec;
    const double h = 1e-4 * std::max(std::fabs(knob.at(base)), 1e-2);
    const ClosurePerturbation p = perturb(spec, knob, h);
    model.parameter_rhs(c.data(), {model.closure_derivative(p.plus, p.minus, p.span)}, analytic.data());
    DiscreteModel(p.plus).rhs(c.data(), up.data());
    DiscreteModel(p.minus).rhs(c.data(), down.data());
    double scale = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) scale = std::max(scale, std::fabs(analytic[i]));
    ASSERT_GT(scale, 0.0) << knob.name << label;
    for (std::size_t i = 0; i < n; ++i) worst = std::max(worst, std::fabs(analytic[i] - (up[i] - down[i]) / (2 * h)));
    EXPECT_LT(worst / scale, 3e-9) << knob.name << label;
  }
}

TEST(Sensitivities, ParameterDerivativeOfTheRightHandSideMatchesDifferences) {
  expect_rhs_derivatives_match(coupled_case(40), knobs(), "");
  // Fixed dbar and no asymmetry: coefficients computed once (alpha = 0 -/+ h would leave its range).
  ContinuumCase frozen = coupled_case(40);
  frozen.d_mean = 1.25;
  frozen.factors.asymmetry_alpha = 0.0;
  std::vector<Knob> without_alpha = knobs();
  without_alpha.pop_back();
  expect_rhs_derivatives_match(frozen, without_alpha, " (frozen coefficients)");
}

TEST(Sensitivities, PressureWeakeningParametersInTheRightHandSide) {
  expect_rhs_derivatives_match(weakened_case(40), weakening_knobs(), " (pressure weakening)");
}

// D = A gdot dbar^2 (1 - beta c) on the coupled case: beta enters the face coefficients through c.
ContinuumCase composition_case(long cells) {
  ContinuumCase spec = coupled_case(cells);
  spec.diffusion = {"shear_rate_composition", {0.042, 0.6}};
  return spec;
}

std::vector<Knob> composition_knobs() {
  return {{"A", [](ContinuumCase& c) -> double& { return c.diffusion.parameters[0]; }},
          {"beta", [](ContinuumCase& c) -> double& { return c.diffusion.parameters[1]; }},
          {"S", [](ContinuumCase& c) -> double& { return c.segregation[0].parameters[0]; }}};
}

TEST(Sensitivities, CompositionDiffusionParametersInTheRightHandSide) {
  expect_rhs_derivatives_match(composition_case(40), composition_knobs(), " (composition diffusion)");
  ContinuumCase fixed = composition_case(40);
  fixed.d_mean = 1.25;
  fixed.factors.asymmetry_alpha = 0.0;
  expect_rhs_derivatives_match(fixed, composition_knobs(), " (composition diffusion, fixed dbar)");
}

// CVODES sensitivities against central differences of two whole runs per parameter.
void expect_trajectories_match(ContinuumCase spec, const std::vector<Knob>& knob_list) {
  spec.initial.kind = InitialSpec::Kind::mixed;
  spec.time.t_end = 200.0;
  spec.time.outputs = {10.0, 50.0, 200.0};
  spec.time.stop_tolerance = 0.0;
  spec.solver.rtol = 1e-10;
  spec.solver.atol = 1e-14;
  std::vector<ClosurePerturbation> perturbations;
  std::vector<double> steps;
  for (const Knob& knob : knob_list) {
    // Scaled to the parameter, as a fit would (dc/d ln x for the positive ones).
    const double scale = std::max(std::fabs(knob.at(spec)), 1e-2);
    const double h = 1e-5 * scale;
    ClosurePerturbation p = perturb(spec, knob, h);
    p.span /= scale;
    perturbations.push_back(p);
    steps.push_back(h);
  }
  TransientSolver solver;
  const ContinuumResult with = solver.run(spec, {}, perturbations);
  ASSERT_EQ(with.sensitivity_count, perturbations.size());
  ASSERT_EQ(with.sensitivities.size(), perturbations.size() * with.records() * with.cells());
  for (std::size_t k = 0; k < perturbations.size(); ++k) {
    const ContinuumResult up = solve_transient(perturbations[k].plus);
    const ContinuumResult down = solve_transient(perturbations[k].minus);
    const double scale = std::max(std::fabs(knob_list[k].at(spec)), 1e-2);
    for (std::size_t r = 0; r < with.records(); ++r) {
      double biggest = 0.0, worst = 0.0;
      for (std::size_t i = 0; i < with.cells(); ++i) {
        const double fd = (up.profile(r)[i] - down.profile(r)[i]) / (2 * steps[k]) * scale;
        biggest = std::max(biggest, std::fabs(fd));
        worst = std::max(worst, std::fabs(with.sensitivity(k, r)[i] - fd));
      }
      if (r == 0) {
        EXPECT_EQ(worst, 0.0) << knob_list[k].name << ": the start does not depend on the parameter";
        continue;
      }
      ASSERT_GT(biggest, 1e-6) << knob_list[k].name << " record " << r;
      // Both sides carry the integrator's error at rtol = 1e-10, which the differences over a
      // span of 2e-5 of the parameter amplify: 3e-9 to 5.4e-5 measured.
      EXPECT_LT(worst / biggest, 2e-4) << knob_list[k].name << " record " << r;
    }
  }
}

TEST(Sensitivities, TrajectoriesMatchCentralDifferencesOfWholeRuns) {
  expect_trajectories_match(coupled_case(60), knobs());
}

TEST(Sensitivities, PressureWeakeningTrajectoriesMatchCentralDifferences) {
  expect_trajectories_match(weakened_case(60), weakening_knobs());
}

TEST(Sensitivities, CompositionDiffusionTrajectoriesMatchCentralDifferences) {
  expect_trajectories_match(composition_case(60), composition_knobs());
}

TEST(Sensitivities, AReusedSolverRunsWithoutThemAsAFreshOne) {
  ContinuumCase spec = coupled_case(40);
  spec.time.t_end = 100.0;
  spec.time.outputs = {20.0, 100.0};
  TransientSolver solver;
  const ContinuumResult first = solver.run(spec, {}, {perturb(spec, knobs()[0], 1e-5)});
  EXPECT_EQ(first.sensitivity_count, 1u);
  const ContinuumResult plain = solver.run(spec);
  const ContinuumResult fresh = solve_transient(spec);
  EXPECT_EQ(plain.sensitivity_count, 0u);
  EXPECT_TRUE(plain.sensitivities.empty());
  EXPECT_EQ(plain.profiles, fresh.profiles);
  EXPECT_EQ(plain.stats.steps, fresh.stats.steps);
  // Two, then one again: CVODES's sensitivity memory is rebuilt for another count.
  const ContinuumResult two = solver.run(spec, {}, {perturb(spec, knobs()[0], 1e-5), perturb(spec, knobs()[3], 1e-6)});
  const ContinuumResult one = solver.run(spec, {}, {perturb(spec, knobs()[3], 1e-6)});
  ASSERT_EQ(two.sensitivity_count, 2u);
  ASSERT_EQ(one.sensitivity_count, 1u);
  for (std::size_t i = 0; i < one.cells(); ++i)
    // The state's steps do not depend on how many sensitivities ride along (identical measured).
    EXPECT_NEAR(one.sensitivity(0, 2)[i], two.sensitivity(1, 2)[i], 1e-15 * (1 + std::fabs(one.sensitivity(0, 2)[i])));
}

TEST(Sensitivities, APerturbationOnAnotherGridIsRefused) {
  ContinuumCase spec = coupled_case(40);
  ClosurePerturbation p = perturb(spec, knobs()[0], 1e-5);
  p.minus.grid.cells = 41;
  TransientSolver solver;
  try {
    solver.run(spec, {}, {p});
    FAIL() << "a perturbed case on another grid was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grid"), std::string::npos) << e.what();
  }
  p = perturb(spec, knobs()[0], 0.0);
  EXPECT_THROW(solver.run(spec, {}, {p}), InputError);
}

}  // namespace
}  // namespace granseg::continuum
