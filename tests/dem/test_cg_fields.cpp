// Physics invariants of the coarse-grained fields on synthetic Frames: mass and momentum
// balance, the static stress balance d sigma_zz/dz = -rho g, solid fraction of a uniform
// packing, temperature of known fluctuations, and the species drifts omega_L, omega_S.
#include "common/errors.hpp"
#include "dem/coarse_grain.hpp"
#include "test_cg_frames.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

using namespace granseg::dem;
using granseg::dem::test_frames::sphere_mass;
using granseg::dem::test_frames::uniform_frame;

namespace {

CgFieldSet fields_of(std::initializer_list<CgField> list) {
  CgFieldSet set;
  for (CgField f : list) set.set(static_cast<std::size_t>(f));
  return set;
}

double sum_of(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0); }

// nx x ny columns of n touching small spheres (d = 1) standing on one wall sphere each, with the
// contact forces of static equilibrium under gravity g: the contact below particle k carries the
// weight of the n - k particles above it (itself included).
Frame loaded_columns(int nx, int ny, int n, double g) {
  Frame f;
  f.cell = CellGeometry{8.0, 6.0, 0.0, 20.0, 0.0};
  const int per_column = n + 1;
  f.resize(static_cast<std::size_t>(nx * ny * per_column));
  std::size_t idx = 0;
  for (int a = 0; a < nx; ++a) {
    for (int b = 0; b < ny; ++b) {
      const std::size_t base = idx;
      for (int k = 0; k <= n; ++k, ++idx) {
        f.id[idx] = static_cast<std::int64_t>(idx);
        f.species[idx] = k == 0 ? Species::wall : Species::small;
        f.radius[idx] = 0.5;
        f.mass[idx] = 1.0;
        f.x[idx] = 1.0 + 2.0 * a;
        f.y[idx] = 1.0 + 1.5 * b;
        f.z[idx] = 0.5 + k;
      }
      for (int k = 1; k <= n; ++k) {  // contact between particle k (above) and k-1 (below)
        ContactRecord c;
        c.i = static_cast<std::int32_t>(base + k);
        c.j = static_cast<std::int32_t>(base + k - 1);
        c.fz = (n - k + 1) * g;  // force on the upper one from the lower one pushes up
        c.bz = -1.0;
        f.contacts.push_back(c);
      }
    }
  }
  return f;
}

}  // namespace

TEST(CgFields, MassAndMomentumIntegrateToTheParticleTotals) {
  Frame f = uniform_frame(3000, 2.0, 18.0, 7);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  double mass = 0.0, px = 0.0, pz = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.vx[i] = 0.3 * f.z[i] + normal(rng);
    f.vz[i] = 0.2 * normal(rng);
    mass += f.mass[i];
    px += f.mass[i] * f.vx[i];
    pz += f.mass[i] * f.vz[i];
  }
  for (const auto& kernel : cg_kernel_table()) {
    // The grid reaches w beyond every particle, so no kernel weight is lost at the ends.
    const CgGrid grid = CgGrid::with_spacing(-1.0, 21.0, 0.02);
    const CgSettings settings{&kernel, 2.0};
    const auto profile = coarse_grain_profile(
        f, CgAxis::z, grid, settings, fields_of({CgField::rho, CgField::vx, CgField::vz_L, CgField::vz_S, CgField::c}));
    const double area = f.cell.length_x * f.cell.width;
    const double h = grid.spacing();
    double cg_mass = 0.0, cg_px = 0.0, cg_pz = 0.0;
    for (std::size_t k = 0; k < grid.bins; ++k) {
      const double rho = profile[CgField::rho][k];
      const double c = profile[CgField::c][k];
      cg_mass += rho * h * area;
      cg_px += rho * profile[CgField::vx][k] * h * area;
      cg_pz += rho * (c * profile[CgField::vz_L][k] + (1 - c) * profile[CgField::vz_S][k]) * h * area;
    }
    const double tolerance = std::string(kernel.name) == "heaviside" ? 2e-3 : 1e-6;
    EXPECT_NEAR(cg_mass / mass, 1.0, tolerance) << kernel.name;
    EXPECT_NEAR(cg_px / px, 1.0, tolerance) << kernel.name;
    EXPECT_NEAR(cg_pz, pz, tolerance * mass * 0.2) << kernel.name;
  }
}

TEST(CgFields, StaticStressBalancesTheWeightAndItsVirial) {
  const double g = 1.0;
  const int n = 12;
  const Frame f = loaded_columns(4, 4, n, g);
  const CgGrid grid = CgGrid::with_spacing(-3.0, 17.0, 0.02);
  const CgSettings settings;
  const auto profile =
      coarse_grain_profile(f, CgAxis::z, grid, settings, fields_of({CgField::rho, CgField::sigma_zz, CgField::Z_S}));
  const double area = f.cell.length_x * f.cell.width;
  const double h = grid.spacing();
  double virial = 0.0;
  for (const auto& c : f.contacts) virial += -c.fz * c.bz;
  EXPECT_NEAR(sum_of(profile[CgField::sigma_zz]) * h * area / virial, 1.0, 1e-6);

  // Momentum balance of the static packing: d sigma_zz / dz = -rho g wherever the wall sphere's
  // kernel does not reach (z > 1 + w).
  const auto& sigma = profile[CgField::sigma_zz];
  const auto& rho = profile[CgField::rho];
  const double rho_max = *std::max_element(rho.begin(), rho.end());
  int checked = 0;
  for (std::size_t k = 1; k + 1 < grid.bins; ++k) {
    if (grid.centre(k) < 3.2) continue;
    const double dsigma = (sigma[k + 1] - sigma[k - 1]) / (2 * h);
    EXPECT_NEAR(dsigma, -rho[k] * g, 2e-3 * rho_max * g) << "z=" << grid.centre(k);
    ++checked;
  }
  EXPECT_GT(checked, 500);
  // Inside a column every particle touches two neighbours.
  for (std::size_t k = 0; k < grid.bins; ++k) {
    if (grid.centre(k) > 3.5 && grid.centre(k) < n - 2.5) {
      EXPECT_NEAR(profile[CgField::Z_S][k], 2.0, 1e-9);
    }
  }
}

TEST(CgFields, UniformRandomPackingGivesItsSolidFractionWithinNoise) {
  const double z_lo = 0.0, z_hi = 20.0, w = 2.0;
  const Frame f = uniform_frame(2000, z_lo, z_hi, 3);
  const double area = f.cell.length_x * f.cell.width;
  double volume = 0.0, volume_sq = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double v = 4.0 / 3.0 * M_PI * std::pow(f.radius[i], 3);
    volume += v;
    volume_sq += v * v;
  }
  const double expected = volume / (area * (z_hi - z_lo));
  // Variance of sum_i V_i phi(z - z_i)/A for independent uniform z_i: sum V_i^2 int phi^2 / (H A^2).
  double phi_sq = 0.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double s = -w + (k + 0.5) * 2 * w / n;
    phi_sq += std::pow(lucy_density(s, w), 2) * 2 * w / n;
  }
  const double sd = std::sqrt(volume_sq * phi_sq / (z_hi - z_lo)) / area;
  const CgGrid grid = CgGrid::with_spacing(z_lo, z_hi, 0.25);
  const auto profile = coarse_grain_profile(f, CgAxis::z, grid, CgSettings{}, fields_of({CgField::phi}));
  double mean = 0.0;
  int bins = 0;
  for (std::size_t k = 0; k < grid.bins; ++k) {
    const double z = grid.centre(k);
    if (z < z_lo + w || z > z_hi - w) continue;  // the kernel is cut by the ends of the packing there
    EXPECT_NEAR(profile[CgField::phi][k], expected, 5 * sd) << "z=" << z;
    mean += profile[CgField::phi][k];
    ++bins;
  }
  mean /= bins;
  EXPECT_NEAR(mean, expected, 3 * sd);
  EXPECT_LT(sd, 0.1 * expected);  // the check above is meaningful only if the noise is small

  // Across the width, the same packing gives the same solid fraction away from the walls.
  const CgGrid ygrid = CgGrid::with_spacing(0.0, f.cell.width, 0.25);
  const auto across =
      coarse_grain_profile(f, CgAxis::y, ygrid, CgSettings{}, fields_of({CgField::phi}), std::make_pair(z_lo, z_hi));
  const double sd_y = std::sqrt(volume_sq * phi_sq / f.cell.width) / (f.cell.length_x * (z_hi - z_lo));
  for (std::size_t k = 0; k < ygrid.bins; ++k) {
    const double y = ygrid.centre(k);
    if (y < w || y > f.cell.width - w) continue;
    EXPECT_NEAR(across[CgField::phi][k], expected, 5 * sd_y) << "y=" << y;
  }
}

TEST(CgFields, TemperatureOfKnownFluctuationsInAShearFlow) {
  // v = (a z, 0, 0) + Gaussian noise of standard deviation s_i per component, so T_i = m_i s_i^2.
  // The shear a^2 w^2 across the kernel (~0.03 here) is three times T: a field-point average
  // would fail this test.
  Frame f = uniform_frame(24000, 0.0, 20.0, 5);
  const double a = 0.5, s_small = 0.1, s_large = 0.05;
  std::mt19937_64 rng(17);
  std::normal_distribution<double> normal(0.0, 1.0);
  double m_small = 0.0, m_large = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double s = f.species[i] == Species::small ? s_small : s_large;
    (f.species[i] == Species::small ? m_small : m_large) = f.mass[i];
    f.vx[i] = a * f.z[i] + s * normal(rng);
    f.vy[i] = s * normal(rng);
    f.vz[i] = s * normal(rng);
  }
  const CgGrid grid = CgGrid::with_spacing(0.0, 20.0, 0.25);
  const auto profile =
      coarse_grain_profile(f, CgAxis::z, grid, CgSettings{},
                           fields_of({CgField::T, CgField::T_L, CgField::T_S, CgField::vx, CgField::shear_rate}));
  const double t_small = m_small * s_small * s_small, t_large = m_large * s_large * s_large;
  for (std::size_t k = 0; k < grid.bins; ++k) {
    const double z = grid.centre(k);
    if (z < 3.0 || z > 17.0) continue;
    EXPECT_NEAR(profile[CgField::T_S][k], t_small, 0.1 * t_small) << "z=" << z;
    EXPECT_NEAR(profile[CgField::T_L][k], t_large, 0.1 * t_large) << "z=" << z;
    // Equal number densities: T = (n_L T_L + n_S T_S) / (n_L + n_S) ~ the plain mean.
    EXPECT_NEAR(profile[CgField::T][k], 0.5 * (t_small + t_large), 0.1 * t_small) << "z=" << z;
    EXPECT_NEAR(profile[CgField::shear_rate][k], a, 0.05 * a) << "z=" << z;
  }
}

// vz = +drift for large, -drift for small grains, plus noise. With the bulk velocity the
// mass-weighted mean, vz_B = c vz_L + (1 - c) vz_S, the drifts are omega_L = (1 - c)(vz_L - vz_S)
// > 0 and omega_S = -c (vz_L - vz_S) < 0: the imposed difference 2 drift comes back, split by the mass
// fraction, with its sign; and c omega_L + (1 - c) omega_S = 0 to round-off.
TEST(CgFields, OmegaRecoversTheImposedDriftAndItsMassWeightedSumIsZero) {
  Frame f = uniform_frame(3000, 0.0, 20.0, 9);
  const double drift = 0.01, noise = 0.02;
  std::mt19937_64 rng(23);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t i = 0; i < f.size(); ++i)
    f.vz[i] = (f.species[i] == Species::large ? drift : -drift) + noise * normal(rng);
  const CgGrid grid = CgGrid::with_spacing(0.0, 20.0, 0.25);
  const CgSettings settings;
  ASSERT_EQ(std::string(settings.kernel->name), "lucy");
  const auto profile =
      coarse_grain_profile(f, CgAxis::z, grid, settings, fields_of({CgField::c, CgField::omega_L, CgField::omega_S}));
  int checked = 0;
  for (std::size_t k = 0; k < grid.bins; ++k) {
    const double c = profile[CgField::c][k];
    const double omega_l = profile[CgField::omega_L][k], omega_s = profile[CgField::omega_S][k];
    EXPECT_NEAR(c * omega_l + (1 - c) * omega_s, 0.0, 1e-14);
    const double z = grid.centre(k);
    if (z < settings.width || z > 20.0 - settings.width) continue;  // the kernel is cut at the ends
    // Standard error of each species' kernel-weighted mean of the noise (equal masses within a
    // species): noise sqrt(sum phi^2) / sum phi over its particles.
    double sum[2] = {0, 0}, sum_sq[2] = {0, 0};
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double phi = lucy_density(z - f.z[i], settings.width);
      const int s = f.species[i] == Species::large ? 1 : 0;
      sum[s] += phi;
      sum_sq[s] += phi * phi;
    }
    const double sd_difference = noise * std::sqrt(sum_sq[0] / (sum[0] * sum[0]) + sum_sq[1] / (sum[1] * sum[1]));
    EXPECT_NEAR(omega_l, (1 - c) * 2 * drift, 5 * (1 - c) * sd_difference) << "z=" << z;
    EXPECT_NEAR(omega_s, -c * 2 * drift, 5 * c * sd_difference) << "z=" << z;
    EXPECT_GT(omega_l, 0.0) << "z=" << z;
    EXPECT_LT(omega_s, 0.0) << "z=" << z;
    EXPECT_LT(5 * sd_difference, 2 * drift) << "z=" << z;  // the sign check is meaningful
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(CgFields, EmptyBinsHoldZerosAndOnlyRequestedFieldsAreComputed) {
  Frame f = uniform_frame(200, 5.0, 10.0, 13);
  f.contacts.push_back(ContactRecord{0, 1, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0});
  const CgGrid grid = CgGrid::with_spacing(0.0, 30.0, 0.5);
  const auto profile = coarse_grain_profile(f, CgAxis::z, grid, CgSettings{}, all_cg_fields());
  for (const auto& info : cg_field_table()) {
    const auto& v = profile[info.field];
    ASSERT_EQ(v.size(), grid.bins) << info.name;
    for (std::size_t k = 0; k < grid.bins; ++k) {
      EXPECT_TRUE(std::isfinite(v[k])) << info.name << " bin " << k;
      if (grid.centre(k) > 13.0) {
        EXPECT_EQ(v[k], 0.0) << info.name << " bin " << k;
      }
    }
  }
  // A contact naming a particle far outside the frame would be read if contacts were visited.
  f.contacts.push_back(ContactRecord{1 << 30, 0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0});
  const auto partial = coarse_grain_profile(f, CgAxis::z, grid, CgSettings{}, fields_of({CgField::phi}));
  EXPECT_EQ(partial[CgField::phi].size(), grid.bins);
  EXPECT_TRUE(partial[CgField::sigma_zz].empty());
  EXPECT_FALSE(cg_needs_contacts(fields_of({CgField::phi, CgField::T})));
  EXPECT_TRUE(cg_needs_contacts(fields_of({CgField::Z_L})));
}

TEST(CgFields, MapIntegratesToTheProfile) {
  const Frame f = uniform_frame(1500, 2.0, 18.0, 21);
  const CgGrid y = CgGrid::with_spacing(-2.0, f.cell.width + 2.0, 0.1);
  const CgGrid z = CgGrid::with_spacing(0.0, 20.0, 0.25);
  const auto map = coarse_grain_map(f, y, z, CgSettings{}, fields_of({CgField::rho, CgField::c}));
  const auto profile = coarse_grain_profile(f, CgAxis::z, z, CgSettings{}, fields_of({CgField::rho}));
  for (std::size_t k = 0; k < z.bins; ++k) {
    double across = 0.0;
    for (std::size_t j = 0; j < y.bins; ++j) across += map[CgField::rho][j * z.bins + k] * y.spacing();
    EXPECT_NEAR(across / f.cell.width, profile[CgField::rho][k], 1e-6 + 1e-6 * profile[CgField::rho][k]);
  }
  EXPECT_THROW(coarse_grain_map(f, y, z, CgSettings{}, fields_of({CgField::T})), granseg::InputError);
}

TEST(CgFields, UnknownFieldNameSuggestsTheClosest) {
  try {
    find_cg_field("sigma_zx", "/dem/output/profiles/fields/2");
    FAIL() << "no error";
  } catch (const granseg::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/dem/output/profiles/fields/2"), std::string::npos) << message;
    EXPECT_NE(message.find("did you mean"), std::string::npos) << message;
  }
}
