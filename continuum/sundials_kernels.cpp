#include "continuum/sundials_kernels.hpp"

#include <cmath>
#include <cstring>
#include <new>
#include <vector>

namespace granseg::continuum::sundials_kernels {

namespace {

// ---------------------------------------------------------------------------------------------
// Serial vector operations. Each keeps the element order and the operation order of the
// library's serial vector (a sum of squares is accumulated front to back, c (x + y) stays
// c (x + y)), so that swapping the kernels changes nothing but the time.

inline double* data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype length(N_Vector v) { return NV_LENGTH_S(v); }

void linear_sum(realtype a, N_Vector x, realtype b, N_Vector y, N_Vector z) {
  const sunindextype n = length(x);
  const double* xd = data(x);
  const double* yd = data(y);
  double* zd = data(z);
  // The library's special cases, in its order: each is the same value as a x + b y except
  // a == b and a == -b, where it factors the coefficient out; those are kept as it computes them.
  if (b == 1.0 && z == y) {  // y += a x
    if (a == 1.0) {
      for (sunindextype i = 0; i < n; ++i) zd[i] += xd[i];
    } else if (a == -1.0) {
      for (sunindextype i = 0; i < n; ++i) zd[i] -= xd[i];
    } else {
      for (sunindextype i = 0; i < n; ++i) zd[i] += a * xd[i];
    }
    return;
  }
  if (a == 1.0 && z == x) {  // x += b y
    if (b == 1.0) {
      for (sunindextype i = 0; i < n; ++i) zd[i] += yd[i];
    } else if (b == -1.0) {
      for (sunindextype i = 0; i < n; ++i) zd[i] -= yd[i];
    } else {
      for (sunindextype i = 0; i < n; ++i) zd[i] += b * yd[i];
    }
    return;
  }
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
    return;
  }
  if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
    return;
  }
  if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
    return;
  }
  if (a == 1.0) {  // z = b y + x
    for (sunindextype i = 0; i < n; ++i) zd[i] = b * yd[i] + xd[i];
    return;
  }
  if (b == 1.0) {  // z = a x + y
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
    return;
  }
  if (a == -1.0) {  // z = b y - x
    for (sunindextype i = 0; i < n; ++i) zd[i] = b * yd[i] - xd[i];
    return;
  }
  if (b == -1.0) {  // z = a x - y
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] - yd[i];
    return;
  }
  if (a == b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
    return;
  }
  if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
    return;
  }
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}

void constant(realtype c, N_Vector z) {
  double* zd = data(z);
  for (sunindextype i = 0, n = length(z); i < n; ++i) zd[i] = c;
}

void product(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void quotient(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(realtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  const sunindextype n = length(x);
  if (z == x) {
    for (sunindextype i = 0; i < n; ++i) zd[i] *= c;
  } else if (c == 1.0) {
    std::memcpy(zd, xd, sizeof(double) * static_cast<std::size_t>(n));
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = -xd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
  }
}

void absolute(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inverse(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_constant(N_Vector x, realtype b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = xd[i] + b;
}

realtype dot_product(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  double sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) sum += xd[i] * yd[i];
  return sum;
}

realtype max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    if (std::fabs(xd[i]) > m) m = std::fabs(xd[i]);
  }
  return m;
}

realtype weighted_square_sum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  double sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    const double p = xd[i] * wd[i];
    sum += p * p;
  }
  return sum;
}

realtype weighted_square_sum_masked(N_Vector x, N_Vector w, N_Vector id) {
  const double *xd = data(x), *wd = data(w), *idd = data(id);
  double sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) {
    if (idd[i] > 0.0) {
      const double p = xd[i] * wd[i];
      sum += p * p;
    }
  }
  return sum;
}

realtype wrms_norm(N_Vector x, N_Vector w) {
  return std::sqrt(weighted_square_sum(x, w) / static_cast<double>(length(x)));
}

realtype wrms_norm_masked(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(weighted_square_sum_masked(x, w, id) / static_cast<double>(length(x)));
}

realtype minimum(N_Vector x) {
  const double* xd = data(x);
  double m = xd[0];
  for (sunindextype i = 1, n = length(x); i < n; ++i) {
    if (xd[i] < m) m = xd[i];
  }
  return m;
}

realtype weighted_l2_norm(N_Vector x, N_Vector w) { return std::sqrt(weighted_square_sum(x, w)); }

realtype l1_norm(N_Vector x) {
  const double* xd = data(x);
  double sum = 0.0;
  for (sunindextype i = 0, n = length(x); i < n; ++i) sum += std::fabs(xd[i]);
  return sum;
}

void compare(realtype c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = length(x); i < n; ++i) zd[i] = std::fabs(xd[i]) >= c ? 1.0 : 0.0;
}

// z = c0 X0 + c1 X1 + ..., summed left to right per element: the value the library's fallback
// (N_VScale then N_VLinearSum(c_i, X_i, 1, z, z) for each further term) produces.
int linear_combination(int count, realtype* c, N_Vector* X, N_Vector z) {
  if (count < 1) return -1;
  if (count == 1) {
    scale(c[0], X[0], z);
    return 0;
  }
  if (count == 2) {
    linear_sum(c[0], X[0], c[1], X[1], z);
    return 0;
  }
  const sunindextype n = length(z);
  double* zd = data(z);
  const double* first = data(X[0]);
  if (z != X[0]) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * first[i];
  } else if (c[0] != 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] *= c[0];
  }
  for (int k = 1; k < count; ++k) {
    const double* xd = data(X[k]);
    const double ck = c[k];
    if (ck == 1.0) {
      for (sunindextype i = 0; i < n; ++i) zd[i] += xd[i];
    } else if (ck == -1.0) {
      for (sunindextype i = 0; i < n; ++i) zd[i] -= xd[i];
    } else {
      for (sunindextype i = 0; i < n; ++i) zd[i] += ck * xd[i];
    }
  }
  return 0;
}

// Z_k = a_k x + Y_k: the library's fallback is N_VLinearSum(a_k, x, 1, Y_k, Z_k) for each k.
int scale_add_multi(int count, realtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  if (count < 1) return -1;
  for (int k = 0; k < count; ++k) linear_sum(a[k], x, 1.0, Y[k], Z[k]);
  return 0;
}

int scale_vector_array(int count, realtype* c, N_Vector* X, N_Vector* Z) {
  if (count < 1) return -1;
  for (int k = 0; k < count; ++k) scale(c[k], X[k], Z[k]);
  return 0;
}

int linear_sum_vector_array(int count, realtype a, N_Vector* X, realtype b, N_Vector* Y, N_Vector* Z) {
  if (count < 1) return -1;
  for (int k = 0; k < count; ++k) linear_sum(a, X[k], b, Y[k], Z[k]);
  return 0;
}

int const_vector_array(int count, realtype c, N_Vector* Z) {
  if (count < 1) return -1;
  for (int k = 0; k < count; ++k) constant(c, Z[k]);
  return 0;
}

int wrms_norm_vector_array(int count, N_Vector* X, N_Vector* W, realtype* norms) {
  if (count < 1) return -1;
  for (int k = 0; k < count; ++k) norms[k] = wrms_norm(X[k], W[k]);
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Band matrix operations (column j holds rows j - s_mu .. j + ml at cols[j][0 .. ldim)).

int band_zero(SUNMatrix A) {
  std::memset(SM_DATA_B(A), 0, sizeof(realtype) * static_cast<std::size_t>(SM_LDATA_B(A)));
  return SUNMAT_SUCCESS;
}

bool same_band_shape(SUNMatrix A, SUNMatrix B) {
  return SUNMatGetID(B) == SUNMATRIX_BAND && SM_COLUMNS_B(A) == SM_COLUMNS_B(B) && SM_ROWS_B(A) == SM_ROWS_B(B) &&
         SM_UBAND_B(A) == SM_UBAND_B(B) && SM_LBAND_B(A) == SM_LBAND_B(B) && SM_SUBAND_B(A) == SM_SUBAND_B(B);
}

int band_copy(SUNMatrix A, SUNMatrix B) {
  if (!same_band_shape(A, B)) return SUNMatCopy_Band(A, B);  // the library's, which re-allocates B
  // The whole storage, so B equals A in the band and in the fill rows alike.
  std::memcpy(SM_DATA_B(B), SM_DATA_B(A), sizeof(realtype) * static_cast<std::size_t>(SM_LDATA_B(A)));
  return SUNMAT_SUCCESS;
}

// A = c A + I over the band.
int band_scale_add_identity(realtype c, SUNMatrix A) {
  const sunindextype columns = SM_COLUMNS_B(A), mu = SM_UBAND_B(A), ml = SM_LBAND_B(A);
  for (sunindextype j = 0; j < columns; ++j) {
    realtype* column = SM_COLUMN_B(A, j);
    const sunindextype first = j - mu > 0 ? j - mu : 0;
    const sunindextype last = j + ml < columns - 1 ? j + ml : columns - 1;
    for (sunindextype i = first; i <= last; ++i) column[i - j] *= c;
    column[0] += 1.0;
  }
  return SUNMAT_SUCCESS;
}

// ---------------------------------------------------------------------------------------------
// Tridiagonal LU with partial pivoting. Step k compares |a(k,k)| with |a(k+1,k)| and swaps the
// rows when the one below is strictly larger, scales the multiplier by -1/pivot and adds
// multiplier times the pivot row, as the band LU does; a swap moves a(k+1,k+2) into row k
// (second superdiagonal, `upper2`).

struct TridiagonalSolver {
  std::vector<double> diagonal, upper, upper2, multiplier;
  std::vector<unsigned char> swapped;
  sunindextype last_flag = 0;
};

TridiagonalSolver& content(SUNLinearSolver S) { return *static_cast<TridiagonalSolver*>(S->content); }

SUNLinearSolver_Type tridiagonal_type(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }
SUNLinearSolver_ID tridiagonal_id(SUNLinearSolver) { return SUNLINEARSOLVER_CUSTOM; }
int tridiagonal_initialize(SUNLinearSolver S) {
  content(S).last_flag = 0;
  return SUNLS_SUCCESS;
}

int tridiagonal_setup(SUNLinearSolver S, SUNMatrix A) {
  TridiagonalSolver& s = content(S);
  const std::size_t n = s.diagonal.size();
  if (SUNMatGetID(A) != SUNMATRIX_BAND || static_cast<std::size_t>(SM_COLUMNS_B(A)) != n) {
    s.last_flag = SUNLS_ILL_INPUT;
    return SUNLS_ILL_INPUT;
  }
  double* d = s.diagonal.data();
  double* u = s.upper.data();
  double* u2 = s.upper2.data();
  double* m = s.multiplier.data();
  for (std::size_t j = 0; j < n; ++j) {
    const realtype* column = SM_COLUMN_B(A, static_cast<sunindextype>(j));
    d[j] = column[0];
    m[j] = j + 1 < n ? column[1] : 0.0;  // a(j+1, j), kept as the sub-diagonal until eliminated
    if (j > 0) u[j - 1] = column[-1];    // a(j-1, j)
    u2[j] = 0.0;
  }
  if (n > 0) u[n - 1] = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const bool swap = std::fabs(m[k]) > std::fabs(d[k]);
    s.swapped[k] = swap;
    if ((swap ? m[k] : d[k]) == 0.0) {
      s.last_flag = static_cast<sunindextype>(k + 1);
      return SUNLS_LUFACT_FAIL;
    }
    if (swap) std::swap(d[k], m[k]);
    m[k] *= -1.0 / d[k];
    // Column k+1: rows k and k+1.
    if (swap) std::swap(u[k], d[k + 1]);
    if (u[k] != 0.0) d[k + 1] += u[k] * m[k];
    // Column k+2: row k holds 0 before a swap brings a(k+1,k+2) up.
    if (k + 2 < n) {
      if (swap) std::swap(u2[k], u[k + 1]);
      if (u2[k] != 0.0) u[k + 1] += u2[k] * m[k];
    }
  }
  if (n > 0) {
    s.swapped[n - 1] = 0;
    if (d[n - 1] == 0.0) {
      s.last_flag = static_cast<sunindextype>(n);
      return SUNLS_LUFACT_FAIL;
    }
  }
  s.last_flag = 0;
  return SUNLS_SUCCESS;
}

int tridiagonal_solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  TridiagonalSolver& s = content(S);
  const std::size_t n = s.diagonal.size();
  double* r = data(x);
  if (x != b) std::memcpy(r, data(b), sizeof(double) * n);
  const double* d = s.diagonal.data();
  const double* u = s.upper.data();
  const double* u2 = s.upper2.data();
  const double* m = s.multiplier.data();
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (s.swapped[k]) std::swap(r[k], r[k + 1]);
    r[k + 1] += r[k] * m[k];
  }
  // Column-oriented back substitution: x_k, then its column is removed from the rows above.
  for (std::size_t k = n; k-- > 0;) {
    r[k] /= d[k];
    const double minus = -r[k];
    if (k >= 2) r[k - 2] += minus * u2[k - 2];
    if (k >= 1) r[k - 1] += minus * u[k - 1];
  }
  s.last_flag = 0;
  return SUNLS_SUCCESS;
}

sunindextype tridiagonal_last_flag(SUNLinearSolver S) { return content(S).last_flag; }

int tridiagonal_space(SUNLinearSolver S, long* real_words, long* integer_words) {
  *real_words = static_cast<long>(4 * content(S).diagonal.size());
  *integer_words = static_cast<long>(content(S).diagonal.size() / sizeof(long) + 1);
  return SUNLS_SUCCESS;
}

int tridiagonal_free(SUNLinearSolver S) {
  if (S == nullptr) return SUNLS_SUCCESS;
  delete static_cast<TridiagonalSolver*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

void install_vector_kernels(N_Vector v) {
  if (v == nullptr || N_VGetVectorID(v) != SUNDIALS_NVEC_SERIAL) return;
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linear_sum;
  ops->nvconst = constant;
  ops->nvprod = product;
  ops->nvdiv = quotient;
  ops->nvscale = scale;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvaddconst = add_constant;
  ops->nvdotprod = dot_product;
  ops->nvmaxnorm = max_norm;
  ops->nvwrmsnorm = wrms_norm;
  ops->nvwrmsnormmask = wrms_norm_masked;
  ops->nvmin = minimum;
  ops->nvwl2norm = weighted_l2_norm;
  ops->nvl1norm = l1_norm;
  ops->nvcompare = compare;
  ops->nvlinearcombination = linear_combination;
  ops->nvscaleaddmulti = scale_add_multi;
  ops->nvscalevectorarray = scale_vector_array;
  ops->nvlinearsumvectorarray = linear_sum_vector_array;
  ops->nvconstvectorarray = const_vector_array;
  ops->nvwrmsnormvectorarray = wrms_norm_vector_array;
  ops->nvdotprodlocal = dot_product;
  ops->nvmaxnormlocal = max_norm;
  ops->nvminlocal = minimum;
  ops->nvl1normlocal = l1_norm;
  ops->nvwsqrsumlocal = weighted_square_sum;
  ops->nvwsqrsummasklocal = weighted_square_sum_masked;
}

void install_band_matrix_kernels(SUNMatrix A) {
  if (A == nullptr || SUNMatGetID(A) != SUNMATRIX_BAND) return;
  A->ops->copy = band_copy;
  A->ops->zero = band_zero;
  A->ops->scaleaddi = band_scale_add_identity;
}

SUNLinearSolver make_tridiagonal_solver(N_Vector y, SUNMatrix A, SUNContext context) {
  if (y == nullptr || A == nullptr || SUNMatGetID(A) != SUNMATRIX_BAND) return nullptr;
  const sunindextype n = SM_COLUMNS_B(A);
  if (SM_ROWS_B(A) != n || N_VGetLength(y) != n || SM_UBAND_B(A) != 1 || SM_LBAND_B(A) != 1) return nullptr;
  if (n > 1 && SM_SUBAND_B(A) < 1) return nullptr;
  SUNLinearSolver S = SUNLinSolNewEmpty(context);
  if (S == nullptr) return nullptr;
  auto* solver = new (std::nothrow) TridiagonalSolver;
  if (solver == nullptr) {
    SUNLinSolFreeEmpty(S);
    return nullptr;
  }
  const auto size = static_cast<std::size_t>(n);
  try {
    solver->diagonal.assign(size, 0.0);
    solver->upper.assign(size, 0.0);
    solver->upper2.assign(size, 0.0);
    solver->multiplier.assign(size, 0.0);
    solver->swapped.assign(size, 0);
  } catch (const std::bad_alloc&) {
    delete solver;
    SUNLinSolFreeEmpty(S);
    return nullptr;
  }
  S->content = solver;
  S->ops->gettype = tridiagonal_type;
  S->ops->getid = tridiagonal_id;
  S->ops->initialize = tridiagonal_initialize;
  S->ops->setup = tridiagonal_setup;
  S->ops->solve = tridiagonal_solve;
  S->ops->lastflag = tridiagonal_last_flag;
  S->ops->space = tridiagonal_space;
  S->ops->free = tridiagonal_free;
  return S;
}

}  // namespace granseg::continuum::sundials_kernels
