#pragma once
// Cell grid plus Verlet half list with a skin (LAMMPS style). A pair (i, j) is listed once, under
// the lower index, when the gap between the spheres is below the skin; wall-wall pairs are never
// listed. The list is rebuilt only when some sphere has moved more than half the skin since the
// last build, so no contact can be missed in between. The tangential history of every pair is
// stored beside the list (same index) and carried across rebuilds and re-orderings.
// Periodicity in x is resolved once per build: each pair stores the image shift of j (-1, 0, +1
// box lengths), and positions are wrapped into [0, L) only at a build, keeping shifts valid.
#include "dem/particle_state.hpp"
#include "dem/vec3.hpp"

#include <cstdint>
#include <vector>

namespace granseg::dem {

class NeighbourList {
 public:
  // `max_diameter`: of any sphere (grain or wall); sets the cell size with the skin.
  void configure(double length_x, double width, double skin, double max_diameter);

  // True when some sphere moved more than half the skin since the last build, from the largest
  // squared displacement since then (the integrator measures it while it moves the spheres;
  // infinity when there is no list yet).
  bool drift_needs_rebuild(double max_drift2) const { return !(max_drift2 <= 0.25 * skin_ * skin_); }

  // Wraps x into [0, L), optionally re-orders the grains along a space-filling order of the
  // cell grid (permuting every per-particle array of `state`), and rebuilds the list, carrying
  // the tangential history over. `threads` sets the balanced partition of the pair loop.
  void rebuild(ParticleState& state, bool sort_grains, int threads);

  std::size_t pair_count() const { return partner.size(); }
  // The most pairs any one sphere owns (scanned from `first`, so a list read back from a
  // checkpoint answers too).
  std::size_t max_pairs_per_sphere() const;
  std::int64_t build_count() const { return builds_; }

  // CSR layout: pairs of sphere i are [first[i], first[i+1]).
  std::vector<std::int32_t> first;
  std::vector<std::int32_t> partner;
  std::vector<double> shift_x;             // added to x_j: -L, 0 or +L
  std::vector<Vec3> shear;                 // tangential history, displacement of i relative to j
  std::vector<Vec3> reference;             // positions at the last build
  std::vector<std::int32_t> thread_begin;  // pair owners of each thread, balanced by a cost model
  // Per thread: one past the highest grain its pairs touch (owner or grain partner). Its force
  // buffer can be non-zero only on grains [thread_begin[t], thread_reach[t]) and on the wall
  // spheres, so a reduction reads no more of it than that.
  std::vector<std::int32_t> thread_reach;
  // Grains [reduce_begin[t], reduce_begin[t + 1]) are reduced and integrated by thread t: a
  // partition of its own, since the reduction has a cost profile of its own (below).
  std::vector<std::int32_t> reduce_begin;
  // Derives thread_reach and reduce_begin from first, partner and thread_begin (rebuild does; a
  // list read back from a checkpoint must).
  void finish_partition(std::size_t n_flowing);

  double skin() const { return skin_; }
  // The grain order applied by the last rebuild: new index k held grain old index permutation[k]
  // (empty when the last rebuild did not sort).
  const std::vector<std::int32_t>& last_permutation() const { return permutation_; }
  // For checkpoints: the number of builds so far.
  void set_build_count(std::int64_t builds) { builds_ = builds; }

 private:
  double length_x_ = 0.0, width_ = 0.0, skin_ = 0.0, cell_ = 1.0;
  std::int64_t builds_ = 0;
  int cells_x_ = 1, cells_y_ = 1, cells_z_ = 1;
  double y_low_ = 0.0, z_low_ = 0.0;
  std::vector<std::int32_t> cell_of_, cell_start_, cell_items_;
  std::vector<std::int32_t> permutation_, old_to_new_;
  std::vector<std::vector<std::int32_t>> thread_partner_;
  std::vector<std::vector<double>> thread_shift_;
  std::vector<std::int32_t> count_;
  std::vector<std::int32_t> touching_;  // per sphere: its listed pairs in contact at the build
  int cell_index(const Vec3& p) const;
  void bin(const ParticleState& state);
  void sort_grains(ParticleState& state);
  // The phases of rebuild, in order; each reuses the member buffers, so a rebuild allocates
  // only when the scene outgrows them.
  void wrap_x(ParticleState& state) const;
  // Bins the spheres and, with `sort_grains_now`, re-orders the grains and bins them again;
  // old_to_new_ maps the indices of the previous build to this one's.
  void bin_and_order(ParticleState& state, bool sort_grains_now);
  // Per thread, the pairs its share of owners lists (thread_partner_, thread_shift_), each owner's
  // pair count in first[i + 1] and touching pairs in touching_.
  void find_pairs(const ParticleState& state, int threads);
  // first as offsets; partner and shift_x from the thread buffers in thread order; shear zeroed.
  void gather_thread_pairs(std::size_t n, int threads);
  // The tangential history of every pair that was listed at the previous build.
  void carry_history(std::size_t n);
  // thread_begin, thread_reach and reduce_begin for `threads` threads.
  void partition_pairs(std::size_t n, std::size_t n_flowing, int threads);
  // scratch of the previous list, for carrying the history over
  std::vector<std::int32_t> old_first_, old_partner_;
  std::vector<Vec3> old_shear_;
};

}  // namespace granseg::dem
