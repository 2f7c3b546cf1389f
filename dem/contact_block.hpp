#pragma once
// A block of contacts as arrays (one entry per contact) and the contact law over it. The pair
// kernel (grain-grain) and the side walls (grain-wall) fill blocks with their own geometry and
// run the same law on them, one contact per SIMD lane: no branch, arrays in, arrays out.
// The arithmetic is the scalar law's of contact_laws.hpp, operation for operation.
#include "dem/scene_config.hpp"

#include <cstddef>
#include <vector>

namespace granseg::dem {

struct ContactBlock {
  void reserve(std::size_t contacts);  // allocates only when the block must grow
  std::size_t capacity() const { return nx.size(); }

  // In: unit normal (from the partner to the body), overlap, effective mass, velocity of the
  // body relative to the partner, the rotation sum r_i w_i + r_j w_j, and the tangential spring.
  std::vector<double> nx, ny, nz, overlap, meff, vx, vy, vz, wx, wy, wz;
  // In and out: the spring (advanced by the law).
  std::vector<double> sx, sy, sz;
  // Out: the force on the body, and meff (n x f_t), from which the torques follow.
  std::vector<double> fx, fy, fz, tx, ty, tz;
};

// Runs the normal (hooke + viscoelastic damping) and, with `friction`, tangential
// (linear_history) law on contacts [0, count) of the block.
template <bool friction>
void apply_contact_law(ContactBlock& block, std::size_t count, const ContactConstants& k, double mu);

}  // namespace granseg::dem
