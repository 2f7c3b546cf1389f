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
  for (auto* v : {&dx_, &dy_, &dz_, &rsq_, &radsum_, &inv_mass_sum_}) v->resize(capacity_);
  block_.reserve(capacity_);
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
  ContactBlock& b = block_;

  // Gather: relative velocity, the rotation sum r_i w_i + r_j w_j, masses and the histories.
  double* ims = inv_mass_sum_.data();
  for (std::size_t q = 0; q < count; ++q) {
    const std::int32_t i = owner[q], j = other[q];
    const Vec3 v = in.velocity[i] - in.velocity[j];
    const Vec3 rw = in.radius[i] * in.omega[i] + in.radius[j] * in.omega[j];
    b.vx[q] = v.x, b.vy[q] = v.y, b.vz[q] = v.z;
    b.wx[q] = rw.x, b.wy[q] = rw.y, b.wz[q] = rw.z;
    if constexpr (friction) {
      const Vec3 s = in.shear[pair[q]];
      b.sx[q] = s.x, b.sy[q] = s.y, b.sz[q] = s.z;
    }
    ims[q] = in.inv_mass[i] + in.inv_mass[j];
  }
  // Geometry, one contact per lane: distance, normal, overlap, effective mass.
  {
    const double* dx = dx_.data();
    const double* dy = dy_.data();
    const double* dz = dz_.data();
    const double* rsq = rsq_.data();
    const double* radsum = radsum_.data();
    double* nx = b.nx.data();
    double* ny = b.ny.data();
    double* nz = b.nz.data();
    double* overlap = b.overlap.data();
    double* meff = b.meff.data();
    // Distinct arrays, which the compiler cannot prove of member vectors: tell it.
#pragma GCC ivdep
    for (std::size_t q = 0; q < count; ++q) {
      const double r = std::sqrt(rsq[q]);
      const Vec3 n = (1.0 / r) * Vec3{dx[q], dy[q], dz[q]};
      nx[q] = n.x, ny[q] = n.y, nz[q] = n.z;
      overlap[q] = radsum[q] - r;
      meff[q] = 1.0 / ims[q];
    }
  }
  apply_contact_law<friction>(b, count, in.constants, in.friction);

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
    const Vec3 force{b.fx[q], b.fy[q], b.fz[q]};
    const Vec3 arm{b.tx[q], b.ty[q], b.tz[q]};
    const double ri = in.radius[i], rj = in.radius[j];
    fi += force;
    f[j] -= force;
    ti -= ri * arm;
    tq[j] -= rj * arm;
    if constexpr (friction) in.shear[pair[q]] = Vec3{b.sx[q], b.sy[q], b.sz[q]};
    // Overlap watch without a division per contact: the ratio is formed only when it grows.
    const double smaller_diameter = 2.0 * std::min(ri, rj);
    const double delta = b.overlap[q];
    if (delta > worst * smaller_diameter) worst = delta / smaller_diameter, wa = i, wb = j;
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
