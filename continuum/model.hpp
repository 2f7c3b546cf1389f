#pragma once
// The finite-volume model on its grid: conservative cell averages c_i, zero-flux walls, and at
// each interior face the exponentially fitted flux of continuum/flux.hpp. Everything that does
// not depend on c (grid, summed segregation q0, diffusion coefficient) is computed once here, so
// the right-hand side and its tridiagonal Jacobian allocate nothing.
#include "continuum/case.hpp"

#include <vector>

namespace granseg::continuum {

struct Grid {
  std::vector<double> faces;    // N+1, faces[0] = 0, faces[N] = H
  std::vector<double> centres;  // N
  std::vector<double> widths;   // N
  std::size_t size() const { return centres.size(); }
};

Grid make_grid(const GridSpec& spec, double H);

// How the c-independent closure parts at the interior faces change with one parameter x:
// dq0/dx and dK/dx per face (D = K dbar^m), and d alpha/dx of the asymmetry factor.
struct ClosureDerivative {
  std::vector<double> dq0, dK;
  double dalpha = 0.0;
  double dbeta = 0.0;  // of the diffusion's composition factor 1 - beta c
};

class DiscreteModel {
 public:
  explicit DiscreteModel(const ContinuumCase& spec);

  const Grid& grid() const { return grid_; }
  std::size_t size() const { return grid_.size(); }
  double H() const { return H_; }

  // q(c) and D(c) at interior face f (between cells f and f+1), with their c-derivatives.
  void face_closures(std::size_t f, double c, double& q, double& dq, double& D, double& dD) const;
  // True when q/D at the faces does not depend on c (fixed dbar, no asymmetry).
  bool peclet_independent_of_c() const;

  // dc/dt for all cells.
  void rhs(const double* c, double* dcdt) const;
  // d(dc_i/dt)/dc_j for j = i-1, i, i+1 (lower[0] and upper[N-1] are unused).
  void jacobian(const double* c, double* lower, double* diag, double* upper) const;
  // The closure derivative from two cases that differ only in closure parameters, taken at
  // x + span/2 (plus) and x - span/2 (minus): central differences of q0, K and alpha. Exact to
  // round-off when they are linear in x, as the term table flags each parameter
  // (ParameterInfo::linear: all but the inertial term's I_0) and the asymmetry factor's alpha
  // are; second order in the span otherwise (I_0, pressure weakening).
  // InputError when the cases are not on this model's grid and diffusion law.
  ClosureDerivative closure_derivative(const ContinuumCase& plus, const ContinuumCase& minus, double span) const;
  // d(dc/dt)/dx_k at state c for every derivative k, into out[k * size() + i]: the flux's chain
  // rule through the face coefficients (no differences).
  void parameter_rhs(const double* c, const std::vector<ClosureDerivative>& derivatives, double* out) const;

  // The flux through interior face f (for tests).
  double face_flux(std::size_t f, const double* c) const;

  // The initial cell values of the case (bounds and mass checked).
  std::vector<double> initial_state() const;
  // The mean concentration of the case's initial state on its grid (sets c_mean for tables).
  static double initial_mean(const ContinuumCase& spec);
  double mass(const double* c) const;  // sum h_i c_i

  // Per-face c-independent parts, exposed for the steady solver and tests.
  const std::vector<double>& segregation_scale() const { return q0_; }
  const std::vector<double>& diffusion_scale() const { return K_; }

 private:
  ContinuumCase spec_;
  Grid grid_;
  double H_;
  std::vector<double> spacing_;  // centre-to-centre distance at interior faces
  std::vector<double> z_faces_;  // heights of the interior faces
  std::vector<double> q0_;       // summed segregation, z-only factors applied
  std::vector<double> K_;        // D = K dbar^m
  // When q/D does not depend on c the face coefficients are constants, computed once.
  bool frozen_ = false;
  std::vector<double> a_, b_;
  int m_ = 2;
  double alpha_ = 0.0;
  double beta_ = 0.0;  // D *= 1 - beta c
  double d_S_ = 1.0, d_L_ = 1.0;
  bool fixed_dbar_ = false;
  double d_fixed_ = 1.0;
  double dbar(double c) const;
};

// The c-independent closure parts at heights z: q0 (summed segregation with the z-only factors)
// and K with D = K dbar^m; InputError when a closure is not finite or K < 0.
struct ClosureScales {
  std::vector<double> q0, K;
  int dbar_exponent = 2;
  double beta = 0.0;  // D = K dbar^m (1 - beta c)
};
ClosureScales closure_scales(const ContinuumCase& spec, const std::vector<double>& z);

// Observables of a profile: centres of mass of large and small, SI = 2 (COM_L - COM_S) / H.
struct Segregation {
  double COM_L, COM_S, SI;
};
// c on cells with these centres and widths over [0, H]; a species that is absent has its centre
// of mass at H / 2. Bins of equal width may pass widths of 1: the common width cancels from the
// centres of mass, and unit widths keep the sums those of the plain values, bit for bit.
Segregation segregation_index(const std::vector<double>& centres, const std::vector<double>& widths, double H,
                              const double* c);
// On the continuum's cells.
Segregation segregation_index(const Grid& grid, const double* c);

}  // namespace granseg::continuum
