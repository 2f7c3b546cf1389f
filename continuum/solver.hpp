#pragma once
// Running a continuum case: transient (CVODE BDF, banded analytic Jacobian) or steady (the zero-
// flux ODE in the logit variable plus the mass constraint, no time stepping).
#include "continuum/case.hpp"
#include "continuum/model.hpp"

#include <memory>
#include <string>
#include <vector>

namespace granseg::continuum {

struct SolverStats {
  long steps = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;
  long nonlinear_failures = 0;
  long error_test_failures = 0;
  double wall_seconds = 0.0;
};

struct ContinuumResult {
  std::vector<double> z;      // cell centres
  std::vector<double> faces;  // cell faces
  std::vector<double> widths;
  std::vector<double> times;             // record times; times[0] = 0 holds the initial state
  std::vector<double> profiles;          // [times.size()][z.size()] row-major
  std::vector<double> SI, COM_L, COM_S;  // one per record
  bool steady = false;                   // produced by the steady solver (one record at t = inf -> 0)
  bool stopped_early = false;            // the stop tolerance was met at stop_time
  double stop_time = 0.0;
  SolverStats stats;
  // Forward sensitivities dc/dx_k of every record (zero at the start), [k][records][cells]
  // row-major; empty unless the run was asked for them (TransientSolver::run with perturbations).
  std::vector<double> sensitivities;
  std::size_t sensitivity_count = 0;

  std::size_t cells() const { return z.size(); }
  std::size_t records() const { return times.size(); }
  const double* profile(std::size_t record) const { return profiles.data() + record * z.size(); }
  const double* sensitivity(std::size_t k, std::size_t record) const {
    return sensitivities.data() + (k * records() + record) * z.size();
  }
  std::vector<double> final_profile() const;
};

// Runs the case as its mode says.
ContinuumResult solve(const ContinuumCase& spec);

// CVODE from the case's initial state (or `initial`, one value per cell, when not empty).
// RunError (naming the SUNDIALS function) on solver failure, max_steps or wall-clock limit.
ContinuumResult solve_transient(const ContinuumCase& spec, const std::vector<double>& initial = {});

// The steady profile with the case's mass; one record.
ContinuumResult solve_steady(const ContinuumCase& spec);

// One parameter x to differentiate the solution by: the case at x + span/2 and at x - span/2,
// differing from the run's case only in closure parameters (DiscreteModel::closure_derivative).
struct ClosurePerturbation {
  ContinuumCase plus, minus;
  double span = 1.0;
};

// The steady profile and its derivatives dc/dx_k by each perturbation's parameter, with the
// mass held (result.sensitivities, [k][1][cells], sensitivity_count = K): forward-mode
// differentiation of the steady solve's own arithmetic (quadrature or RK4 shooting, then the
// mass shift), so they are the exact derivatives of what solve_steady returns wherever the
// closures are linear in the parameter. At most 11 parameters; InputError when a perturbed case
// differs from `spec` in more than closure parameters.
ContinuumResult solve_steady(const ContinuumCase& spec, const std::vector<ClosurePerturbation>& perturbations);

// Reusable CVODE memory for many runs of the same size (sweeps, inverse fits): the second and
// later runs of the same cell count re-initialise instead of re-allocating.
class TransientSolver {
 public:
  TransientSolver();
  ~TransientSolver();
  TransientSolver(const TransientSolver&) = delete;
  TransientSolver& operator=(const TransientSolver&) = delete;

  ContinuumResult run(const ContinuumCase& spec, const std::vector<double>& initial = {});
  // The same run with CVODES forward sensitivities dc/dx_k, one per perturbation, integrated
  // on the state's steps with the state's tolerances (x should be scaled so that dc/dx is O(c)).
  ContinuumResult run(const ContinuumCase& spec, const std::vector<double>& initial,
                      const std::vector<ClosurePerturbation>& perturbations);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace granseg::continuum
