#pragma once
// Geometry of the scene: the rough wall lattices and the initial, overlap-free fill.
#include "dem/particle_state.hpp"
#include "dem/scene_config.hpp"
#include "dem/vec3.hpp"

#include <random>
#include <vector>

namespace granseg::dem {

// The triangular lattice of wall spheres (bottom and top use the same one): per_row spheres per
// row along x with spacing a = L / per_row (x stays periodic), rows spread evenly from y = r_w
// to y = W - r_w (the outer rows touch the side walls, leaving no gap), odd rows shifted by
// a / 2. Counts from /dem/walls (per_row, rows, or the target spacings; see WallConfig).
struct WallLattice {
  int per_row = 0;
  int rows = 0;
  double spacing_x = 0.0;
  double spacing_y = 0.0;
  std::vector<Vec3> sites;  // z = 0
};
WallLattice wall_lattice(const SceneConfig& config);

// Closest distance between two sphere centres of the lattice (must be at least a diameter).
double lattice_nearest_distance(const WallLattice& lattice);

// Radius of the largest sphere that passes through the lattice plane: the empty circle at the
// circumcentre of a lattice triangle, minus the wall radius.
double lattice_hole_radius(const WallLattice& lattice, double wall_radius);

// Grain diameters drawn until each species reaches its mass share, ordered bottom to top by
// the start pattern: one species after the other for inverse and normal starts; for a mixed
// start the species interleaved evenly (every stretch of the order holds each species' share
// to within about one grain, so the fill has no composition noise in depth beyond that).
struct GrainDraw {
  std::vector<double> diameter;
  std::vector<Species> species;
};
GrainDraw draw_grains(const SceneConfig& config, std::mt19937_64& rng);

// Places the grains without overlap at continuous random positions, at solid fraction 0.5
// (looser only if a thin slab cannot hold its grains): one slab above the bottom lattice for a
// mixed start, one slab per species stacked in draw order for a sorted one. Heights follow the
// draw order (stratified by volume), x and y are uniform, and overlaps are then relaxed away by
// pushing pairs apart, which no gravity or force biases in z. Returns the height of the
// topmost grain surface. Throws RunError if no overlap-free fill is found.
double place_grains(const SceneConfig& config, const GrainDraw& grains, std::mt19937_64& rng,
                    std::vector<Vec3>& positions);

// Estimated height of the settled bed (solid fraction 0.6), for checks and cases.
double estimated_bed_height(const SceneConfig& config);
// Estimated height of the initial fill (the slabs of place_grains at the nominal volumes).
double estimated_fill_height(const SceneConfig& config);

// Uniform number in [0, 1) from the top 53 bits: the same on every standard library.
double uniform01(std::mt19937_64& rng);

// The whole initial state: grains, bottom lattice at z = 0, lid above the fill.
void build_scene(const SceneConfig& config, std::mt19937_64& rng, ParticleState& state, LidState& lid);

}  // namespace granseg::dem
