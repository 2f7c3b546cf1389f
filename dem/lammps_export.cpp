#include "dem/lammps_export.hpp"

#include "common/atomic_output.hpp"
#include "common/errors.hpp"
#include "common/provenance.hpp"
#include "dem/simulation.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>

namespace granseg::dem {

namespace {

// Shortest round-trip text of a double: the deck carries the exact constants granseg uses.
std::string num(double value) {
  if (!std::isfinite(value)) throw RunError("LAMMPS export: non-finite value in the scene");
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

// Six significant digits, for the human-readable header.
std::string short_num(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 6);
  return std::string(buffer, result.ptr);
}

std::string fixed3(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, 3);
  return std::string(buffer, result.ptr);
}

double effective_mass(double mi, double mj) {
  if (mi == 0.0) return mj;  // 0 marks a frozen, infinitely massive wall sphere
  if (mj == 0.0) return mi;
  return mi * mj / (mi + mj);
}

double sphere_volume(double diameter) { return std::numbers::pi / 6.0 * diameter * diameter * diameter; }

LammpsPairCoefficients coefficients_for(const SceneConfig& config, const ContactConstants& constants, int ti, int tj,
                                        double mi, double mj, double mu) {
  LammpsPairCoefficients c;
  c.type_i = std::min(ti, tj);
  c.type_j = std::max(ti, tj);
  c.nominal_mass_i = ti <= tj ? mi : mj;
  c.nominal_mass_j = ti <= tj ? mj : mi;
  const double meff = effective_mass(mi, mj);
  c.kn = constants.kappa * meff;
  c.eta_n0 = constants.gamma;
  c.kt = constants.kappa_t * meff;
  c.x_gamma_t = config.contact.tangential_damping_ratio;
  c.mu = config.contact.tangential == "frictionless" ? 0.0 : mu;
  return c;
}

// LAMMPS ids are positive: granseg id k is LAMMPS id k + 1.
std::int64_t lammps_id(const Frame& frame, std::size_t i) { return frame.id[i] + 1; }

// "a:b c d:e" ranges of sorted ids, for the `group ... id` command.
std::string id_ranges(std::vector<std::int64_t> ids) {
  std::sort(ids.begin(), ids.end());
  std::string text;
  for (std::size_t k = 0; k < ids.size();) {
    std::size_t end = k;
    while (end + 1 < ids.size() && ids[end + 1] == ids[end] + 1) ++end;
    if (!text.empty()) text += ' ';
    text += std::to_string(ids[k]);
    if (end > k) text += ':' + std::to_string(ids[end]);
    k = end + 1;
  }
  return text;
}

std::vector<std::int64_t> ids_where(const Frame& frame, bool bottom) {
  std::vector<std::int64_t> ids;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (frame.species[i] == Species::wall && is_bottom_wall_sphere(frame, i) == bottom) {
      ids.push_back(lammps_id(frame, i));
    }
  }
  return ids;
}

std::int64_t default_run_steps(const LammpsScene& scene) {
  const RunLength& run = scene.config.run;
  const double end_time = run.as_shear_displacement ? run.value / scene.config.walls.velocity : run.value;
  return static_cast<std::int64_t>(std::ceil(end_time / scene.constants.dt - 1e-9));
}

// Extremes of the collision time and restitution LAMMPS gives the real (polydisperse) pairs,
// whose stiffness is sized for the nominal masses.
struct Spread {
  double t_lo = std::numeric_limits<double>::infinity(), t_hi = 0.0;
  double e_lo = std::numeric_limits<double>::infinity(), e_hi = 0.0;
  void add(double kn, double eta, double meff) {
    const double t = lammps_collision_time(kn, eta, meff);
    const double e = lammps_restitution(kn, eta, meff);
    t_lo = std::min(t_lo, t);
    t_hi = std::max(t_hi, t);
    e_lo = std::min(e_lo, e);
    e_hi = std::max(e_hi, e);
  }
};

Spread polydispersity_spread(const LammpsScene& scene, const LammpsExportOptions& options) {
  double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  double hi[2] = {0.0, 0.0};
  const Frame& f = scene.frame;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.species[i] == Species::wall) continue;
    const int k = f.species[i] == Species::large ? 1 : 0;
    lo[k] = std::min(lo[k], f.mass[i]);
    hi[k] = std::max(hi[k], f.mass[i]);
  }
  Spread spread;
  const auto type_index = [&](int type) {
    return type == options.types.large ? 1 : (type == options.types.small ? 0 : -1);
  };
  for (const auto& c : lammps_pair_coefficients(scene.config, scene.constants, options.types)) {
    const int a = type_index(c.type_i), b = type_index(c.type_j);
    if (a < 0 && b < 0) continue;
    for (double mi : {a < 0 ? 0.0 : lo[a], a < 0 ? 0.0 : hi[a]}) {
      for (double mj : {b < 0 ? 0.0 : lo[b], b < 0 ? 0.0 : hi[b]}) {
        if (std::isfinite(mi) && std::isfinite(mj) && mi + mj > 0.0) spread.add(c.kn, c.eta_n0, effective_mass(mi, mj));
      }
    }
  }
  return spread;
}

std::string pair_coeff_arguments(const LammpsPairCoefficients& c) {
  return "hooke " + num(c.kn) + " " + num(c.eta_n0) + " tangential linear_history " + num(c.kt) + " " +
         num(c.x_gamma_t) + " " + num(c.mu) + " damping mass_velocity";
}

}  // namespace

bool is_bottom_wall_sphere(const Frame& frame, std::size_t i) {
  return frame.species[i] == Species::wall &&
         std::abs(frame.z[i] - frame.cell.z_bottom) <= std::abs(frame.z[i] - frame.cell.z_top);
}

LammpsScene lammps_scene_of(const Simulation& sim) {
  LammpsScene scene;
  scene.config = sim.config();
  scene.constants = sim.constants();
  sim.fill_frame(scene.frame, false);
  scene.lid_mass = sim.lid().mass;
  scene.lid_load = sim.lid().load;
  scene.time = sim.time();
  return scene;
}

double LammpsPairCoefficients::nominal_effective_mass() const { return effective_mass(nominal_mass_i, nominal_mass_j); }

std::vector<LammpsPairCoefficients> lammps_pair_coefficients(const SceneConfig& config,
                                                             const ContactConstants& constants,
                                                             const LammpsTypeMap& types) {
  const double m_small = sphere_mass(small_diameter());
  const double m_large = sphere_mass(large_diameter(config));
  const double mu = config.contact.friction;
  const int s = types.small, l = types.large, w = types.wall;
  const double m_wall = sphere_mass(config.walls.sphere_diameter);
  return {
      coefficients_for(config, constants, s, s, m_small, m_small, mu),
      coefficients_for(config, constants, s, l, m_small, m_large, mu),
      coefficients_for(config, constants, l, l, m_large, m_large, mu),
      coefficients_for(config, constants, s, w, m_small, 0.0, mu),
      coefficients_for(config, constants, l, w, m_large, 0.0, mu),
      // Wall spheres never touch each other (the pair is excluded); LAMMPS still wants values.
      coefficients_for(config, constants, w, w, m_wall, m_wall, mu),
  };
}

LammpsPairCoefficients lammps_side_wall_coefficients(const SceneConfig& config, const ContactConstants& constants,
                                                     Species species, const LammpsTypeMap& types) {
  if (species == Species::wall) throw RunError("LAMMPS export: side walls act on grains only");
  const double mass = sphere_mass(species == Species::large ? large_diameter(config) : small_diameter());
  return coefficients_for(config, constants, types.type_of(species), types.type_of(species), mass, 0.0,
                          config.walls.wall_friction);
}

double lammps_collision_time(double kn, double eta_n0, double effective_mass) {
  const double omega2 = kn / effective_mass - 0.25 * eta_n0 * eta_n0;
  if (!(omega2 > 0.0)) return std::numeric_limits<double>::infinity();  // overdamped: no rebound
  return std::numbers::pi / std::sqrt(omega2);
}

double lammps_restitution(double kn, double eta_n0, double effective_mass) {
  const double t = lammps_collision_time(kn, eta_n0, effective_mass);
  return std::isfinite(t) ? std::exp(-0.5 * eta_n0 * t) : 0.0;
}

std::string lammps_data_file(const LammpsScene& scene, const LammpsExportOptions& options) {
  const Frame& f = scene.frame;
  const std::size_t n_top = ids_where(f, false).size();
  if (n_top == 0) throw RunError("LAMMPS export: the scene has no lid spheres");
  double zlo = f.cell.z_bottom, zhi = f.cell.z_top;
  for (std::size_t i = 0; i < f.size(); ++i) {
    zlo = std::min(zlo, f.z[i] - f.radius[i]);
    zhi = std::max(zhi, f.z[i] + f.radius[i]);
  }
  // Head room: the upper z boundary is shrink-wrapped (fm), the lower one is fixed below the
  // bottom lattice.
  zlo -= 0.1 * small_diameter();
  zhi += 1.0 * small_diameter();
  const double lid_atom_mass = scene.lid_mass / static_cast<double>(n_top);

  std::string text = "LAMMPS data file: granseg scene";
  if (!scene.case_name.empty()) text += " '" + scene.case_name + "'";
  text += " at t = " + num(scene.time) + " (granseg id k is LAMMPS id k+1)\n\n";
  text += std::to_string(f.size()) + " atoms\n3 atom types\n\n";
  text += "0 " + num(f.cell.length_x) + " xlo xhi\n";
  text += "0 " + num(f.cell.width) + " ylo yhi\n";
  text += num(zlo) + " " + num(zhi) + " zlo zhi\n\n";
  text += "Atoms # sphere\n\n";
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double diameter = 2.0 * f.radius[i];
    double mass = f.mass[i];
    if (f.species[i] == Species::wall) {
      // The lid's spheres share the lid's mass (fix rigid sums them); the frozen bottom's
      // masses are never used (fix freeze makes pair granular treat them as infinite).
      mass = is_bottom_wall_sphere(f, i) ? sphere_mass(diameter) : lid_atom_mass;
    }
    text += std::to_string(lammps_id(f, i)) + " " + std::to_string(options.types.type_of(f.species[i])) + " " +
            num(diameter) + " " + num(mass / sphere_volume(diameter)) + " " + num(f.x[i]) + " " + num(f.y[i]) + " " +
            num(f.z[i]) + "\n";
  }
  text += "\nVelocities\n\n";
  const bool spin = f.has_angular_velocity();
  for (std::size_t i = 0; i < f.size(); ++i) {
    text += std::to_string(lammps_id(f, i)) + " " + num(f.vx[i]) + " " + num(f.vy[i]) + " " + num(f.vz[i]) + " " +
            (spin ? num(f.wx[i]) + " " + num(f.wy[i]) + " " + num(f.wz[i]) : std::string("0 0 0")) + "\n";
  }
  return text;
}

std::string lammps_input_deck(const LammpsScene& scene, const LammpsExportOptions& options) {
  const Frame& f = scene.frame;
  const SceneConfig& config = scene.config;
  const ContactConstants& k = scene.constants;
  const auto bottom_ids = ids_where(f, true);
  const auto top_ids = ids_where(f, false);
  if (bottom_ids.empty() || top_ids.empty()) throw RunError("LAMMPS export: the scene lacks a wall lattice");
  std::size_t counts[2] = {0, 0};
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f.species[i] != Species::wall) ++counts[f.species[i] == Species::large ? 1 : 0];
  }
  const std::int64_t steps = options.run_steps > 0 ? options.run_steps : default_run_steps(scene);
  const Spread spread = polydispersity_spread(scene, options);
  const double max_grain_mass = sphere_mass(large_diameter(config) * (1.0 + config.mixture.polydispersity));

  std::string d;
  d += "# LAMMPS input deck written by granseg " + program_version() + " (" + git_commit() + ")";
  if (!scene.case_name.empty()) d += " for case '" + scene.case_name + "'";
  if (!scene.case_hash.empty()) d += ", case hash " + scene.case_hash;
  d += "\n# Run: lmp -in in.granseg [-var steps N] [-var thermo_every N]   (LAMMPS 29 Sep 2021 or later,\n";
  d += "# packages GRANULAR and RIGID; MPI: mpirun -np P lmp -in in.granseg).\n#\n";
  d += "# Scene: periodic x (L = " + short_num(f.cell.length_x) +
       "), side walls y = 0 and y = " + short_num(f.cell.width) +
       " (fix wall/gran, mu_pw = " + short_num(config.walls.wall_friction) + "),\n";
  d += "# " + std::to_string(counts[0]) + " small (type " + std::to_string(options.types.small) + ") and " +
       std::to_string(counts[1]) + " large (type " + std::to_string(options.types.large) +
       ") grains, R = " + short_num(config.mixture.size_ratio) + ", " + std::to_string(bottom_ids.size()) +
       " bottom and " + std::to_string(top_ids.size()) + " lid spheres (type " + std::to_string(options.types.wall) +
       ").\n";
  d += "# Bottom frozen, moving at U = " + short_num(config.walls.velocity) + " along x; lid one rigid body (mass " +
       short_num(scene.lid_mass) + ")\n# free in z only, pressed by " + short_num(scene.lid_load) +
       " (the grains' weight).\n";
  d += "# Contacts: k_n/m_eff = " + short_num(k.kappa) + ", gamma_n/m_eff = " + short_num(k.gamma) +
       " (t_c = " + short_num(k.collision_time) + ", e_n = " + short_num(config.contact.restitution) +
       "), k_t/k_n = " + short_num(config.contact.stiffness_ratio) +
       ", gamma_t/gamma_n = " + short_num(config.contact.tangential_damping_ratio) +
       ",\n# mu_pp = " + short_num(config.contact.friction) + ", dt = " + short_num(k.dt) + " = t_c * " +
       short_num(config.contact.dt_fraction) + ".\n#\n";
  d += "# What LAMMPS cannot match, and how close this deck stays:\n";
  d += "# - granseg sets k_n = kappa m_eff from the two actual masses of EVERY contact, so every pair has\n";
  d += "#   the same t_c. pair_style granular takes one k_n per TYPE pair: here it is sized for the nominal\n";
  d += "#   diameters (small 1, large R, wall spheres infinitely massive), and damping mass_velocity keeps\n";
  d += "#   eta_n = gamma m_eff exact. The polydispersity within a type (+-" +
       num(100.0 * config.mixture.polydispersity) + " % in diameter) spreads the\n";
  d += "#   collision time over [" + fixed3(spread.t_lo / k.collision_time) + ", " +
       fixed3(spread.t_hi / k.collision_time) + "] t_c and e_n over [" + fixed3(spread.e_lo) + ", " +
       fixed3(spread.e_hi) + "];\n#   the side walls (one fix wall/gran per type) likewise.\n";
  d += "# - Lid spheres: granseg treats them as infinitely massive in contacts; LAMMPS uses the rigid lid's\n";
  d += "#   mass M, m_eff = m M / (m + M), a relative difference below " +
       short_num(max_grain_mass / (max_grain_mass + scene.lid_mass)) + ".\n";
  d += "# - At the tensile end of a damped contact (F_n < 0) LAMMPS still allows mu |F_n| of friction,\n";
  d += "#   granseg none.\n";
  d += "# - Neighbour lists, sorting and summation order differ: trajectories agree statistically, not bit\n";
  d += "#   for bit. granseg id k is LAMMPS id k+1.\n\n";

  d += "variable steps index " + std::to_string(steps) + "\n";
  d += "variable thermo_every index " + std::to_string(options.thermo_every) + "\n\n";
  d += "units lj\natom_style sphere\ndimension 3\n";
  d += "boundary p f fm\n";
  d += "comm_modify vel yes\n";
  d += "read_data data.granseg\n\n";
  d += "group small type " + std::to_string(options.types.small) + "\n";
  d += "group large type " + std::to_string(options.types.large) + "\n";
  d += "group grains type " + std::to_string(options.types.small) + " " + std::to_string(options.types.large) + "\n";
  d += "group bottom id " + id_ranges(bottom_ids) + "\n";
  d += "group lid id " + id_ranges(top_ids) + "\n\n";
  d += "neighbor " + num(config.contact.skin) + " bin\n";
  d += "neigh_modify delay 0 every 1 check yes exclude type " + std::to_string(options.types.wall) + " " +
       std::to_string(options.types.wall) + "\n\n";
  d += "pair_style granular\n";
  for (const auto& c : lammps_pair_coefficients(config, k, options.types)) {
    d += "pair_coeff " + std::to_string(c.type_i) + " " + std::to_string(c.type_j) + " " + pair_coeff_arguments(c) +
         "\n";
  }
  d += "\n";
  for (Species species : {Species::small, Species::large}) {
    const auto c = lammps_side_wall_coefficients(config, k, species, options.types);
    const std::string group = species == Species::small ? "small" : "large";
    d += "fix side_walls_" + group + " " + group + " wall/gran granular " + pair_coeff_arguments(c) + " yplane 0.0 " +
         num(f.cell.width) + "\n";
  }
  d += "fix bottom_frozen bottom freeze\n";
  d += "fix bottom_drive bottom move linear " + num(config.walls.velocity) + " 0.0 0.0\n";
  d += "fix grains_nve grains nve/sphere\n";
  d += "fix gravity grains gravity 1.0 vector 0.0 0.0 -1.0\n";
  // The load is defined before the rigid lid: fixes run in order, and fix rigid must sum the
  // load into the lid's force already in the setup of a run (else the first step goes unloaded).
  d += "fix lid_load lid addforce 0.0 0.0 " + num(-scene.lid_load / static_cast<double>(top_ids.size())) + "\n";
  d += "fix lid lid rigid single force * off off on torque * off off off\n\n";
  d += "timestep " + num(k.dt) + "\n";
  d += "variable lid_z equal xcm(lid,z)\n";
  d += "thermo_style custom step time v_lid_z ke atoms\n";
  d += "thermo_modify lost error norm no\n";
  d += "thermo ${thermo_every}\n";
  if (options.dump_every > 0) {
    d += "dump grains all custom " + std::to_string(options.dump_every) +
         " dump.granseg id type radius x y z vx vy vz omegax omegay omegaz\n";
    d += "dump_modify grains sort id time yes\n";
  }
  d += "run ${steps}\n";
  return d;
}

LammpsExportResult export_lammps(const LammpsScene& scene, const std::filesystem::path& folder,
                                 const LammpsExportOptions& options) {
  // Both texts are built first, so a scene the deck cannot express writes nothing.
  const std::string data = lammps_data_file(scene, options);
  const std::string deck = lammps_input_deck(scene, options);
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw RunError(folder.string() + ": cannot create the export folder (" + ec.message() + ")");

  LammpsExportResult result;
  result.data = folder / "data.granseg";
  result.input = folder / "in.granseg";
  AtomicOutput data_out(result.data), deck_out(result.input);
  for (auto [out, text] : {std::pair{&data_out, &data}, std::pair{&deck_out, &deck}}) {
    std::ofstream stream(out->temporary());
    stream << *text;
    stream.close();
    if (!stream) throw RunError(out->temporary().string() + ": write failed");
  }
  data_out.commit();
  deck_out.commit();
  result.atoms = static_cast<std::int64_t>(scene.frame.size());
  result.run_steps = options.run_steps > 0 ? options.run_steps : default_run_steps(scene);
  return result;
}

}  // namespace granseg::dem
