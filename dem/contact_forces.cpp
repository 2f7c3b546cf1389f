// The force evaluation of Simulation, in passes that step() runs inside one parallel region:
//   pair_pass(t)    every thread t: the contacts of its share of the half list;
//   reduce_pass(t)  every thread t, after a barrier: sums the per-thread force buffers over its
//                   share of the spheres, adds side walls, gravity and settling damping, and
//                   applies the grains' second half-kick;
//   finish_forces() one thread, after a barrier: overlap and finiteness watch, wall sums
//                   (the lid's contact force is summed by the thread that reduced the lid).
// Why passes instead of one function with its own parallel region: the cell is small (about
// 4000 spheres, a step takes ~0.1 ms), and forking a team twice per step cost about 20 % of the
// run time; inside one region the threads meet at barriers only.
// Every thread writes its pair forces to its own buffer, and the buffers are summed in a fixed
// order, so the same thread count gives the same bits.
#include "dem/contact_block.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace granseg::dem {

void Simulation::prepare_thread_buffers() {
  const int nt = threads_;
  const std::size_t n = state_.size();
  if (static_cast<int>(thread_force_.size()) != nt) {
    thread_force_.assign(nt, {});
    thread_torque_.assign(nt, {});
    thread_tally_.assign(nt, ThreadTally{});
    pair_worst_.assign(nt, 0.0);
    pair_worst_i_.assign(nt, -1);
    pair_worst_j_.assign(nt, -1);
  }
  for (int t = 0; t < nt; ++t) {  // zero-filled; reduce_pass returns them to zero
    thread_force_[t].resize(n);
    thread_torque_[t].resize(n);
  }
  thread_kernel_.resize(nt);
  thread_walls_.resize(nt);
  for (auto& walls : thread_walls_) {
    walls.block.reserve(2 * side_wall_chunk);
    walls.grain.resize(2 * side_wall_chunk);
    walls.side.resize(2 * side_wall_chunk);
  }
  for (auto& kernel : thread_kernel_) kernel.reserve(list_.max_pairs_per_sphere());
}

void Simulation::compute_forces(bool kick) {
  prepare_thread_buffers();
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    const int t = omp_get_thread_num();
    pair_pass(t);
#pragma omp barrier
    reduce_pass(t, kick, false);
  }
  sum_lid_force();
  finish_forces();
}

void Simulation::pair_pass(int t) {
  if (model_.tangential == TangentialModel::linear_history)
    pair_pass_with<true>(t);
  else
    pair_pass_with<false>(t);
}

void Simulation::reduce_pass(int t, bool kick, bool next_first_half) {
  if (model_.tangential == TangentialModel::linear_history)
    reduce_pass_with<true>(t, kick, next_first_half);
  else
    reduce_pass_with<false>(t, kick, next_first_half);
}

template <bool friction>
void Simulation::pair_pass_with(int t) {
  const PairKernelInput in{state_.position.data(),  state_.velocity.data(),
                           state_.omega.data(),     state_.radius.data(),
                           state_.inv_mass.data(),  list_.first.data(),
                           list_.partner.data(),    list_.shift_x.data(),
                           list_.shear.data(),      constants_,
                           config_.contact.friction};
  // The buffers are all zero here: reduce_pass clears what it sums, which is all a pair pass
  // writes (a thread's pairs (i, j) have j > i >= its first sphere). That saves clearing them.
  const std::size_t begin = list_.thread_begin[t], end = list_.thread_begin[t + 1];
  PairKernelOutput out;
  out.force = thread_force_[t].data();
  out.torque = thread_torque_[t].data();
  thread_kernel_[t].run<friction>(in, begin, end, out);
  // Kept apart from thread_tally_ (which reduce_pass completes): after the step's last barrier
  // one thread still reads those while the others may already be in the next pair pass.
  pair_worst_[t] = out.worst_ratio;
  pair_worst_i_[t] = out.worst_i;
  pair_worst_j_[t] = out.worst_j;
}

std::size_t Simulation::gather_side_wall_contacts(std::size_t begin, std::size_t end, SideWallScratch& walls) {
  const std::size_t n_flowing = state_.n_flowing;
  const double width = config_.box.width;
  const Vec3* pos = state_.position.data();
  const Vec3* vel = state_.velocity.data();
  const Vec3* omg = state_.omega.data();
  const double* rad = state_.radius.data();
  const double* mass = state_.mass.data();
  ContactBlock& block = walls.block;
  std::size_t count = 0;
  for (std::size_t i = begin; i < std::min(end, n_flowing); ++i) {
    const double ri = rad[i];
    for (int w = 0; w < 2; ++w) {
      const double gap = w == 0 ? pos[i].y : width - pos[i].y;
      Vec3& hist = side_shear_[2 * i + w];
      if (gap >= ri) {
        hist = Vec3{};
        continue;
      }
      const Vec3 rw = ri * omg[i];
      walls.grain[count] = static_cast<std::int32_t>(i);
      walls.side[count] = w;
      block.nx[count] = 0.0, block.ny[count] = w == 0 ? 1.0 : -1.0, block.nz[count] = 0.0;
      block.overlap[count] = ri - gap;
      block.meff[count] = mass[i];
      block.vx[count] = vel[i].x, block.vy[count] = vel[i].y, block.vz[count] = vel[i].z;
      block.wx[count] = rw.x, block.wy[count] = rw.y, block.wz[count] = rw.z;
      block.sx[count] = hist.x, block.sy[count] = hist.y, block.sz[count] = hist.z;
      ++count;
    }
  }
  return count;
}

template <bool friction>
void Simulation::reduce_pass_with(int t, bool kick, bool next_first_half) {
  const std::size_t n = state_.size();
  const std::size_t n_flowing = state_.n_flowing;
  const int nt = threads_;
  const ContactConstants k = constants_;
  const double half = 0.5 * k.dt;
  const double mu_wall = config_.walls.wall_friction;
  const bool settling = phase_ == Phase::settling;
  const double settle_damping = config_.settle.damping;
  const bool side_walls = config_.side_walls;
  const bool gravity = config_.gravity;
  Vec3* pos = state_.position.data();
  Vec3* vel = state_.velocity.data();
  Vec3* omg = state_.omega.data();
  const double* rad = state_.radius.data();
  const double* mass = state_.mass.data();
  const Vec3* ref = list_.reference.size() == n ? list_.reference.data() : nullptr;
  double drift2 = ref ? 0.0 : std::numeric_limits<double>::infinity();
  const double dt = k.dt;
  const double* inv_m = state_.inv_mass.data();
  const double* inv_i = state_.inv_inertia.data();
  Vec3* force = state_.force.data();
  Vec3* torque = state_.torque.data();
  SideWallScratch& walls = thread_walls_[t];
  ContactBlock& block = walls.block;

  double low = 0.0, high = 0.0;
  std::int64_t first_bad = -1;
  double worst = pair_worst_[t];
  std::int64_t wa = pair_worst_i_[t], wb = pair_worst_j_[t];
  // Thread t's grains, then the wall it holds: the bottom wall goes with the lowest grains
  // (thread 0), the lid with the highest (the last thread), as in step().
  const auto [gb, ge] = reduce_share(t);
  std::pair<std::size_t, std::size_t> ranges[3] = {{gb, ge}, {0, 0}, {0, 0}};
  if (t == 0) ranges[1] = {state_.bottom_begin(), state_.top_begin()};
  if (t == nt - 1) ranges[2] = {state_.top_begin(), n};
  for (const auto& [rb, re] : ranges) {
    for (std::size_t cb = rb; cb < re; cb += side_wall_chunk) {
      const std::size_t ce = std::min(re, cb + side_wall_chunk);
      // The side-wall contacts of this chunk's grains, gathered into a block and run through the
      // vectorised law; a grain off the wall forgets its wall spring. (A branch here, not a
      // branch-free append: few grains touch a wall, and they come in runs along the cell order.)
      const std::size_t count = side_walls ? gather_side_wall_contacts(cb, ce, walls) : 0;
      if (count > 0) apply_contact_law<friction>(block, count, k, mu_wall);
      std::size_t next = 0;  // the chunk's next wall contact
      for (std::size_t i = cb; i < ce; ++i) {
        // The thread buffers in a fixed order, skipping the parts a pair pass cannot have filled
        // (thread_reach), which are zero: a sum of fewer terms, the same bits.
        Vec3 fi{}, ti{};
        for (int s = 0; s < nt; ++s) {
          if (i < n_flowing && (i < static_cast<std::size_t>(list_.thread_begin[s]) ||
                                i >= static_cast<std::size_t>(list_.thread_reach[s])))
            continue;
          fi += thread_force_[s][i];
          ti += thread_torque_[s][i];
          thread_force_[s][i] = thread_torque_[s][i] = Vec3{};
        }
        if (i < n_flowing) {
          const double ri = rad[i];
          const double m = mass[i];
          for (; next < count && walls.grain[next] == static_cast<std::int32_t>(i); ++next) {
            const Vec3 f_wall{block.fx[next], block.fy[next], block.fz[next]};
            const Vec3 arm{block.tx[next], block.ty[next], block.tz[next]};
            fi += f_wall;
            ti -= ri * arm;
            (walls.side[next] == 0 ? low : high) -= f_wall.y;
            side_shear_[2 * i + walls.side[next]] = {block.sx[next], block.sy[next], block.sz[next]};
            const double ratio = block.overlap[next] / (2.0 * ri);
            if (ratio > worst) worst = ratio, wa = static_cast<std::int64_t>(i), wb = -1;
          }
          if (gravity) fi.z -= m;  // g = 1
          if (settling) fi -= (settle_damping * m) * vel[i];
          if (kick) {
            vel[i] += (half * inv_m[i]) * fi;
            omg[i] += (half * inv_i[i]) * ti;
          }
          const Vec3 p = pos[i], v = vel[i], w = omg[i];
          if (first_bad < 0 && !std::isfinite(p.x + p.y + p.z + v.x + v.y + v.z + w.x + w.y + w.z))
            first_bad = static_cast<std::int64_t>(i);
          if (next_first_half)  // the next step's first half, while the grain is in cache
            drift2 = std::max(drift2, half_kick_and_drift(pos[i], vel[i], omg[i], fi, ti, half * inv_m[i],
                                                          half * inv_i[i], dt, ref ? ref + i : nullptr));
        }
        force[i] = fi;
        torque[i] = ti;
      }
    }
  }
  ThreadTally& tally = thread_tally_[t];
  tally.worst = worst;
  tally.worst_i = wa;
  tally.worst_j = wb;
  tally.side_low = low;
  tally.side_high = high;
  tally.non_finite = first_bad;
  if (next_first_half) tally.drift2 = drift2;
}

void Simulation::finish_forces() {
  max_overlap_ratio_ = 0.0;
  worst_i_ = worst_j_ = -1;
  non_finite_ = -1;
  wall_forces_ = WallForces{};
  for (int t = 0; t < threads_; ++t) {
    const ThreadTally& tally = thread_tally_[t];
    if (tally.worst > max_overlap_ratio_) {
      max_overlap_ratio_ = tally.worst;
      worst_i_ = tally.worst_i;
      worst_j_ = tally.worst_j;
    }
    wall_forces_.side_low_y += tally.side_low;
    wall_forces_.side_high_y += tally.side_high;
    if (non_finite_ < 0) non_finite_ = tally.non_finite;
  }
  for (std::size_t i = state_.bottom_begin(); i < state_.top_begin(); ++i) wall_forces_.bottom += state_.force[i];
  wall_forces_.top_z = lid_.contact_force;
}

void Simulation::sum_lid_force() {
  double lid_force = 0.0;
  for (std::size_t i = state_.top_begin(); i < state_.size(); ++i) lid_force += state_.force[i].z;
  lid_.contact_force = lid_force;
}

}  // namespace granseg::dem
