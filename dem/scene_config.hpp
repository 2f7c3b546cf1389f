#pragma once
// The physics of a DEM scene, read from the case file's `dem` block. Every value defaults to the
// seed paper's set-up (docs/dem.md, section 1). Dimensionless units: d_S = 1, m(d=1) = 1
// (rho = 6/pi), g = 1, time sqrt(d_S/g).
//
// Keys read here (the observables/output keys of the same block are read by their owners, and
// the caller runs finish() on the block after everyone has read their keys):
//   "box":      {"length_x": 20, "width": 11.25, "max_fill_height": 400}
//   "mixture":  {"size_ratio": 1.5, "mass_ratio": 1, "total_mass": 6000, "polydispersity": 0.1,
//                "start": "inverse" | "mixed" | "normal"}
//   "walls":    {"velocity": 2, "sphere_diameter": 1, "wall_friction": 0.3,
//                "lattice_spacing": 20/9, "row_spacing": 10.25/18   (targets, see WallConfig)
//                or "per_row": 9, "rows": 19                       (explicit counts)}
//   "contact":  {"normal": "hooke", "damping": "viscoelastic" (one value each), "tangential":
//                "linear_history" | "frictionless",
//                "stiffness": 1e5  (k_n^SS / (P d_S)), "restitution": 0.7,
//                "stiffness_ratio": 2/7 (k_t/k_n), "tangential_damping_ratio": 0.5 (gamma_t/gamma_n),
//                "friction": 0.5, "dt_fraction": 0.01 (dt / t_c), "skin": 0.1}
//   "settle":   {"damping": 0.5, "speed_tolerance": 0.02, "min_time": 2, "max_time": 100}
//   "run":      {"shear_displacement": 400} or {"time": 200}; "until_steady": true stops the run once
//               it is steady (then the length is the maximum), judged every "steady_check": 50 d_S
//   "stability": {"overlap_warning": 0.05, "overlap_abort": 0.25}  (of the smaller diameter, see StabilityConfig)
//   "threads":  0 (0 = OpenMP default)
#include "common/json_input.hpp"

#include <cstdint>
#include <string>

namespace granseg::dem {

enum class StartPattern { inverse, mixed, normal };

struct BoxConfig {
  double length_x = 20.0;          // periodic
  double width = 11.25;            // side walls at y = 0 and y = width
  double max_fill_height = 400.0;  // the loose initial fill must fit below this
};

struct MixtureConfig {
  double size_ratio = 1.5;      // R = d_L / d_S
  double mass_ratio = 1.0;      // M_L / M_S
  double total_mass = 6000.0;   // flowing mass, in m(d=1)
  double polydispersity = 0.1;  // diameters uniform in [(1-p) d_i, (1+p) d_i]
  StartPattern start = StartPattern::inverse;
};

struct WallConfig {
  double velocity = 2.0;         // bottom speed U along x
  double sphere_diameter = 1.0;  // the frozen lattice spheres of bottom and top
  double wall_friction = 0.3;    // mu_pw at the flat side walls
  // The rough walls' triangular lattice: rows along x of `per_row` spheres (spacing L / per_row),
  // `rows` rows spread evenly across the width, the outer ones touching the side walls, odd
  // rows shifted by half a spacing. Counts are given directly, or derived from target spacings:
  // per_row = ceil(L / lattice_spacing), rows = ceil((W - d_w) / row_spacing) + 1 (at most the
  // target). The defaults give the seed paper's 171 spheres per wall on L = 20, W = 11.25:
  // 9 x 19, about 2 d apart along the rows (the paper's "slightly smaller than 2d"; 9 per
  // row is the count that gives 171), nearest neighbours 1.14-1.25 d apart.
  double lattice_spacing = 20.0 / 9.0;  // target spacing along x within a row
  double row_spacing = 10.25 / 18.0;    // target spacing between rows, across the width
  int per_row = 0;                      // 0: from lattice_spacing
  int rows = 0;                         // 0: from row_spacing
};

struct ContactConfig {
  std::string tangential = "linear_history";
  double stiffness = 1e5;                 // k_n^SS / (P d_S), P = bottom pressure (load + weight) / area
  double restitution = 0.7;               // e_n, for every pair type and the side walls
  double stiffness_ratio = 2.0 / 7.0;     // k_t / k_n
  double tangential_damping_ratio = 0.5;  // gamma_t / gamma_n (LAMMPS' default)
  double friction = 0.5;                  // mu_pp, also sphere-wall-sphere contacts
  double dt_fraction = 0.01;              // dt / t_c
  double skin = 0.1;                      // Verlet skin, in d_S
};

struct SettleConfig {
  double damping = 0.5;  // mass-proportional: a = -damping * v for every body alike
  double speed_tolerance =
      0.02;  // settled when the grains' RMS speed and the lid speed stay below this (dem/settling.cpp)
  double min_time = 2.0;
  double max_time = 100.0;
};

// When an overlap is worth a warning and when it means the run is unstable. Neither changes the
// physics of a step, so a resumed run may set them anew. Why an abort level far above the
// warning level: at the speeds of the shear cell (U = 2, granular temperature well below U^2) a
// binary collision at k_n/(P d) = 1e3 compresses a contact by about 1 % of d, and force chains
// under the lid's load by a few %; a single pair crossing 5 % once in a long run is a marginal
// event, not an instability (issue 15). An unstable integration (dt too large for the contact
// stiffness) grows its overlaps by orders of magnitude within a few collision times, through 25 %
// into non-finite values, so the abort level catches it within those few collision times.
struct StabilityConfig {
  double overlap_warning = 0.05;  // logged and counted (/observables/scalars/overlap_warning_steps)
  double overlap_abort = 0.25;    // ends the run (RunError naming step, pair and dt_fraction)
};

struct RunLength {
  bool as_shear_displacement = true;
  double value = 400.0;  // dx = U t in d_S, or t in sqrt(d_S/g); with until_steady the maximum
  // Stop once the run is steady by its own series (dem/steady_monitor.hpp), judged every
  // steady_check of shear displacement (d_S); needs scalars and C_L profiles in the output.
  bool until_steady = false;
  double steady_check = 50.0;
};

struct SceneConfig {
  BoxConfig box;
  MixtureConfig mixture;
  WallConfig walls;
  ContactConfig contact;
  SettleConfig settle;
  RunLength run;
  StabilityConfig stability;
  int threads = 0;
  // Not case keys: switches for the isolated scenes of tests (Simulation::from_grains).
  bool side_walls = true;
  bool gravity = true;
};

// Reads the physics keys of the `dem` block (see above) and checks them, including the
// cross-checks that need the whole scene (box large enough for the mass, wall lattice tight
// enough that no flowing sphere can pass, dt below the collision time). Does not call finish().
SceneConfig parse_scene_config(const JsonReader& dem);

// Contact constants derived from the physical inputs. Every pair (grain-grain, grain-wall
// sphere, grain-side wall) has k_n = kappa * m_eff and gamma_n = gamma * m_eff, so one
// collision time t_c = pi / sqrt(kappa - gamma^2/4) and one restitution e_n = exp(-gamma t_c/2).
struct ContactConstants {
  double pressure = 0.0;  // P at the bottom, (load + weight) / (L W)
  double kappa = 0.0;     // k_n / m_eff
  double gamma = 0.0;     // gamma_n / m_eff
  double kappa_t = 0.0;   // k_t / m_eff
  double gamma_t = 0.0;   // gamma_t / m_eff
  double collision_time = 0.0;
  double dt = 0.0;
};
ContactConstants derive_contact_constants(const SceneConfig& config);

// Nominal species properties (diameter and mass of the mean particle of each species).
double small_diameter();  // 1
double large_diameter(const SceneConfig& config);
double sphere_mass(double diameter);  // m = d^3 (rho = 6/pi)

}  // namespace granseg::dem
