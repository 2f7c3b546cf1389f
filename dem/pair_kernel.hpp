#pragma once
// The grain-grain contact forces of one thread's share of the half neighbour list, computed in
// blocks so that the force law runs as vector code.
//
// Why blocks: in a listed pair the spheres touch or not at random (about 4 in 10 touch in the
// sheared cell), so a pair-by-pair loop pays a mispredicted branch per pair and runs the long
// force law one contact at a time. Here each block goes through three loops:
//   1. test  - every listed pair: gap test; touching pairs are appended to the block without a
//              branch, the history of the others is cleared;
//   2. law   - normals and overlaps, gather of the partners' data, then the contact law over
//              the block (contact_block.hpp): arrays in, arrays out, no branch, SIMD code;
//   3. apply - forces and torques added to both spheres and the new histories stored, in the
//              order of the pair list.
// The arithmetic of every contact is the scalar law's (contact_laws.hpp), operation for
// operation, and step 3 sums in the pair-by-pair order, so the results are the same bits.
#include "dem/contact_block.hpp"
#include "dem/particle_state.hpp"
#include "dem/scene_config.hpp"
#include "dem/vec3.hpp"

#include <cstdint>
#include <vector>

namespace granseg::dem {

struct PairKernelInput {
  const Vec3* position;
  const Vec3* velocity;
  const Vec3* omega;
  const double* radius;
  const double* inv_mass;
  const std::int32_t* first;  // CSR of the half list
  const std::int32_t* partner;
  const double* shift_x;
  Vec3* shear;  // tangential history, per listed pair
  ContactConstants constants;
  double friction;
};

// Where a thread's forces go, and its overlap watch (largest overlap / smaller diameter, with
// the pair it belongs to).
struct PairKernelOutput {
  Vec3* force;
  Vec3* torque;
  double worst_ratio = 0.0;
  std::int64_t worst_i = -1, worst_j = -1;
};

class PairKernel {
 public:
  // Sizes the scratch for lists in which no sphere owns more than `max_pairs_per_sphere` pairs.
  // Allocates only when that grows.
  void reserve(std::size_t max_pairs_per_sphere);

  // The contacts of spheres [begin, end) (the pairs they own in the half list).
  template <bool friction>
  void run(const PairKernelInput& in, std::size_t begin, std::size_t end, PairKernelOutput& out);

 private:
  template <bool friction>
  void process_block(const PairKernelInput& in, std::size_t count, PairKernelOutput& out);

  static constexpr std::size_t block_target = 128;  // contacts per block: the scratch stays in L1
  std::size_t capacity_ = 0;
  // per contact of the current block
  std::vector<std::int32_t> pair_, owner_, other_;
  std::vector<double> dx_, dy_, dz_, rsq_, radsum_, inv_mass_sum_;
  ContactBlock block_;
};

}  // namespace granseg::dem
