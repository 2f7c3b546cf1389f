#include "dem/simulation.hpp"

#include "common/errors.hpp"
#include "dem/contact_laws.hpp"
#include "dem/scene_builder.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace granseg::dem {

namespace {
constexpr int rebuilds_per_sort = 20;

ContactModel resolve_model(const ContactConfig& c) {
  ContactModel m;
  m.tangential = find_tangential_sub_model(c.tangential, "/dem/contact/tangential").model;
  return m;
}

int resolve_threads(int requested) { return requested > 0 ? requested : std::max(1, omp_get_max_threads()); }

}  // namespace

Simulation::Simulation(SceneConfig config, std::uint64_t seed) : Simulation(std::move(config), seed, true) {}

Simulation::Simulation(SceneConfig config, std::uint64_t seed, bool build)
    : config_(std::move(config)),
      constants_(derive_contact_constants(config_)),
      model_(resolve_model(config_.contact)),
      rng_(seed) {
  threads_ = resolve_threads(config_.threads);
  const double d_max =
      std::max(large_diameter(config_) * (1.0 + config_.mixture.polydispersity), config_.walls.sphere_diameter);
  list_.configure(config_.box.length_x, config_.box.width, config_.contact.skin, d_max);
  if (!build) return;
  build_scene(config_, rng_, state_, lid_);
  side_shear_.assign(2 * state_.n_flowing, Vec3{});
  list_.rebuild(state_, true, threads_);
  compute_forces();
  check_stability();
}

CellGeometry Simulation::geometry() const {
  CellGeometry g;
  g.length_x = config_.box.length_x;
  g.width = config_.box.width;
  g.z_bottom = 0.0;
  g.z_top = lid_.z;
  g.wall_velocity = bottom_velocity();
  return g;
}

double Simulation::run_end_time() const {
  if (!config_.run.as_shear_displacement) return config_.run.value;
  return config_.run.value / std::abs(config_.walls.velocity);
}

void Simulation::first_half_grains(int t) {
  const double dt = constants_.dt;
  const double half = 0.5 * dt;
  Vec3* x = state_.position.data();
  Vec3* v = state_.velocity.data();
  Vec3* w = state_.omega.data();
  const Vec3* f = state_.force.data();
  const Vec3* tq = state_.torque.data();
  const double* inv_m = state_.inv_mass.data();
  const double* inv_i = state_.inv_inertia.data();
  // The largest squared drift since the last list build comes out of the same pass, so the
  // rebuild test needs no serial sweep over the particles. Same grains as the thread's reduce
  // pass, so the data it touches is still in its cache.
  const Vec3* ref = list_.reference.size() == state_.size() ? list_.reference.data() : nullptr;
  const auto [rb, re] = reduce_share(t);
  double drift2 = ref ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t i = rb; i < re; ++i)
    drift2 = std::max(drift2, half_kick_and_drift(x[i], v[i], w[i], f[i], tq[i], half * inv_m[i], half * inv_i[i], dt,
                                                  ref ? ref + i : nullptr));
  thread_tally_[t].drift2 = drift2;
}

std::pair<std::size_t, std::size_t> Simulation::reduce_share(int t) const {
  return {static_cast<std::size_t>(list_.reduce_begin[t]), static_cast<std::size_t>(list_.reduce_begin[t + 1])};
}

void Simulation::first_half_bottom() {
  const double dt = constants_.dt;
  Vec3* x = state_.position.data();
  Vec3* v = state_.velocity.data();
  const Vec3* ref = list_.reference.size() == state_.size() ? list_.reference.data() : nullptr;
  const double u = bottom_velocity();
  for (std::size_t i = state_.bottom_begin(); i < state_.top_begin(); ++i) {
    v[i] = {u, 0.0, 0.0};
    x[i].x += dt * u;
  }
  // The wall moves rigidly: one of its spheres stands for all.
  double drift2 = ref ? 0.0 : std::numeric_limits<double>::infinity();
  if (ref && state_.n_bottom > 0) drift2 = norm2(x[state_.bottom_begin()] - ref[state_.bottom_begin()]);
  bottom_drift2_ = drift2;
}

void Simulation::first_half_top() {
  const Vec3* ref = list_.reference.size() == state_.size() ? list_.reference.data() : nullptr;
  double drift2 = ref ? 0.0 : std::numeric_limits<double>::infinity();
  if (state_.n_top > 0) {
    const double dt = constants_.dt;
    lid_.velocity += 0.5 * dt * lid_net_force() / lid_.mass;
    lid_.z += dt * lid_.velocity;
    Vec3* x = state_.position.data();
    Vec3* v = state_.velocity.data();
    for (std::size_t i = state_.top_begin(); i < state_.size(); ++i) {
      v[i] = {0.0, 0.0, lid_.velocity};
      x[i].z = lid_.z;
    }
    if (ref) drift2 = norm2(x[state_.top_begin()] - ref[state_.top_begin()]);
  }
  top_drift2_ = drift2;
}

double Simulation::largest_drift2() const {
  double drift2 = std::max(bottom_drift2_, top_drift2_);
  for (int t = 0; t < threads_; ++t) drift2 = std::max(drift2, thread_tally_[t].drift2);
  return drift2;
}

double Simulation::lid_net_force() const {
  double f = lid_.contact_force - lid_.load;
  if (phase_ == Phase::settling) f -= config_.settle.damping * lid_.mass * lid_.velocity;
  return f;
}

void Simulation::integrate_second_half() {
  // The grains' second half-kick is fused into reduce_pass; only the lid is left.
  if (state_.n_top == 0) return;
  const double half = 0.5 * constants_.dt;
  lid_.velocity += half * lid_net_force() / lid_.mass;
  Vec3* v = state_.velocity.data();
  for (std::size_t i = state_.top_begin(); i < state_.size(); ++i) v[i].z = lid_.velocity;
}

bool Simulation::unstable_in_threads() const {
  const double limit = config_.stability.overlap_abort;
  for (int t = 0; t < threads_; ++t)
    if (thread_tally_[t].worst > limit || thread_tally_[t].non_finite >= 0) return true;
  return !std::isfinite(lid_.z + lid_.velocity);
}

void Simulation::check_stability() const {
  const double limit = config_.stability.overlap_abort;
  if (max_overlap_ratio_ > limit) {
    std::ostringstream out;
    out << "DEM unstable at step " << step_ << " (t = " << time_ << "): particle " << state_.id[worst_i_];
    if (worst_j_ >= 0)
      out << " overlaps particle " << state_.id[worst_j_];
    else
      out << " overlaps a side wall";
    out << " by " << 100.0 * max_overlap_ratio_
        << " % of its diameter (/dem/stability/overlap_abort = " << 100.0 * limit
        << " %, far beyond any collision at this stiffness";
    out << "); reduce /dem/contact/dt_fraction (now " << config_.contact.dt_fraction
        << ") or raise /dem/contact/stiffness";
    throw RunError(out.str());
  }
  if (non_finite_ >= 0) {
    std::ostringstream out;
    out << "DEM unstable at step " << step_ << " (t = " << time_ << "): particle " << state_.id[non_finite_]
        << " has a non-finite position or velocity; reduce /dem/contact/dt_fraction (now "
        << config_.contact.dt_fraction << ")";
    throw RunError(out.str());
  }
  if (!std::isfinite(lid_.z + lid_.velocity))
    throw RunError("DEM unstable at step " + std::to_string(step_) +
                   ": the lid's position is not finite; reduce /dem/contact/dt_fraction");
}

void Simulation::rebuild_list() {
  const bool sort = ++rebuilds_since_sort_ >= rebuilds_per_sort;
  if (sort) rebuilds_since_sort_ = 0;
  list_.rebuild(state_, sort, threads_);
  if (!sort) return;
  const auto& perm = list_.last_permutation();
  std::vector<Vec3> moved(side_shear_.size());
  for (std::size_t k = 0; k < perm.size(); ++k) {
    moved[2 * k] = side_shear_[2 * perm[k]];
    moved[2 * k + 1] = side_shear_[2 * perm[k] + 1];
  }
  side_shear_.swap(moved);
}

void Simulation::finish_step() {
  ++step_;
  time_ = static_cast<double>(step_) * constants_.dt;
  particle_steps_ += static_cast<std::int64_t>(state_.size());
  watch_overlap(interval_watch_);
  watch_overlap(run_watch_);
}

void Simulation::watch_overlap(OverlapWatch& watch) const {
  ++watch.steps;
  if (max_overlap_ratio_ > config_.stability.overlap_warning) ++watch.steps_above_warning;
  if (max_overlap_ratio_ <= watch.largest) return;
  watch.largest = max_overlap_ratio_;
  watch.step = step_;
  watch.id_i = worst_i_ >= 0 ? state_.id[worst_i_] : -1;
  watch.id_j = worst_j_ >= 0 ? state_.id[worst_j_] : -1;
}

OverlapCensus Simulation::overlap_census() const {
  OverlapCensus census;
  double sum = 0.0;
  auto count = [&](double ratio) {
    ++census.contacts;
    sum += ratio;
    census.largest = std::max(census.largest, ratio);
    census.above_1pct += ratio > 0.01 ? 1 : 0;
    census.above_2pct += ratio > 0.02 ? 1 : 0;
    census.above_5pct += ratio > 0.05 ? 1 : 0;
  };
  // As the force pass sees them: the listed pairs (grains and wall spheres), then the side walls.
  for (std::size_t i = 0; i + 1 < list_.first.size(); ++i) {
    for (std::int32_t p = list_.first[i]; p < list_.first[i + 1]; ++p) {
      const std::int32_t j = list_.partner[p];
      const Vec3 pj{state_.position[j].x + list_.shift_x[p], state_.position[j].y, state_.position[j].z};
      const double radsum = state_.radius[i] + state_.radius[j];
      const double rsq = norm2(state_.position[i] - pj);
      if (rsq >= radsum * radsum) continue;
      count((radsum - std::sqrt(rsq)) / (2.0 * std::min(state_.radius[i], state_.radius[j])));
    }
  }
  if (config_.side_walls) {
    for (std::size_t i = 0; i < state_.n_flowing; ++i) {
      const double r = state_.radius[i];
      for (const double gap : {state_.position[i].y, config_.box.width - state_.position[i].y})
        if (gap < r) count((r - gap) / (2.0 * r));
    }
  }
  census.mean = census.contacts > 0 ? sum / static_cast<double>(census.contacts) : 0.0;
  return census;
}

void Simulation::step(std::int64_t n) {
  // The threads stay in one parallel region for as many steps as the neighbour list holds and
  // meet at two barriers per step: after the pair pass (buffers complete) and after the
  // reduction, into which the next step's first half-kick and drift are folded (same
  // operations, same order as velocity Verlet done step by step). The thread holding the wall
  // spheres moves the walls and the lid. A list rebuild (every few hundred steps) or an
  // instability ends the region; the rebuild runs with its own team and the step it
  // interrupted is completed here.
  std::int64_t done = 0;
  while (done < n) {
    prepare_thread_buffers();
    const std::int64_t remaining = n - done;
    std::int64_t taken = 0;
    bool rebuild_now = false;
#pragma omp parallel num_threads(threads_) if (threads_ > 1)
    {
      const int t = omp_get_thread_num();
      // The bottom wall goes with the lowest grains, the lid with the highest: each wall's
      // spheres are moved and reduced by the thread whose grains touch them.
      const bool bottom_here = t == 0, top_here = t == threads_ - 1;
      first_half_grains(t);
      if (bottom_here) first_half_bottom();
      if (top_here) first_half_top();
#pragma omp barrier
      bool rebuild = list_.drift_needs_rebuild(largest_drift2());  // the same in every thread
      for (std::int64_t s = 0; !rebuild && s < remaining; ++s) {
        pair_pass(t);
#pragma omp barrier
        const bool more = s + 1 < remaining;
        reduce_pass(t, true, more);
        if (bottom_here && more) first_half_bottom();
        if (top_here) {
          sum_lid_force();
          integrate_second_half();
          if (more) first_half_top();
        }
#pragma omp barrier
        if (t == 0) {
          finish_forces();
          finish_step();
          ++taken;
        }
        if (unstable_in_threads()) break;
        if (more) rebuild = list_.drift_needs_rebuild(largest_drift2());
      }
      if (t == 0) rebuild_now = rebuild;
    }
    done += taken;
    check_stability();
    if (!rebuild_now) continue;
    rebuild_list();
    compute_forces(true);
    integrate_second_half();
    finish_step();
    ++done;
    check_stability();
  }
}

void Simulation::advance_to_time(double t) {
  const double dt = constants_.dt;
  const auto target = static_cast<std::int64_t>(std::ceil(t / dt - 1e-9));
  if (target > step_) step(target - step_);
}

void Simulation::advance_to_shear(double dx) { advance_to_time(dx / std::abs(config_.walls.velocity)); }

void Simulation::start_shearing() {
  phase_ = Phase::shearing;
  step_ = 0;
  time_ = 0.0;
  interval_watch_ = run_watch_ = OverlapWatch{};
  const double u = config_.walls.velocity;
  for (std::size_t i = state_.bottom_begin(); i < state_.top_begin(); ++i) state_.velocity[i] = {u, 0.0, 0.0};
}

Simulation Simulation::from_grains(SceneConfig config, const std::vector<Grain>& grains) {
  Simulation sim(std::move(config), 1, false);
  auto& s = sim.state_;
  s.n_flowing = grains.size();
  s.resize(grains.size());
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const Grain& g = grains[i];
    const double m = sphere_mass(2.0 * g.radius);
    s.id[i] = static_cast<std::int64_t>(i);
    s.species[i] = g.species;
    s.radius[i] = g.radius;
    s.mass[i] = m;
    s.inv_mass[i] = 1.0 / m;
    s.inv_inertia[i] = 1.0 / (0.4 * m * g.radius * g.radius);
    s.position[i] = g.position;
    s.velocity[i] = g.velocity;
    s.omega[i] = g.omega;
  }
  sim.side_shear_.assign(2 * grains.size(), Vec3{});
  sim.phase_ = Phase::shearing;
  sim.list_.rebuild(s, true, sim.threads_);
  sim.compute_forces();
  sim.check_stability();
  return sim;
}

void Simulation::fill_frame(Frame& frame, bool with_contacts) const {
  const std::size_t n = state_.size();
  frame.resize(n);
  frame.wx.resize(n);
  frame.wy.resize(n);
  frame.wz.resize(n);
  frame.time = time_;
  frame.step = step_;
  frame.cell = geometry();
  const double length = config_.box.length_x;
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(state_.id[i]);
    Vec3 p = state_.position[i];
    p.x -= length * std::floor(p.x / length);
    if (p.x >= length) p.x -= length;
    frame.id[k] = state_.id[i];
    frame.species[k] = state_.species[i];
    frame.radius[k] = state_.radius[i];
    frame.mass[k] = state_.mass[i];
    frame.x[k] = p.x;
    frame.y[k] = p.y;
    frame.z[k] = p.z;
    frame.vx[k] = state_.velocity[i].x;
    frame.vy[k] = state_.velocity[i].y;
    frame.vz[k] = state_.velocity[i].z;
    frame.wx[k] = state_.omega[i].x;
    frame.wy[k] = state_.omega[i].y;
    frame.wz[k] = state_.omega[i].z;
  }
  frame.contacts.clear();
  if (!with_contacts) return;
  // Forces from the stored history at the current (full-step) velocities, history untouched.
  // The stored spring is the one the last force evaluation used (already advanced by that
  // step's slip), so it enters as it is; running tangential_linear_history again would advance
  // it a second time. Right after a force evaluation at these velocities this is exactly the
  // force the engine applied.
  const bool friction = model_.tangential == TangentialModel::linear_history;
  const ContactConstants& k = constants_;
  auto recorded_force = [&](double meff, Vec3 nrm, double overlap, Vec3 v_rel, Vec3 rw_sum, Vec3 stored, double mu) {
    const double fn = normal_hooke(k.kappa, overlap) + damping_viscoelastic(k.gamma, dot(v_rel, nrm));
    Vec3 ft{};
    if (friction) {
      const Vec3 vc = contact_point_velocity(v_rel, nrm, rw_sum);
      const Vec3 vt = vc - dot(vc, nrm) * nrm;
      ft = -k.kappa_t * stored - k.gamma_t * vt;
      const double limit = fn > 0.0 ? mu * fn : 0.0;
      const double ft2 = norm2(ft);
      if (ft2 > limit * limit) ft = (ft2 > 0.0 ? limit / std::sqrt(ft2) : 0.0) * ft;
    }
    return meff * (fn * nrm + ft);
  };
  auto record = [&](std::size_t i, std::int32_t j, Vec3 force, Vec3 branch) {
    frame.contacts.push_back(
        {static_cast<std::int32_t>(state_.id[i]), j, force.x, force.y, force.z, branch.x, branch.y, branch.z});
  };
  const double mu = config_.contact.friction;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::int32_t p = list_.first[i]; p < list_.first[i + 1]; ++p) {
      const std::int32_t j = list_.partner[p];
      const Vec3 pj{state_.position[j].x + list_.shift_x[p], state_.position[j].y, state_.position[j].z};
      const Vec3 d = state_.position[i] - pj;
      const double rsq = norm2(d);
      const double radsum = state_.radius[i] + state_.radius[j];
      if (rsq >= radsum * radsum) continue;
      const double r = std::sqrt(rsq);
      const Vec3 nrm = (1.0 / r) * d;
      const double meff = 1.0 / (state_.inv_mass[i] + state_.inv_mass[j]);
      const Vec3 force =
          recorded_force(meff, nrm, radsum - r, state_.velocity[i] - state_.velocity[j],
                         state_.radius[i] * state_.omega[i] + state_.radius[j] * state_.omega[j], list_.shear[p], mu);
      record(i, static_cast<std::int32_t>(state_.id[j]), force, -1.0 * d);
    }
  }
  if (!config_.side_walls) return;
  // The flat side walls, as reduce_pass_with sees them: a grain closer than its radius to a wall
  // touches it, normal along +-y, m_eff = m_grain, the wall at rest, the wall's own friction.
  const double width = config_.box.width;
  const double mu_wall = config_.walls.wall_friction;
  for (std::size_t i = 0; i < state_.n_flowing; ++i) {
    const double ri = state_.radius[i];
    for (int w = 0; w < 2; ++w) {
      const double gap = w == 0 ? state_.position[i].y : width - state_.position[i].y;
      if (gap >= ri) continue;
      const Vec3 nrm{0.0, w == 0 ? 1.0 : -1.0, 0.0};
      const Vec3 force = recorded_force(state_.mass[i], nrm, ri - gap, state_.velocity[i], ri * state_.omega[i],
                                        side_shear_[2 * i + w], mu_wall);
      record(i, w == 0 ? side_wall_y0 : side_wall_yW, force, -gap * nrm);  // to the contact point on the wall
    }
  }
}

}  // namespace granseg::dem
