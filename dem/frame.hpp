#pragma once
// The particle-trajectory interface: one snapshot of particles, whatever produced it (granseg's
// own DEM, a granseg HDF5 file, a LAMMPS dump). Coarse-graining and every observable read only
// this, so live DEM output and calibration from stored data run the same code.
#include <cstdint>
#include <vector>

namespace granseg::dem {

// Species codes used in every file granseg writes (LAMMPS types are mapped onto these).
enum class Species : std::int32_t { small = 0, large = 1, wall = 2 };

// The cell the snapshot lives in: periodic in x over [0, length_x), walls at y = 0 and y = width;
// z from the bottom wall's sphere centres (z_bottom) to the top wall's (z_top).
struct CellGeometry {
  double length_x = 0.0;
  double width = 0.0;
  double z_bottom = 0.0;
  double z_top = 0.0;
  double wall_velocity = 0.0;  // bottom wall speed U along x
};

// Partner codes of the flat side walls in ContactRecord::j (a particle is j >= 0).
constexpr std::int32_t side_wall_y0 = -1;  // the wall y = 0
constexpr std::int32_t side_wall_yW = -2;  // the wall y = width
inline bool is_side_wall(std::int32_t j) { return j == side_wall_y0 || j == side_wall_yW; }

// One contact, for contact stresses and coordination numbers. Force on i from j. With a particle
// j: branch vector from the centre of i to the centre of j (periodic image resolved). With a side
// wall (j = side_wall_y0 or side_wall_yW): branch vector from the centre of i to the contact
// point on the wall plane, (0, -y_i, 0) or (0, W - y_i, 0); the wall is not material, so such a
// contact belongs to grain i alone (one in its coordination number, the boundary term of the
// stress).
struct ContactRecord {
  std::int32_t i = 0;
  std::int32_t j = 0;
  double fx = 0.0, fy = 0.0, fz = 0.0;
  double bx = 0.0, by = 0.0, bz = 0.0;
};

// Structure of arrays, one entry per particle, flowing and wall particles alike (species says
// which). Angular velocity and contacts may be empty when the source does not provide them.
struct Frame {
  double time = 0.0;
  std::int64_t step = 0;
  CellGeometry cell;
  std::vector<std::int64_t> id;
  std::vector<Species> species;
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<double> x, y, z;
  std::vector<double> vx, vy, vz;
  std::vector<double> wx, wy, wz;
  std::vector<ContactRecord> contacts;

  std::size_t size() const { return id.size(); }
  bool has_angular_velocity() const { return wx.size() == id.size() && !id.empty(); }
  bool has_contacts() const { return !contacts.empty(); }
  void resize(std::size_t n) {
    id.resize(n);
    species.resize(n);
    radius.resize(n);
    mass.resize(n);
    x.resize(n);
    y.resize(n);
    z.resize(n);
    vx.resize(n);
    vy.resize(n);
    vz.resize(n);
  }
};

}  // namespace granseg::dem
