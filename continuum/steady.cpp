// The steady state without time stepping. F = q c (1-c) - D dc/dz = 0 is, in the logit
// u = ln(c/(1-c)), the first-order ODE du/dz = q(z,c)/D(z,c); its constant of integration is
// the one scalar fixed by the mass sum h_i c_i = c_mean H (the finite-volume mass, so the
// transient run converges to the same mass). When q/D does not depend on c, u_i = s + U_i with
// U_i a quadrature of q/D, and the mass is a monotone function of s alone (safeguarded Newton).
// Otherwise the ODE is shot from the lowest centre with RK4 and s is found by bracketing.
#include "common/errors.hpp"
#include "common/stopwatch.hpp"
#include "continuum/closures.hpp"
#include "continuum/solver.hpp"
#include "continuum/terms.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace granseg::continuum {

namespace {

// Beyond this the logistic is 0 or 1 in double precision; a jump across a cell without
// diffusion (D = 0) is represented by it.
constexpr double saturated_logit = 800.0;

inline double logistic(double u) {
  if (u >= 0.0) return 1.0 / (1.0 + std::exp(-u));
  const double e = std::exp(u);
  return e / (1.0 + e);
}

double ratio(double q, double D) {
  if (D > 0.0) return q / D;
  if (q == 0.0) return 0.0;
  return q > 0.0 ? HUGE_VAL : -HUGE_VAL;
}

// A value with its first derivatives by up to SteadyDual::capacity variables (forward mode):
// the steady profile's derivatives come from differentiating the very arithmetic of the solve.
struct SteadyDual {
  static constexpr std::size_t capacity = 12;
  double v = 0.0;
  std::array<double, capacity> d{};
  SteadyDual() = default;
  SteadyDual(double value) : v(value) {}  // NOLINT: constants mix with duals as in plain arithmetic
};
inline SteadyDual operator+(SteadyDual a, const SteadyDual& b) {
  a.v += b.v;
  for (std::size_t k = 0; k < SteadyDual::capacity; ++k) a.d[k] += b.d[k];
  return a;
}
inline SteadyDual operator-(SteadyDual a, const SteadyDual& b) {
  a.v -= b.v;
  for (std::size_t k = 0; k < SteadyDual::capacity; ++k) a.d[k] -= b.d[k];
  return a;
}
inline SteadyDual operator*(const SteadyDual& a, const SteadyDual& b) {
  SteadyDual r(a.v * b.v);
  for (std::size_t k = 0; k < SteadyDual::capacity; ++k) r.d[k] = a.d[k] * b.v + a.v * b.d[k];
  return r;
}
inline SteadyDual operator/(const SteadyDual& a, const SteadyDual& b) {
  SteadyDual r(a.v / b.v);
  for (std::size_t k = 0; k < SteadyDual::capacity; ++k) r.d[k] = (a.d[k] - r.v * b.d[k]) / b.v;
  return r;
}
inline SteadyDual operator*(double a, const SteadyDual& b) { return SteadyDual(a) * b; }
inline SteadyDual operator+(double a, const SteadyDual& b) { return SteadyDual(a) + b; }
inline SteadyDual operator-(double a, const SteadyDual& b) { return SteadyDual(a) - b; }

inline double value_of(double x) { return x; }
inline double value_of(const SteadyDual& x) { return x.v; }
inline double logistic_of(double u) { return logistic(u); }
inline SteadyDual logistic_of(const SteadyDual& u) {
  SteadyDual c(logistic(u.v));
  const double slope = c.v * (1.0 - c.v);
  for (std::size_t k = 0; k < SteadyDual::capacity; ++k) c.d[k] = slope * u.d[k];
  return c;
}
// Clamped to [-limit, limit]; a clamped value does not move with the variables.
inline double clamp_value(double x, double limit) { return std::clamp(x, -limit, limit); }
inline SteadyDual clamp_value(const SteadyDual& x, double limit) {
  return x.v > limit || x.v < -limit ? SteadyDual(std::clamp(x.v, -limit, limit)) : x;
}
// q / D as ratio() takes it: 0 for q = 0, +-inf (then clamped) for D = 0.
inline double ratio_of(double q, double D) { return ratio(q, D); }
inline SteadyDual ratio_of(const SteadyDual& q, const SteadyDual& D) {
  return D.v > 0.0 ? q / D : SteadyDual(ratio(q.v, D.v));
}

struct MassMismatch {
  double value, slope;
};

// Safeguarded Newton for a monotone increasing mass(s): bisection whenever Newton leaves the
// bracket. `mass` returns mass - target and d/ds.
template <class Mass>
double find_shift(Mass mass, double lo, double hi, double start) {
  double s = std::clamp(start, lo, hi);
  for (int iteration = 0; iteration < 300; ++iteration) {
    const MassMismatch m = mass(s);
    if (m.value == 0.0) return s;
    if (m.value < 0.0)
      lo = s;
    else
      hi = s;
    // Converged when the Newton step is below the tolerance. Tested before the bracket check:
    // a step under half an ulp leaves next == s == lo (or hi), which the check would otherwise
    // turn into a bisection of the whole remaining bracket (about 20 more mass evaluations).
    if (m.slope > 0.0 && std::fabs(m.value / m.slope) <= 1e-15 * (1.0 + std::fabs(s))) return s - m.value / m.slope;
    double next = m.slope > 0.0 ? s - m.value / m.slope : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::fabs(next - s) <= 1e-15 * (1.0 + std::fabs(s)) || hi - lo <= 1e-15 * (1.0 + std::fabs(s))) return next;
    s = next;
  }
  return s;
}

double dbar_min(const ContinuumCase& spec) { return spec.d_mean ? *spec.d_mean : std::min(spec.d_S, spec.d_L()); }

double dbar_of(const ContinuumCase& spec, double c) {
  return spec.d_mean ? *spec.d_mean : mixture_diameter(spec.d_S, spec.d_L(), c);
}

// U_i = u_i - u_0 for q/D independent of c: the logit increments between neighbouring centres
// (3-point Gauss-Legendre of q/D), summed upwards. The closures are evaluated for a block of
// intervals at a time, so the only array of the grid's size is U itself.
std::vector<double> relative_logits(const ContinuumCase& spec, const Grid& grid) {
  const std::size_t n = grid.size();
  static const double node = std::sqrt(0.6);
  constexpr std::size_t block = 128;  // intervals per closure evaluation
  const double d = dbar_of(spec, 0.0);
  std::vector<double> U(n, 0.0);
  std::vector<double> z;
  z.reserve(3 * block);
  for (std::size_t start = 0; start + 1 < n; start += block) {
    const std::size_t end = std::min(n - 1, start + block);
    z.clear();
    for (std::size_t i = start; i < end; ++i) {
      const double mid = 0.5 * (grid.centres[i] + grid.centres[i + 1]);
      const double half = 0.5 * (grid.centres[i + 1] - grid.centres[i]);
      z.push_back(mid - node * half);
      z.push_back(mid);
      z.push_back(mid + node * half);
    }
    const ClosureScales scales = closure_scales(spec, z);
    const double dm = dbar_power(d, scales.dbar_exponent);
    for (std::size_t i = start; i < end; ++i) {
      const std::size_t k = 3 * (i - start);
      const double half = 0.5 * (grid.centres[i + 1] - grid.centres[i]);
      const double r0 = ratio(scales.q0[k], scales.K[k] * dm);
      const double r1 = ratio(scales.q0[k + 1], scales.K[k + 1] * dm);
      const double r2 = ratio(scales.q0[k + 2], scales.K[k + 2] * dm);
      double step = half * (5.0 * r0 + 8.0 * r1 + 5.0 * r2) / 9.0;
      if (std::isnan(step)) step = 0.0;
      U[i + 1] = U[i] + std::clamp(step, -saturated_logit, saturated_logit);
    }
  }
  return U;
}

// The grid and the profile are moved into the result: no copies of grid-sized arrays.
void fill_result(ContinuumResult& result, Grid&& grid, std::vector<double>&& c) {
  const Segregation s = segregation_index(grid, c.data());
  result.z = std::move(grid.centres);
  result.faces = std::move(grid.faces);
  result.widths = std::move(grid.widths);
  result.times = {0.0};
  result.profiles = std::move(c);
  result.SI = {s.SI};
  result.COM_L = {s.COM_L};
  result.COM_S = {s.COM_S};
  result.steady = true;
}

// The mass constraint's shift s of the logit (at the lowest centre when shot upwards, of the
// relative logits U otherwise), and the profile it gives.
struct ShotProfile {
  double s = 0.0;
  std::vector<double> c;
};

ShotProfile steady_independent_of_c(const ContinuumCase& spec, const Grid& grid) {
  const std::size_t n = grid.size();
  std::vector<double> U = relative_logits(spec, grid);
  const double target = spec.c_mean * spec.H;
  const auto [min_it, max_it] = std::minmax_element(U.begin(), U.end());
  double weighted = 0.0;
  for (std::size_t i = 0; i < n; ++i) weighted += grid.widths[i] * U[i];
  const double start = std::log(spec.c_mean / (1.0 - spec.c_mean)) - weighted / spec.H;
  const double s = find_shift(
      [&](double shift) {
        MassMismatch m{-target, 0.0};
        for (std::size_t i = 0; i < n; ++i) {
          const double c = logistic(shift + U[i]);
          m.value += grid.widths[i] * c;
          m.slope += grid.widths[i] * c * (1.0 - c);
        }
        return m;
      },
      -*max_it - saturated_logit, -*min_it + saturated_logit, start);
  for (double& u : U) u = logistic(s + u);  // U becomes the profile
  return {s, std::move(U)};
}

// q/D depends on c (asymmetry, composition-dependent diffusion or concentration-weighted dbar): RK4 in u with steps
// small enough that |du| <= 0.02 per step, on closure scales tabulated at the half steps. The plan (sub-steps and
// tabulated scales) is shared by the solve and its parameter derivatives.
struct ShootingPlan {
  std::vector<std::size_t> substeps;
  std::vector<double> z;  // the tabulation heights: 2 per sub-step, then the top centre
};

ShootingPlan shooting_plan(const ContinuumCase& spec, const Grid& grid) {
  const std::size_t n = grid.size();
  const double d_low = dbar_min(spec);
  ShootingPlan plan;
  plan.substeps.assign(n - 1, 1);
  const ClosureScales ends = closure_scales(spec, grid.centres);
  // The smallest D over c: dbar at its smallest and the composition factor at c = 1.
  const double dm = dbar_power(d_low, ends.dbar_exponent) * composition_factor(ends.beta, 1.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double K = std::min(ends.K[i], ends.K[i + 1]) * dm;
    const double q = std::max(std::fabs(ends.q0[i]), std::fabs(ends.q0[i + 1]));
    const double bound = K > 0.0 ? q / K * (grid.centres[i + 1] - grid.centres[i]) : 0.0;
    plan.substeps[i] = static_cast<std::size_t>(std::clamp(std::ceil(bound / 0.02), 1.0, 20000.0));
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double dz = (grid.centres[i + 1] - grid.centres[i]) / static_cast<double>(2 * plan.substeps[i]);
    for (std::size_t k = 0; k < 2 * plan.substeps[i]; ++k)
      plan.z.push_back(grid.centres[i] + dz * static_cast<double>(k));
  }
  plan.z.push_back(grid.centres[n - 1]);
  return plan;
}

// The logit profile u shot upwards from u[0] = s. T is double for the solve and SteadyDual for
// its derivatives; q0(node), K(node), alpha and beta give the closure scales in that type.
template <class T, class Q0, class KScale>
void shoot_logits(const ContinuumCase& spec, const Grid& grid, const ShootingPlan& plan, int m, const Q0& q0,
                  const KScale& K, const T& alpha, const T& beta, const T& s, std::vector<T>& u) {
  const std::size_t n = grid.size();
  const auto rate = [&](std::size_t node, const T& v) {
    const T c = logistic_of(v);
    const T d = spec.d_mean ? T(*spec.d_mean) : c * spec.d_L() + (1.0 - c) * spec.d_S;
    const T r = ratio_of(q0(node) * (1.0 - alpha * c), K(node) * dbar_power(d, m) * (1.0 - beta * c));
    return clamp_value(r, 1e300);
  };
  u.resize(n);
  u[0] = s;
  std::size_t node = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = (grid.centres[i + 1] - grid.centres[i]) / static_cast<double>(plan.substeps[i]);
    T v = u[i];
    for (std::size_t k = 0; k < plan.substeps[i]; ++k, node += 2) {
      if (value_of(K(node)) == 0.0 || value_of(K(node + 2)) == 0.0) {
        const double q = value_of(q0(node + 1));
        v = q == 0.0 ? v : clamp_value(v + (q > 0.0 ? saturated_logit : -saturated_logit), 4 * saturated_logit);
        continue;
      }
      const T k1 = rate(node, v);
      const T k2 = rate(node + 1, v + 0.5 * h * k1);
      const T k3 = rate(node + 1, v + 0.5 * h * k2);
      const T k4 = rate(node + 2, v + h * k3);
      v = clamp_value(v + h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0, 4 * saturated_logit);
    }
    u[i + 1] = v;
  }
}

ShotProfile steady_dependent_on_c(const ContinuumCase& spec, const Grid& grid, const ShootingPlan& plan) {
  const std::size_t n = grid.size();
  const ClosureScales scales = closure_scales(spec, plan.z);
  const auto q0 = [&](std::size_t node) { return scales.q0[node]; };
  const auto K = [&](std::size_t node) { return scales.K[node]; };
  std::vector<double> u(n);
  const auto shoot = [&](double s) {
    shoot_logits(spec, grid, plan, scales.dbar_exponent, q0, K, spec.factors.asymmetry_alpha, scales.beta, s, u);
    double mass = 0.0;
    for (std::size_t i = 0; i < n; ++i) mass += grid.widths[i] * logistic(u[i]);
    return mass - spec.c_mean * spec.H;
  };
  // Bracket, then regula falsi (Illinois) with bisection as the fallback.
  double lo = -60.0, hi = 60.0;
  double f_lo = shoot(lo), f_hi = shoot(hi);
  for (int k = 0; k < 40 && f_lo > 0.0; ++k) f_lo = shoot(lo -= 100.0 * (k + 1));
  for (int k = 0; k < 40 && f_hi < 0.0; ++k) f_hi = shoot(hi += 100.0 * (k + 1));
  if (f_lo > 0.0 || f_hi < 0.0) throw RunError("steady solver: cannot bracket the mass constraint");
  int side = 0;
  for (int iteration = 0; iteration < 400 && hi - lo > 1e-14 * (1.0 + std::fabs(lo)); ++iteration) {
    double s = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
    const double f = shoot(s);
    if (f == 0.0) {
      lo = hi = s;
      break;
    }
    if (f < 0.0) {
      lo = s;
      f_lo = f;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = s;
      f_hi = f;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  ShotProfile shot;
  shot.s = 0.5 * (lo + hi);
  shoot(shot.s);
  shot.c.resize(n);
  for (std::size_t i = 0; i < n; ++i) shot.c[i] = logistic(u[i]);
  return shot;
}

bool independent_of_c(const ContinuumCase& spec) {
  return spec.factors.asymmetry_alpha == 0.0 && diffusion_composition(spec) == 0.0 && (spec.d_mean || spec.R == 1.0);
}

}  // namespace

ContinuumResult solve_steady(const ContinuumCase& spec) {
  const Stopwatch stopwatch;
  ContinuumCase as_steady = spec;
  as_steady.mode = ContinuumCase::Mode::steady;
  check_continuum_case(as_steady);
  Grid grid = make_grid(spec.grid, spec.H);
  std::vector<double> c = independent_of_c(spec) ? steady_independent_of_c(spec, grid).c
                                                 : steady_dependent_on_c(spec, grid, shooting_plan(spec, grid)).c;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c[i])) throw RunError("steady solver: non-finite concentration in cell " + std::to_string(i));
  }
  ContinuumResult result;
  fill_result(result, std::move(grid), std::move(c));
  result.stats.wall_seconds = stopwatch.seconds();
  return result;
}

namespace {

// The closure scales at heights z as duals: value from the case, derivative k + 1 (0 is the
// shift s) from the perturbation pair's central difference, exact to round-off where q0 and K
// are linear in the parameter (ParameterInfo::linear), second order in the span otherwise.
struct DualScales {
  std::vector<SteadyDual> q0, K;
  SteadyDual alpha, beta;
  int dbar_exponent = 2;
};

DualScales dual_scales(const ContinuumCase& spec, const std::vector<ClosurePerturbation>& perturbations,
                       const std::vector<double>& z) {
  const ClosureScales base = closure_scales(spec, z);
  DualScales out;
  out.dbar_exponent = base.dbar_exponent;
  out.q0.assign(base.q0.begin(), base.q0.end());
  out.K.assign(base.K.begin(), base.K.end());
  out.alpha = SteadyDual(spec.factors.asymmetry_alpha);
  out.beta = SteadyDual(base.beta);
  for (std::size_t k = 0; k < perturbations.size(); ++k) {
    const ClosurePerturbation& p = perturbations[k];
    const ClosureScales up = closure_scales(p.plus, z), down = closure_scales(p.minus, z);
    for (std::size_t j = 0; j < z.size(); ++j) {
      out.q0[j].d[k + 1] = (up.q0[j] - down.q0[j]) / p.span;
      out.K[j].d[k + 1] = (up.K[j] - down.K[j]) / p.span;
    }
    out.alpha.d[k + 1] = (p.plus.factors.asymmetry_alpha - p.minus.factors.asymmetry_alpha) / p.span;
    out.beta.d[k + 1] = (up.beta - down.beta) / p.span;
  }
  return out;
}

// The logits u_i as duals in (s, x_1..x_K) for q/D independent of c: u_i = s + U_i, with U the
// same quadrature as relative_logits().
std::vector<SteadyDual> dual_relative_logits(const ContinuumCase& spec, const Grid& grid,
                                             const std::vector<ClosurePerturbation>& perturbations, double s) {
  const std::size_t n = grid.size();
  static const double node = std::sqrt(0.6);
  std::vector<double> z;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double mid = 0.5 * (grid.centres[i] + grid.centres[i + 1]);
    const double half = 0.5 * (grid.centres[i + 1] - grid.centres[i]);
    z.push_back(mid - node * half);
    z.push_back(mid);
    z.push_back(mid + node * half);
  }
  const DualScales scales = dual_scales(spec, perturbations, z);
  const double d = dbar_of(spec, 0.0);
  const double dm = dbar_power(d, scales.dbar_exponent);
  std::vector<SteadyDual> u(n);
  u[0] = SteadyDual(s);
  u[0].d[0] = 1.0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double half = 0.5 * (grid.centres[i + 1] - grid.centres[i]);
    const std::size_t k = 3 * i;
    const SteadyDual r0 = ratio_of(scales.q0[k], scales.K[k] * SteadyDual(dm));
    const SteadyDual r1 = ratio_of(scales.q0[k + 1], scales.K[k + 1] * SteadyDual(dm));
    const SteadyDual r2 = ratio_of(scales.q0[k + 2], scales.K[k + 2] * SteadyDual(dm));
    SteadyDual step = half * (5.0 * r0 + 8.0 * r1 + 5.0 * r2) / SteadyDual(9.0);
    if (std::isnan(step.v)) step = SteadyDual(0.0);
    u[i + 1] = u[i] + clamp_value(step, saturated_logit);
  }
  return u;
}

}  // namespace

ContinuumResult solve_steady(const ContinuumCase& spec, const std::vector<ClosurePerturbation>& perturbations) {
  if (perturbations.empty()) return solve_steady(spec);
  if (perturbations.size() + 1 > SteadyDual::capacity)
    throw InputError("steady sensitivities: at most " + std::to_string(SteadyDual::capacity - 1) +
                     " parameters at once, got " + std::to_string(perturbations.size()));
  for (const ClosurePerturbation& p : perturbations) {
    for (const ContinuumCase* side : {&p.plus, &p.minus})
      if (side->grid.cells != spec.grid.cells || side->grid.kind != spec.grid.kind ||
          side->grid.ratio != spec.grid.ratio || side->H != spec.H || side->c_mean != spec.c_mean ||
          side->diffusion.name != spec.diffusion.name || side->d_mean != spec.d_mean || side->R != spec.R)
        throw InputError(
            "steady sensitivities: the perturbed cases must share the case's grid, H, c_mean, R, "
            "diffusion term and d_mean");
    if (!(p.span != 0.0) || !std::isfinite(p.span))
      throw InputError("steady sensitivities: the span must be finite and non-zero");
  }
  const Stopwatch stopwatch;
  ContinuumResult result = solve_steady(spec);
  const Grid grid = make_grid(spec.grid, spec.H);
  const std::size_t n = grid.size(), count = perturbations.size();
  std::vector<SteadyDual> u;
  // The quadrature path has no c-dependent factor to differentiate: a derivative in alpha at
  // alpha = 0 (or in beta at beta = 0) goes through the shooting path (the same profile to its
  // discretisation error).
  bool moves_factor = false;
  for (const ClosurePerturbation& p : perturbations)
    moves_factor = moves_factor || p.plus.factors.asymmetry_alpha != p.minus.factors.asymmetry_alpha ||
                   diffusion_composition(p.plus) != diffusion_composition(p.minus);
  if (independent_of_c(spec) && !moves_factor) {
    u = dual_relative_logits(spec, grid, perturbations, steady_independent_of_c(spec, grid).s);
  } else {
    const ShootingPlan plan = shooting_plan(spec, grid);
    const double s = steady_dependent_on_c(spec, grid, plan).s;
    const DualScales scales = dual_scales(spec, perturbations, plan.z);
    SteadyDual start(s);
    start.d[0] = 1.0;
    shoot_logits(
        spec, grid, plan, scales.dbar_exponent, [&](std::size_t j) { return scales.q0[j]; },
        [&](std::size_t j) { return scales.K[j]; }, scales.alpha, scales.beta, start, u);
  }
  // The mass sum h_i c_i is held: ds/dx_k = -sum h c' du/dx_k / sum h c' du/ds.
  double mass_by_s = 0.0;
  std::vector<double> mass_by_x(count, 0.0), slope(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double c = logistic(u[i].v);
    slope[i] = c * (1.0 - c);
    mass_by_s += grid.widths[i] * slope[i] * u[i].d[0];
    for (std::size_t k = 0; k < count; ++k) mass_by_x[k] += grid.widths[i] * slope[i] * u[i].d[k + 1];
  }
  result.sensitivity_count = count;
  result.sensitivities.assign(count * n, 0.0);
  for (std::size_t k = 0; k < count; ++k) {
    const double ds = mass_by_s > 0.0 ? -mass_by_x[k] / mass_by_s : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double dc = slope[i] * (u[i].d[k + 1] + u[i].d[0] * ds);
      if (!std::isfinite(dc))
        throw RunError("steady sensitivities: non-finite derivative in cell " + std::to_string(i));
      result.sensitivities[k * n + i] = dc;
    }
  }
  result.stats.wall_seconds = stopwatch.seconds();
  return result;
}

}  // namespace granseg::continuum
