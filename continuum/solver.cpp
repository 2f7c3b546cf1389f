#include "continuum/solver.hpp"

#include "common/errors.hpp"
#include "continuum/cvode_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace granseg::continuum {

namespace {

using Clock = std::chrono::steady_clock;

std::string text(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

// The finite-volume model seen as an ODE system, with the run's wall-clock guard.
class ModelSystem final : public OdeSystem {
 public:
  ModelSystem(const DiscreteModel& model, double max_wall_seconds)
      : model_(model),
        deadline_(Clock::now() +
                  std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(max_wall_seconds))),
        max_wall_seconds_(max_wall_seconds) {}
  std::size_t size() const override { return model_.size(); }
  void eval(double t, const double* y, double* ydot) override {
    if ((++evaluations_ & 63u) == 0 && Clock::now() > deadline_) {
      throw RunError("the wall-clock limit /continuum/solver/max_wall_seconds = " + text(max_wall_seconds_) +
                     " s was reached at t = " + text(t));
    }
    model_.rhs(y, ydot);
    for (std::size_t i = 0; i < model_.size(); ++i) {
      if (!std::isfinite(ydot[i])) throw RecoverableEvaluationError("non-finite dc/dt");
    }
  }
  void jacobian(double, const double* y, double* lower, double* diag, double* upper) override {
    model_.jacobian(y, lower, diag, upper);
  }
  void differentiate_by(std::vector<ClosureDerivative> derivatives) {
    derivatives_ = std::move(derivatives);
    lower_.assign(model_.size(), 0.0);
    diag_.assign(model_.size(), 0.0);
    upper_.assign(model_.size(), 0.0);
    parameter_rates_.assign(derivatives_.size() * model_.size(), 0.0);
    cached_y_.clear();
  }
  std::size_t sensitivity_count() const override { return derivatives_.size(); }
  // ds/dt = J s + df/dx with the analytic tridiagonal J, for all parameters at once. J and df/dx
  // depend on y alone, and CVODES's staggered corrector asks again at the same y for every
  // sensitivity iteration of a step: they are kept until y changes.
  void sensitivity_rhs(double, const double* y, const double* const* s, double* const* sdot) override {
    const std::size_t n = model_.size();
    if (cached_y_.size() != n || !std::equal(y, y + n, cached_y_.begin())) {
      model_.jacobian(y, lower_.data(), diag_.data(), upper_.data());
      model_.parameter_rhs(y, derivatives_, parameter_rates_.data());
      cached_y_.assign(y, y + n);
    }
    for (std::size_t k = 0; k < derivatives_.size(); ++k) {
      const double* sk = s[k];
      const double* rate = parameter_rates_.data() + k * n;
      double* out = sdot[k];
      for (std::size_t i = 0; i < n; ++i) {
        double js = diag_[i] * sk[i];
        if (i > 0) js += lower_[i] * sk[i - 1];
        if (i + 1 < n) js += upper_[i] * sk[i + 1];
        out[i] = rate[i] + js;
        if (!std::isfinite(out[i])) throw RecoverableEvaluationError("non-finite sensitivity right-hand side");
      }
    }
  }
  // The semi-discrete system keeps 0 <= c <= 1 exactly, but a BDF step may overshoot a bound by
  // about atol where c approaches it. Such overshoots are moved back onto the bound and their
  // mass is returned to the cells in proportion to h c (1-c), so the mass sum is unchanged.
  void project(const double* c, double* correction) override {
    const Grid& grid = model_.grid();
    const std::size_t n = grid.size();
    double moved = 0.0;
    bool any = false;
    for (std::size_t i = 0; i < n; ++i) {
      const double inside = std::clamp(c[i], 0.0, 1.0);
      correction[i] = inside - c[i];
      if (correction[i] != 0.0) {
        any = true;
        moved += grid.widths[i] * correction[i];
      }
    }
    if (!any) return;
    double weight = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double inside = c[i] + correction[i];
      weight += grid.widths[i] * grid.widths[i] * inside * (1.0 - inside);
    }
    if (!(weight > 0.0)) return;
    for (std::size_t i = 0; i < n; ++i) {
      const double inside = c[i] + correction[i];
      correction[i] -= moved * grid.widths[i] * inside * (1.0 - inside) / weight;
    }
  }

 private:
  const DiscreteModel& model_;
  Clock::time_point deadline_;
  double max_wall_seconds_;
  unsigned evaluations_ = 0;
  std::vector<ClosureDerivative> derivatives_;
  std::vector<double> lower_, diag_, upper_;
  std::vector<double> parameter_rates_;  // df/dx_k at cached_y_, [k][n]
  std::vector<double> cached_y_;
};

void record(ContinuumResult& result, const Grid& grid, double t, const double* c) {
  result.times.push_back(t);
  result.profiles.insert(result.profiles.end(), c, c + grid.size());
  const Segregation s = segregation_index(grid, c);
  result.SI.push_back(s.SI);
  result.COM_L.push_back(s.COM_L);
  result.COM_S.push_back(s.COM_S);
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::fabs(x));
  return m;
}

}  // namespace

std::vector<double> ContinuumResult::final_profile() const {
  if (times.empty()) return {};
  const double* last = profile(records() - 1);
  return std::vector<double>(last, last + cells());
}

struct TransientSolver::Impl {
  CvodeIntegrator integrator;
};

TransientSolver::TransientSolver() : impl_(std::make_unique<Impl>()) {}
TransientSolver::~TransientSolver() = default;

ContinuumResult TransientSolver::run(const ContinuumCase& spec, const std::vector<double>& initial) {
  return run(spec, initial, {});
}

ContinuumResult TransientSolver::run(const ContinuumCase& spec, const std::vector<double>& initial,
                                     const std::vector<ClosurePerturbation>& perturbations) {
  const auto started = Clock::now();
  if (spec.mode != ContinuumCase::Mode::transient) {
    ContinuumCase as_transient = spec;
    as_transient.mode = ContinuumCase::Mode::transient;
    check_continuum_case(as_transient);
  } else {
    check_continuum_case(spec);
  }
  const DiscreteModel model(spec);
  const Grid& grid = model.grid();
  std::vector<double> c0 = initial.empty() ? model.initial_state() : initial;
  if (c0.size() != grid.size()) {
    throw InputError("initial profile: expected " + std::to_string(grid.size()) + " cells, got " +
                     std::to_string(c0.size()));
  }
  ContinuumResult result;
  result.z = grid.centres;
  result.faces = grid.faces;
  result.widths = grid.widths;
  result.profiles.reserve((spec.time.outputs.size() + 1) * grid.size());
  record(result, grid, 0.0, c0.data());

  ModelSystem system(model, spec.solver.max_wall_seconds);
  const std::size_t parameters = perturbations.size();
  const std::size_t records = spec.time.outputs.size() + 1;
  if (parameters > 0) {
    std::vector<ClosureDerivative> derivatives;
    for (const auto& p : perturbations) derivatives.push_back(model.closure_derivative(p.plus, p.minus, p.span));
    system.differentiate_by(std::move(derivatives));
    // [k][records][cells], written in place; record 0 stays 0: the start does not depend on x.
    result.sensitivities.assign(parameters * records * grid.size(), 0.0);
  }
  result.sensitivity_count = parameters;
  std::vector<double> sensitivities_now;
  CvodeIntegrator& integrator = impl_->integrator;
  IntegratorSettings settings;
  settings.rtol = spec.solver.rtol;
  settings.atol = spec.solver.atol;
  settings.max_order = static_cast<int>(spec.solver.max_order);
  settings.setup_frequency = spec.solver.setup_frequency;
  settings.jacobian_frequency = spec.solver.jacobian_frequency;
  integrator.initialize(system, 0.0, c0.data(), settings);
  const bool watch_rate = spec.time.stop_tolerance > 0.0;
  std::vector<double> rate;
  double t = 0.0;
  for (const double t_out : spec.time.outputs) {
    if (!result.stopped_early) {
      integrator.set_stop_time(t_out);
      while (t < t_out) {
        const long remaining = spec.solver.max_steps - integrator.counters().steps;
        if (remaining <= 0) {
          throw RunError("/continuum/solver/max_steps = " + std::to_string(spec.solver.max_steps) +
                         " steps were used up at t = " + text(t) + " before t_end = " + text(spec.time.t_end));
        }
        integrator.set_max_steps(remaining);
        t = integrator.advance(t_out, watch_rate);
        if (integrator.hit_step_limit()) continue;
        if (watch_rate) {
          integrator.derivative(t, rate);
          if (max_abs(rate) < spec.time.stop_tolerance) {
            result.stopped_early = true;
            result.stop_time = t;
            break;
          }
        }
      }
    }
    const double* c = integrator.state();
    for (std::size_t i = 0; i < grid.size(); ++i) {
      if (!std::isfinite(c[i])) throw RunError("the solution became non-finite at t = " + text(t));
    }
    record(result, grid, t_out, c);
    if (parameters > 0) {
      integrator.sensitivities(sensitivities_now);
      const std::size_t r = result.records() - 1;  // the record just written
      for (std::size_t k = 0; k < parameters; ++k) {
        const double* sk = sensitivities_now.data() + k * grid.size();
        for (std::size_t i = 0; i < grid.size(); ++i) {
          if (!std::isfinite(sk[i])) throw RunError("a sensitivity became non-finite at t = " + text(t));
        }
        std::copy(sk, sk + grid.size(), result.sensitivities.begin() + (k * records + r) * grid.size());
      }
    }
  }
  if (!result.stopped_early) result.stop_time = t;
  const IntegratorCounters counters = integrator.counters();
  result.stats.steps = counters.steps;
  result.stats.rhs_evaluations = counters.rhs_evaluations;
  result.stats.jacobian_evaluations = counters.jacobian_evaluations;
  result.stats.nonlinear_failures = counters.nonlinear_failures;
  result.stats.error_test_failures = counters.error_test_failures;
  result.stats.wall_seconds = std::chrono::duration<double>(Clock::now() - started).count();
  return result;
}

ContinuumResult solve_transient(const ContinuumCase& spec, const std::vector<double>& initial) {
  TransientSolver solver;
  return solver.run(spec, initial);
}

ContinuumResult solve(const ContinuumCase& spec) {
  return spec.mode == ContinuumCase::Mode::steady ? solve_steady(spec) : solve_transient(spec);
}

}  // namespace granseg::continuum
