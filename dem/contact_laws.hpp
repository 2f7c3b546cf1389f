#pragma once
// Contact force laws as pure inline functions (LAMMPS GRANULAR style): no state beyond the
// arguments, so each is unit-testable alone and the pair loop inlines them without dispatch.
// Conventions: n is the unit normal pointing from the partner to the body the force acts on,
// delta > 0 the overlap, v_rel the velocity of that body's contact point relative to the
// partner's. All coefficients are per unit effective mass (k = kappa m_eff, gamma = gamma m_eff),
// which keeps the collision time the same for every pair type.
#include "dem/vec3.hpp"

#include <cmath>

namespace granseg::dem {

// Normal law "hooke" (the only one): the elastic part of the normal force, per unit effective mass.
inline double normal_hooke(double kappa, double delta) { return kappa * delta; }

// Damping law "viscoelastic" (the only one): dashpot along the normal, per unit effective mass;
// vn = v_rel . n (negative while approaching). Not clamped: the force may turn slightly tensile
// just before separation, which is what makes e_n = exp(-gamma t_c / 2) and the duration exactly
// t_c.
inline double damping_viscoelastic(double gamma, double vn) { return -gamma * vn; }

// Relative velocity of the contact point of body i with respect to body j, for spheres of radii
// r_i, r_j touching along n (from j to i): v_i - v_j + n x (r_i w_i + r_j w_j).
inline Vec3 contact_point_velocity(Vec3 v_rel, Vec3 n, Vec3 rw_sum) { return v_rel + cross(n, rw_sum); }

// Tangential slot "linear_history": a tangential spring with history and a Coulomb limit
// (Cundall & Strack; LAMMPS hooke/history). `shear` is the stored tangential displacement of the
// contact; it is advanced by the tangential slip, turned back into the tangent plane (keeping its
// length, so a rolling pair does not lose stored elastic energy), and shortened when the force
// exceeds mu * f_n so that the spring holds exactly the Coulomb force. f_n <= 0 (the tensile end
// of a damped contact) carries no friction and releases the spring. Returns the tangential force
// per unit effective mass on body i.
// Written without branches: every case is computed and the result selected, so that the blocked
// pair kernel (pair_kernel.cpp) can run it over several contacts in one vector instruction. The
// denominators of unselected cases are guarded so that no lane divides by zero.
inline Vec3 tangential_linear_history(double kappa_t, double gamma_t, double mu, double f_n, Vec3 n, Vec3 v_contact,
                                      double dt, Vec3& shear) {
  const Vec3 vt = v_contact - dot(v_contact, n) * n;
  // Rotation into the tangent plane, rescaled to the old length (a zero spring stays zero).
  const double old_len2 = norm2(shear);
  const Vec3 projected = shear - dot(shear, n) * n;
  const double new_len2 = norm2(projected);
  const double rescale = std::sqrt(old_len2 / (new_len2 > 0.0 ? new_len2 : 1.0));
  const Vec3 rotated = select(new_len2 > 0.0, rescale * projected, Vec3{});
  Vec3 spring = select(old_len2 > 0.0, rotated, shear);
  spring += dt * vt;
  const Vec3 ft = -kappa_t * spring - gamma_t * vt;
  // Coulomb limit: a sliding contact holds exactly mu f_n, its spring shortened to match.
  const double limit = f_n > 0.0 ? mu * f_n : 0.0;
  const double ft2 = norm2(ft);
  const bool sliding = ft2 > limit * limit;
  const double scale = limit / std::sqrt(ft2 > 0.0 ? ft2 : 1.0);
  const Vec3 ft_limited = scale * ft;
  const Vec3 spring_limited = (-1.0 / kappa_t) * (ft_limited + gamma_t * vt);
  // A sliding contact without a normal force (limit 0) is released: no force, no spring.
  shear = select(sliding, select(limit == 0.0, Vec3{}, spring_limited), spring);
  return select(sliding, select(limit == 0.0, Vec3{}, ft_limited), ft);
}

// Tangential slot "frictionless".
inline Vec3 tangential_frictionless() { return Vec3{}; }

}  // namespace granseg::dem
