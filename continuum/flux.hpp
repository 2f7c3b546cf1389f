#pragma once
// The face flux of the finite-volume scheme, an exponentially fitted (Scharfetter-Gummel)
// discretisation of F = q c (1-c) - D dc/dz between cells i (below) and j = i+1 (above):
//   J = (D/h) [B(-P) c_i (1 - c_j) - B(P) c_j (1 - c_i)],   P = q h / D,   B(x) = x / (e^x - 1).
// Why this form: both coefficients are >= 0, so no flux enters a full cell or leaves an empty one
// (0 <= c <= 1 is invariant at any cell Peclet number); B(-P) - B(P) = P makes it consistent with
// F to second order; and J = 0 exactly when logit(c_j) - logit(c_i) = P, the discrete logistic.
// With D = 0 it is the upwind flux q+ c_i (1-c_j) - q- c_j (1-c_i), reached without dividing by 0.
#include <cmath>

namespace granseg::continuum {

// B(x) = x / (e^x - 1), accurate for tiny |x| and free of overflow for large |x|.
inline double bernoulli(double x) {
  if (x == 0.0) return 1.0;
  if (x > 0.0) {
    const double e = std::exp(-x);
    return x * e / (-std::expm1(-x));
  }
  return x / std::expm1(x);
}

// B'(x) = (1 - B(-x)) / (e^x - 1); a series near 0 where that form cancels.
inline double bernoulli_derivative(double x) {
  if (std::fabs(x) < 1e-3) return -0.5 + x / 6.0 - x * x * x / 180.0;
  return (1.0 - bernoulli(-x)) / std::expm1(x);
}

// Beyond this |P| the fitted coefficients equal the upwind ones to round-off.
constexpr double upwind_peclet = 700.0;

// The two coefficients a = (D/h) B(-P), b = (D/h) B(P) and their derivatives with respect to the
// face concentration, given q, D, h and dq, dD (derivatives of q and D in that concentration).
struct FaceCoefficients {
  double a, b, da, db;
};

// B(P) and B(-P) from one exponential: the smaller is computed, the other follows from
// B(-x) = B(x) + x without cancellation.
inline void bernoulli_pair(double P, double& B_plus, double& B_minus) {
  if (P == 0.0) {
    B_plus = B_minus = 1.0;
  } else if (P > 0.0) {
    const double em = std::expm1(-P);
    B_plus = -P * (em + 1.0) / em;
    B_minus = B_plus + P;
  } else {
    B_minus = -P / std::expm1(-P);
    B_plus = B_minus - P;
  }
}

inline FaceCoefficients face_coefficients(double q, double dq, double D, double dD, double h) {
  const double g = D / h;
  if (!(g > 0.0) || std::fabs(q) > upwind_peclet * g) {
    if (q >= 0.0) return {q, 0.0, dq, 0.0};
    return {0.0, -q, 0.0, -dq};
  }
  const double dg = dD / h;
  const double P = q / g;
  const double g_dP = dq - P * dg;  // g dP/dc, kept as a product so a tiny g cannot overflow
  double Bp, Bm;
  bernoulli_pair(P, Bp, Bm);
  if (dq == 0.0 && dD == 0.0) return {g * Bm, g * Bp, 0.0, 0.0};
  return {g * Bm, g * Bp, dg * Bm - bernoulli_derivative(-P) * g_dP, dg * Bp + bernoulli_derivative(P) * g_dP};
}

inline double face_flux(const FaceCoefficients& k, double ci, double cj) {
  return k.a * ci * (1.0 - cj) - k.b * cj * (1.0 - ci);
}

}  // namespace granseg::continuum
