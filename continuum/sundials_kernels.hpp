#pragma once
// Compiled replacements for the SUNDIALS kernels that CVODE spends its time in on granseg's
// tridiagonal systems: the serial N_Vector operations, three band-matrix operations and the band
// LU of SUNLinSol_Band specialised to one sub- and one super-diagonal.
//
// Why: Debian 12's libsundials 6.4.1 is built without optimisation (its serial vector loops keep
// every operand on the stack, about 20 instructions per element for a weighted sum of squares),
// so on the 50..1600-cell anchor these kernels, not the physics, set the cost of a step. SUNDIALS
// lets an application supply its own vector, matrix and solver operations; these do the same
// arithmetic in the same order as the library's own (special cases of N_VLinearSum included, the
// band LU's pivoting and its multiply-by-reciprocal), so results are bit-identical with either
// set (tests/continuum/test_sundials_kernels.cpp checks every operation and a whole solve).
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_band.h>

namespace granseg::continuum::sundials_kernels {

// Replaces the element-wise, reduction and fused operations of a serial vector; vectors cloned
// from it afterwards (all of CVODE's work vectors) inherit them. Operations CVODE does not use
// (InvTest, ConstrMask, MinQuotient, ...) are left as they are.
void install_vector_kernels(N_Vector v);

// Replaces Zero, Copy and ScaleAddI of a band matrix (the three CVODE's linear-solver setup calls
// on the Newton matrix); Copy falls back to the library's when the two bandwidths differ.
void install_band_matrix_kernels(SUNMatrix A);

// A direct linear solver for a SUNBandMatrix with upper and lower bandwidth 1 (storage upper
// bandwidth 2, as SUNBandMatrix(N, 1, 1) allocates): LU with partial pivoting, the algorithm and
// arithmetic of SUNLinSol_Band, with the factors kept in the solver (the matrix is only read).
// A zero pivot makes setup return SUNLS_LUFACT_FAIL (recoverable), as SUNLinSol_Band does.
// Returns NULL when A is not such a matrix or y's length does not match.
SUNLinearSolver make_tridiagonal_solver(N_Vector y, SUNMatrix A, SUNContext context);

}  // namespace granseg::continuum::sundials_kernels
