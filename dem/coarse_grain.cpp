#include "dem/coarse_grain.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::dem {

const std::vector<CgFieldInfo>& cg_field_table() {
  // name, formula (the code below implements exactly this), contacts?, fluctuations?
  static const std::vector<CgFieldInfo> table = {
      {CgField::c, "c", "rho_L / (rho_L + rho_S), mass concentration of large particles", false, false},
      {CgField::phi, "phi", "sum_i V_i phi(z - z_i) / A, solid fraction", false, false},
      {CgField::phi_L, "phi_L", "solid fraction of the large species", false, false},
      {CgField::rho, "rho", "sum_i m_i phi(z - z_i) / A, bulk mass density", false, false},
      {CgField::vx, "vx", "sum_i m_i vx_i phi / sum_i m_i phi, mass-weighted", false, false},
      {CgField::shear_rate, "shear_rate", "d vx / dz (central differences on the grid)", false, false},
      {CgField::T, "T", "(n_L T_L + n_S T_S) / (n_L + n_S)", false, true},
      {CgField::T_L, "T_L", "sum_{i in L} m_i |v_i - u_L(z_i)|^2 phi / (3 sum_{i in L} phi)", false, true},
      {CgField::T_S, "T_S", "sum_{i in S} m_i |v_i - u_S(z_i)|^2 phi / (3 sum_{i in S} phi)", false, true},
      {CgField::sigma_zz, "sigma_zz", "[sum_i m_i Vz Vz phi - sum_c f_z b_z <phi>_branch] / A, compression positive",
       true, true},
      {CgField::sigma_xz, "sigma_xz", "[sum_i m_i Vx Vz phi - sum_c f_x b_z <phi>_branch] / A", true, true},
      {CgField::p, "p", "(sigma_xx + sigma_yy + sigma_zz) / 3", true, true},
      {CgField::I, "I", "|shear_rate| dbar / sqrt(p / rho), dbar volume-weighted", true, true},
      {CgField::vz_L, "vz_L", "mass-weighted vz of the large species", false, false},
      {CgField::vz_S, "vz_S", "mass-weighted vz of the small species", false, false},
      {CgField::omega_L, "omega_L", "vz_L - vz_B, vz_B = (rho_L vz_L + rho_S vz_S) / rho", false, false},
      {CgField::omega_S, "omega_S", "vz_S - vz_B", false, false},
      {CgField::Z_L, "Z_L", "sum_{i in L} n_contacts_i phi / sum_{i in L} phi", true, false},
      {CgField::Z_S, "Z_S", "sum_{i in S} n_contacts_i phi / sum_{i in S} phi", true, false},
  };
  return table;
}

const CgFieldInfo& cg_field_info(CgField field) { return cg_field_table()[static_cast<std::size_t>(field)]; }

std::vector<std::string> cg_field_names() {
  std::vector<std::string> names;
  for (const auto& info : cg_field_table()) names.emplace_back(info.name);
  return names;
}

CgField find_cg_field(const std::string& name, const std::string& pointer) {
  for (const auto& info : cg_field_table())
    if (name == info.name) return info.field;
  throw_unknown_name(pointer, "field", name, cg_field_names());
}

CgFieldSet all_cg_fields() { return CgFieldSet{}.set(); }

bool cg_needs_contacts(const CgFieldSet& fields) {
  for (const auto& info : cg_field_table())
    if (info.needs_contacts && fields[static_cast<std::size_t>(info.field)]) return true;
  return false;
}

CgFieldSet cg_map_fields() {
  CgFieldSet set;
  for (CgField f : {CgField::c, CgField::phi, CgField::phi_L, CgField::rho, CgField::vx})
    set.set(static_cast<std::size_t>(f));
  return set;
}

std::vector<double> CgGrid::centres() const {
  std::vector<double> out(bins);
  for (std::size_t k = 0; k < bins; ++k) out[k] = centre(k);
  return out;
}

CgGrid CgGrid::with_spacing(double lo, double hi, double spacing) {
  const double count = std::round((hi - lo) / spacing);
  return CgGrid{lo, hi, static_cast<std::size_t>(std::max(1.0, count))};
}

const std::vector<double>& CgProfile::operator[](CgField field) const {
  return values[static_cast<std::size_t>(field)];
}

const std::vector<double>& CgMap::operator[](CgField field) const { return values[static_cast<std::size_t>(field)]; }

namespace {

constexpr double empty_weight = 1e-12;
constexpr int small_index = 0;
constexpr int large_index = 1;

int species_index(Species s) { return s == Species::large ? large_index : small_index; }

double sphere_volume(double radius) { return 4.0 / 3.0 * M_PI * radius * radius * radius; }

double safe_ratio(double num, double den) { return den > empty_weight ? num / den : 0.0; }

// Bins whose centres lie within the kernel support around `s`.
std::pair<std::size_t, std::size_t> bins_in_support(const CgGrid& grid, double s, double w) {
  const double h = grid.spacing();
  const double first = std::ceil((s - w - grid.lo) / h - 0.5);
  const double last = std::floor((s + w - grid.lo) / h - 0.5);
  const double n = static_cast<double>(grid.bins);
  const auto lo = static_cast<std::size_t>(std::clamp(first, 0.0, n));
  const auto hi = static_cast<std::size_t>(std::clamp(last + 1.0, 0.0, n));
  return {lo, std::max(lo, hi)};
}

// Linear interpolation of a bin-centre field at s, clamped to the end values. On the uniform grid
// the bin comes from s directly (no search), with weights (1 - frac, frac): not the table
// interpolation of common/linear_interpolation.hpp, whose rounding differs.
double interpolate(const CgGrid& grid, const std::vector<double>& field, double s) {
  const double t = (s - grid.lo) / grid.spacing() - 0.5;
  if (t <= 0.0) return field.front();
  const double last = static_cast<double>(grid.bins - 1);
  if (t >= last) return field.back();
  const auto k = static_cast<std::size_t>(t);
  const double frac = t - static_cast<double>(k);
  return field[k] * (1.0 - frac) + field[k + 1] * frac;
}

// d f / ds on the grid: central differences where both neighbours hold material, one-sided
// where only one does, 0 where neither does.
std::vector<double> gradient(const CgGrid& grid, const std::vector<double>& f, const std::vector<bool>& filled) {
  const std::size_t n = grid.bins;
  const double h = grid.spacing();
  std::vector<double> out(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!filled[k]) continue;
    const bool left = k > 0 && filled[k - 1];
    const bool right = k + 1 < n && filled[k + 1];
    if (left && right)
      out[k] = (f[k + 1] - f[k - 1]) / (2.0 * h);
    else if (right)
      out[k] = (f[k + 1] - f[k]) / h;
    else if (left)
      out[k] = (f[k] - f[k - 1]) / h;
  }
  return out;
}

// Kernel-weighted sums per bin and species (index 0 small, 1 large).
struct SpeciesSums {
  std::vector<double> number, mass, volume, volume_diameter, px, py, pz, fluctuation, contacts;
  explicit SpeciesSums(std::size_t n)
      : number(n), mass(n), volume(n), volume_diameter(n), px(n), py(n), pz(n), fluctuation(n), contacts(n) {}
};

// Kinetic plus contact stress sums per bin (compression positive), before division by A.
struct StressSums {
  std::vector<double> xx, yy, zz, xz;
  explicit StressSums(std::size_t n) : xx(n), yy(n), zz(n), xz(n) {}
};

// What every pass over a frame's particles shares: the coordinate along the profile's axis, the
// grid and kernel, and which particles count (flowing ones; for axis y only those inside the
// z range).
struct ProfilePass {
  const Frame& frame;
  CgAxis axis;
  const std::vector<double>& coordinate;
  const CgGrid& grid;
  const CgKernel& kernel;
  double w;
  double z_lo, z_hi;
  bool counts(std::size_t i) const {
    if (frame.species[i] == Species::wall) return false;
    return axis == CgAxis::z || (frame.z[i] >= z_lo && frame.z[i] < z_hi);
  }
};

// The first pass: number, mass, volume and momentum per bin and species.
void sum_mass_and_momentum(const ProfilePass& pass, std::array<SpeciesSums, 2>& sums) {
  const Frame& frame = pass.frame;
  const CgGrid& grid = pass.grid;
  const double w = pass.w;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (!pass.counts(i)) continue;
    SpeciesSums& s = sums[species_index(frame.species[i])];
    const double m = frame.mass[i];
    const double volume = sphere_volume(frame.radius[i]);
    const auto [k0, k1] = bins_in_support(grid, pass.coordinate[i], w);
    for (std::size_t k = k0; k < k1; ++k) {
      const double weight = pass.kernel.density(grid.centre(k) - pass.coordinate[i], w);
      s.number[k] += weight;
      s.mass[k] += m * weight;
      s.volume[k] += volume * weight;
      s.volume_diameter[k] += volume * 2.0 * frame.radius[i] * weight;
      s.px[k] += m * frame.vx[i] * weight;
      s.py[k] += m * frame.vy[i] * weight;
      s.pz[k] += m * frame.vz[i] * weight;
    }
  }
}

// The second pass: each species' velocity fluctuations (for T) and the bulk's (the kinetic stress),
// given the first pass's sums, the total mass and v_x per bin.
void add_fluctuations(const ProfilePass& pass, const std::vector<double>& mass, const std::vector<double>& vx,
                      std::array<SpeciesSums, 2>& sums, StressSums& stress) {
  const Frame& frame = pass.frame;
  const CgGrid& grid = pass.grid;
  const double w = pass.w;
  const std::size_t n_bins = grid.bins;
  // Fluctuations are taken about the mean velocity AT THE PARTICLE (interpolated from the
  // first pass), not at the field point: otherwise the mean shear across the kernel width,
  // gdot^2 w^2, would show up as temperature.
  std::array<std::array<std::vector<double>, 3>, 2> species_mean;
  std::array<std::vector<double>, 3> bulk_mean;
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 3; ++a) species_mean[s][a].resize(n_bins);
    for (std::size_t k = 0; k < n_bins; ++k) {
      species_mean[s][0][k] = safe_ratio(sums[s].px[k], sums[s].mass[k]);
      species_mean[s][1][k] = safe_ratio(sums[s].py[k], sums[s].mass[k]);
      species_mean[s][2][k] = safe_ratio(sums[s].pz[k], sums[s].mass[k]);
    }
  }
  for (int a = 0; a < 3; ++a) bulk_mean[a].resize(n_bins);
  for (std::size_t k = 0; k < n_bins; ++k) {
    bulk_mean[0][k] = vx[k];
    bulk_mean[1][k] = safe_ratio(sums[0].py[k] + sums[1].py[k], mass[k]);
    bulk_mean[2][k] = safe_ratio(sums[0].pz[k] + sums[1].pz[k], mass[k]);
  }
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (!pass.counts(i)) continue;
    const int s = species_index(frame.species[i]);
    const double m = frame.mass[i];
    const double at = pass.coordinate[i];
    const double sx = frame.vx[i] - interpolate(grid, species_mean[s][0], at);
    const double sy = frame.vy[i] - interpolate(grid, species_mean[s][1], at);
    const double sz = frame.vz[i] - interpolate(grid, species_mean[s][2], at);
    const double bx = frame.vx[i] - interpolate(grid, bulk_mean[0], at);
    const double by = frame.vy[i] - interpolate(grid, bulk_mean[1], at);
    const double bz = frame.vz[i] - interpolate(grid, bulk_mean[2], at);
    const auto [k0, k1] = bins_in_support(grid, at, w);
    for (std::size_t k = k0; k < k1; ++k) {
      const double weight = pass.kernel.density(grid.centre(k) - at, w);
      sums[s].fluctuation[k] += m * (sx * sx + sy * sy + sz * sz) * weight;  // m |V_i|^2 phi
      stress.xx[k] += m * bx * bx * weight;                                  // kinetic: m V V phi
      stress.yy[k] += m * by * by * weight;
      stress.zz[k] += m * bz * bz * weight;
      stress.xz[k] += m * bx * bz * weight;
    }
  }
}

// The contact pass: the contact stress along each branch and the contact number per particle.
void add_contacts(const ProfilePass& pass, std::array<SpeciesSums, 2>& sums, StressSums& stress) {
  const Frame& frame = pass.frame;
  const CgGrid& grid = pass.grid;
  const CgKernel& kernel = pass.kernel;
  const double w = pass.w;
  const auto& coordinate = pass.coordinate;
  const CgAxis axis = pass.axis;
  // Each ContactRecord is one contact: force f on i from j, branch b from i to j. The contact
  // stress -f (x) b is spread uniformly along the branch, which makes d sigma/dz equal the
  // coarse-grained contact force density exactly. A j that is a flat side wall (frame.hpp)
  // is not material: the contact counts once, for i, and its branch ends at the contact point
  // on the wall, so the stress carries the boundary term -f (x) (x_c - x_i) of grain i alone,
  // consistent with the pair term (the whole -f (x) b of a contact, spread along its branch).
  const auto n = static_cast<std::int32_t>(frame.size());
  std::vector<double> contact_count(frame.size(), 0.0);
  for (const ContactRecord& c : frame.contacts) {
    if (c.i < 0 || c.i >= n)
      throw RunError("coarse-graining: contact record names particle " + std::to_string(c.i) + " of " +
                     std::to_string(n));
    if (!is_side_wall(c.j) && (c.j < 0 || c.j >= n))
      throw RunError("coarse-graining: contact record of particle " + std::to_string(c.i) + " names partner " +
                     std::to_string(c.j) + ", neither a particle of " + std::to_string(n) +
                     " nor a side wall (-1, -2)");
    const bool j_particle = !is_side_wall(c.j);
    const bool i_flowing = pass.counts(static_cast<std::size_t>(c.i));
    const bool j_flowing = j_particle && pass.counts(static_cast<std::size_t>(c.j));
    if (!i_flowing && !j_flowing) continue;
    if (i_flowing) contact_count[c.i] += 1.0;
    if (j_flowing) contact_count[c.j] += 1.0;
    const double a = coordinate[c.i];
    const double b = a + (axis == CgAxis::z ? c.bz : c.by);
    const std::size_t k0 = bins_in_support(grid, std::min(a, b), w).first;
    const std::size_t k1 = bins_in_support(grid, std::max(a, b), w).second;
    for (std::size_t k = k0; k < k1; ++k) {
      const double weight = kernel.segment_average(grid.centre(k), a, b, w);
      stress.xx[k] -= c.fx * c.bx * weight;
      stress.yy[k] -= c.fy * c.by * weight;
      stress.zz[k] -= c.fz * c.bz * weight;
      stress.xz[k] -= c.fx * c.bz * weight;
    }
  }
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (!pass.counts(i) || contact_count[i] == 0.0) continue;
    SpeciesSums& s = sums[species_index(frame.species[i])];
    const auto [k0, k1] = bins_in_support(grid, coordinate[i], w);
    for (std::size_t k = k0; k < k1; ++k)
      s.contacts[k] += contact_count[i] * kernel.density(grid.centre(k) - coordinate[i], w);
  }
}

}  // namespace

CgProfile coarse_grain_profile(const Frame& frame, CgAxis axis, const CgGrid& grid, const CgSettings& settings,
                               const CgFieldSet& fields, std::optional<std::pair<double, double>> z_range) {
  const std::size_t n_bins = grid.bins;
  const std::pair<double, double> range = z_range.value_or(std::make_pair(frame.cell.z_bottom, frame.cell.z_top));
  const double z_lo = range.first, z_hi = range.second;
  const double area = axis == CgAxis::z ? frame.cell.length_x * frame.cell.width : frame.cell.length_x * (z_hi - z_lo);
  if (!(area > 0.0)) throw RunError("coarse-graining: cell cross-section must be positive");

  const ProfilePass pass{frame, axis, axis == CgAxis::z ? frame.z : frame.y, grid, *settings.kernel, settings.width,
                         z_lo,  z_hi};
  std::array<SpeciesSums, 2> sums{SpeciesSums(n_bins), SpeciesSums(n_bins)};
  sum_mass_and_momentum(pass, sums);

  std::vector<double> mass(n_bins), vx(n_bins);
  std::vector<bool> filled(n_bins);
  for (std::size_t k = 0; k < n_bins; ++k) {
    mass[k] = sums[0].mass[k] + sums[1].mass[k];
    filled[k] = sums[0].number[k] + sums[1].number[k] > empty_weight;
    vx[k] = safe_ratio(sums[0].px[k] + sums[1].px[k], mass[k]);
  }

  bool want_fluctuations = false, want_contacts = false;
  for (const auto& info : cg_field_table()) {
    if (!fields[static_cast<std::size_t>(info.field)]) continue;
    want_fluctuations |= info.needs_fluctuations;
    want_contacts |= info.needs_contacts;
  }

  StressSums stress(n_bins);
  if (want_fluctuations) add_fluctuations(pass, mass, vx, sums, stress);
  if (want_contacts) add_contacts(pass, sums, stress);

  CgProfile out;
  out.axis = axis;
  out.grid = grid;
  out.fields = fields;
  // Densities and stresses are plain sums and are kept everywhere (a contact's stress reaches
  // below the lowest flowing centre, towards the wall spheres); ratios are 0 where no material is.
  auto put = [&](CgField f, auto&& formula) {
    if (!fields[static_cast<std::size_t>(f)]) return;
    const bool sum_type = f == CgField::phi || f == CgField::phi_L || f == CgField::rho || f == CgField::sigma_zz ||
                          f == CgField::sigma_xz || f == CgField::p;
    std::vector<double> v(n_bins);
    for (std::size_t k = 0; k < n_bins; ++k) v[k] = sum_type || filled[k] ? formula(k) : 0.0;
    out.values[static_cast<std::size_t>(f)] = std::move(v);
  };
  const SpeciesSums& S = sums[small_index];
  const SpeciesSums& L = sums[large_index];
  const std::vector<double> shear = gradient(grid, vx, filled);
  auto pressure = [&](std::size_t k) { return (stress.xx[k] + stress.yy[k] + stress.zz[k]) / (3.0 * area); };
  auto vz_bulk = [&](std::size_t k) { return safe_ratio(S.pz[k] + L.pz[k], mass[k]); };

  put(CgField::c, [&](std::size_t k) { return safe_ratio(L.mass[k], mass[k]); });
  put(CgField::phi, [&](std::size_t k) { return (S.volume[k] + L.volume[k]) / area; });
  put(CgField::phi_L, [&](std::size_t k) { return L.volume[k] / area; });
  put(CgField::rho, [&](std::size_t k) { return mass[k] / area; });
  put(CgField::vx, [&](std::size_t k) { return vx[k]; });
  put(CgField::shear_rate, [&](std::size_t k) { return shear[k]; });
  // T_i = <m |V|^2> / 3 per particle; T = (n_L T_L + n_S T_S)/(n_L + n_S) = sum m|V|^2 phi / (3 sum phi).
  put(CgField::T, [&](std::size_t k) {
    return safe_ratio(S.fluctuation[k] + L.fluctuation[k], 3.0 * (S.number[k] + L.number[k]));
  });
  put(CgField::T_L, [&](std::size_t k) { return safe_ratio(L.fluctuation[k], 3.0 * L.number[k]); });
  put(CgField::T_S, [&](std::size_t k) { return safe_ratio(S.fluctuation[k], 3.0 * S.number[k]); });
  put(CgField::sigma_zz, [&](std::size_t k) { return stress.zz[k] / area; });
  put(CgField::sigma_xz, [&](std::size_t k) { return stress.xz[k] / area; });
  put(CgField::p, pressure);
  put(CgField::I, [&](std::size_t k) {
    const double p = pressure(k);
    const double rho = mass[k] / area;
    if (!(p > 0.0) || !(rho > 0.0)) return 0.0;
    const double dbar = safe_ratio(S.volume_diameter[k] + L.volume_diameter[k], S.volume[k] + L.volume[k]);
    return std::abs(shear[k]) * dbar / std::sqrt(p / rho);
  });
  put(CgField::vz_L, [&](std::size_t k) { return safe_ratio(L.pz[k], L.mass[k]); });
  put(CgField::vz_S, [&](std::size_t k) { return safe_ratio(S.pz[k], S.mass[k]); });
  // omega_i = <vz_i> - <vz_B>; where species i is absent it is 0 (no velocity to compare).
  put(CgField::omega_L,
      [&](std::size_t k) { return L.mass[k] > empty_weight ? L.pz[k] / L.mass[k] - vz_bulk(k) : 0.0; });
  put(CgField::omega_S,
      [&](std::size_t k) { return S.mass[k] > empty_weight ? S.pz[k] / S.mass[k] - vz_bulk(k) : 0.0; });
  put(CgField::Z_L, [&](std::size_t k) { return safe_ratio(L.contacts[k], L.number[k]); });
  put(CgField::Z_S, [&](std::size_t k) { return safe_ratio(S.contacts[k], S.number[k]); });
  return out;
}

CgMap coarse_grain_map(const Frame& frame, const CgGrid& y, const CgGrid& z, const CgSettings& settings,
                       const CgFieldSet& fields) {
  const CgFieldSet unsupported = fields & ~cg_map_fields();
  if (unsupported.any()) {
    for (const auto& info : cg_field_table())
      if (unsupported[static_cast<std::size_t>(info.field)])
        throw InputError(std::string("y-z map: field \"") + info.name +
                         "\" is not available on a map (c, phi, phi_L, rho, vx are)");
  }
  const double w = settings.width;
  const CgKernel& kernel = *settings.kernel;
  const double length = frame.cell.length_x;
  if (!(length > 0.0)) throw RunError("coarse-graining: cell length must be positive");
  const std::size_t ny = y.bins, nz = z.bins;
  std::vector<double> mass_s(ny * nz), mass_l(ny * nz), volume_s(ny * nz), volume_l(ny * nz), px(ny * nz),
      number(ny * nz);
  std::vector<double> wz(nz);
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (frame.species[i] == Species::wall) continue;
    const bool large = frame.species[i] == Species::large;
    const double m = frame.mass[i];
    const double volume = sphere_volume(frame.radius[i]);
    const auto [j0, j1] = bins_in_support(y, frame.y[i], w);
    const auto [k0, k1] = bins_in_support(z, frame.z[i], w);
    for (std::size_t k = k0; k < k1; ++k) wz[k] = kernel.density(z.centre(k) - frame.z[i], w);
    for (std::size_t j = j0; j < j1; ++j) {
      const double wy = kernel.density(y.centre(j) - frame.y[i], w);
      for (std::size_t k = k0; k < k1; ++k) {
        const double weight = wy * wz[k];  // product kernel phi(y - y_i) phi(z - z_i)
        const std::size_t b = j * nz + k;
        (large ? mass_l : mass_s)[b] += m * weight;
        (large ? volume_l : volume_s)[b] += volume * weight;
        px[b] += m * frame.vx[i] * weight;
        number[b] += weight;
      }
    }
  }
  CgMap out;
  out.y = y;
  out.z = z;
  out.fields = fields;
  auto put = [&](CgField f, auto&& formula) {
    if (!fields[static_cast<std::size_t>(f)]) return;
    std::vector<double> v(ny * nz);
    for (std::size_t b = 0; b < ny * nz; ++b) v[b] = number[b] > empty_weight ? formula(b) : 0.0;
    out.values[static_cast<std::size_t>(f)] = std::move(v);
  };
  put(CgField::c, [&](std::size_t b) { return safe_ratio(mass_l[b], mass_l[b] + mass_s[b]); });
  put(CgField::phi, [&](std::size_t b) { return (volume_s[b] + volume_l[b]) / length; });
  put(CgField::phi_L, [&](std::size_t b) { return volume_l[b] / length; });
  put(CgField::rho, [&](std::size_t b) { return (mass_s[b] + mass_l[b]) / length; });
  put(CgField::vx, [&](std::size_t b) { return safe_ratio(px[b], mass_s[b] + mass_l[b]); });
  return out;
}

}  // namespace granseg::dem
