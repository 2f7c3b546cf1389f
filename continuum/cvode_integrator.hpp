#pragma once
// A thin C++ layer over SUNDIALS 6.4 CVODE(S) for banded (here tridiagonal) systems, in the shape
// Cantera uses: the physics implements OdeSystem; static C callbacks call it through a noexcept
// wrapper that turns exceptions into CVODE return codes (1 recoverable, -1 fatal) and keeps the
// exception to rethrow once CVODE has returned; every SUNDIALS flag is checked and turned into a
// RunError that names the SUNDIALS function; context, vectors, matrix and solver are RAII.
// Forward sensitivities (CVODES, staggered corrector, outside the error test) run when the system
// declares parameters; their right-hand side is the system's, so it can use its analytic Jacobian.
#include <cstddef>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace granseg::continuum {

// Thrown by an OdeSystem to ask CVODE for a smaller step (e.g. a non-finite trial state).
struct RecoverableEvaluationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OdeSystem {
 public:
  virtual ~OdeSystem() = default;
  virtual std::size_t size() const = 0;
  virtual void eval(double t, const double* y, double* ydot) = 0;
  // d ydot_i / d y_j for j = i-1, i, i+1.
  virtual void jacobian(double t, const double* y, double* lower, double* diag, double* upper) = 0;
  // After each step: write into `correction` what moves y back onto its invariant set (CVODE's
  // projection, BDF only). The default leaves y as it is.
  virtual void project(const double* /*y*/, double* correction) {
    for (std::size_t i = 0; i < size(); ++i) correction[i] = 0.0;
  }
  // Forward sensitivities s_k = dy/dp_k, k < sensitivity_count() (0: none, the default). They
  // start at 0 and are judged with the state's tolerances, so a system should scale its
  // parameters to make s_k about as large as y (e.g. derivatives in ln p).
  virtual std::size_t sensitivity_count() const { return 0; }
  // ds_k/dt = J(y) s_k + df/dp_k for every k.
  virtual void sensitivity_rhs(double /*t*/, const double* /*y*/, const double* const* /*s*/, double* const* /*sdot*/) {
  }
};

// CVODE's tolerances and the optional inputs granseg sets (continuum/CASE.md, "solver").
struct IntegratorSettings {
  double rtol = 1e-8, atol = 1e-12;
  int max_order = 5;            // BDF order limit (CVodeSetMaxOrd), 1..5
  long setup_frequency = 5;     // steps between Newton-matrix updates (CVodeSetLSetupFrequency)
  long jacobian_frequency = 1;  // steps between Jacobian evaluations (CVodeSetJacEvalFrequency)
};

// Which implementation of the vector, band-matrix and band-solver kernels CVODE runs on:
// granseg's compiled ones (continuum/sundials_kernels.hpp, the default) or the library's own.
// Both give bit-identical results; the choice exists so that tests can show it.
enum class Kernels { granseg, sundials };

struct IntegratorCounters {
  long steps = 0, rhs_evaluations = 0, jacobian_evaluations = 0;
  long nonlinear_failures = 0, error_test_failures = 0;
  long linear_setups = 0, nonlinear_iterations = 0;
};

class CvodeIntegrator {
 public:
  explicit CvodeIntegrator(Kernels kernels = Kernels::granseg);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // (Re)starts at t0 from y0; memory is reused when the size is unchanged (CVodeReInit).
  void initialize(OdeSystem& system, double t0, const double* y0, const IntegratorSettings& settings);
  void set_stop_time(double t);
  void set_max_steps(long steps);
  // One CVode call towards t_out (CV_ONE_STEP or CV_NORMAL); returns the time reached. With a
  // stop time at t_out it lands exactly on it.
  double advance(double t_out, bool one_step);
  const double* state() const;
  // dy/dt at t (from CVODE's interpolating polynomial, no extra right-hand side evaluation).
  void derivative(double t, std::vector<double>& dydt);
  // The sensitivities at the time the last advance() reached, [k][i] row-major (CVodeGetSens);
  // empty when the system has none.
  void sensitivities(std::vector<double>& out);
  IntegratorCounters counters() const;
  // True when the last advance() hit CVODE's per-call step limit (CV_TOO_MUCH_WORK).
  bool hit_step_limit() const { return hit_step_limit_; }

  // Entry points of the C callbacks.
  int eval_no_throw(double t, const double* y, double* ydot) noexcept;
  int jacobian_no_throw(double t, const double* y, void* matrix) noexcept;
  int project_no_throw(const double* y, double* correction) noexcept;
  int sensitivity_no_throw(double t, const double* y, void* s, void* sdot) noexcept;

 private:
  struct Handles;
  std::unique_ptr<Handles> h_;
  Kernels kernels_;
  OdeSystem* system_ = nullptr;
  std::size_t n_ = 0;
  std::vector<double> lower_, diag_, upper_;
  std::size_t sensitivities_ = 0;  // of the running problem (0: off)
  std::vector<const double*> s_rows_;
  std::vector<double*> sdot_rows_;
  std::exception_ptr pending_;
  bool hit_step_limit_ = false;
  void allocate(std::size_t n, const double* y0, double t0);
  void apply(const IntegratorSettings& settings);
  void start_sensitivities(std::size_t count, const IntegratorSettings& settings);
  template <class Body>
  int guarded(Body&& body, bool recoverable) noexcept;
};

}  // namespace granseg::continuum
