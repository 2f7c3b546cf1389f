#include "continuum/cvode_integrator.hpp"

#include "common/errors.hpp"
#include "continuum/sundials_kernels.hpp"

#include <cvodes/cvodes.h>
#include <cvodes/cvodes_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include <sstream>

namespace granseg::continuum {

namespace {

void check_flag(int flag, const char* function) {
  if (flag < 0) {
    throw RunError(std::string(function) + " failed: " + CVodeGetReturnFlagName(flag) + " (" + std::to_string(flag) +
                   ")");
  }
}

template <class T>
T* check_pointer(T* p, const char* function) {
  if (p == nullptr) throw RunError(std::string(function) + " returned NULL (out of memory?)");
  return p;
}

int rhs_callback(realtype t, N_Vector y, N_Vector ydot, void* user) {
  return static_cast<CvodeIntegrator*>(user)->eval_no_throw(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

int jacobian_callback(realtype t, N_Vector y, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
  return static_cast<CvodeIntegrator*>(user)->jacobian_no_throw(t, N_VGetArrayPointer(y), J);
}

int projection_callback(realtype, N_Vector y, N_Vector correction, realtype, N_Vector, void* user) {
  return static_cast<CvodeIntegrator*>(user)->project_no_throw(N_VGetArrayPointer(y), N_VGetArrayPointer(correction));
}

int sensitivity_callback(int, realtype t, N_Vector y, N_Vector, N_Vector* yS, N_Vector* ySdot, void* user, N_Vector,
                         N_Vector) {
  return static_cast<CvodeIntegrator*>(user)->sensitivity_no_throw(t, N_VGetArrayPointer(y), yS, ySdot);
}

// Failures are reported once, as a RunError naming the function; CVODE's own printout would
// be a second, differently worded message.
void silent_error_handler(int, const char*, const char*, char*, void*) {}

}  // namespace

// Owned SUNDIALS objects, freed in reverse order of creation.
struct CvodeIntegrator::Handles {
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector dky = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver solver = nullptr;
  void* cvode = nullptr;
  N_Vector* yS = nullptr;  // sensitivity vectors, `sensitivities` of them, set up in CVODES
  int sensitivities = 0;

  Handles() { check_flag(SUNContext_Create(nullptr, &context), "SUNContext_Create"); }
  ~Handles() {
    release();
    if (context) SUNContext_Free(&context);
  }
  void release() {
    if (cvode) CVodeFree(&cvode);  // frees CVODES's sensitivity memory as well
    if (yS) N_VDestroyVectorArray(yS, sensitivities);
    yS = nullptr;
    sensitivities = 0;
    if (solver) SUNLinSolFree(solver);
    if (matrix) SUNMatDestroy(matrix);
    if (dky) N_VDestroy(dky);
    if (y) N_VDestroy(y);
    cvode = nullptr;
    solver = nullptr;
    matrix = nullptr;
    dky = nullptr;
    y = nullptr;
  }
};

CvodeIntegrator::CvodeIntegrator(Kernels kernels) : h_(std::make_unique<Handles>()), kernels_(kernels) {}
CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::allocate(std::size_t n, const double* y0, double t0) {
  h_->release();
  const auto length = static_cast<sunindextype>(n);
  const bool own_kernels = kernels_ == Kernels::granseg;
  h_->y = check_pointer(N_VNew_Serial(length, h_->context), "N_VNew_Serial");
  h_->dky = check_pointer(N_VNew_Serial(length, h_->context), "N_VNew_Serial");
  // Before CVodeInit, so that every work vector CVODE clones from y carries the same kernels.
  if (own_kernels) {
    sundials_kernels::install_vector_kernels(h_->y);
    sundials_kernels::install_vector_kernels(h_->dky);
  }
  std::copy(y0, y0 + n, N_VGetArrayPointer(h_->y));
  h_->cvode = check_pointer(CVodeCreate(CV_BDF, h_->context), "CVodeCreate");
  check_flag(CVodeInit(h_->cvode, rhs_callback, t0, h_->y), "CVodeInit");
  check_flag(CVodeSetUserData(h_->cvode, this), "CVodeSetUserData");
  h_->matrix = check_pointer(SUNBandMatrix(length, 1, 1, h_->context), "SUNBandMatrix");
  if (own_kernels) {
    sundials_kernels::install_band_matrix_kernels(h_->matrix);
    h_->solver = check_pointer(sundials_kernels::make_tridiagonal_solver(h_->y, h_->matrix, h_->context),
                               "make_tridiagonal_solver");
  } else {
    h_->solver = check_pointer(SUNLinSol_Band(h_->y, h_->matrix, h_->context), "SUNLinSol_Band");
  }
  check_flag(CVodeSetLinearSolver(h_->cvode, h_->solver, h_->matrix), "CVodeSetLinearSolver");
  check_flag(CVodeSetJacFn(h_->cvode, jacobian_callback), "CVodeSetJacFn");
  check_flag(CVodeSetErrHandlerFn(h_->cvode, silent_error_handler, nullptr), "CVodeSetErrHandlerFn");
  check_flag(CVodeSetProjFn(h_->cvode, projection_callback), "CVodeSetProjFn");
  check_flag(CVodeSetProjErrEst(h_->cvode, SUNFALSE), "CVodeSetProjErrEst");
  n_ = n;
  lower_.assign(n, 0.0);
  diag_.assign(n, 0.0);
  upper_.assign(n, 0.0);
}

void CvodeIntegrator::initialize(OdeSystem& system, double t0, const double* y0, const IntegratorSettings& settings) {
  system_ = &system;
  pending_ = nullptr;
  hit_step_limit_ = false;
  const std::size_t n = system.size();
  if (h_->cvode == nullptr || n != n_) {
    allocate(n, y0, t0);
  } else {
    std::copy(y0, y0 + n, N_VGetArrayPointer(h_->y));
    check_flag(CVodeReInit(h_->cvode, t0, h_->y), "CVodeReInit");
  }
  apply(settings);
  start_sensitivities(system.sensitivity_count(), settings);
}

// After CVodeInit or CVodeReInit. The same count re-initialises (CVodeSensReInit); another count
// frees CVODES's sensitivity memory and starts it again; 0 switches sensitivities off for this run.
void CvodeIntegrator::start_sensitivities(std::size_t count, const IntegratorSettings& settings) {
  sensitivities_ = count;
  if (count == 0) {
    if (h_->yS) check_flag(CVodeSensToggleOff(h_->cvode), "CVodeSensToggleOff");
    return;
  }
  const int ns = static_cast<int>(count);
  if (h_->yS && h_->sensitivities != ns) {
    CVodeSensFree(h_->cvode);
    N_VDestroyVectorArray(h_->yS, h_->sensitivities);
    h_->yS = nullptr;
    h_->sensitivities = 0;
  }
  const bool fresh = h_->yS == nullptr;
  if (fresh) {
    h_->yS = check_pointer(N_VCloneVectorArray(ns, h_->y), "N_VCloneVectorArray");
    h_->sensitivities = ns;
  }
  for (int k = 0; k < ns; ++k) N_VConst(0.0, h_->yS[k]);  // the initial state does not depend on p
  if (fresh) {
    check_flag(CVodeSensInit(h_->cvode, ns, CV_STAGGERED, sensitivity_callback, h_->yS), "CVodeSensInit");
  } else {
    check_flag(CVodeSensReInit(h_->cvode, CV_STAGGERED, h_->yS), "CVodeSensReInit");
  }
  std::vector<realtype> atol(count, settings.atol);
  check_flag(CVodeSensSStolerances(h_->cvode, settings.rtol, atol.data()), "CVodeSensSStolerances");
  // Out of the error test: the steps stay those the state needs. In the error test they took
  // 1.7 times the steps on the paper-mixture fits, for derivatives that agree with tight
  // differences of whole runs to 2e-4 either way (tests/continuum/test_sensitivities.cpp).
  check_flag(CVodeSetSensErrCon(h_->cvode, SUNFALSE), "CVodeSetSensErrCon");
  s_rows_.assign(count, nullptr);
  sdot_rows_.assign(count, nullptr);
}

// Set on every (re)start: a reused integrator may run a case with other settings.
void CvodeIntegrator::apply(const IntegratorSettings& settings) {
  check_flag(CVodeSStolerances(h_->cvode, settings.rtol, settings.atol), "CVodeSStolerances");
  check_flag(CVodeSetMaxOrd(h_->cvode, settings.max_order), "CVodeSetMaxOrd");
  // The analytic tridiagonal Jacobian costs about one right-hand side, so it is re-evaluated at
  // every Newton-matrix update by default (CVODE's default reuses it for 51 steps): with a
  // current Jacobian the corrections, and with them CVODE's error estimate, are those of the
  // converged corrector, which on the anchor halves the steps and removes most error-test
  // failures at loose tolerances.
  check_flag(CVodeSetJacEvalFrequency(h_->cvode, settings.jacobian_frequency), "CVodeSetJacEvalFrequency");
  check_flag(CVodeSetLSetupFrequency(h_->cvode, settings.setup_frequency), "CVodeSetLSetupFrequency");
}

void CvodeIntegrator::set_stop_time(double t) { check_flag(CVodeSetStopTime(h_->cvode, t), "CVodeSetStopTime"); }

void CvodeIntegrator::set_max_steps(long steps) {
  check_flag(CVodeSetMaxNumSteps(h_->cvode, steps), "CVodeSetMaxNumSteps");
}

double CvodeIntegrator::advance(double t_out, bool one_step) {
  double t_reached = 0.0;
  hit_step_limit_ = false;
  const int flag = CVode(h_->cvode, t_out, h_->y, &t_reached, one_step ? CV_ONE_STEP : CV_NORMAL);
  if (pending_) {
    std::exception_ptr e = pending_;
    pending_ = nullptr;
    std::rethrow_exception(e);
  }
  if (flag == CV_TOO_MUCH_WORK) {
    hit_step_limit_ = true;
    return t_reached;
  }
  if (flag < 0) {
    std::ostringstream out;
    out.precision(6);
    out << "CVode failed at t = " << t_reached << ": " << CVodeGetReturnFlagName(flag) << " (" << flag << ")";
    throw RunError(out.str());
  }
  return t_reached;
}

const double* CvodeIntegrator::state() const { return N_VGetArrayPointer(h_->y); }

void CvodeIntegrator::derivative(double t, std::vector<double>& dydt) {
  check_flag(CVodeGetDky(h_->cvode, t, 1, h_->dky), "CVodeGetDky");
  const double* d = N_VGetArrayPointer(h_->dky);
  dydt.assign(d, d + n_);
}

void CvodeIntegrator::sensitivities(std::vector<double>& out) {
  out.clear();
  if (sensitivities_ == 0) return;
  realtype t = 0.0;
  check_flag(CVodeGetSens(h_->cvode, &t, h_->yS), "CVodeGetSens");
  out.reserve(sensitivities_ * n_);
  for (std::size_t k = 0; k < sensitivities_; ++k) {
    const double* s = N_VGetArrayPointer(h_->yS[k]);
    out.insert(out.end(), s, s + n_);
  }
}

IntegratorCounters CvodeIntegrator::counters() const {
  IntegratorCounters c;
  long jac = 0, rhs_ls = 0;
  check_flag(CVodeGetNumLinSolvSetups(h_->cvode, &c.linear_setups), "CVodeGetNumLinSolvSetups");
  check_flag(CVodeGetNumNonlinSolvIters(h_->cvode, &c.nonlinear_iterations), "CVodeGetNumNonlinSolvIters");
  check_flag(CVodeGetNumSteps(h_->cvode, &c.steps), "CVodeGetNumSteps");
  check_flag(CVodeGetNumRhsEvals(h_->cvode, &c.rhs_evaluations), "CVodeGetNumRhsEvals");
  check_flag(CVodeGetNumJacEvals(h_->cvode, &jac), "CVodeGetNumJacEvals");
  check_flag(CVodeGetNumLinRhsEvals(h_->cvode, &rhs_ls), "CVodeGetNumLinRhsEvals");
  check_flag(CVodeGetNumNonlinSolvConvFails(h_->cvode, &c.nonlinear_failures), "CVodeGetNumNonlinSolvConvFails");
  check_flag(CVodeGetNumErrTestFails(h_->cvode, &c.error_test_failures), "CVodeGetNumErrTestFails");
  c.jacobian_evaluations = jac;
  c.rhs_evaluations += rhs_ls;
  return c;
}

// CVODE's return-code convention for a callback body: 0 done, 1 recoverable (CVODE retries with
// a smaller step), -1 fatal with the exception kept for advance() to rethrow.
template <class Body>
int CvodeIntegrator::guarded(Body&& body, bool recoverable) noexcept {
  try {
    body();
    return 0;
  } catch (const RecoverableEvaluationError&) {
    if (recoverable) return 1;
    pending_ = std::current_exception();
    return -1;
  } catch (...) {
    pending_ = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::eval_no_throw(double t, const double* y, double* ydot) noexcept {
  return guarded([&] { system_->eval(t, y, ydot); }, true);
}

// A projection has no smaller step to retry with: every failure is fatal.
int CvodeIntegrator::project_no_throw(const double* y, double* correction) noexcept {
  return guarded([&] { system_->project(y, correction); }, false);
}

int CvodeIntegrator::sensitivity_no_throw(double t, const double* y, void* s, void* sdot) noexcept {
  return guarded(
      [&] {
        N_Vector* yS = static_cast<N_Vector*>(s);
        N_Vector* ySdot = static_cast<N_Vector*>(sdot);
        for (std::size_t k = 0; k < sensitivities_; ++k) {
          s_rows_[k] = N_VGetArrayPointer(yS[k]);
          sdot_rows_[k] = N_VGetArrayPointer(ySdot[k]);
        }
        system_->sensitivity_rhs(t, y, s_rows_.data(), sdot_rows_.data());
      },
      true);
}

int CvodeIntegrator::jacobian_no_throw(double t, const double* y, void* matrix) noexcept {
  return guarded(
      [&] {
        system_->jacobian(t, y, lower_.data(), diag_.data(), upper_.data());
        SUNMatrix J = static_cast<SUNMatrix>(matrix);
        for (std::size_t j = 0; j < n_; ++j) {
          realtype* column = SUNBandMatrix_Column(J, static_cast<sunindextype>(j));
          // column[i - j] is element (i, j): (j-1, j) is the upper diagonal of row j-1.
          if (j > 0) column[-1] = upper_[j - 1];
          column[0] = diag_[j];
          if (j + 1 < n_) column[1] = lower_[j + 1];
        }
      },
      true);
}

}  // namespace granseg::continuum
