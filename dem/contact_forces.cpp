// The force evaluation of Simulation, in passes that step() runs inside one parallel region:
//   pair_pass(t)    every thread t: the contacts of its share of the half list;
//   reduce_pass(t)  every thread t, after a barrier: sums the per-thread force buffers over its
//                   share of the spheres, adds side walls, gravity and settling damping, and
//                   applies the grains' second half-kick;
//   finish_forces() one thread, after a barrier: overlap and finiteness watch, wall sums.
// Why passes instead of one function with its own parallel region: the cell is small (about
// 4000 spheres, a step takes ~0.1 ms), and forking a team twice per step cost about 20 % of the
// run time; inside one region the threads meet at barriers only.
// Every thread writes its pair forces to its own buffer (thread 0 straight into state_.force),
// and the buffers are summed in a fixed order, so the same thread count gives the same bits.
#include "dem/contact_laws.hpp"
#include "dem/pair_kernel.hpp"
#include "dem/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace granseg::dem {

namespace {
// One contact between a grain and a flat side wall.
// Returns the force on i; `n_cross_ft` receives n x f_t, from which the torques are
// -r_i (n x f_t) on i and -r_j (n x f_t) on j.
struct PairResult {
  Vec3 force;
  Vec3 n_cross_ft;
  double delta;
};

template <bool friction>
inline PairResult contact(const ContactConstants& k, double mu, double meff, Vec3 n, double delta, Vec3 v_rel,
                          Vec3 rw_sum, Vec3& shear, double dt) {
  const double fn = normal_hooke(k.kappa, delta) + damping_viscoelastic(k.gamma, dot(v_rel, n));
  Vec3 ft{};
  if constexpr (friction) {
    const Vec3 vc = contact_point_velocity(v_rel, n, rw_sum);
    ft = tangential_linear_history(k.kappa_t, k.gamma_t, mu, fn, n, vc, dt, shear);
  }
  return {meff * (fn * n + ft), meff * cross(n, ft), delta};
}
}  // namespace

void Simulation::prepare_thread_buffers() {
  const int nt = threads_;
  const std::size_t n = state_.size();
  if (static_cast<int>(thread_force_.size()) != nt) {
    thread_force_.assign(nt, {});
    thread_torque_.assign(nt, {});
    thread_worst_.assign(nt, 0.0);
    thread_side_low_.assign(nt, 0.0);
    thread_side_high_.assign(nt, 0.0);
    thread_worst_i_.assign(nt, -1);
    thread_worst_j_.assign(nt, -1);
    thread_non_finite_.assign(nt, -1);
    thread_drift2_.assign(nt, 0.0);
  }
  for (int t = 1; t < nt; ++t) {
    thread_force_[t].resize(n);
    thread_torque_[t].resize(n);
  }
  thread_kernel_.resize(nt);
  for (auto& kernel : thread_kernel_) kernel.reserve(list_.max_pairs_per_sphere());
}

void Simulation::compute_forces(bool kick) {
  prepare_thread_buffers();
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
  {
    const int t = omp_get_thread_num();
    pair_pass(t);
#pragma omp barrier
    reduce_pass(t, kick);
  }
  finish_forces();
}

void Simulation::pair_pass(int t) {
  if (model_.tangential == TangentialModel::linear_history)
    pair_pass_with<true>(t);
  else
    pair_pass_with<false>(t);
}

void Simulation::reduce_pass(int t, bool kick) {
  if (model_.tangential == TangentialModel::linear_history)
    reduce_pass_with<true>(t, kick);
  else
    reduce_pass_with<false>(t, kick);
}

template <bool friction>
void Simulation::pair_pass_with(int t) {
  const std::size_t n = state_.size();
  const PairKernelInput in{state_.position.data(), state_.velocity.data(), state_.omega.data(),
                           state_.radius.data(),   state_.inv_mass.data(), list_.first.data(),
                           list_.partner.data(),   list_.shift_x.data(),   list_.shear.data(),
                           constants_,             config_.contact.friction};
  // A thread's pairs (i, j) have j > i >= its first sphere, so its buffer is written (and has
  // to be cleared and summed) only from there on.
  const std::size_t begin = list_.thread_begin[t], end = list_.thread_begin[t + 1];
  PairKernelOutput out;
  out.force = t == 0 ? state_.force.data() : thread_force_[t].data();
  out.torque = t == 0 ? state_.torque.data() : thread_torque_[t].data();
  const std::size_t clear_from = t == 0 ? 0 : begin;
  std::fill(out.force + clear_from, out.force + n, Vec3{});
  std::fill(out.torque + clear_from, out.torque + n, Vec3{});
  thread_kernel_[t].run<friction>(in, begin, end, out);
  thread_worst_[t] = out.worst_ratio;
  thread_worst_i_[t] = out.worst_i;
  thread_worst_j_[t] = out.worst_j;
}

template <bool friction>
void Simulation::reduce_pass_with(int t, bool kick) {
  const std::size_t n = state_.size();
  const std::size_t n_flowing = state_.n_flowing;
  const int nt = threads_;
  const ContactConstants k = constants_;
  const double dt = k.dt;
  const double half = 0.5 * dt;
  const double mu_wall = config_.walls.wall_friction;
  const double width = config_.box.width;
  const bool settling = phase_ == Phase::settling;
  const double settle_damping = config_.settle.damping;
  const bool side_walls = config_.side_walls;
  const bool gravity = config_.gravity;
  const Vec3* pos = state_.position.data();
  Vec3* vel = state_.velocity.data();
  Vec3* omg = state_.omega.data();
  const double* rad = state_.radius.data();
  const double* mass = state_.mass.data();
  const double* inv_m = state_.inv_mass.data();
  const double* inv_i = state_.inv_inertia.data();
  Vec3* force = state_.force.data();
  Vec3* torque = state_.torque.data();

  double low = 0.0, high = 0.0;
  std::int64_t first_bad = -1;
  double worst = thread_worst_[t];
  std::int64_t wa = thread_worst_i_[t], wb = thread_worst_j_[t];
  const std::size_t rb = n * t / nt, re = n * (t + 1) / nt;
  for (std::size_t i = rb; i < re; ++i) {
    Vec3 fi = force[i];
    Vec3 ti = torque[i];
    for (int s = 1; s < nt; ++s) {
      if (i < static_cast<std::size_t>(list_.thread_begin[s])) break;  // buffers s.. are zero here
      fi += thread_force_[s][i];
      ti += thread_torque_[s][i];
    }
    if (i < n_flowing) {
      const double ri = rad[i];
      const double m = mass[i];
      if (side_walls) {
        for (int w = 0; w < 2; ++w) {
          const double gap = w == 0 ? pos[i].y : width - pos[i].y;
          Vec3& hist = side_shear_[2 * i + w];
          if (gap >= ri) {
            hist = Vec3{};
            continue;
          }
          const Vec3 nrm{0.0, w == 0 ? 1.0 : -1.0, 0.0};
          const PairResult c = contact<friction>(k, mu_wall, m, nrm, ri - gap, vel[i], ri * omg[i], hist, dt);
          fi += c.force;
          ti -= ri * c.n_cross_ft;
          (w == 0 ? low : high) -= c.force.y;
          const double ratio = c.delta / (2.0 * ri);
          if (ratio > worst) worst = ratio, wa = static_cast<std::int64_t>(i), wb = -1;
        }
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
    }
    force[i] = fi;
    torque[i] = ti;
  }
  thread_worst_[t] = worst;
  thread_worst_i_[t] = wa;
  thread_worst_j_[t] = wb;
  thread_side_low_[t] = low;
  thread_side_high_[t] = high;
  thread_non_finite_[t] = first_bad;
}

void Simulation::finish_forces() {
  const std::size_t n = state_.size();
  max_overlap_ratio_ = 0.0;
  worst_i_ = worst_j_ = -1;
  non_finite_ = -1;
  wall_forces_ = WallForces{};
  for (int t = 0; t < threads_; ++t) {
    if (thread_worst_[t] > max_overlap_ratio_) {
      max_overlap_ratio_ = thread_worst_[t];
      worst_i_ = thread_worst_i_[t];
      worst_j_ = thread_worst_j_[t];
    }
    wall_forces_.side_low_y += thread_side_low_[t];
    wall_forces_.side_high_y += thread_side_high_[t];
    if (non_finite_ < 0) non_finite_ = thread_non_finite_[t];
  }
  for (std::size_t i = state_.bottom_begin(); i < state_.top_begin(); ++i) wall_forces_.bottom += state_.force[i];
  double lid_force = 0.0;
  for (std::size_t i = state_.top_begin(); i < n; ++i) lid_force += state_.force[i].z;
  wall_forces_.top_z = lid_force;
  lid_.contact_force = lid_force;
}

}  // namespace granseg::dem
