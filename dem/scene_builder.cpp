#include "dem/scene_builder.hpp"

#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace granseg::dem {

namespace {
// Solid fraction of the initial fill. The settled bed has about 0.58, so a fill at 0.5 only has to
// compact by about 15 % in height (a few d for a 25 d bed) instead of falling tens of d from a
// loose fill, and 0.5 is far enough below random close packing (about 0.64) that the overlap
// relaxation below converges quickly.
constexpr double fill_solid_fraction = 0.5;
constexpr double fill_gap = 0.01;      // between the fill and the wall spheres
constexpr double fill_margin = 1e-3;   // gap left between grains, and between grains and side walls
constexpr int max_fill_sweeps = 2000;  // per attempt; a fill at 0.5 needs some tens
constexpr int fill_attempts = 4;
constexpr int fill_candidates = 16;  // random (x, y) tried per grain

// Height of the slab that holds `volume` of grains at solid fraction `fraction`, plus one largest
// diameter for the half-diameter layers at floor and ceiling that no centre can reach, and
// never thinner than two of its largest grains.
double block_height(double volume, double widest, const SceneConfig& config, double fraction) {
  return std::max(volume / (fraction * config.box.length_x * config.box.width) + widest, 2.0 * widest);
}
}  // namespace

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

WallLattice wall_lattice(const SceneConfig& config) {
  WallLattice lattice;
  const WallConfig& w = config.walls;
  const double length = config.box.length_x;
  const double r_w = 0.5 * w.sphere_diameter;
  const double span = config.box.width - 2.0 * r_w;
  lattice.per_row =
      w.per_row > 0 ? w.per_row : std::max(1, static_cast<int>(std::ceil(length / w.lattice_spacing - 1e-9)));
  lattice.rows = w.rows > 0 ? w.rows : std::max(2, static_cast<int>(std::ceil(span / w.row_spacing - 1e-9)) + 1);
  lattice.spacing_x = length / lattice.per_row;
  lattice.spacing_y = span / (lattice.rows - 1);
  lattice.sites.reserve(static_cast<std::size_t>(lattice.rows * lattice.per_row));
  for (int row = 0; row < lattice.rows; ++row) {
    const double offset = (row % 2 == 0) ? 0.25 * lattice.spacing_x : 0.75 * lattice.spacing_x;
    for (int k = 0; k < lattice.per_row; ++k)
      lattice.sites.push_back({offset + k * lattice.spacing_x, r_w + row * lattice.spacing_y, 0.0});
  }
  return lattice;
}

double lattice_nearest_distance(const WallLattice& lattice) {
  const double a = lattice.spacing_x, b = lattice.spacing_y;
  double nearest = std::hypot(0.5 * a, b);                     // neighbours in the next row
  if (lattice.per_row > 1) nearest = std::min(nearest, a);     // along a row
  if (lattice.rows > 2) nearest = std::min(nearest, 2.0 * b);  // the same x two rows on
  return nearest;
}

double lattice_hole_radius(const WallLattice& lattice, double wall_radius) {
  // The widest passage is the centre of the largest empty circle among the sites. The lattice
  // repeats over a x 2b; search one period on a grid, then refine around the best point.
  const double a = lattice.spacing_x;
  const double b = lattice.spacing_y;
  auto clearance = [&](double px, double py) {
    double nearest = 1e300;
    for (int row = -2; row <= 3; ++row) {
      const double offset = (row % 2 == 0) ? 0.0 : 0.5 * a;
      for (int k = -2; k <= 2; ++k) {
        const double dx = px - (offset + k * a);
        const double dy = py - row * b;
        nearest = std::min(nearest, dx * dx + dy * dy);
      }
    }
    return std::sqrt(nearest);
  };
  constexpr int grid = 200;
  double best = 0.0, best_x = 0.0, best_y = 0.0;
  for (int i = 0; i <= grid; ++i)
    for (int j = 0; j <= grid; ++j) {
      const double px = a * i / grid, py = 2.0 * b * j / grid;
      const double c = clearance(px, py);
      if (c > best) best = c, best_x = px, best_y = py;
    }
  for (double step = a / grid; step > 1e-9; step *= 0.5) {
    for (int i = -2; i <= 2; ++i)
      for (int j = -2; j <= 2; ++j) {
        const double px = best_x + i * step, py = best_y + j * step;
        const double c = clearance(px, py);
        if (c > best) best = c, best_x = px, best_y = py;
      }
  }
  return best - wall_radius;
}

namespace {

double species_mass_target(const SceneConfig& config, Species s) {
  const double r = config.mixture.mass_ratio;
  const double share = s == Species::large ? r / (1.0 + r) : 1.0 / (1.0 + r);
  return config.mixture.total_mass * share;
}
}  // namespace

double estimated_bed_height(const SceneConfig& config) {
  const double volume = config.mixture.total_mass * std::numbers::pi / 6.0;  // rho = 6/pi
  return volume / (0.6 * config.box.length_x * config.box.width);
}

double estimated_fill_height(const SceneConfig& config) {
  // The slabs of place_grains at the nominal volumes: one per species, or one for a mixed fill.
  const double p = config.mixture.polydispersity;
  double total = 0.0, mixed_volume = 0.0, mixed_widest = 0.0;
  for (Species s : {Species::small, Species::large}) {
    const double d = s == Species::large ? large_diameter(config) : small_diameter();
    const double volume = species_mass_target(config, s) * std::numbers::pi / 6.0;  // rho = 6/pi
    if (volume <= 0.0) continue;
    total += block_height(volume, d * (1.0 + p), config, fill_solid_fraction);
    mixed_volume += volume;
    mixed_widest = std::max(mixed_widest, d * (1.0 + p));
  }
  if (config.mixture.start == StartPattern::mixed)
    return block_height(mixed_volume, mixed_widest, config, fill_solid_fraction);
  return total;
}

GrainDraw draw_grains(const SceneConfig& config, std::mt19937_64& rng) {
  GrainDraw grains;
  const double p = config.mixture.polydispersity;
  const Species order[2] = {config.mixture.start == StartPattern::normal ? Species::small : Species::large,
                            config.mixture.start == StartPattern::normal ? Species::large : Species::small};
  for (Species s : order) {
    const double nominal = s == Species::large ? large_diameter(config) : small_diameter();
    const double target = species_mass_target(config, s);
    double mass = 0.0;
    while (true) {
      const double d = nominal * (1.0 - p + 2.0 * p * uniform01(rng));
      const double m = sphere_mass(d);
      if (mass + 0.5 * m > target) break;
      grains.diameter.push_back(d);
      grains.species.push_back(s);
      mass += m;
    }
  }
  if (config.mixture.start == StartPattern::mixed) {
    // Interleave the species evenly from bottom to top: the j-th of the N_s grains of species s
    // gets the key (j + u) / N_s, u uniform in [0, 1), and the grains go up in key order. Every
    // stretch of the order then holds each species' share to within about one grain. A plain
    // shuffle (or the former layer-by-layer grid) leaves binomial composition noise in every
    // depth slab, one standard deviation of about 0.05 in C_L per 2 d of the default bed, which
    // the creep zone never mixes away and which then reads as horizontal stripes of C_L.
    std::vector<std::pair<double, std::size_t>> key(grains.diameter.size());
    for (Species s : order) {
      std::size_t count = 0, j = 0;
      for (Species t : grains.species) count += t == s;
      for (std::size_t i = 0; i < key.size(); ++i)
        if (grains.species[i] == s) key[i] = {(static_cast<double>(j++) + uniform01(rng)) / count, i};
    }
    std::sort(key.begin(), key.end());
    GrainDraw ordered;
    for (const auto& [k, i] : key) {
      ordered.diameter.push_back(grains.diameter[i]);
      ordered.species.push_back(grains.species[i]);
    }
    grains = std::move(ordered);
  }
  if (grains.diameter.empty()) throw InputError("/dem/mixture/total_mass: too small for a single grain");
  return grains;
}

namespace {

// The grains of one start-pattern block (a pure species, or the whole mixed fill) and the slab
// they are placed in: sphere surfaces stay inside [z_low, z_high].
struct FillBlock {
  std::size_t begin = 0, end = 0;
  double z_low = 0.0, z_high = 0.0;
};

// Cell grid over the fill for the overlap search: cells at least one largest diameter wide, x
// periodic, y and z clamped at the edges.
class FillGrid {
 public:
  FillGrid(double length, double width, double z_low, double z_high, double reach) : z_low_(z_low) {
    nx_ = std::max(1, static_cast<int>(std::floor(length / reach)));
    ny_ = std::max(1, static_cast<int>(std::floor(width / reach)));
    nz_ = std::max(1, static_cast<int>(std::floor((z_high - z_low) / reach)));
    cx_ = length / nx_;
    cy_ = width / ny_;
    cz_ = (z_high - z_low) / nz_;
    head_.assign(static_cast<std::size_t>(nx_ * ny_ * nz_), -1);
  }
  // Empties the grid for grains 0..n-1.
  void clear(std::size_t n) {
    std::fill(head_.begin(), head_.end(), -1);
    next_.assign(n, -1);
  }
  void insert(std::size_t i, Vec3 p) {
    const int c = cell_of(p);
    next_[i] = head_[c];
    head_[c] = static_cast<int>(i);
  }
  void fill(const std::vector<Vec3>& p) {
    clear(p.size());
    for (std::size_t i = p.size(); i-- > 0;) insert(i, p[i]);
  }
  // Calls f(j) for every grain j in the 27 cells around p.
  template <class F>
  void for_neighbours(Vec3 p, F&& f) const {
    const int ix = clamp(static_cast<int>(std::floor(p.x / cx_)), nx_);
    const int iy = clamp(static_cast<int>(std::floor(p.y / cy_)), ny_);
    const int iz = clamp(static_cast<int>(std::floor((p.z - z_low_) / cz_)), nz_);
    for (int dz = -1; dz <= 1; ++dz) {
      const int kz = iz + dz;
      if (kz < 0 || kz >= nz_) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        const int ky = iy + dy;
        if (ky < 0 || ky >= ny_) continue;
        // Fewer than 3 cells around x: visit each once.
        for (int dx = nx_ >= 3 ? -1 : 0; dx <= (nx_ >= 3 ? 1 : nx_ - 1); ++dx) {
          const int kx = (ix + dx + nx_) % nx_;
          for (int j = head_[(kz * ny_ + ky) * nx_ + kx]; j >= 0; j = next_[j]) f(static_cast<std::size_t>(j));
        }
      }
    }
  }

 private:
  static int clamp(int i, int n) { return std::min(n - 1, std::max(0, i)); }
  int cell_of(Vec3 p) const {
    const int ix = clamp(static_cast<int>(std::floor(p.x / cx_)), nx_);
    const int iy = clamp(static_cast<int>(std::floor(p.y / cy_)), ny_);
    const int iz = clamp(static_cast<int>(std::floor((p.z - z_low_) / cz_)), nz_);
    return (iz * ny_ + iy) * nx_ + ix;
  }
  double z_low_;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  double cx_ = 0.0, cy_ = 0.0, cz_ = 0.0;
  std::vector<int> head_, next_;
};

// One slab for a mixed fill; for a sorted start one slab per species, stacked in draw order,
// so the species cannot meet before settling.
std::vector<FillBlock> fill_blocks(const SceneConfig& config, const GrainDraw& grains, double fraction) {
  const std::size_t n = grains.diameter.size();
  const bool mixed = config.mixture.start == StartPattern::mixed;
  std::vector<FillBlock> blocks;
  double z = 0.5 * config.walls.sphere_diameter + fill_gap;
  for (std::size_t begin = 0; begin < n;) {
    std::size_t end = begin;
    double volume = 0.0, widest = 0.0;
    while (end < n && (mixed || grains.species[end] == grains.species[begin])) {
      const double d = grains.diameter[end++];
      volume += std::numbers::pi / 6.0 * d * d * d;
      widest = std::max(widest, d);
    }
    const double height = block_height(volume, widest, config, fraction);
    blocks.push_back({begin, end, z, z + height});
    z += height;
    begin = end;
  }
  return blocks;
}

// Places the grains in their slabs without overlap; false if the relaxation did not converge.
bool fill_blocks_without_overlap(const SceneConfig& config, const GrainDraw& grains,
                                 const std::vector<FillBlock>& blocks, std::mt19937_64& rng,
                                 std::vector<Vec3>& positions) {
  const double length = config.box.length_x;
  const double width = config.box.width;
  const std::size_t n = grains.diameter.size();
  // Random positions inside each slab, z stratified along the draw order: grain i starts at a
  // uniform height within its share of the slab's volume, (V_<i + u v_i) / V, so the
  // bottom-to-top order of draw_grains carries over to depth as continuous random heights. Of
  // `fill_candidates` random (x, y) at that height, the one overlapping the grains already
  // placed least is kept: the relaxation below then moves grains by less than a diameter,
  // which keeps the order in depth.
  std::vector<double> radius(n), z_min(n), z_max(n);
  positions.assign(n, Vec3{});
  const double widest = *std::max_element(grains.diameter.begin(), grains.diameter.end());
  FillGrid grid(length, width, blocks.front().z_low, blocks.back().z_high, widest * (1.0 + 1e-9) + fill_margin);
  grid.clear(n);
  auto overlap_with_placed = [&](std::size_t i, Vec3 p) {
    double sum = 0.0;
    grid.for_neighbours(p, [&](std::size_t j) {
      Vec3 d = positions[j] - p;
      d.x -= length * std::round(d.x / length);
      const double gap = radius[i] + radius[j] - std::sqrt(norm2(d));
      if (gap > 0.0) sum += gap * gap;
    });
    return sum;
  };
  for (const FillBlock& block : blocks) {
    double block_volume = 0.0;
    for (std::size_t i = block.begin; i < block.end; ++i) block_volume += std::pow(grains.diameter[i], 3);
    double below = 0.0;
    for (std::size_t i = block.begin; i < block.end; ++i) {
      const double d = grains.diameter[i];
      const double share = (below + uniform01(rng) * d * d * d) / block_volume;
      below += d * d * d;
      radius[i] = 0.5 * d;
      z_min[i] = block.z_low + radius[i];
      z_max[i] = block.z_high - radius[i];
      const double z = std::clamp(block.z_low + share * (block.z_high - block.z_low), z_min[i], z_max[i]);
      const double y_room = width - 2.0 * (radius[i] + fill_margin);
      double best = 1e300;
      for (int c = 0; c < fill_candidates && best > 0.0; ++c) {
        const Vec3 p{length * uniform01(rng), radius[i] + fill_margin + y_room * uniform01(rng), z};
        const double overlap = overlap_with_placed(i, p);
        if (overlap < best) best = overlap, positions[i] = p;
      }
      grid.insert(i, positions[i]);
    }
  }

  // Then push overlapping pairs apart (Gauss-Seidel projection, half the overlap plus a margin
  // each), keeping every grain inside its slab and off the side walls, until one whole sweep
  // finds no overlap. No forces, no gravity: the moves are symmetric in z, so the fill stays
  // statistically uniform in depth. At solid fraction 0.5, far below jamming, this converges in
  // some tens of sweeps.
  auto keep_inside = [&](std::size_t i) {
    Vec3& p = positions[i];
    p.x -= length * std::floor(p.x / length);
    p.y = std::clamp(p.y, radius[i] + fill_margin, width - radius[i] - fill_margin);
    p.z = std::clamp(p.z, z_min[i], z_max[i]);
  };
  bool overlap_free = false;
  for (int sweep = 0; sweep < max_fill_sweeps && !overlap_free; ++sweep) {
    grid.fill(positions);
    overlap_free = true;
    for (std::size_t i = 0; i < n; ++i) {
      grid.for_neighbours(positions[i], [&](std::size_t j) {
        if (j <= i) return;
        Vec3 d = positions[j] - positions[i];
        d.x -= length * std::round(d.x / length);
        const double contact = radius[i] + radius[j];
        const double dist2 = norm2(d);
        if (dist2 >= contact * contact) return;
        overlap_free = false;
        double dist = std::sqrt(dist2);
        if (dist < 1e-12) {  // coincident centres: any direction separates them
          d = {uniform01(rng) - 0.5, uniform01(rng) - 0.5, uniform01(rng) - 0.5};
          dist = std::sqrt(norm2(d));
        }
        const double push = 0.5 * (contact + fill_margin - dist) / dist;
        positions[i] -= push * d;
        positions[j] += push * d;
        keep_inside(i);
        keep_inside(j);
      });
    }
  }
  return overlap_free;
}

}  // namespace

double place_grains(const SceneConfig& config, const GrainDraw& grains, std::mt19937_64& rng,
                    std::vector<Vec3>& positions) {
  // A slab too thin for its grains (a few grains of a species in a small box) may not relax:
  // such a fill is retried looser, which only changes how far the bed has to settle.
  double fraction = fill_solid_fraction;
  for (int attempt = 0; attempt < fill_attempts; ++attempt) {
    if (attempt > 0) fraction *= 0.85;
    const std::vector<FillBlock> blocks = fill_blocks(config, grains, fraction);
    if (!fill_blocks_without_overlap(config, grains, blocks, rng, positions)) continue;
    double top = blocks.front().z_low;
    for (std::size_t i = 0; i < positions.size(); ++i) top = std::max(top, positions[i].z + 0.5 * grains.diameter[i]);
    return top;
  }
  throw RunError("DEM fill: could not place " + std::to_string(grains.diameter.size()) +
                 " grains without overlap in the " + format_number(config.box.length_x, 6) + " x " +
                 format_number(config.box.width, 6) + " box, even at solid fraction " + format_number(fraction, 3) +
                 "; widen the box or change /dem/mixture");
}

void build_scene(const SceneConfig& config, std::mt19937_64& rng, ParticleState& state, LidState& lid) {
  const GrainDraw grains = draw_grains(config, rng);
  std::vector<Vec3> positions;
  const double fill_top = place_grains(config, grains, rng, positions);
  const WallLattice lattice = wall_lattice(config);
  const std::size_t n_grains = grains.diameter.size();
  const std::size_t n_wall = lattice.sites.size();
  state.n_flowing = n_grains;
  state.n_bottom = n_wall;
  state.n_top = n_wall;
  state.resize(n_grains + 2 * n_wall);
  double flowing_mass = 0.0;
  for (std::size_t i = 0; i < n_grains; ++i) {
    const double r = 0.5 * grains.diameter[i];
    const double m = sphere_mass(grains.diameter[i]);
    state.id[i] = static_cast<std::int64_t>(i);
    state.species[i] = grains.species[i];
    state.radius[i] = r;
    state.mass[i] = m;
    state.inv_mass[i] = 1.0 / m;
    state.inv_inertia[i] = 1.0 / (0.4 * m * r * r);
    state.position[i] = positions[i];
    flowing_mass += m;
  }
  const double r_w = 0.5 * config.walls.sphere_diameter;
  lid.z = fill_top + r_w + fill_gap;
  lid.velocity = 0.0;
  lid.mass = flowing_mass;
  lid.load = flowing_mass;  // g = 1
  for (std::size_t k = 0; k < 2 * n_wall; ++k) {
    const std::size_t i = n_grains + k;
    const bool top = k >= n_wall;
    state.id[i] = static_cast<std::int64_t>(i);
    state.species[i] = Species::wall;
    state.radius[i] = r_w;
    state.mass[i] = sphere_mass(config.walls.sphere_diameter);
    state.inv_mass[i] = 0.0;
    state.inv_inertia[i] = 0.0;
    state.position[i] = lattice.sites[k % n_wall];
    if (top) state.position[i].z = lid.z;
  }
}

void ParticleState::resize(std::size_t n) {
  id.resize(n);
  species.resize(n);
  radius.resize(n);
  mass.resize(n);
  inv_mass.resize(n);
  inv_inertia.resize(n);
  position.resize(n);
  velocity.resize(n);
  omega.resize(n);
  force.resize(n);
  torque.resize(n);
}

}  // namespace granseg::dem
