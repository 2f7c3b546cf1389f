#pragma once
// Coarse-graining of a Frame into continuum fields, split MercuryCG style into
//   coordinates (a slab profile along z or y, or a y-z map) x kernel (cg_kernel.hpp) x fields.
// A slab profile along z averages over the periodic length L and the width W:
//   density(z) = sum_i m_i phi(z - z_i) / (L W),
// so it integrates over z to the total mass. Wall particles never count as material; their
// contacts with flowing particles do count in the stress, and so do the flat side walls'
// (ContactRecord::j < 0, frame.hpp: one contact of the grain, the boundary term of the stress). Fields are computed
// only when asked for: contacts are skipped when no stress or coordination field is requested, the second pass over
// particles (velocity fluctuations) when no temperature or stress is requested. Bins where no material is present
// (total kernel weight < 1e-12) hold 0, never NaN.
#include "dem/cg_kernel.hpp"
#include "dem/frame.hpp"

#include <array>
#include <bitset>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace granseg::dem {

// Field names are the continuum's (c is the large-particle concentration).
enum class CgField : int {
  c,
  phi,
  phi_L,
  rho,
  vx,
  shear_rate,
  T,
  T_L,
  T_S,
  sigma_zz,
  sigma_xz,
  p,
  I,
  vz_L,
  vz_S,
  omega_L,
  omega_S,
  Z_L,
  Z_S,
};
constexpr std::size_t cg_field_count = 19;
using CgFieldSet = std::bitset<cg_field_count>;

struct CgFieldInfo {
  CgField field;
  const char* name;
  const char* formula;
  bool needs_contacts;
  bool needs_fluctuations;
};

// The one table of fields, in enum order.
const std::vector<CgFieldInfo>& cg_field_table();
const CgFieldInfo& cg_field_info(CgField field);
std::vector<std::string> cg_field_names();
CgField find_cg_field(const std::string& name, const std::string& pointer);
CgFieldSet all_cg_fields();
bool cg_needs_contacts(const CgFieldSet& fields);
// The fields a y-z map can hold (no gradients, fluctuations or contacts).
CgFieldSet cg_map_fields();

// A uniform grid of bins on [lo, hi]; fields are evaluated at the bin centres.
struct CgGrid {
  double lo = 0.0;
  double hi = 1.0;
  std::size_t bins = 1;
  double spacing() const { return (hi - lo) / static_cast<double>(bins); }
  double centre(std::size_t k) const { return lo + (static_cast<double>(k) + 0.5) * spacing(); }
  std::vector<double> centres() const;
  // The bin count is the nearest integer to (hi - lo) / spacing (at least 1); hi is kept.
  static CgGrid with_spacing(double lo, double hi, double spacing);
};

enum class CgAxis { y, z };

struct CgSettings {
  const CgKernel* kernel = &cg_kernel_table().front();
  double width = 2.0;  // support radius w of the kernel (seed paper: 2 d)
};

// A profile along one axis: values[field] has grid.bins entries when fields[field] is set.
struct CgProfile {
  CgAxis axis = CgAxis::z;
  CgGrid grid;
  CgFieldSet fields;
  std::array<std::vector<double>, cg_field_count> values;
  const std::vector<double>& operator[](CgField field) const;
};

// A slab profile along `axis`. For axis z the cross-section is L x W. For axis y only particles
// with z inside `z_range` (default: the cell's z_bottom..z_top) count, and the cross-section is
// L x (z_range length).
CgProfile coarse_grain_profile(const Frame& frame, CgAxis axis, const CgGrid& grid, const CgSettings& settings,
                               const CgFieldSet& fields,
                               std::optional<std::pair<double, double>> z_range = std::nullopt);

// A y-z map with the product kernel phi(y - y_i) phi(z - z_i), averaged over x:
// density(y, z) = sum_i m_i phi(y - y_i) phi(z - z_i) / L. values[field] is row-major [y][z].
struct CgMap {
  CgGrid y;
  CgGrid z;
  CgFieldSet fields;
  std::array<std::vector<double>, cg_field_count> values;
  const std::vector<double>& operator[](CgField field) const;
};

CgMap coarse_grain_map(const Frame& frame, const CgGrid& y, const CgGrid& z, const CgSettings& settings,
                       const CgFieldSet& fields);

}  // namespace granseg::dem
