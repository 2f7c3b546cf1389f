#pragma once
// Export of a granseg DEM scene as a LAMMPS input deck (in.granseg) and data file
// (data.granseg), for users who outgrow one machine and for the throughput benchmark. The deck
// runs the same cell: periodic x, fix wall/gran side walls at y = 0 and y = W, the bottom lattice
// frozen and moving at U (fix freeze + fix move), the lid as one rigid body free in z only
// (fix rigid) pressed by fix addforce with the grains' weight, gravity on the grains, the same
// dt, and pair_style granular with coefficients per type pair that keep one collision time and
// one restitution for every nominal pair. The deck's header states what LAMMPS cannot match.
//
//   Simulation sim(parse_scene_config(doc.block("dem")), doc.seed());
//   sim.settle();
//   export_lammps(lammps_scene_of(sim), "lammps/", {});
//   // then: cd lammps && lmp -in in.granseg [-var steps 1000]
#include "dem/frame.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/scene_config.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granseg::dem {

class Simulation;

// Everything the export needs, copied out of a Simulation (or built by hand in tests).
struct LammpsScene {
  SceneConfig config;
  ContactConstants constants;
  Frame frame;            // grains and wall spheres; bottom spheres at cell.z_bottom, lid at z_top
  double lid_mass = 0.0;  // the rigid lid's total mass
  double lid_load = 0.0;  // downward force on the lid (the grains' weight)
  double time = 0.0;      // time of the state (shearing phase), written into the header
  std::string case_name;  // for the header
  std::string case_hash;  // hash of the resolved case, for the header
};

// The scene of `sim` as it is now (settled or freshly built).
LammpsScene lammps_scene_of(const Simulation& sim);

// Whether a wall sphere of the frame belongs to the bottom lattice (else to the lid).
bool is_bottom_wall_sphere(const Frame& frame, std::size_t i);

// pair_coeff values of one type pair: normal hooke k_n with mass_velocity damping eta_n0
// (eta_n = eta_n0 m_eff), tangential linear_history k_t, x_gamma_t (eta_t = x_gamma_t eta_n), mu.
struct LammpsPairCoefficients {
  int type_i = 0;
  int type_j = 0;
  double nominal_mass_i = 0.0;  // nominal masses the stiffness is sized for
  double nominal_mass_j = 0.0;  // (0: a frozen wall sphere, infinitely massive)
  double kn = 0.0;
  double eta_n0 = 0.0;
  double kt = 0.0;
  double x_gamma_t = 0.0;
  double mu = 0.0;
  // Effective mass of the nominal pair, m_i m_j / (m_i + m_j) (= m_i against a wall sphere).
  double nominal_effective_mass() const;
};

// Grain-grain and grain-wall-sphere pairs (small-small, small-large, large-large, small-wall,
// large-wall, wall-wall), the stiffness sized for each pair's nominal effective mass.
std::vector<LammpsPairCoefficients> lammps_pair_coefficients(const SceneConfig& config,
                                                             const ContactConstants& constants,
                                                             const LammpsTypeMap& types = {});
// The side-wall coefficients for one grain type (fix wall/gran acts on one group, m_eff = m_i).
LammpsPairCoefficients lammps_side_wall_coefficients(const SceneConfig& config, const ContactConstants& constants,
                                                     Species species, const LammpsTypeMap& types = {});

// Collision time and restitution LAMMPS gives a linear spring-dashpot pair of stiffness kn,
// mass_velocity damping eta_n0 and effective mass m_eff (pi / omega_damped, exp(-eta t_c / 2)).
double lammps_collision_time(double kn, double eta_n0, double effective_mass);
double lammps_restitution(double kn, double eta_n0, double effective_mass);

struct LammpsExportOptions {
  LammpsTypeMap types;
  // Steps of the run in the deck; 0 = the case's run length (`-var steps N` overrides it).
  std::int64_t run_steps = 0;
  std::int64_t thermo_every = 1000;
  // A `dump custom` every this many steps into dump.granseg (0 = none).
  std::int64_t dump_every = 0;
};

// The two files as text (the deck refers to the data file by the name data.granseg).
std::string lammps_data_file(const LammpsScene& scene, const LammpsExportOptions& options);
std::string lammps_input_deck(const LammpsScene& scene, const LammpsExportOptions& options);

struct LammpsExportResult {
  std::filesystem::path input;
  std::filesystem::path data;
  std::int64_t atoms = 0;
  std::int64_t run_steps = 0;
};

// Writes folder/in.granseg and folder/data.granseg (the folder is created if missing; each file
// is written under a temporary name and moved into place, so a failure leaves no partial file).
LammpsExportResult export_lammps(const LammpsScene& scene, const std::filesystem::path& folder,
                                 const LammpsExportOptions& options);

}  // namespace granseg::dem
