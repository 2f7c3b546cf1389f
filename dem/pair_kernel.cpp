#include "dem/pair_kernel.hpp"

#include "dem/contact_laws.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::dem {

void PairKernel::reserve(std::size_t max_pairs_per_sphere) {
  const std::size_t needed = block_target + max_pairs_per_sphere;
  if (needed <= capacity_) return;
  capacity_ = needed;
  for (auto* v : {&pair_, &owner_, &other_}) v->resize(capacity_);
  for (auto* v : {&dx_, &dy_, &dz_, &rsq_, &radsum_, &vx_, &vy_, &vz_, &wx_, &wy_, &wz_, &inv_mass_sum_, &sx_, &sy_,
                  &sz_, &fx_, &fy_, &fz_, &tx_, &ty_, &tz_, &delta_})
    v->resize(capacity_);
}

template <bool friction>
void PairKernel::run(const PairKernelInput& in, std::size_t begin, std::size_t end, PairKernelOutput& out) {
  const Vec3* pos = in.position;
  const double* rad = in.radius;
  std::int32_t* pair = pair_.data();
  std::int32_t* owner = owner_.data();
  std::int32_t* other = other_.data();
  double* dx = dx_.data();
  double* dy = dy_.data();
  double* dz = dz_.data();
  double* rsq = rsq_.data();
  double* radsum = radsum_.data();
  std::size_t count = 0;
  for (std::size_t i = begin; i < end; ++i) {
    const Vec3 pi = pos[i];
    const double ri = rad[i];
    for (std::int32_t p = in.first[i]; p < in.first[i + 1]; ++p) {
      const std::int32_t j = in.partner[p];
      const double ddx = pi.x - pos[j].x - in.shift_x[p];
      const double ddy = pi.y - pos[j].y;
      const double ddz = pi.z - pos[j].z;
      const double r2 = ddx * ddx + ddy * ddy + ddz * ddz;
      const double rs = ri + rad[j];
      // Not "r2 < rs^2": a NaN distance counts as a contact, so the finiteness watch sees it.
      const bool touching = !(r2 >= rs * rs);
      pair[count] = p;
      owner[count] = static_cast<std::int32_t>(i);
      other[count] = j;
      dx[count] = ddx;
      dy[count] = ddy;
      dz[count] = ddz;
      rsq[count] = r2;
      radsum[count] = rs;
      count += touching ? 1 : 0;
      const Vec3 kept = in.shear[p];
      in.shear[p] = touching ? kept : Vec3{};  // a pair that has parted forgets its spring
    }
    if (count >= block_target) {
      process_block<friction>(in, count, out);
      count = 0;
    }
  }
  if (count > 0) process_block<friction>(in, count, out);
}

template <bool friction>
void PairKernel::process_block(const PairKernelInput& in, std::size_t count, PairKernelOutput& out) {
  const std::int32_t* pair = pair_.data();
  const std::int32_t* owner = owner_.data();
  const std::int32_t* other = other_.data();
  double* vx = vx_.data();
  double* vy = vy_.data();
  double* vz = vz_.data();
  double* wx = wx_.data();
  double* wy = wy_.data();
  double* wz = wz_.data();
  double* ims = inv_mass_sum_.data();
  double* sx = sx_.data();
  double* sy = sy_.data();
  double* sz = sz_.data();

  // Gather: relative velocity, the rotation sum r_i w_i + r_j w_j, masses and the histories.
  for (std::size_t q = 0; q < count; ++q) {
    const std::int32_t i = owner[q], j = other[q];
    const Vec3 v = in.velocity[i] - in.velocity[j];
    const Vec3 rw = in.radius[i] * in.omega[i] + in.radius[j] * in.omega[j];
    const Vec3 s = in.shear[pair[q]];
    vx[q] = v.x, vy[q] = v.y, vz[q] = v.z;
    wx[q] = rw.x, wy[q] = rw.y, wz[q] = rw.z;
    ims[q] = in.inv_mass[i] + in.inv_mass[j];
    sx[q] = s.x, sy[q] = s.y, sz[q] = s.z;
  }

  // The law, one contact per lane: only arrays of this block in and out.
  {
    const ContactConstants k = in.constants;
    const double mu = in.friction;
    const double* __restrict dx = dx_.data();
    const double* __restrict dy = dy_.data();
    const double* __restrict dz = dz_.data();
    const double* __restrict rsq = rsq_.data();
    const double* __restrict radsum = radsum_.data();
    const double* __restrict cvx = vx;
    const double* __restrict cvy = vy;
    const double* __restrict cvz = vz;
    const double* __restrict cwx = wx;
    const double* __restrict cwy = wy;
    const double* __restrict cwz = wz;
    const double* __restrict cims = ims;
    double* __restrict hx = sx;
    double* __restrict hy = sy;
    double* __restrict hz = sz;
    double* __restrict fx = fx_.data();
    double* __restrict fy = fy_.data();
    double* __restrict fz = fz_.data();
    double* __restrict tx = tx_.data();
    double* __restrict ty = ty_.data();
    double* __restrict tz = tz_.data();
    double* __restrict delta = delta_.data();
    // The arrays are distinct, which the compiler cannot prove of member vectors: tell it.
#pragma GCC ivdep
    for (std::size_t q = 0; q < count; ++q) {
      const double r = std::sqrt(rsq[q]);
      const Vec3 n = (1.0 / r) * Vec3{dx[q], dy[q], dz[q]};
      const double meff = 1.0 / cims[q];
      const Vec3 v_rel{cvx[q], cvy[q], cvz[q]};
      const double overlap = radsum[q] - r;
      const double fn = normal_hooke(k.kappa, overlap) + damping_viscoelastic(k.gamma, dot(v_rel, n));
      Vec3 ft{};
      if constexpr (friction) {
        Vec3 spring{hx[q], hy[q], hz[q]};
        const Vec3 vc = contact_point_velocity(v_rel, n, Vec3{cwx[q], cwy[q], cwz[q]});
        ft = tangential_linear_history(k.kappa_t, k.gamma_t, mu, fn, n, vc, k.dt, spring);
        hx[q] = spring.x, hy[q] = spring.y, hz[q] = spring.z;
      }
      const Vec3 force = meff * (fn * n + ft);
      const Vec3 arm = meff * cross(n, ft);
      fx[q] = force.x, fy[q] = force.y, fz[q] = force.z;
      tx[q] = arm.x, ty[q] = arm.y, tz[q] = arm.z;
      delta[q] = overlap;
    }
  }

  // Apply, in list order: the owner's sums are added once its last contact is done, exactly as
  // the pair-by-pair loop did.
  Vec3* f = out.force;
  Vec3* tq = out.torque;
  double worst = out.worst_ratio;
  std::int64_t wa = out.worst_i, wb = out.worst_j;
  std::int32_t current = owner[0];
  Vec3 fi{}, ti{};
  for (std::size_t q = 0; q < count; ++q) {
    const std::int32_t i = owner[q], j = other[q];
    if (i != current) {
      f[current] += fi;
      tq[current] += ti;
      fi = ti = Vec3{};
      current = i;
    }
    const Vec3 force{fx_[q], fy_[q], fz_[q]};
    const Vec3 arm{tx_[q], ty_[q], tz_[q]};
    const double ri = in.radius[i], rj = in.radius[j];
    fi += force;
    f[j] -= force;
    ti -= ri * arm;
    tq[j] -= rj * arm;
    if constexpr (friction) in.shear[pair[q]] = Vec3{sx[q], sy[q], sz[q]};
    // Overlap watch without a division per contact: the ratio is formed only when it grows.
    const double smaller_diameter = 2.0 * std::min(ri, rj);
    if (delta_[q] > worst * smaller_diameter) worst = delta_[q] / smaller_diameter, wa = i, wb = j;
  }
  f[current] += fi;
  tq[current] += ti;
  out.worst_ratio = worst;
  out.worst_i = wa;
  out.worst_j = wb;
}

template void PairKernel::run<true>(const PairKernelInput&, std::size_t, std::size_t, PairKernelOutput&);
template void PairKernel::run<false>(const PairKernelInput&, std::size_t, std::size_t, PairKernelOutput&);

}  // namespace granseg::dem
