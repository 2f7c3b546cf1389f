#pragma once
// Coarse-graining kernels (the "kernel" axis of coordinates x kernel x fields, MercuryCG style).
// Each kernel is a 1D weight phi(s; w) with compact support |s| < w that integrates to 1 over the
// line, plus its cumulative integral, which spreads a contact's stress along the branch vector
// exactly. Multi-dimensional kernels are products of 1D ones, so they integrate to 1 as well.
// Names map to kernels through ONE table (cg_kernel.cpp); unknown names get a "did you mean".
#include <cmath>
#include <string>
#include <vector>

namespace granseg::dem {

// Lucy (1977) in 1D: phi(s) = 5/(4w) (1 - 6r^2 + 8r^3 - 3r^4), r = |s|/w < 1 (docs/dem.md, section 5).
inline double lucy_density(double s, double w) {
  const double r = std::abs(s) / w;
  if (r >= 1.0) return 0.0;
  const double r2 = r * r;
  return 1.25 / w * (1.0 - 6.0 * r2 + 8.0 * r2 * r - 3.0 * r2 * r2);
}

// Integral of lucy_density from -infinity to s: 1/2 + sign(s) 5/4 (r - 2r^3 + 2r^4 - 3/5 r^5).
inline double lucy_cumulative(double s, double w) {
  const double r = std::abs(s) / w;
  if (r >= 1.0) return s > 0.0 ? 1.0 : 0.0;
  const double r2 = r * r;
  const double half_integral = 1.25 * (r - 2.0 * r2 * r + 2.0 * r2 * r2 - 0.6 * r2 * r2 * r);
  return s >= 0.0 ? 0.5 + half_integral : 0.5 - half_integral;
}

// Gaussian with standard deviation w/3, cut at |s| = w (3 standard deviations) and renormalised
// so that it still integrates to 1; the cut keeps every kernel's support the same.
inline double gauss_density(double s, double w) {
  if (std::abs(s) >= w) return 0.0;
  const double sigma = w / 3.0;
  const double norm = sigma * std::sqrt(2.0 * M_PI) * std::erf(3.0 / std::sqrt(2.0));
  return std::exp(-0.5 * (s / sigma) * (s / sigma)) / norm;
}

inline double gauss_cumulative(double s, double w) {
  if (s <= -w) return 0.0;
  if (s >= w) return 1.0;
  const double sigma = w / 3.0;
  return 0.5 + 0.5 * std::erf(s / (sigma * std::sqrt(2.0))) / std::erf(3.0 / std::sqrt(2.0));
}

// Heaviside (box) kernel: a plain bin average over |s| < w, phi = 1/(2w).
inline double heaviside_density(double s, double w) { return std::abs(s) < w ? 0.5 / w : 0.0; }

inline double heaviside_cumulative(double s, double w) {
  if (s <= -w) return 0.0;
  if (s >= w) return 1.0;
  return (s + w) / (2.0 * w);
}

struct CgKernel {
  const char* name;
  const char* summary;
  double (*density)(double s, double w);
  double (*cumulative)(double s, double w);

  // Mean of the kernel over the segment [a, b] of a contact's branch vector (length-weighted
  // line spreading): (C(s - a) - C(s - b)) / (b - a), with the point value when a ~ b.
  double segment_average(double s, double a, double b, double w) const {
    const double length = b - a;
    if (std::abs(length) < 1e-9 * w) return density(s - 0.5 * (a + b), w);
    return (cumulative(s - a, w) - cumulative(s - b, w)) / length;
  }
};

// The one registry of kernels, in the order help texts list them.
const std::vector<CgKernel>& cg_kernel_table();
std::vector<std::string> cg_kernel_names();
// InputError naming `pointer` and the closest known name when `name` is unknown.
const CgKernel& find_cg_kernel(const std::string& name, const std::string& pointer);

}  // namespace granseg::dem
