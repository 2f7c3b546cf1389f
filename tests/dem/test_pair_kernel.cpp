// The blocked pair kernel against the plain pair-by-pair loop it replaced: same forces, torques,
// histories and overlap watch, to the bit, on a random packing with touching, parted, sliding
// and tensile contacts, through the periodic boundary too; and the branch-free tangential law
// against its branching form.
#include "dem/contact_laws.hpp"
#include "dem/pair_kernel.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace granseg::dem {
namespace {

// The tangential law as first written, with branches (the reference for the select form).
Vec3 branching_tangential(double kappa_t, double gamma_t, double mu, double f_n, Vec3 n, Vec3 v_contact, double dt,
                          Vec3& shear) {
  const Vec3 vt = v_contact - dot(v_contact, n) * n;
  const double old_len2 = norm2(shear);
  if (old_len2 > 0.0) {
    shear -= dot(shear, n) * n;
    const double new_len2 = norm2(shear);
    shear = new_len2 > 0.0 ? std::sqrt(old_len2 / new_len2) * shear : Vec3{};
  }
  shear += dt * vt;
  Vec3 ft = -kappa_t * shear - gamma_t * vt;
  const double limit = f_n > 0.0 ? mu * f_n : 0.0;
  const double ft2 = norm2(ft);
  if (ft2 > limit * limit) {
    if (limit == 0.0) {
      shear = Vec3{};
      return Vec3{};
    }
    ft = (limit / std::sqrt(ft2)) * ft;
    shear = (-1.0 / kappa_t) * (ft + gamma_t * vt);
  }
  return ft;
}

bool same_bits(Vec3 a, Vec3 b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

TEST(PairKernel, SelectFormOfTheTangentialLawMatchesTheBranchingForm) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int sliding = 0, released = 0, zero_spring = 0;
  for (int k = 0; k < 50000; ++k) {
    Vec3 n{u(rng), u(rng), u(rng)};
    n = (1.0 / std::sqrt(norm2(n))) * n;
    Vec3 shear = k % 7 == 0 ? Vec3{} : Vec3{0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)};
    if (k % 7 == 0) ++zero_spring;
    const double fn = k % 5 == 0 ? -std::abs(u(rng)) : 2.0 * u(rng);
    const Vec3 v{u(rng), u(rng), u(rng)};
    Vec3 shear_ref = shear;
    const Vec3 ft = tangential_linear_history(3.0, 0.7, 0.5, fn, n, v, 0.01, shear);
    const Vec3 ft_ref = branching_tangential(3.0, 0.7, 0.5, fn, n, v, 0.01, shear_ref);
    ASSERT_TRUE(same_bits(ft, ft_ref)) << "case " << k;
    ASSERT_TRUE(same_bits(shear, shear_ref)) << "case " << k;
    if (norm2(ft_ref) == 0.0)
      ++released;
    else if (std::abs(std::sqrt(norm2(ft_ref)) - 0.5 * fn) < 1e-12)
      ++sliding;
  }
  EXPECT_GT(sliding, 1000);  // every regime was visited
  EXPECT_GT(released, 1000);
  EXPECT_GT(zero_spring, 1000);
}

struct Packing {
  std::vector<Vec3> position, velocity, omega, shear;
  std::vector<double> radius, inv_mass, shift;
  std::vector<std::int32_t> first, partner;
};

constexpr int lattice_side = 9;
constexpr double lattice_spacing = 0.95;
constexpr double period_x = lattice_side * lattice_spacing;  // the packing is periodic in x

// The periodic image of j nearest to i, as the neighbour list stores it: j is seen at
// x_j + shift, so that x_i - (x_j + shift) is the minimum-image separation.
double image_shift(double xi, double xj) {
  const double d = xj - xi;
  return d > 0.5 * period_x ? -period_x : (d < -0.5 * period_x ? period_x : 0.0);
}

// Spheres jittered on a cubic lattice of spacing a bit below one diameter, periodic in x (so
// that the first and last planes touch through the boundary), every pair within reach listed
// (half list) with its image shift, some with a stored spring, some of them already parted.
Packing random_packing(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Packing p;
  const int side = lattice_side;
  for (int x = 0; x < side; ++x)
    for (int y = 0; y < side; ++y)
      for (int z = 0; z < side; ++z) {
        const double r = 0.5 * (1.0 + 0.25 * u(rng));
        p.radius.push_back(r);
        p.inv_mass.push_back((z == 0) ? 0.0 : 1.0 / (r * r * r));  // a frozen bottom layer
        const double px = lattice_spacing * x + 0.05 * u(rng);
        p.position.push_back({px - period_x * std::floor(px / period_x), lattice_spacing * y + 0.05 * u(rng),
                              lattice_spacing * z + 0.05 * u(rng)});
        p.velocity.push_back({u(rng), u(rng), u(rng)});
        p.omega.push_back({3.0 * u(rng), 3.0 * u(rng), 3.0 * u(rng)});
      }
  const std::size_t n = p.radius.size();
  p.first.push_back(0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double shift = image_shift(p.position[i].x, p.position[j].x);
      const Vec3 d = p.position[i] - p.position[j] - Vec3{shift, 0.0, 0.0};
      const double reach = p.radius[i] + p.radius[j] + 0.1;
      if (norm2(d) >= reach * reach) continue;
      p.partner.push_back(static_cast<std::int32_t>(j));
      p.shift.push_back(shift);
      p.shear.push_back(u(rng) > 0.0 ? Vec3{0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng)} : Vec3{});
    }
    p.first.push_back(static_cast<std::int32_t>(p.partner.size()));
  }
  return p;
}

ContactConstants constants() {
  ContactConstants k;
  k.kappa = 2.0e4;
  k.gamma = 60.0;
  k.kappa_t = 2.0 / 7.0 * k.kappa;
  k.gamma_t = 2.0 / 7.0 * k.gamma;
  k.dt = 2.0e-4;
  return k;
}

// The pair-by-pair loop the kernel replaced.
template <bool friction>
void reference_loop(Packing& p, const ContactConstants& k, double mu, std::vector<Vec3>& f, std::vector<Vec3>& tq,
                    double& worst, std::int64_t& wa, std::int64_t& wb) {
  for (std::size_t i = 0; i + 1 < p.first.size(); ++i) {
    const Vec3 rwi = p.radius[i] * p.omega[i];
    Vec3 fi{}, ti{};
    for (std::int32_t q = p.first[i]; q < p.first[i + 1]; ++q) {
      const std::int32_t j = p.partner[q];
      const Vec3 d{p.position[i].x - p.position[j].x - p.shift[q], p.position[i].y - p.position[j].y,
                   p.position[i].z - p.position[j].z};
      const double radsum = p.radius[i] + p.radius[j];
      if (norm2(d) >= radsum * radsum) {
        p.shear[q] = Vec3{};
        continue;
      }
      const double r = std::sqrt(norm2(d));
      const Vec3 nrm = (1.0 / r) * d;
      const double meff = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
      const Vec3 v_rel = p.velocity[i] - p.velocity[j];
      const double fn = normal_hooke(k.kappa, radsum - r) + damping_viscoelastic(k.gamma, dot(v_rel, nrm));
      Vec3 ft{};
      if (friction) {
        const Vec3 vc = contact_point_velocity(v_rel, nrm, rwi + p.radius[j] * p.omega[j]);
        ft = branching_tangential(k.kappa_t, k.gamma_t, mu, fn, nrm, vc, k.dt, p.shear[q]);
      }
      const Vec3 force = meff * (fn * nrm + ft);
      const Vec3 arm = meff * cross(nrm, ft);
      fi += force;
      f[j] -= force;
      ti -= p.radius[i] * arm;
      tq[j] -= p.radius[j] * arm;
      const double smaller = 2.0 * std::min(p.radius[i], p.radius[j]);
      if (radsum - r > worst * smaller) worst = (radsum - r) / smaller, wa = static_cast<std::int64_t>(i), wb = j;
    }
    f[i] += fi;
    tq[i] += ti;
  }
}

template <bool friction>
void expect_kernel_matches_reference() {
  Packing ref = random_packing(5);
  Packing blk = ref;
  const std::size_t n = ref.radius.size();
  const ContactConstants k = constants();
  std::vector<Vec3> f_ref(n), tq_ref(n), f(n), tq(n);
  double worst_ref = 0.0;
  std::int64_t wa = -1, wb = -1;
  reference_loop<friction>(ref, k, 0.5, f_ref, tq_ref, worst_ref, wa, wb);

  PairKernel kernel;
  std::size_t most = 0;
  for (std::size_t i = 0; i < n; ++i) most = std::max<std::size_t>(most, blk.first[i + 1] - blk.first[i]);
  kernel.reserve(most);
  const PairKernelInput in{blk.position.data(),
                           blk.velocity.data(),
                           blk.omega.data(),
                           blk.radius.data(),
                           blk.inv_mass.data(),
                           blk.first.data(),
                           blk.partner.data(),
                           blk.shift.data(),
                           blk.shear.data(),
                           k,
                           0.5};
  PairKernelOutput out{f.data(), tq.data()};
  // In two calls, as two threads would split the spheres; the second continues the watch.
  kernel.run<friction>(in, 0, n / 3, out);
  kernel.run<friction>(in, n / 3, n, out);

  for (std::size_t q = 0; q < ref.shear.size(); ++q)
    ASSERT_TRUE(same_bits(blk.shear[q], ref.shear[q])) << "history of pair " << q;
  // The packing exercises what it should: several blocks of contacts, and parted pairs that
  // held a spring (which both must clear).
  const Packing start = random_packing(5);
  std::size_t touching = 0, touching_across = 0, parted_with_spring = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t q = start.first[i]; q < start.first[i + 1]; ++q) {
      const std::int32_t j = start.partner[q];
      const double radsum = start.radius[i] + start.radius[j];
      const bool touches =
          norm2(start.position[i] - start.position[j] - Vec3{start.shift[q], 0.0, 0.0}) < radsum * radsum;
      touching += touches;
      touching_across += touches && start.shift[q] != 0.0;
      parted_with_spring += !touches && norm2(start.shear[q]) > 0.0;
    }
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_TRUE(same_bits(f[i], f_ref[i])) << "force on sphere " << i;
    ASSERT_TRUE(same_bits(tq[i], tq_ref[i])) << "torque on sphere " << i;
  }
  EXPECT_EQ(out.worst_ratio, worst_ref);
  EXPECT_EQ(out.worst_i, wa);
  EXPECT_EQ(out.worst_j, wb);
  EXPECT_GT(touching, 4u * 128u);
  EXPECT_GT(touching_across, 50u);  // contacts through the periodic boundary (shifted images)
  EXPECT_GT(parted_with_spring, 100u);
  EXPECT_GT(worst_ref, 0.0);
}

TEST(PairKernel, FrictionalForcesTorquesAndHistoriesAreThePairLoopsBits) { expect_kernel_matches_reference<true>(); }

TEST(PairKernel, FrictionlessForcesAreThePairLoopsBits) { expect_kernel_matches_reference<false>(); }

// The forces of the periodic packing do not depend on where the period starts: moved by half a
// period and wrapped, every sphere feels the same force and torque, though the pairs that cross
// the boundary are now others. Independent of the reference loop's reading of the shift sign.
// Tolerance: the wrapped positions differ from the moved ones by one rounding of x (1e-16 of
// the period), which reaches the forces through the stiffness, k delta_x ~ 2e4 * 1e-15.
TEST(PairKernel, ForcesDoNotDependOnWhereThePeriodicBoxStarts) {
  const Packing original = random_packing(7);
  Packing moved = original;
  for (Vec3& r : moved.position) {
    r.x += 0.5 * period_x;
    r.x -= period_x * std::floor(r.x / period_x);
  }
  std::size_t changed = 0;
  for (std::size_t i = 0; i + 1 < moved.first.size(); ++i)
    for (std::int32_t q = moved.first[i]; q < moved.first[i + 1]; ++q) {
      moved.shift[q] = image_shift(moved.position[i].x, moved.position[moved.partner[q]].x);
      changed += moved.shift[q] != original.shift[q];
    }
  EXPECT_GT(changed, 200u) << "the move must change which pairs cross the boundary";
  const std::size_t n = original.radius.size();
  std::size_t most = 0;
  for (std::size_t i = 0; i < n; ++i) most = std::max<std::size_t>(most, original.first[i + 1] - original.first[i]);
  auto forces = [&](Packing p, std::vector<Vec3>& f, std::vector<Vec3>& tq) {
    f.assign(n, Vec3{});
    tq.assign(n, Vec3{});
    PairKernel kernel;
    kernel.reserve(most);
    const PairKernelInput in{p.position.data(),
                             p.velocity.data(),
                             p.omega.data(),
                             p.radius.data(),
                             p.inv_mass.data(),
                             p.first.data(),
                             p.partner.data(),
                             p.shift.data(),
                             p.shear.data(),
                             constants(),
                             0.5};
    PairKernelOutput out{f.data(), tq.data()};
    kernel.run<true>(in, 0, n, out);
    return out.worst_ratio;
  };
  std::vector<Vec3> f0, t0, f1, t1;
  const double worst0 = forces(original, f0, t0);
  const double worst1 = forces(moved, f1, t1);
  // The frozen layer (inverse mass 0) is left out: between two of its spheres m_eff is infinite.
  double scale = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (original.inv_mass[i] > 0.0) scale = std::max(scale, std::sqrt(norm2(f0[i])));
  ASSERT_GT(scale, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (original.inv_mass[i] == 0.0) continue;
    ASSERT_LT(std::sqrt(norm2(f1[i] - f0[i])), 1e-9 * scale) << "force on sphere " << i;
    ASSERT_LT(std::sqrt(norm2(t1[i] - t0[i])), 1e-9 * scale) << "torque on sphere " << i;
  }
  EXPECT_NEAR(worst1, worst0, 1e-12);
}

}  // namespace
}  // namespace granseg::dem
