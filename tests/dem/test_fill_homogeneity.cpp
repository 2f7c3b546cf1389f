// A mixed fill must not be sorted in depth, neither as built nor after settling (issue 3:
// "Settling must not pre-segregate a mixed fill"). The number of large grains in each depth
// bin is compared with binomial noise around the mean share by a chi-square statistic.
//
// Why a binomial model: if the species are placed independently of depth, the large-grain count
// of a bin holding n grains is Binomial(n, p) (hypergeometric for a finite bed, whose variance is
// smaller, so the upper bound below errs on the permissive side). Sorting of any kind, such as a
// settle that lets large grains fall faster, puts bins far outside that noise: chi-square above
// its upper 1e-3 quantile. The fill itself interleaves the species evenly in depth
// (scene_builder.hpp), so its noise must be well BELOW binomial: chi-square under the lower
// 1e-3 quantile, which an independent placement (a shuffle, or the old layer-by-layer grid,
// chi-square/dof 1.0-1.6) passes only once in a thousand.
#include "engine_test_scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace granseg::dem {
namespace {

using testing::config_from;

// A small, soft cell deep enough (about 27 d settled) for two dozen independent depth bins;
// dt = t_c / 25 is enough for a settle (no impacts faster than the fall onto the bed).
Json mixed_cell() {
  return Json{{"box", {{"length_x", 8.0}, {"width", 6.0}}},
              {"mixture", {{"size_ratio", 1.5}, {"mass_ratio", 1.0}, {"total_mass", 1500.0}, {"start", "mixed"}}},
              {"contact", {{"stiffness", 1e3}, {"dt_fraction", 0.04}}},
              {"settle", {{"max_time", 15.0}}},
              {"threads", 1}};  // ctest runs two tests at a time on two cores
}

struct Homogeneity {
  double chi_square = 0.0;
  int dof = 0;
  double worst_z = 0.0;
  std::string table;  // bin by bin, for the failure message
};

// Quantile of chi-square with k degrees of freedom at the standard normal quantile z
// (Wilson-Hilferty; within 1 % of the exact value for k >= 10, which every use here has).
constexpr double z_upper = 3.090;   // 1 - 1e-3
constexpr double z_lower = -3.090;  // 1e-3
double chi_square_quantile(int k, double normal_quantile) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + normal_quantile * std::sqrt(a), 3.0);
}

// Large-grain counts in bins of `bin` d between z_low and z_high (grain centres) against
// Binomial(n_b, p), p the large share of all grains in that range. Bins with fewer than 8
// grains are merged into their upper neighbour so the chi-square approximation holds.
Homogeneity depth_homogeneity(const ParticleState& s, double z_low, double z_high, double bin) {
  const int bins = std::max(1, static_cast<int>(std::floor((z_high - z_low) / bin)));
  std::vector<int> count(bins, 0), large(bins, 0);
  for (std::size_t i = 0; i < s.n_flowing; ++i) {
    const double z = s.position[i].z;
    if (z < z_low || z >= z_low + bins * bin) continue;
    const int b = std::min(bins - 1, static_cast<int>((z - z_low) / bin));
    ++count[b];
    if (s.species[i] == Species::large) ++large[b];
  }
  std::vector<int> n, l;
  int carry_n = 0, carry_l = 0;
  for (int b = 0; b < bins; ++b) {
    carry_n += count[b];
    carry_l += large[b];
    if (carry_n >= 8) n.push_back(carry_n), l.push_back(carry_l), carry_n = carry_l = 0;
  }
  if (carry_n > 0 && !n.empty()) n.back() += carry_n, l.back() += carry_l;
  double total = 0.0, total_large = 0.0;
  for (std::size_t b = 0; b < n.size(); ++b) total += n[b], total_large += l[b];
  const double p = total_large / total;
  Homogeneity h;
  for (std::size_t b = 0; b < n.size(); ++b) {
    const double expected = n[b] * p;
    const double variance = n[b] * p * (1.0 - p);
    const double z = (l[b] - expected) / std::sqrt(variance);
    h.chi_square += z * z;
    h.worst_z = std::max(h.worst_z, std::abs(z));
    h.table += "  bin " + std::to_string(b) + ": " + std::to_string(l[b]) + " large of " + std::to_string(n[b]) +
               " (z = " + std::to_string(z) + ")\n";
  }
  h.dof = static_cast<int>(n.size()) - 1;
  return h;
}

std::string describe(const Homogeneity& h) {
  return "chi-square " + std::to_string(h.chi_square) + " with " + std::to_string(h.dof) +
         " degrees of freedom, worst |z| " + std::to_string(h.worst_z) + "\n" + h.table;
}

// Bins start and stop 2 d away from the lattice planes: next to a wall only small grains fit in
// the first r_L - r_S of height, and the packing layers there for about two diameters, which
// is geometry and not sorting.
constexpr double wall_margin = 2.0;

TEST(FillHomogeneity, MixedFillIsInterleavedEvenlyInDepth) {
  // Three seeds pooled: independent chi-squares add, and so do their degrees of freedom.
  const SceneConfig config = config_from(mixed_cell());
  double chi_square = 0.0;
  int dof = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Simulation sim(config, seed);
    const Homogeneity h = depth_homogeneity(sim.state(), wall_margin, sim.lid().z - wall_margin, 1.0);
    ASSERT_GE(h.dof, 20) << "seed " << seed << ": too few bins for the test";
    EXPECT_LT(h.chi_square, chi_square_quantile(h.dof, z_upper))
        << "fill sorted in depth, seed " << seed << ": " << describe(h);
    chi_square += h.chi_square;
    dof += h.dof;
  }
  EXPECT_LT(chi_square, chi_square_quantile(dof, z_lower))
      << "composition noise of the fill is not below binomial: pooled chi-square " << chi_square << " with " << dof
      << " degrees of freedom";
}

TEST(FillHomogeneity, SettlingDoesNotSortAMixedFill) {
  Simulation sim(config_from(mixed_cell()), 1);
  const SettleReport report = sim.settle();
  EXPECT_TRUE(report.converged) << "not settled after t = " << report.time;
  const Homogeneity h = depth_homogeneity(sim.state(), wall_margin, sim.lid().z - wall_margin, 1.0);
  ASSERT_GE(h.dof, 20) << "too few bins for the test";
  EXPECT_LT(h.chi_square, chi_square_quantile(h.dof, z_upper)) << "settling sorted the bed: " << describe(h);
}

}  // namespace
}  // namespace granseg::dem
