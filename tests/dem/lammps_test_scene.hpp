#pragma once
// The scenes of the LAMMPS export tests (test_lammps_export.cpp, test_lammps_run.cpp): a small
// shear cell and the fill the scene builder makes of it, as the export sees it before settling.
#include "dem/lammps_export.hpp"
#include "dem/scene_builder.hpp"
#include "dem/scene_config.hpp"

#include <cmath>
#include <random>

namespace granseg::dem::lammps_test {

inline SceneConfig small_config(double size_ratio = 1.5, double restitution = 0.7) {
  Json dem = {{"box", {{"length_x", 8.0}, {"width", 6.0}}},
              {"mixture", {{"size_ratio", size_ratio}, {"mass_ratio", 1.0}, {"total_mass", 320.0}}},
              {"contact", {{"stiffness", 1e3}, {"restitution", restitution}, {"dt_fraction", 0.02}}}};
  Json resolved = Json::object();
  return parse_scene_config(granseg::JsonReader(dem, "/dem", resolved));
}

// A scene straight from the builder (the fill before settling), as the export sees it.
inline LammpsScene built_scene(const SceneConfig& config, unsigned seed = 7) {
  std::mt19937_64 rng(seed);
  ParticleState state;
  LidState lid;
  build_scene(config, rng, state, lid);
  LammpsScene scene;
  scene.config = config;
  scene.constants = derive_contact_constants(config);
  scene.lid_mass = lid.mass;
  scene.lid_load = lid.load;
  scene.case_name = "export-test";
  Frame& f = scene.frame;
  f.cell = {config.box.length_x, config.box.width, 0.0, lid.z, config.walls.velocity};
  f.resize(state.size());
  for (std::size_t i = 0; i < state.size(); ++i) {
    f.id[i] = state.id[i];
    f.species[i] = state.species[i];
    f.radius[i] = state.radius[i];
    f.mass[i] = state.mass[i];
    f.x[i] = std::fmod(state.position[i].x + config.box.length_x, config.box.length_x);
    f.y[i] = state.position[i].y;
    f.z[i] = state.position[i].z;
    f.vx[i] = state.velocity[i].x;
    f.vy[i] = state.velocity[i].y;
    f.vz[i] = state.velocity[i].z;
  }
  return scene;
}

}  // namespace granseg::dem::lammps_test
