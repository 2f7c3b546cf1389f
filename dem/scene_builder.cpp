#include "dem/scene_builder.hpp"

#include "common/errors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace granseg::dem {

namespace {
constexpr double fill_clearance = 1.02;  // grid spacing over the largest diameter of a layer
constexpr double fill_gap = 0.01;        // between the fill and the wall spheres
}  // namespace

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

WallLattice wall_lattice(const SceneConfig& config) {
  WallLattice lattice;
  const WallConfig& w = config.walls;
  const double length = config.box.length_x;
  const double r_w = 0.5 * w.sphere_diameter;
  const double span = config.box.width - 2.0 * r_w;
  lattice.per_row = w.per_row > 0 ? w.per_row
                                  : std::max(1, static_cast<int>(std::ceil(length / w.lattice_spacing - 1e-9)));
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
double mean_cube(double p) { return 1.0 + p * p; }  // E[u^3], u uniform in [1-p, 1+p]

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
  const double p = config.mixture.polydispersity;
  double volume = 0.0;
  for (Species s : {Species::small, Species::large}) {
    const double d = s == Species::large ? large_diameter(config) : small_diameter();
    const double count = species_mass_target(config, s) / (sphere_mass(d) * mean_cube(p));
    const double cell = fill_clearance * d * (1.0 + p);
    volume += count * cell * cell * cell;
  }
  return volume / (config.box.length_x * config.box.width) * 1.3;  // whole cells per layer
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
    for (std::size_t i = grains.diameter.size(); i > 1; --i) {
      const auto k = static_cast<std::size_t>(uniform01(rng) * static_cast<double>(i));
      std::swap(grains.diameter[i - 1], grains.diameter[k]);
      std::swap(grains.species[i - 1], grains.species[k]);
    }
  }
  if (grains.diameter.empty()) throw InputError("/dem/mixture/total_mass: too small for a single grain");
  return grains;
}

double place_grains(const SceneConfig& config, const GrainDraw& grains, std::mt19937_64& rng,
                    std::vector<Vec3>& positions) {
  const double length = config.box.length_x;
  const double width = config.box.width;
  const std::size_t n = grains.diameter.size();
  positions.assign(n, Vec3{});
  double layer_floor = 0.5 * config.walls.sphere_diameter + fill_gap;  // lowest point of the layer
  std::size_t next = 0;
  double top = layer_floor;
  const bool mixed = config.mixture.start == StartPattern::mixed;
  while (next < n) {
    // Sorted starts begin a new layer where the species changes, so the layers stay pure.
    std::size_t run_end = next;
    while (run_end < n && (mixed || grains.species[run_end] == grains.species[next])) ++run_end;
    double spacing = fill_clearance * grains.diameter[next];
    int nx = 0, ny = 0;
    for (int pass = 0; pass < 3; ++pass) {
      nx = static_cast<int>(std::floor(length / spacing));
      ny = static_cast<int>(std::floor(width / spacing));
      const std::size_t end = std::min(run_end, next + static_cast<std::size_t>(nx * ny));
      const double widest = *std::max_element(grains.diameter.begin() + next, grains.diameter.begin() + end);
      spacing = std::max(spacing, fill_clearance * widest);
    }
    nx = static_cast<int>(std::floor(length / spacing));
    ny = static_cast<int>(std::floor(width / spacing));
    const double cell_x = length / nx;
    const double cell_y = width / ny;
    const double centre_z = layer_floor + 0.5 * spacing;
    for (int k = 0; k < nx * ny && next < run_end; ++k, ++next) {
      const int ix = k % nx;
      const int iy = k / nx;
      const double d = grains.diameter[next];
      auto jitter = [&](double room) { return (uniform01(rng) - 0.5) * std::max(0.0, room - d); };
      positions[next] = {(ix + 0.5) * cell_x + jitter(cell_x), (iy + 0.5) * cell_y + jitter(cell_y),
                         centre_z + jitter(spacing)};
      top = std::max(top, positions[next].z + 0.5 * d);
    }
    layer_floor += spacing;
  }
  return top;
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
