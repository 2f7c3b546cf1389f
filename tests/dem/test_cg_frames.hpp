#pragma once
// Synthetic Frames for the coarse-graining and output tests: particles placed by a seeded
// generator, so every number a test checks is computed from the frame, never typed in.
#include "dem/frame.hpp"

#include <cmath>
#include <cstdint>
#include <random>

namespace granseg::dem::test_frames {

inline double sphere_mass(double radius, double density) { return density * 4.0 / 3.0 * M_PI * std::pow(radius, 3); }

// n particles uniformly in [0,L) x [0,W) x [z_lo, z_hi); every other one large (radius r_large).
// Velocities zero unless filled in by the caller.
inline Frame uniform_frame(std::size_t n, double z_lo, double z_hi, std::uint64_t seed, double r_small = 0.5,
                           double r_large = 0.75) {
  Frame f;
  f.cell = CellGeometry{20.0, 11.25, z_lo, z_hi, 2.0};
  f.resize(n);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double density = 6.0 / M_PI;
  for (std::size_t i = 0; i < n; ++i) {
    f.id[i] = static_cast<std::int64_t>(i) + 1;
    f.species[i] = i % 2 == 0 ? Species::small : Species::large;
    f.radius[i] = f.species[i] == Species::small ? r_small : r_large;
    f.mass[i] = sphere_mass(f.radius[i], density);
    f.x[i] = f.cell.length_x * u01(rng);
    f.y[i] = f.cell.width * u01(rng);
    f.z[i] = z_lo + (z_hi - z_lo) * u01(rng);
  }
  return f;
}

}  // namespace granseg::dem::test_frames
