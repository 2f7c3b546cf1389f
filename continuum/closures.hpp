#pragma once
// The closure physics as pure inline functions: segregation velocity scales q(z, c), diffusion
// D(z, c), the mixture diameter and the optional factors, each with its derivative in c where it
// depends on c (for the analytic Jacobian). Formulas and published values: docs/closures.md.
#include <cmath>

namespace granseg::continuum {

// Kinematic state at one height: what the closures may read.
struct PointKinematics {
  double z = 0.0;
  double gdot = 0.0;      // shear rate
  double dgdot_dz = 0.0;  // its gradient (kinematic term)
  double T = 0.0;         // granular temperature
  double p = 0.0;         // pressure
  double phi = 0.0;       // solid fraction
  double head = 0.0;      // pressure head l_p = p / (phi rho g)
  double I = 0.0;         // inertial number gdot dbar / sqrt(p / (phi rho))
};

// Fan et al. 2014 / Schlick et al. 2015: S = C_S d_S ln R with C_S = 0.26.
inline double default_shear_segregation(double d_S, double R) { return 0.26 * d_S * std::log(R); }

inline double shear_rate_segregation(double S, double gdot) { return S * gdot; }

// The seed paper's collapse with sqrt(T); S_T may have either sign.
inline double temperature_segregation(double S_T, double T) { return S_T * std::sqrt(T); }

// Jing et al. 2021 buoyancy-like factors of the force on a large particle.
inline double jing_f_g(double R) { return (1.0 - 1.43 * std::exp(-R / 0.92)) * (1.0 + 3.55 * std::exp(-R / 2.94)); }
inline double jing_f_k(double R) { return 0.19 * std::tanh((R - 1.0) / 0.59) * (1.0 + 3.63 * std::exp(-R / 5.48)); }

// q = S gdot [1 + kappa l_p dln(gdot)/dz], written with dgdot/dz so that gdot -> 0 is harmless.
// With gdot ~ exp(-z/lambda) it is negative (large particles pushed down) where
// l_p > lambda / kappa, i.e. l_p > (f_g/f_k) lambda for the default kappa = f_k/f_g.
inline double kinematic_segregation(double S, double kappa, double gdot, double dgdot_dz, double head) {
  return S * (gdot + kappa * head * dgdot_dz);
}

// The shear-rate law weakened where the flow is quasi-static: q = S gdot I / (I + I_0). For
// I >> I_0 it is S gdot (the dense, inertial flows the published S comes from); for I << I_0 it
// falls as I, the way segregation weakens under overburden at fixed shear rate (Fry et al. 2018),
// written in the inertial number as the mu(I) rheology is.
inline double inertial_segregation(double S, double I_0, double gdot, double I) { return S * gdot * I / (I + I_0); }

// The inertial number with a fixed mixture diameter; 0 where there is no pressure to scale by.
inline double inertial_number(double gdot, double dbar, double p, double phi, double rho) {
  return p > 0.0 && phi > 0.0 ? std::fabs(gdot) * dbar / std::sqrt(p / (phi * rho)) : 0.0;
}

// van der Vaart 2015 / Jones 2018: few small among many large move fastest.
inline double asymmetry_factor(double alpha, double c) { return 1.0 - alpha * c; }
inline double asymmetry_factor_dc(double alpha) { return -alpha; }

// Fry et al. 2018: segregation weakens under overburden, diffusion does not.
inline double pressure_weakening(double p, double p_ref, double beta) { return std::pow(1.0 + p / p_ref, -beta); }

inline double mixture_diameter(double d_S, double d_L, double c) { return c * d_L + (1.0 - c) * d_S; }
inline double mixture_diameter_dc(double d_S, double d_L) { return d_L - d_S; }

// Utter & Behringer 2004, Fan 2014: D = A gdot dbar^2, with A = 0.042 measured.
inline constexpr double default_shear_diffusivity = 0.042;

// dbar^m for the diffusion laws' exponent m (2: shear rate, 1: temperature).
// Templated for the steady solver's dual numbers.
template <class T>
T dbar_power(const T& dbar, int exponent) {
  return exponent == 2 ? dbar * dbar : dbar;
}

inline double shear_rate_diffusion(double A, double gdot, double dbar) { return A * gdot * dbar * dbar; }
inline double shear_rate_diffusion_ddbar(double A, double gdot, double dbar) { return 2.0 * A * gdot * dbar; }

// Diffusion that falls with the large-grain fraction: D *= 1 - beta c (0 <= beta < 1).
inline double composition_factor(double beta, double c) { return 1.0 - beta * c; }

// Kinetic-theory scaling (Artoni et al. 2021): D = B dbar sqrt(T).
inline double temperature_diffusion(double B, double T, double dbar) { return B * dbar * std::sqrt(T); }
inline double temperature_diffusion_ddbar(double B, double T) { return B * std::sqrt(T); }

}  // namespace granseg::continuum
