#pragma once
// The dynamic state of a DEM scene in contiguous arrays, one entry per sphere. Flowing grains
// occupy [0, n_flowing); the frozen spheres of the bottom lattice follow, then those of the top
// lattice (the lid). Only the grains are ever re-ordered (spatial sorting), so wall ranges are
// fixed. Wall spheres have inverse mass and inverse inertia 0, which makes m_eff = m_grain in
// every grain-wall contact without a branch.
#include "dem/frame.hpp"
#include "dem/vec3.hpp"

#include <cstdint>
#include <vector>

namespace granseg::dem {

struct ParticleState {
  std::size_t n_flowing = 0;
  std::size_t n_bottom = 0;
  std::size_t n_top = 0;

  std::vector<std::int64_t> id;  // stable across sorting: grains 0..n_flowing-1, then walls
  std::vector<Species> species;
  std::vector<double> radius;
  std::vector<double> mass;         // wall spheres: the mass of their volume (for reports)
  std::vector<double> inv_mass;     // 0 for wall spheres
  std::vector<double> inv_inertia;  // 1 / (2/5 m r^2); 0 for wall spheres
  std::vector<Vec3> position;       // x may leave [0, L) between neighbour-list rebuilds
  std::vector<Vec3> velocity;
  std::vector<Vec3> omega;
  std::vector<Vec3> force;
  std::vector<Vec3> torque;

  std::size_t size() const { return id.size(); }
  std::size_t bottom_begin() const { return n_flowing; }
  std::size_t top_begin() const { return n_flowing + n_bottom; }
  void resize(std::size_t n);
};

// The lid: the top lattice moves as one rigid body along z only.
struct LidState {
  double z = 0.0;              // height of its sphere centres
  double velocity = 0.0;       // dz/dt
  double mass = 0.0;           // chosen equal to the flowing mass (see simulation.hpp)
  double load = 0.0;           // downward force, the total weight of the grains
  double contact_force = 0.0;  // z force of the grains on the lid at the last force evaluation
};

}  // namespace granseg::dem
