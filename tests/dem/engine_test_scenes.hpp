#pragma once
// Small scenes shared by the engine tests.
#include "common/json_input.hpp"
#include "dem/scene_config.hpp"
#include "dem/simulation.hpp"

namespace granseg::dem::testing {

// A scene config from a `dem` block given as JSON (defaults for everything not given).
inline SceneConfig config_from(const Json& dem_block) {
  Json resolved;
  const JsonReader reader(dem_block, "/dem", resolved);
  SceneConfig config = parse_scene_config(reader);
  reader.finish();
  return config;
}

// An isolated pair or few grains: no side walls, no gravity.
inline SceneConfig free_space_config(const Json& contact = Json::object()) {
  SceneConfig config = config_from(Json{{"contact", contact}});
  config.side_walls = false;
  config.gravity = false;
  config.threads = 1;
  return config;
}

inline double kinetic_energy(const Simulation& sim) {
  const auto& s = sim.state();
  double e = 0.0;
  for (std::size_t i = 0; i < s.n_flowing; ++i) {
    e += 0.5 * s.mass[i] * norm2(s.velocity[i]);
    e += 0.5 / s.inv_inertia[i] * norm2(s.omega[i]);
  }
  return e;
}

}  // namespace granseg::dem::testing
