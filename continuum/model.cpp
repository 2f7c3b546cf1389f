#include "continuum/model.hpp"

#include "common/errors.hpp"
#include "continuum/flux.hpp"
#include "continuum/kinematics.hpp"
#include "continuum/terms.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::continuum {

Grid make_grid(const GridSpec& spec, double H) {
  const std::size_t n = static_cast<std::size_t>(spec.cells);
  Grid grid;
  grid.faces.resize(n + 1);
  grid.faces[0] = 0.0;
  if (spec.kind == GridSpec::Kind::uniform || spec.ratio == 1.0) {
    for (std::size_t i = 1; i < n; ++i) grid.faces[i] = H * static_cast<double>(i) / static_cast<double>(n);
  } else {
    // Geometric widths h0 r^i summing to H; the running sum is rescaled so the top face is H.
    double width = 1.0, sum = 0.0;
    for (std::size_t i = 1; i <= n; ++i) {
      sum += width;
      grid.faces[i] = sum;
      width *= spec.ratio;
    }
    for (std::size_t i = 1; i < n; ++i) grid.faces[i] *= H / sum;
  }
  grid.faces[n] = H;
  grid.centres.resize(n);
  grid.widths.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    grid.centres[i] = 0.5 * (grid.faces[i] + grid.faces[i + 1]);
    grid.widths[i] = grid.faces[i + 1] - grid.faces[i];
  }
  return grid;
}

namespace {

// Cell averages of a profile that is `below` under the interface z_s and `above` over it.
std::vector<double> step_profile(const Grid& grid, double z_s, double below, double above) {
  std::vector<double> c(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const double share_below = std::clamp((z_s - grid.faces[i]) / grid.widths[i], 0.0, 1.0);
    c[i] = below * share_below + above * (1.0 - share_below);
  }
  return c;
}

std::vector<double> initial_profile(const ContinuumCase& spec, const Grid& grid) {
  const auto& init = spec.initial;
  switch (init.kind) {
    case InitialSpec::Kind::inverse:
      return step_profile(grid, spec.c_mean * spec.H, 1.0, 0.0);
    case InitialSpec::Kind::normal:
      return step_profile(grid, (1.0 - spec.c_mean) * spec.H, 0.0, 1.0);
    case InitialSpec::Kind::mixed:
      return std::vector<double>(grid.size(), spec.c_mean);
    case InitialSpec::Kind::step: {
      const double above = (spec.c_mean * spec.H - init.step_below * init.step_z) / (spec.H - init.step_z);
      return step_profile(grid, init.step_z, init.step_below, std::clamp(above, 0.0, 1.0));
    }
    case InitialSpec::Kind::table: {
      ContinuumCase probe;
      probe.H = spec.H;
      probe.kinematics.shear_rate = ShearRateSpec{ShearRateSpec::Kind::table, 0, 1, 0, init.table};
      FieldNeeds needs;
      needs.shear_rate = true;
      std::vector<double> c;
      for (const auto& p : evaluate_kinematics(probe, needs, grid.centres)) c.push_back(std::clamp(p.gdot, 0.0, 1.0));
      return c;
    }
    case InitialSpec::Kind::cells:
      return init.cells;
  }
  return {};
}

}  // namespace

ClosureScales closure_scales(const ContinuumCase& spec, const std::vector<double>& z) {
  const FieldNeeds needs = required_fields(spec);
  const auto& diffusion = find_diffusion_term(spec.diffusion.name, "/continuum/diffusion/term");
  std::vector<const SegregationTermInfo*> terms;
  for (const auto& term : spec.segregation)
    terms.push_back(&find_segregation_term(term.name, "/continuum/segregation"));
  ClosureScales scales;
  scales.dbar_exponent = diffusion.dbar_exponent;
  scales.beta = diffusion_composition(spec);
  scales.q0.resize(z.size());
  scales.K.resize(z.size());
  // The kinematics in blocks: the per-point fields of every height at once would be a temporary
  // of 56 bytes per point, which from about 2400 points on (the steady solver's 3 (N-1) heights
  // at N = 800) crosses glibc's mmap threshold and costs fresh, zeroed pages on every call.
  constexpr std::size_t block = 512;
  std::vector<double> heights;
  heights.reserve(std::min(block, z.size()));
  for (std::size_t start = 0; start < z.size(); start += block) {
    const std::size_t end = std::min(z.size(), start + block);
    heights.assign(z.begin() + static_cast<std::ptrdiff_t>(start), z.begin() + static_cast<std::ptrdiff_t>(end));
    const std::vector<PointKinematics> points = evaluate_kinematics(spec, needs, heights);
    for (std::size_t f = start; f < end; ++f) {
      const PointKinematics& point = points[f - start];
      double q = 0.0;
      for (std::size_t t = 0; t < terms.size(); ++t) q += terms[t]->q(spec.segregation[t].parameters.data(), point);
      if (spec.factors.pressure_reference) {
        q *= pressure_weakening(point.p, *spec.factors.pressure_reference, spec.factors.pressure_exponent);
      }
      const double K = diffusion.coefficient(spec.diffusion.parameters.data(), point);
      if (!std::isfinite(q) || !std::isfinite(K) || K < 0.0) {
        throw InputError("/continuum: the closures give q = " + std::to_string(q) +
                         ", D/dbar^m = " + std::to_string(K) + " at z = " + std::to_string(z[f]) +
                         " (check the kinematic fields and term parameters)");
      }
      scales.q0[f] = q;
      scales.K[f] = K;
    }
  }
  return scales;
}

double DiscreteModel::initial_mean(const ContinuumCase& spec) {
  const Grid grid = make_grid(spec.grid, spec.H);
  const std::vector<double> c = initial_profile(spec, grid);
  double mass = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) mass += grid.widths[i] * c[i];
  return mass / spec.H;
}

DiscreteModel::DiscreteModel(const ContinuumCase& spec) : spec_(spec), grid_(make_grid(spec.grid, spec.H)), H_(spec.H) {
  const std::size_t n = grid_.size();
  z_faces_.assign(grid_.faces.begin() + 1, grid_.faces.end() - 1);
  spacing_.resize(n - 1);
  for (std::size_t f = 0; f + 1 < n; ++f) spacing_[f] = grid_.centres[f + 1] - grid_.centres[f];

  ClosureScales scales = closure_scales(spec, z_faces_);
  q0_ = std::move(scales.q0);
  K_ = std::move(scales.K);
  m_ = scales.dbar_exponent;
  beta_ = scales.beta;
  alpha_ = spec.factors.asymmetry_alpha;
  d_S_ = spec.d_S;
  d_L_ = spec.d_L();
  fixed_dbar_ = spec.d_mean.has_value();
  d_fixed_ = spec.d_mean.value_or(1.0);
  frozen_ = peclet_independent_of_c();
  if (frozen_) {
    a_.resize(n - 1);
    b_.resize(n - 1);
    for (std::size_t f = 0; f + 1 < n; ++f) {
      double q, dq, D, dD;
      face_closures(f, 0.0, q, dq, D, dD);
      const FaceCoefficients k = face_coefficients(q, 0.0, D, 0.0, spacing_[f]);
      a_[f] = k.a;
      b_[f] = k.b;
    }
  }
}

double DiscreteModel::dbar(double c) const { return fixed_dbar_ ? d_fixed_ : mixture_diameter(d_S_, d_L_, c); }

bool DiscreteModel::peclet_independent_of_c() const {
  return alpha_ == 0.0 && beta_ == 0.0 && (fixed_dbar_ || d_L_ == d_S_);
}

void DiscreteModel::face_closures(std::size_t f, double c, double& q, double& dq, double& D, double& dD) const {
  q = q0_[f] * asymmetry_factor(alpha_, c);
  dq = q0_[f] * asymmetry_factor_dc(alpha_);
  const double d = dbar(c);
  const double dd = fixed_dbar_ ? 0.0 : mixture_diameter_dc(d_S_, d_L_);
  // D = K dbar^m (1 - beta c): the product rule over the two c-dependent factors.
  const double f_c = composition_factor(beta_, c);
  if (m_ == 2) {
    D = K_[f] * d * d * f_c;
    dD = K_[f] * (2.0 * d * dd * f_c - d * d * beta_);
  } else {
    D = K_[f] * d * f_c;
    dD = K_[f] * (dd * f_c - d * beta_);
  }
}

double DiscreteModel::face_flux(std::size_t f, const double* c) const {
  if (frozen_) return a_[f] * c[f] * (1.0 - c[f + 1]) - b_[f] * c[f + 1] * (1.0 - c[f]);
  double q, dq, D, dD;
  face_closures(f, 0.5 * (c[f] + c[f + 1]), q, dq, D, dD);
  return granseg::continuum::face_flux(face_coefficients(q, dq, D, dD, spacing_[f]), c[f], c[f + 1]);
}

void DiscreteModel::rhs(const double* c, double* dcdt) const {
  const std::size_t n = grid_.size();
  double below = 0.0;  // flux through the lower face of cell i; zero at the wall
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double above = face_flux(i, c);
    dcdt[i] = -(above - below) / grid_.widths[i];
    below = above;
  }
  dcdt[n - 1] = below / grid_.widths[n - 1];
}

void DiscreteModel::jacobian(const double* c, double* lower, double* diag, double* upper) const {
  const std::size_t n = grid_.size();
  for (std::size_t i = 0; i < n; ++i) lower[i] = diag[i] = upper[i] = 0.0;
  for (std::size_t f = 0; f + 1 < n; ++f) {
    const double ci = c[f], cj = c[f + 1];
    FaceCoefficients k{0.0, 0.0, 0.0, 0.0};
    if (frozen_) {
      k.a = a_[f];
      k.b = b_[f];
    } else {
      double q, dq, D, dD;
      face_closures(f, 0.5 * (ci + cj), q, dq, D, dD);
      k = face_coefficients(q, dq, D, dD, spacing_[f]);
    }
    // J = a ci (1-cj) - b cj (1-ci), with a, b functions of (ci + cj)/2.
    const double coefficient_part = 0.5 * (k.da * ci * (1.0 - cj) - k.db * cj * (1.0 - ci));
    const double dJ_dci = coefficient_part + k.a * (1.0 - cj) + k.b * cj;
    const double dJ_dcj = coefficient_part - k.a * ci - k.b * (1.0 - ci);
    // Cell f loses J, cell f+1 gains it.
    const double hi = grid_.widths[f], hj = grid_.widths[f + 1];
    diag[f] -= dJ_dci / hi;
    upper[f] -= dJ_dcj / hi;
    lower[f + 1] += dJ_dci / hj;
    diag[f + 1] += dJ_dcj / hj;
  }
}

ClosureDerivative DiscreteModel::closure_derivative(const ContinuumCase& plus, const ContinuumCase& minus,
                                                    double span) const {
  for (const ContinuumCase* side : {&plus, &minus}) {
    if (side->grid.cells != spec_.grid.cells || side->grid.kind != spec_.grid.kind ||
        side->grid.ratio != spec_.grid.ratio || side->H != spec_.H || side->diffusion.name != spec_.diffusion.name ||
        side->d_mean != spec_.d_mean)
      throw InputError(
          "closure derivative: the perturbed cases must share the model's grid, H, diffusion term and d_mean");
  }
  if (!(span != 0.0) || !std::isfinite(span))
    throw InputError("closure derivative: the span must be finite and non-zero");
  const ClosureScales up = closure_scales(plus, z_faces_), down = closure_scales(minus, z_faces_);
  ClosureDerivative d;
  d.dq0.resize(z_faces_.size());
  d.dK.resize(z_faces_.size());
  for (std::size_t f = 0; f < z_faces_.size(); ++f) {
    d.dq0[f] = (up.q0[f] - down.q0[f]) / span;
    d.dK[f] = (up.K[f] - down.K[f]) / span;
  }
  d.dalpha = (plus.factors.asymmetry_alpha - minus.factors.asymmetry_alpha) / span;
  d.dbeta = (up.beta - down.beta) / span;
  return d;
}

void DiscreteModel::parameter_rhs(const double* c, const std::vector<ClosureDerivative>& derivatives,
                                  double* out) const {
  const std::size_t n = grid_.size();
  for (const auto& d : derivatives)
    if (d.dq0.size() + 1 != n || d.dK.size() + 1 != n)
      throw InputError("parameter derivative: " + std::to_string(d.dq0.size()) + " faces for " + std::to_string(n) +
                       " cells");
  for (std::size_t i = 0; i < n * derivatives.size(); ++i) out[i] = 0.0;
  for (std::size_t f = 0; f + 1 < n; ++f) {
    const double ci = c[f], cj = c[f + 1];
    // The face mean, as rhs() takes it (frozen coefficients do not depend on it; their alpha
    // derivative does).
    const double face_c = 0.5 * (ci + cj);
    double q, dq_dc, D, dD_dc;
    face_closures(f, face_c, q, dq_dc, D, dD_dc);
    const double d = dbar(face_c);
    const double d_m = dbar_power(d, m_);
    // face_coefficients differentiates a and b along whatever (dq, dD) describe, linearly in
    // them: the partials in q and in D, once per face, serve every parameter.
    const FaceCoefficients along_q = face_coefficients(q, 1.0, D, 0.0, spacing_[f]);
    const FaceCoefficients along_D = face_coefficients(q, 0.0, D, 1.0, spacing_[f]);
    const double left = ci * (1.0 - cj), right = cj * (1.0 - ci);
    for (std::size_t k = 0; k < derivatives.size(); ++k) {
      const ClosureDerivative& x = derivatives[k];
      // q = q0 (1 - alpha c), D = K dbar^m (1 - beta c): their derivatives in x at this face
      // concentration.
      const double dq = x.dq0[f] * asymmetry_factor(alpha_, face_c) - q0_[f] * face_c * x.dalpha;
      const double dD = x.dK[f] * d_m * composition_factor(beta_, face_c) - K_[f] * d_m * face_c * x.dbeta;
      const double da = along_q.da * dq + along_D.da * dD, db = along_q.db * dq + along_D.db * dD;
      const double dJ = da * left - db * right;
      out[k * n + f] -= dJ / grid_.widths[f];
      out[k * n + f + 1] += dJ / grid_.widths[f + 1];
    }
  }
}

std::vector<double> DiscreteModel::initial_state() const {
  std::vector<double> c = initial_profile(spec_, grid_);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!(c[i] >= 0.0 && c[i] <= 1.0)) {
      throw InputError("/continuum/initial: cell " + std::to_string(i) + " starts at c = " + std::to_string(c[i]) +
                       ", outside [0, 1]");
    }
  }
  return c;
}

double DiscreteModel::mass(const double* c) const {
  double m = 0.0;
  for (std::size_t i = 0; i < grid_.size(); ++i) m += grid_.widths[i] * c[i];
  return m;
}

Segregation segregation_index(const std::vector<double>& centres, const std::vector<double>& widths, double H,
                              const double* c) {
  double large = 0.0, small = 0.0, z_large = 0.0, z_small = 0.0;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const double h = widths[i];
    large += h * c[i];
    small += h * (1.0 - c[i]);
    z_large += h * c[i] * centres[i];
    z_small += h * (1.0 - c[i]) * centres[i];
  }
  Segregation s;
  s.COM_L = large > 0.0 ? z_large / large : 0.5 * H;
  s.COM_S = small > 0.0 ? z_small / small : 0.5 * H;
  s.SI = 2.0 * (s.COM_L - s.COM_S) / H;
  return s;
}

Segregation segregation_index(const Grid& grid, const double* c) {
  return segregation_index(grid.centres, grid.widths, grid.faces.back(), c);
}

}  // namespace granseg::continuum
