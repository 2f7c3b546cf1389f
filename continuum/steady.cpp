// The steady state without time stepping. F = q c (1-c) - D dc/dz = 0 is, in the logit
// u = ln(c/(1-c)), the first-order ODE du/dz = q(z,c)/D(z,c); its constant of integration is
// the one scalar fixed by the mass sum h_i c_i = c_mean H (the finite-volume mass, so the
// transient run converges to the same mass). When q/D does not depend on c, u_i = s + U_i with
// U_i a quadrature of q/D, and the mass is a monotone function of s alone (safeguarded Newton).
// Otherwise the ODE is shot from the lowest centre with RK4 and s is found by bracketing.
#include "common/errors.hpp"
#include "continuum/closures.hpp"
#include "continuum/solver.hpp"

#include <algorithm>
#include <chrono>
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
    if (m.value < 0.0) lo = s; else hi = s;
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

double ratio(double q, double D) {
  if (D > 0.0) return q / D;
  if (q == 0.0) return 0.0;
  return q > 0.0 ? HUGE_VAL : -HUGE_VAL;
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
    const double dm = scales.dbar_exponent == 2 ? d * d : d;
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

std::vector<double> steady_independent_of_c(const ContinuumCase& spec, const Grid& grid) {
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
  return U;
}

// q/D depends on c (asymmetry or concentration-weighted dbar): RK4 in u with steps small enough
// that |du| <= 0.02 per step, on closure scales tabulated at the half steps.
std::vector<double> steady_dependent_on_c(const ContinuumCase& spec, const Grid& grid) {
  const std::size_t n = grid.size();
  const double alpha = spec.factors.asymmetry_alpha;
  const double d_low = dbar_min(spec);
  std::vector<std::size_t> substeps(n - 1, 1);
  {
    const ClosureScales ends = closure_scales(spec, grid.centres);
    const double dm = ends.dbar_exponent == 2 ? d_low * d_low : d_low;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double K = std::min(ends.K[i], ends.K[i + 1]) * dm;
      const double q = std::max(std::fabs(ends.q0[i]), std::fabs(ends.q0[i + 1]));
      const double bound = K > 0.0 ? q / K * (grid.centres[i + 1] - grid.centres[i]) : 0.0;
      substeps[i] = static_cast<std::size_t>(std::clamp(std::ceil(bound / 0.02), 1.0, 20000.0));
    }
  }
  std::vector<double> z;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double dz = (grid.centres[i + 1] - grid.centres[i]) / static_cast<double>(2 * substeps[i]);
    for (std::size_t k = 0; k < 2 * substeps[i]; ++k) z.push_back(grid.centres[i] + dz * static_cast<double>(k));
  }
  z.push_back(grid.centres[n - 1]);
  const ClosureScales scales = closure_scales(spec, z);
  const int m = scales.dbar_exponent;
  const auto rate = [&](std::size_t node, double u) {
    const double c = logistic(u);
    const double d = dbar_of(spec, c);
    const double r = ratio(scales.q0[node] * asymmetry_factor(alpha, c), scales.K[node] * (m == 2 ? d * d : d));
    return std::clamp(r, -1e300, 1e300);
  };
  std::vector<double> u(n);
  const auto shoot = [&](double s) {
    u[0] = s;
    std::size_t node = 0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double h = (grid.centres[i + 1] - grid.centres[i]) / static_cast<double>(substeps[i]);
      double v = u[i];
      for (std::size_t k = 0; k < substeps[i]; ++k, node += 2) {
        if (scales.K[node] == 0.0 || scales.K[node + 2] == 0.0) {
          const double q = scales.q0[node + 1];
          v = q == 0.0 ? v : std::clamp(v + (q > 0.0 ? saturated_logit : -saturated_logit), -4 * saturated_logit, 4 * saturated_logit);
          continue;
        }
        const double k1 = rate(node, v);
        const double k2 = rate(node + 1, v + 0.5 * h * k1);
        const double k3 = rate(node + 1, v + 0.5 * h * k2);
        const double k4 = rate(node + 2, v + h * k3);
        v += h * (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0;
        v = std::clamp(v, -4 * saturated_logit, 4 * saturated_logit);
      }
      u[i + 1] = v;
    }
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
  shoot(0.5 * (lo + hi));
  std::vector<double> c(n);
  for (std::size_t i = 0; i < n; ++i) c[i] = logistic(u[i]);
  return c;
}

}  // namespace

ContinuumResult solve_steady(const ContinuumCase& spec) {
  const auto started = std::chrono::steady_clock::now();
  ContinuumCase as_steady = spec;
  as_steady.mode = ContinuumCase::Mode::steady;
  check_continuum_case(as_steady);
  Grid grid = make_grid(spec.grid, spec.H);
  const bool independent = spec.factors.asymmetry_alpha == 0.0 && (spec.d_mean || spec.R == 1.0);
  std::vector<double> c = independent ? steady_independent_of_c(spec, grid) : steady_dependent_on_c(spec, grid);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c[i])) throw RunError("steady solver: non-finite concentration in cell " + std::to_string(i));
  }
  ContinuumResult result;
  fill_result(result, std::move(grid), std::move(c));
  result.stats.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace granseg::continuum
