#include "dem/contact_block.hpp"

#include "dem/contact_laws.hpp"

namespace granseg::dem {

void ContactBlock::reserve(std::size_t contacts) {
  if (contacts <= capacity()) return;
  for (auto* v :
       {&nx, &ny, &nz, &overlap, &meff, &vx, &vy, &vz, &wx, &wy, &wz, &sx, &sy, &sz, &fx, &fy, &fz, &tx, &ty, &tz})
    v->resize(contacts);
}

template <bool friction>
void apply_contact_law(ContactBlock& b, std::size_t count, const ContactConstants& k, double mu) {
  const double* nx = b.nx.data();
  const double* ny = b.ny.data();
  const double* nz = b.nz.data();
  const double* overlap = b.overlap.data();
  const double* meff = b.meff.data();
  const double* vx = b.vx.data();
  const double* vy = b.vy.data();
  const double* vz = b.vz.data();
  const double* wx = b.wx.data();
  const double* wy = b.wy.data();
  const double* wz = b.wz.data();
  double* sx = b.sx.data();
  double* sy = b.sy.data();
  double* sz = b.sz.data();
  double* fx = b.fx.data();
  double* fy = b.fy.data();
  double* fz = b.fz.data();
  double* tx = b.tx.data();
  double* ty = b.ty.data();
  double* tz = b.tz.data();
  // The arrays are distinct, which the compiler cannot prove of member vectors: tell it.
#pragma GCC ivdep
  for (std::size_t q = 0; q < count; ++q) {
    const Vec3 n{nx[q], ny[q], nz[q]};
    const Vec3 v_rel{vx[q], vy[q], vz[q]};
    const double fn = normal_hooke(k.kappa, overlap[q]) + damping_viscoelastic(k.gamma, dot(v_rel, n));
    Vec3 ft{};
    if constexpr (friction) {
      Vec3 spring{sx[q], sy[q], sz[q]};
      const Vec3 vc = contact_point_velocity(v_rel, n, Vec3{wx[q], wy[q], wz[q]});
      ft = tangential_linear_history(k.kappa_t, k.gamma_t, mu, fn, n, vc, k.dt, spring);
      sx[q] = spring.x, sy[q] = spring.y, sz[q] = spring.z;
    }
    const Vec3 force = meff[q] * (fn * n + ft);
    const Vec3 arm = meff[q] * cross(n, ft);
    fx[q] = force.x, fy[q] = force.y, fz[q] = force.z;
    tx[q] = arm.x, ty[q] = arm.y, tz[q] = arm.z;
  }
}

template void apply_contact_law<true>(ContactBlock&, std::size_t, const ContactConstants&, double);
template void apply_contact_law<false>(ContactBlock&, std::size_t, const ContactConstants&, double);

}  // namespace granseg::dem
