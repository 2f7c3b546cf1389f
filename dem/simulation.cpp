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
constexpr double overlap_limit = 0.05;  // of the smaller diameter
constexpr int rebuilds_per_sort = 20;

ContactModel resolve_model(const ContactConfig& c) {
  ContactModel m;
  m.normal = static_cast<NormalModel>(find_contact_sub_model(ContactSlot::normal, c.normal, "/dem/contact/normal").code);
  m.damping =
      static_cast<DampingModel>(find_contact_sub_model(ContactSlot::damping, c.damping, "/dem/contact/damping").code);
  m.tangential = static_cast<TangentialModel>(
      find_contact_sub_model(ContactSlot::tangential, c.tangential, "/dem/contact/tangential").code);
  return m;
}

int resolve_threads(int requested) { return requested > 0 ? requested : std::max(1, omp_get_max_threads()); }

// One contact between body i and body j (or a flat wall), shared by the pair loop, the wall
// loop and fill_frame. Returns the force on i; `torque_arm` receives n x f_t, from which the
// torques are -r_i (n x f_t) on i and -r_j (n x f_t) on j.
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

Simulation::Simulation(SceneConfig config, std::uint64_t seed) : Simulation(std::move(config), seed, true) {}

Simulation::Simulation(SceneConfig config, std::uint64_t seed, bool build)
    : config_(std::move(config)), constants_(derive_contact_constants(config_)), model_(resolve_model(config_.contact)),
      rng_(seed) {
  threads_ = resolve_threads(config_.threads);
  const double d_max = std::max(large_diameter(config_) * (1.0 + config_.mixture.polydispersity),
                                config_.walls.sphere_diameter);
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

void Simulation::compute_forces(bool kick) {
  if (model_.tangential == TangentialModel::linear_history)
    compute_forces_with<true>(kick);
  else
    compute_forces_with<false>(kick);
}

template <bool friction>
void Simulation::compute_forces_with(bool kick) {
  const std::size_t n = state_.size();
  const std::size_t n_flowing = state_.n_flowing;
  const int nt = threads_;
  if (static_cast<int>(thread_force_.size()) != nt) {
    thread_force_.assign(nt, {});
    thread_torque_.assign(nt, {});
    thread_worst_.assign(nt, 0.0);
    thread_side_low_.assign(nt, 0.0);
    thread_side_high_.assign(nt, 0.0);
    thread_worst_i_.assign(nt, -1);
    thread_worst_j_.assign(nt, -1);
    thread_non_finite_.assign(nt, -1);
  }
  double* worst_ratio = thread_worst_.data();
  std::int64_t* worst_a = thread_worst_i_.data();
  std::int64_t* worst_b = thread_worst_j_.data();
  double* side_low = thread_side_low_.data();
  double* side_high = thread_side_high_.data();
  const ContactConstants k = constants_;
  const double dt = k.dt;
  const double half = 0.5 * dt;
  const double mu = config_.contact.friction;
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
  const double* inv_m = state_.inv_mass.data();
  const double* inv_i = state_.inv_inertia.data();
  const std::int32_t* first = list_.first.data();
  const std::int32_t* partner = list_.partner.data();
  const double* shift = list_.shift_x.data();
  Vec3* shear = list_.shear.data();

#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    const int t = omp_get_thread_num();
    Vec3* f = t == 0 ? state_.force.data() : nullptr;
    Vec3* tq = t == 0 ? state_.torque.data() : nullptr;
    if (t != 0) {
      thread_force_[t].resize(n);
      thread_torque_[t].resize(n);
      f = thread_force_[t].data();
      tq = thread_torque_[t].data();
    }
    std::fill(f, f + n, Vec3{});
    std::fill(tq, tq + n, Vec3{});
    double worst = 0.0;
    std::int64_t wa = -1, wb = -1;
    const std::size_t begin = list_.thread_begin[t], end = list_.thread_begin[t + 1];
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 pi = pos[i];
      const Vec3 vi = vel[i];
      const double ri = rad[i];
      const Vec3 rwi = ri * omg[i];
      const double inv_mi = inv_m[i];
      Vec3 fi{}, ti{};
      for (std::int32_t p = first[i]; p < first[i + 1]; ++p) {
        const std::int32_t j = partner[p];
        const Vec3 d{pi.x - pos[j].x - shift[p], pi.y - pos[j].y, pi.z - pos[j].z};
        const double rsq = norm2(d);
        const double radsum = ri + rad[j];
        if (rsq >= radsum * radsum) {
          shear[p] = Vec3{};
          continue;
        }
        const double r = std::sqrt(rsq);
        const Vec3 nrm = (1.0 / r) * d;
        const double meff = 1.0 / (inv_mi + inv_m[j]);
        const Vec3 rw = rwi + rad[j] * omg[j];
        const PairResult c = contact<friction>(k, mu, meff, nrm, radsum - r, vi - vel[j], rw, shear[p], dt);
        fi += c.force;
        f[j] -= c.force;
        ti -= ri * c.n_cross_ft;
        tq[j] -= rad[j] * c.n_cross_ft;
        // Overlap watch without a division per contact: the ratio is formed only when it grows.
        const double smaller_diameter = 2.0 * std::min(ri, rad[j]);
        if (c.delta > worst * smaller_diameter)
          worst = c.delta / smaller_diameter, wa = static_cast<std::int64_t>(i), wb = j;
      }
      f[i] += fi;
      tq[i] += ti;
    }
    worst_ratio[t] = worst;
    worst_a[t] = wa;
    worst_b[t] = wb;
#pragma omp barrier
    // Fixed-order reduction of the per-thread buffers, then side walls, gravity and damping.
    // The finiteness watch rides along here, where every grain is touched anyway.
    double low = 0.0, high = 0.0;
    std::int64_t first_bad = -1;
    const std::size_t rb = n * t / nt, re = n * (t + 1) / nt;
    for (std::size_t i = rb; i < re; ++i) {
      Vec3 fi = state_.force[i];
      Vec3 ti = state_.torque[i];
      for (int s = 1; s < nt; ++s) {
        fi += thread_force_[s][i];
        ti += thread_torque_[s][i];
      }
      if (i < n_flowing) {
        const double ri = rad[i];
        const double m = state_.mass[i];
        for (int w = 0; w < (side_walls ? 2 : 0); ++w) {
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
          if (ratio > worst_ratio[t]) worst_ratio[t] = ratio, worst_a[t] = static_cast<std::int64_t>(i), worst_b[t] = -1;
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
      state_.force[i] = fi;
      state_.torque[i] = ti;
    }
    side_low[t] = low;
    side_high[t] = high;
    thread_non_finite_[t] = first_bad;
  }

  max_overlap_ratio_ = 0.0;
  worst_i_ = worst_j_ = -1;
  non_finite_ = -1;
  wall_forces_ = WallForces{};
  for (int t = 0; t < nt; ++t) {
    if (worst_ratio[t] > max_overlap_ratio_) {
      max_overlap_ratio_ = worst_ratio[t];
      worst_i_ = worst_a[t];
      worst_j_ = worst_b[t];
    }
    wall_forces_.side_low_y += side_low[t];
    wall_forces_.side_high_y += side_high[t];
    if (non_finite_ < 0) non_finite_ = thread_non_finite_[t];
  }
  for (std::size_t i = state_.bottom_begin(); i < state_.top_begin(); ++i) wall_forces_.bottom += state_.force[i];
  double lid_force = 0.0;
  for (std::size_t i = state_.top_begin(); i < n; ++i) lid_force += state_.force[i].z;
  wall_forces_.top_z = lid_force;
  lid_.contact_force = lid_force;
}

void Simulation::integrate_first_half() {
  const double dt = constants_.dt;
  const double half = 0.5 * dt;
  const std::size_t n_flowing = state_.n_flowing;
  Vec3* x = state_.position.data();
  Vec3* v = state_.velocity.data();
  Vec3* w = state_.omega.data();
  const Vec3* f = state_.force.data();
  const Vec3* tq = state_.torque.data();
  const double* inv_m = state_.inv_mass.data();
  const double* inv_i = state_.inv_inertia.data();
  // The largest squared drift since the last list build comes out of the same pass, so the
  // rebuild test needs no serial sweep over the particles.
  const Vec3* ref = list_.reference.size() == state_.size() ? list_.reference.data() : nullptr;
  double drift2 = ref ? 0.0 : std::numeric_limits<double>::infinity();
#pragma omp parallel for schedule(static) num_threads(threads_) if (threads_ > 1) reduction(max : drift2)
  for (std::size_t i = 0; i < n_flowing; ++i) {
    v[i] += (half * inv_m[i]) * f[i];
    x[i] += dt * v[i];
    w[i] += (half * inv_i[i]) * tq[i];
    if (ref) drift2 = std::max(drift2, norm2(x[i] - ref[i]));
  }
  const double u = bottom_velocity();
  for (std::size_t i = state_.bottom_begin(); i < state_.top_begin(); ++i) {
    v[i] = {u, 0.0, 0.0};
    x[i].x += dt * u;
  }
  // Wall spheres move rigidly: one of each wall stands for all.
  if (ref && state_.n_bottom > 0)
    drift2 = std::max(drift2, norm2(x[state_.bottom_begin()] - ref[state_.bottom_begin()]));
  max_drift2_ = drift2;
  if (state_.n_top == 0) return;
  lid_.velocity += half * lid_net_force() / lid_.mass;
  lid_.z += dt * lid_.velocity;
  for (std::size_t i = state_.top_begin(); i < state_.size(); ++i) {
    v[i] = {0.0, 0.0, lid_.velocity};
    x[i].z = lid_.z;
  }
  if (ref) max_drift2_ = std::max(max_drift2_, norm2(x[state_.top_begin()] - ref[state_.top_begin()]));
}

double Simulation::lid_net_force() const {
  double f = lid_.contact_force - lid_.load;
  if (phase_ == Phase::settling) f -= config_.settle.damping * lid_.mass * lid_.velocity;
  return f;
}

void Simulation::integrate_second_half() {
  // The grains' second half-kick is fused into compute_forces(true); only the lid is left.
  if (state_.n_top == 0) return;
  const double half = 0.5 * constants_.dt;
  lid_.velocity += half * lid_net_force() / lid_.mass;
  Vec3* v = state_.velocity.data();
  for (std::size_t i = state_.top_begin(); i < state_.size(); ++i) v[i].z = lid_.velocity;
}

void Simulation::check_stability() const {
  if (max_overlap_ratio_ > overlap_limit) {
    std::ostringstream out;
    out << "DEM unstable at step " << step_ << " (t = " << time_ << "): particle " << state_.id[worst_i_];
    if (worst_j_ >= 0)
      out << " overlaps particle " << state_.id[worst_j_];
    else
      out << " overlaps a side wall";
    out << " by " << 100.0 * max_overlap_ratio_ << " % of its diameter (limit 5 %); reduce /dem/contact/dt_fraction"
        << " (now " << config_.contact.dt_fraction << ") or raise /dem/contact/stiffness";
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

void Simulation::step(std::int64_t n) {
  for (std::int64_t s = 0; s < n; ++s) {
    integrate_first_half();
    if (list_.drift_needs_rebuild(max_drift2_)) {
      const bool sort = ++rebuilds_since_sort_ >= rebuilds_per_sort;
      if (sort) rebuilds_since_sort_ = 0;
      list_.rebuild(state_, sort, threads_);
      if (sort) {
        const auto& perm = list_.last_permutation();
        std::vector<Vec3> moved(side_shear_.size());
        for (std::size_t k = 0; k < perm.size(); ++k) {
          moved[2 * k] = side_shear_[2 * perm[k]];
          moved[2 * k + 1] = side_shear_[2 * perm[k] + 1];
        }
        side_shear_.swap(moved);
      }
    }
    compute_forces(true);
    integrate_second_half();
    ++step_;
    time_ = static_cast<double>(step_) * constants_.dt;
    particle_steps_ += static_cast<std::int64_t>(state_.size());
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
  const bool friction = model_.tangential == TangentialModel::linear_history;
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
      const Vec3 v_rel = state_.velocity[i] - state_.velocity[j];
      const double fn = normal_hooke(constants_.kappa, radsum - r) + damping_viscoelastic(constants_.gamma, dot(v_rel, nrm));
      Vec3 ft{};
      if (friction) {
        const Vec3 vc = contact_point_velocity(v_rel, nrm, state_.radius[i] * state_.omega[i] + state_.radius[j] * state_.omega[j]);
        const Vec3 vt = vc - dot(vc, nrm) * nrm;
        ft = -constants_.kappa_t * list_.shear[p] - constants_.gamma_t * vt;
        const double limit = fn > 0.0 ? mu * fn : 0.0;
        const double ft2 = norm2(ft);
        if (ft2 > limit * limit) ft = (ft2 > 0.0 ? limit / std::sqrt(ft2) : 0.0) * ft;
      }
      const Vec3 force = meff * (fn * nrm + ft);
      ContactRecord c;
      c.i = static_cast<std::int32_t>(state_.id[i]);
      c.j = static_cast<std::int32_t>(state_.id[j]);
      c.fx = force.x;
      c.fy = force.y;
      c.fz = force.z;
      c.bx = -d.x;
      c.by = -d.y;
      c.bz = -d.z;
      frame.contacts.push_back(c);
    }
  }
}

}  // namespace granseg::dem
