// granseg's compiled SUNDIALS kernels (continuum/sundials_kernels.hpp) against the library's own:
// every vector operation CVODE uses, the tridiagonal band LU, and a whole CVODE solve must give
// the same bits, so the faster kernels cannot change a result.
#include "case_helpers.hpp"
#include "continuum/cvode_integrator.hpp"
#include "continuum/model.hpp"
#include "continuum/sundials_kernels.hpp"

#include <gtest/gtest.h>
#include <sunlinsol/sunlinsol_band.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace granseg::continuum {
namespace {

class Context {
 public:
  Context() { SUNContext_Create(nullptr, &context_); }
  ~Context() { SUNContext_Free(&context_); }
  operator SUNContext() const { return context_; }

 private:
  SUNContext context_ = nullptr;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Two sets of vectors with identical contents, one with the library's operations and one with
// granseg's; an operation is run on both and every vector and the returned value compared.
class VectorPair {
 public:
  static constexpr int count = 6;
  static constexpr sunindextype length = 37;

  explicit VectorPair(SUNContext context) {
    for (int k = 0; k < count; ++k) {
      library_.push_back(N_VNew_Serial(length, context));
      own_.push_back(N_VNew_Serial(length, context));
      sundials_kernels::install_vector_kernels(own_.back());
    }
  }
  ~VectorPair() {
    for (N_Vector v : library_) N_VDestroy(v);
    for (N_Vector v : own_) N_VDestroy(v);
  }

  void expect_same(const std::function<double(std::vector<N_Vector>&)>& operation, const std::string& label) {
    fill();
    const double expected = operation(library_);
    const double got = operation(own_);
    EXPECT_TRUE(same_bits(expected, got)) << label << ": " << expected << " vs " << got;
    for (int k = 0; k < count; ++k) {
      EXPECT_EQ(std::memcmp(N_VGetArrayPointer(library_[k]), N_VGetArrayPointer(own_[k]), sizeof(double) * length), 0)
          << label << ", vector " << k;
    }
  }

 private:
  std::vector<N_Vector> library_, own_;
  std::mt19937_64 random_{20240601};

  // Values of mixed sign and magnitude, none zero (Div and Inv divide by them), and a mask vector
  // (index count-1) of zeros and ones.
  void fill() {
    std::uniform_real_distribution<double> mantissa(0.1, 1.0);
    std::uniform_int_distribution<int> exponent(-12, 3);
    for (int k = 0; k < count; ++k) {
      double* a = N_VGetArrayPointer(library_[k]);
      double* b = N_VGetArrayPointer(own_[k]);
      for (sunindextype i = 0; i < length; ++i) {
        double v = mantissa(random_) * std::pow(10.0, exponent(random_)) * (random_() % 2 ? 1.0 : -1.0);
        if (k == count - 1) v = random_() % 3 ? 1.0 : 0.0;
        a[i] = b[i] = v;
      }
    }
  }
};

// Each TEST below is one family of the vector operations CVODE uses, on a fresh VectorPair.

TEST(SundialsKernels, LinearSumAndScalingOperationsMatchTheLibraryBitForBit) {
  Context context;
  VectorPair pair(context);
  const std::vector<double> coefficients = {1.0, -1.0, 0.5, -0.5, 2.25, 0.0};
  for (const double a : coefficients) {
    for (const double b : coefficients) {
      const std::string ab = " a " + std::to_string(a) + " b " + std::to_string(b);
      pair.expect_same(
          [&](auto& v) {
            N_VLinearSum(a, v[0], b, v[1], v[2]);
            return 0.0;
          },
          "LinearSum z" + ab);
      pair.expect_same(
          [&](auto& v) {
            N_VLinearSum(a, v[0], b, v[1], v[0]);
            return 0.0;
          },
          "LinearSum z=x" + ab);
      pair.expect_same(
          [&](auto& v) {
            N_VLinearSum(a, v[0], b, v[1], v[1]);
            return 0.0;
          },
          "LinearSum z=y" + ab);
    }
    const std::string c = " c " + std::to_string(a);
    pair.expect_same(
        [&](auto& v) {
          N_VScale(a, v[0], v[1]);
          return 0.0;
        },
        "Scale" + c);
    pair.expect_same(
        [&](auto& v) {
          N_VScale(a, v[0], v[0]);
          return 0.0;
        },
        "Scale in place" + c);
    pair.expect_same(
        [&](auto& v) {
          N_VConst(a, v[0]);
          return 0.0;
        },
        "Const" + c);
    pair.expect_same(
        [&](auto& v) {
          N_VAddConst(v[0], a, v[1]);
          return 0.0;
        },
        "AddConst" + c);
    pair.expect_same(
        [&](auto& v) {
          N_VCompare(std::fabs(a) * 1e-6, v[0], v[1]);
          return 0.0;
        },
        "Compare" + c);
  }
}

TEST(SundialsKernels, ElementwiseProductsQuotientsAndAbsMatchTheLibraryBitForBit) {
  Context context;
  VectorPair pair(context);
  pair.expect_same(
      [](auto& v) {
        N_VProd(v[0], v[1], v[2]);
        return 0.0;
      },
      "Prod");
  pair.expect_same(
      [](auto& v) {
        N_VDiv(v[0], v[1], v[2]);
        return 0.0;
      },
      "Div");
  pair.expect_same(
      [](auto& v) {
        N_VAbs(v[0], v[1]);
        return 0.0;
      },
      "Abs");
  pair.expect_same(
      [](auto& v) {
        N_VAbs(v[0], v[0]);
        return 0.0;
      },
      "Abs in place");
  pair.expect_same(
      [](auto& v) {
        N_VInv(v[0], v[1]);
        return 0.0;
      },
      "Inv");
}

TEST(SundialsKernels, ReductionsAndNormsMatchTheLibraryBitForBit) {
  Context context;
  VectorPair pair(context);
  pair.expect_same([](auto& v) { return N_VDotProd(v[0], v[1]); }, "DotProd");
  pair.expect_same([](auto& v) { return N_VMaxNorm(v[0]); }, "MaxNorm");
  pair.expect_same([](auto& v) { return N_VWrmsNorm(v[0], v[1]); }, "WrmsNorm");
  pair.expect_same([](auto& v) { return N_VWrmsNormMask(v[0], v[1], v[5]); }, "WrmsNormMask");
  pair.expect_same([](auto& v) { return N_VMin(v[0]); }, "Min");
  pair.expect_same([](auto& v) { return N_VWL2Norm(v[0], v[1]); }, "WL2Norm");
  pair.expect_same([](auto& v) { return N_VL1Norm(v[0]); }, "L1Norm");
  pair.expect_same([](auto& v) { return N_VWSqrSumLocal(v[0], v[1]); }, "WSqrSumLocal");
  pair.expect_same([](auto& v) { return N_VWSqrSumMaskLocal(v[0], v[1], v[5]); }, "WSqrSumMaskLocal");
  pair.expect_same([](auto& v) { return N_VDotProdLocal(v[0], v[1]); }, "DotProdLocal");
  pair.expect_same([](auto& v) { return N_VMaxNormLocal(v[0]); }, "MaxNormLocal");
  pair.expect_same([](auto& v) { return N_VMinLocal(v[0]); }, "MinLocal");
  pair.expect_same([](auto& v) { return N_VL1NormLocal(v[0]); }, "L1NormLocal");
}

// The fused and array operations: the library's serial vector runs its fallbacks for these.
const std::vector<double> fused_coefficients = {1.0, -0.75, -1.0, 3.5, 1.0};

TEST(SundialsKernels, FusedOperationsMatchTheLibraryBitForBit) {
  Context context;
  VectorPair pair(context);
  std::vector<double> c = fused_coefficients;
  for (int terms = 1; terms <= 5; ++terms) {
    const std::string t = " terms " + std::to_string(terms);
    pair.expect_same(
        [&](auto& v) {
          N_VLinearCombination(terms, c.data(), v.data(), v[5]);
          return 0.0;
        },
        "LinearCombination" + t);
    pair.expect_same(
        [&](auto& v) {
          N_VLinearCombination(terms, c.data(), v.data(), v[0]);
          return 0.0;
        },
        "LinearCombination z=X0" + t);
  }
  for (int terms = 1; terms <= 2; ++terms) {
    const std::string t = " terms " + std::to_string(terms);
    pair.expect_same(
        [&](auto& v) {
          N_Vector Y[2] = {v[1], v[2]}, Z[2] = {v[3], v[4]};
          N_VScaleAddMulti(terms, c.data() + 1, v[0], Y, Z);
          return 0.0;
        },
        "ScaleAddMulti" + t);
    pair.expect_same(
        [&](auto& v) {
          N_Vector Y[2] = {v[1], v[2]};
          N_VScaleAddMulti(terms, c.data(), v[0], Y, Y);
          return 0.0;
        },
        "ScaleAddMulti Z=Y" + t);
  }
}

TEST(SundialsKernels, VectorArrayOperationsMatchTheLibraryBitForBit) {
  Context context;
  VectorPair pair(context);
  std::vector<double> c = fused_coefficients;
  for (int terms = 1; terms <= 2; ++terms) {
    const std::string t = " terms " + std::to_string(terms);
    pair.expect_same(
        [&](auto& v) {
          N_Vector X[2] = {v[0], v[1]}, Z[2] = {v[2], v[3]};
          N_VScaleVectorArray(terms, c.data() + 1, X, Z);
          return 0.0;
        },
        "ScaleVectorArray" + t);
    pair.expect_same(
        [&](auto& v) {
          N_Vector X[2] = {v[0], v[1]}, Y[2] = {v[2], v[3]}, Z[2] = {v[4], v[2]};
          N_VLinearSumVectorArray(terms, 0.5, X, -2.0, Y, Z);
          return 0.0;
        },
        "LinearSumVectorArray" + t);
    pair.expect_same(
        [&](auto& v) {
          N_Vector Z[2] = {v[0], v[1]};
          N_VConstVectorArray(terms, -3.0, Z);
          return 0.0;
        },
        "ConstVectorArray" + t);
    pair.expect_same(
        [&](auto& v) {
          N_Vector X[2] = {v[0], v[1]}, W[2] = {v[2], v[3]};
          double norms[2] = {0.0, 0.0};
          N_VWrmsNormVectorArray(terms, X, W, norms);
          return norms[0] + 3.0 * norms[1];
        },
        "WrmsNormVectorArray" + t);
  }
}

// A tridiagonal SUNBandMatrix(n, 1, 1) from its three diagonals.
void set_tridiagonal(SUNMatrix A, const std::vector<double>& lower, const std::vector<double>& diag,
                     const std::vector<double>& upper) {
  SUNMatZero(A);
  const std::size_t n = diag.size();
  for (std::size_t j = 0; j < n; ++j) {
    double* column = SUNBandMatrix_Column(A, static_cast<sunindextype>(j));
    column[0] = diag[j];
    if (j > 0) column[-1] = upper[j - 1];
    if (j + 1 < n) column[1] = lower[j + 1];
  }
}

TEST(SundialsKernels, TridiagonalSolverMatchesSunLinSolBandBitForBit) {
  Context context;
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (const sunindextype n : {2, 3, 7, 50, 400}) {
    for (const double dominance : {0.0, 0.3, 3.0}) {  // 0: pivoting on about half the rows
      std::vector<double> lower(n), diag(n), upper(n), rhs(n);
      for (sunindextype i = 0; i < n; ++i) {
        lower[i] = value(random);
        upper[i] = value(random);
        diag[i] = value(random) + (value(random) > 0 ? dominance : -dominance);
        rhs[i] = value(random);
      }
      N_Vector y = N_VNew_Serial(n, context);
      N_Vector x_library = N_VNew_Serial(n, context), x_own = N_VNew_Serial(n, context), b = N_VNew_Serial(n, context);
      std::copy(rhs.begin(), rhs.end(), N_VGetArrayPointer(b));
      SUNMatrix A_library = SUNBandMatrix(n, 1, 1, context), A_own = SUNBandMatrix(n, 1, 1, context);
      set_tridiagonal(A_library, lower, diag, upper);
      set_tridiagonal(A_own, lower, diag, upper);
      SUNLinearSolver library = SUNLinSol_Band(y, A_library, context);
      SUNLinearSolver own = sundials_kernels::make_tridiagonal_solver(y, A_own, context);
      ASSERT_NE(own, nullptr);
      ASSERT_EQ(SUNLinSolInitialize(library), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolInitialize(own), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolSetup(library, A_library), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolSetup(own, A_own), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolSolve(library, A_library, x_library, b, 0.0), SUNLS_SUCCESS);
      ASSERT_EQ(SUNLinSolSolve(own, A_own, x_own, b, 0.0), SUNLS_SUCCESS);
      const double* xl = N_VGetArrayPointer(x_library);
      const double* xo = N_VGetArrayPointer(x_own);
      double residual = 0.0, scale = 0.0;
      for (sunindextype i = 0; i < n; ++i) {
        EXPECT_TRUE(same_bits(xl[i], xo[i])) << "n " << n << " dominance " << dominance << " row " << i;
        double r = diag[i] * xo[i] - rhs[i];
        if (i > 0) r += lower[i] * xo[i - 1];
        if (i + 1 < n) r += upper[i] * xo[i + 1];
        residual = std::max(residual, std::fabs(r));
        scale = std::max(scale, std::fabs(xo[i]));
      }
      // Partial pivoting is backward stable: a few eps of |A| |x| (2.8e-16 measured at most).
      EXPECT_LT(residual, 2e-15 * std::max(1.0, scale)) << "n " << n << " dominance " << dominance;
      // In place (x = b), as CVODE may call it.
      N_VScale(1.0, b, x_own);
      ASSERT_EQ(SUNLinSolSolve(own, A_own, x_own, x_own, 0.0), SUNLS_SUCCESS);
      for (sunindextype i = 0; i < n; ++i) EXPECT_TRUE(same_bits(xl[i], N_VGetArrayPointer(x_own)[i]));
      SUNLinSolFree(library);
      SUNLinSolFree(own);
      SUNMatDestroy(A_library);
      SUNMatDestroy(A_own);
      for (N_Vector v : {y, x_library, x_own, b}) N_VDestroy(v);
    }
  }
}

TEST(SundialsKernels, ZeroPivotIsARecoverableFailureLikeSunLinSolBand) {
  Context context;
  const sunindextype n = 6;
  std::vector<double> lower(n, 0.5), diag(n, 2.0), upper(n, 0.5);
  // Rows 2 and 3 are equal, (0, 1, 0.5, 0) in columns 1..4, and a(4,3) = 0: the elimination
  // leaves nothing to pivot on in column 3.
  lower[2] = 0.0;
  diag[2] = 1.0;
  upper[2] = 0.5;
  lower[3] = 1.0;
  diag[3] = 0.5;
  upper[3] = 0.0;
  lower[4] = 0.0;
  N_Vector y = N_VNew_Serial(n, context);
  SUNMatrix A_library = SUNBandMatrix(n, 1, 1, context), A_own = SUNBandMatrix(n, 1, 1, context);
  set_tridiagonal(A_library, lower, diag, upper);
  set_tridiagonal(A_own, lower, diag, upper);
  SUNLinearSolver library = SUNLinSol_Band(y, A_library, context);
  SUNLinearSolver own = sundials_kernels::make_tridiagonal_solver(y, A_own, context);
  EXPECT_EQ(SUNLinSolSetup(library, A_library), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolSetup(own, A_own), SUNLS_LUFACT_FAIL);
  EXPECT_EQ(SUNLinSolLastFlag(own), SUNLinSolLastFlag(library));
  SUNLinSolFree(library);
  SUNLinSolFree(own);
  SUNMatDestroy(A_library);
  SUNMatDestroy(A_own);
  N_VDestroy(y);
  // Only a tridiagonal band matrix is accepted.
  N_Vector y5 = N_VNew_Serial(5, context);
  SUNMatrix wide = SUNBandMatrix(5, 2, 1, context);
  EXPECT_EQ(sundials_kernels::make_tridiagonal_solver(y5, wide, context), nullptr);
  SUNMatDestroy(wide);
  N_VDestroy(y5);
}

// The finite-volume model as a bare ODE system (no projection), for the integrator alone.
class ModelOde final : public OdeSystem {
 public:
  explicit ModelOde(const DiscreteModel& model) : model_(model) {}
  std::size_t size() const override { return model_.size(); }
  void eval(double, const double* y, double* ydot) override { model_.rhs(y, ydot); }
  void jacobian(double, const double* y, double* lower, double* diag, double* upper) override {
    model_.jacobian(y, lower, diag, upper);
  }

 private:
  const DiscreteModel& model_;
};

struct Trajectory {
  std::vector<double> states;
  IntegratorCounters counters;
};

Trajectory integrate(Kernels kernels, const ContinuumCase& spec, const IntegratorSettings& settings) {
  const DiscreteModel model(spec);
  ModelOde ode(model);
  const std::vector<double> c0 = model.initial_state();
  CvodeIntegrator integrator(kernels);
  integrator.initialize(ode, 0.0, c0.data(), settings);
  Trajectory trajectory;
  for (const double t_out : {1.0, 1e3, 1e5, 1e8}) {
    integrator.set_stop_time(t_out);
    integrator.advance(t_out, false);
    trajectory.states.insert(trajectory.states.end(), integrator.state(), integrator.state() + model.size());
  }
  trajectory.counters = integrator.counters();
  return trajectory;
}

TEST(SundialsKernels, WholeCvodeSolveIsBitIdenticalWithEitherKernels) {
  ContinuumCase spec = testing::anchor_case(120);
  IntegratorSettings current;  // granseg's defaults
  current.rtol = 1e-6;
  current.atol = 1e-10;
  IntegratorSettings library_defaults = current;  // CVODE's Jacobian reuse: exercises the saved-Jacobian copies
  library_defaults.setup_frequency = 20;
  library_defaults.jacobian_frequency = 51;
  for (const IntegratorSettings& settings : {current, library_defaults}) {
    const Trajectory own = integrate(Kernels::granseg, spec, settings);
    const Trajectory library = integrate(Kernels::sundials, spec, settings);
    EXPECT_GT(own.counters.steps, 50);
    EXPECT_EQ(own.counters.steps, library.counters.steps);
    EXPECT_EQ(own.counters.rhs_evaluations, library.counters.rhs_evaluations);
    EXPECT_EQ(own.counters.jacobian_evaluations, library.counters.jacobian_evaluations);
    EXPECT_EQ(own.counters.linear_setups, library.counters.linear_setups);
    ASSERT_EQ(own.states.size(), library.states.size());
    EXPECT_EQ(std::memcmp(own.states.data(), library.states.data(), sizeof(double) * own.states.size()), 0)
        << "jacobian_frequency " << settings.jacobian_frequency;
  }
}

// The current Jacobian at every Newton-matrix update is what the default settings are for: on
// the anchor it needs fewer steps than CVODE's reuse of one Jacobian for up to 51 steps.
TEST(SundialsKernels, CurrentJacobianTakesFewerStepsThanCvodesReuse) {
  const ContinuumCase spec = testing::anchor_case(100);
  IntegratorSettings current;
  current.rtol = 1e-4;
  current.atol = 1e-6;
  IntegratorSettings reuse = current;
  reuse.setup_frequency = 20;
  reuse.jacobian_frequency = 51;
  const long current_steps = integrate(Kernels::granseg, spec, current).counters.steps;
  const long reuse_steps = integrate(Kernels::granseg, spec, reuse).counters.steps;
  std::printf("anchor 100 cells rtol 1e-4: %ld steps (Jacobian at every update) vs %ld (CVODE's reuse)\n",
              current_steps, reuse_steps);
  EXPECT_LT(current_steps, reuse_steps);
}

}  // namespace
}  // namespace granseg::continuum
