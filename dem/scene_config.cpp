#include "dem/scene_config.hpp"

#include "common/errors.hpp"
#include "dem/contact_registry.hpp"
#include "dem/scene_builder.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace granseg::dem {

double small_diameter() { return 1.0; }
double large_diameter(const SceneConfig& config) { return config.mixture.size_ratio; }
double sphere_mass(double diameter) { return diameter * diameter * diameter; }

namespace {

std::string format(double v) { return format_number(v, 6); }

StartPattern parse_start(const std::string& name) {
  if (name == "inverse") return StartPattern::inverse;
  if (name == "normal") return StartPattern::normal;
  return StartPattern::mixed;
}

void read_contact(const JsonReader& r, ContactConfig& c) {
  // Read (and so resolved into the stored case) but fixed: there is one normal and one damping law.
  require_fixed_contact_law("normal", normal_law_name, r.string("normal", normal_law_name), r.pointer_of("normal"));
  require_fixed_contact_law("damping", damping_law_name, r.string("damping", damping_law_name),
                            r.pointer_of("damping"));
  c.tangential = r.string("tangential", c.tangential);
  find_tangential_sub_model(c.tangential, r.pointer_of("tangential"));
  c.stiffness = r.number("stiffness", c.stiffness, Range::positive());
  c.restitution = r.number("restitution", c.restitution, Range::open_closed(0.0, 1.0));
  c.stiffness_ratio = r.number("stiffness_ratio", c.stiffness_ratio, Range::positive());
  c.tangential_damping_ratio = r.number("tangential_damping_ratio", c.tangential_damping_ratio, Range::non_negative());
  c.friction = r.number("friction", c.friction, Range::non_negative());
  c.dt_fraction = r.number("dt_fraction", c.dt_fraction, Range::positive());
  // Velocity Verlet on a spring is stable only for omega dt < 2 (dt < 0.64 t_c); contacts need
  // tens of steps to resolve, so anything above t_c / 5 is refused.
  if (c.dt_fraction > 0.2) {
    throw InputError(r.pointer_of("dt_fraction") + ": dt must be well below the collision time " +
                     "(at most 0.2 t_c; the paper uses 0.01), got " + format(c.dt_fraction));
  }
  c.skin = r.number("skin", c.skin, Range::positive());
  r.finish();
}

void read_box(const JsonReader& r, BoxConfig& b) {
  b.length_x = r.number("length_x", b.length_x, Range::positive());
  b.width = r.number("width", b.width, Range::positive());
  b.max_fill_height = r.number("max_fill_height", b.max_fill_height, Range::positive());
  r.finish();
}

void read_mixture(const JsonReader& r, MixtureConfig& m) {
  m.size_ratio = r.number("size_ratio", m.size_ratio, Range::at_least(1.0));
  m.mass_ratio = r.number("mass_ratio", m.mass_ratio, Range::non_negative());
  m.total_mass = r.number("total_mass", m.total_mass, Range::positive());
  m.polydispersity = r.number("polydispersity", m.polydispersity, Range{0.0, 0.5, false, true});
  m.start = parse_start(r.choice("start", {"inverse", "mixed", "normal"}, std::string("inverse")));
  r.finish();
}

void read_walls(const JsonReader& r, WallConfig& w) {
  w.velocity = r.number("velocity", w.velocity, Range::any());
  w.sphere_diameter = r.number("sphere_diameter", w.sphere_diameter, Range::positive());
  w.wall_friction = r.number("wall_friction", w.wall_friction, Range::non_negative());
  // A count and the spacing it replaces together would leave one of them silently unused.
  for (const auto& [count, spacing] : {std::pair{"per_row", "lattice_spacing"}, std::pair{"rows", "row_spacing"}})
    if (r.has(count) && r.has(spacing))
      throw InputError(r.pointer_of(count) + ": give either " + count + " or " + spacing + ", not both");
  // Only the key in use is read, so the resolved case holds one of each pair and reads back.
  if (r.has("per_row"))
    w.per_row = static_cast<int>(r.integer("per_row", 1, 100000));
  else
    w.lattice_spacing = r.number("lattice_spacing", w.lattice_spacing, Range::positive());
  if (r.has("rows"))
    w.rows = static_cast<int>(r.integer("rows", 2, 100000));
  else
    w.row_spacing = r.number("row_spacing", w.row_spacing, Range::positive());
  r.finish();
}

void read_settle(const JsonReader& r, SettleConfig& s) {
  s.damping = r.number("damping", s.damping, Range::non_negative());
  s.speed_tolerance = r.number("speed_tolerance", s.speed_tolerance, Range::positive());
  s.min_time = r.number("min_time", s.min_time, Range::non_negative());
  s.max_time = r.number("max_time", s.max_time, Range::positive());
  if (s.max_time < s.min_time)
    throw InputError(r.pointer_of("max_time") + ": must be at least min_time " + format(s.min_time) + ", got " +
                     format(s.max_time));
  r.finish();
}

// `wall_velocity`: a run measured in shear displacement, or until steady, needs a moving bottom.
RunLength read_run(const JsonReader& r, double wall_velocity) {
  RunLength run;
  const bool by_dx = r.has("shear_displacement");
  const bool by_t = r.has("time");
  if (by_dx && by_t) throw InputError(r.pointer() + ": give either shear_displacement or time, not both");
  if (by_t) {
    run = {false, r.number("time", Range::positive())};
  } else {
    run = {true, r.number("shear_displacement", 400.0, Range::positive())};
    if (wall_velocity == 0.0)
      throw InputError(r.pointer_of("shear_displacement") +
                       ": a run length in shear displacement needs a moving bottom, but /dem/walls/velocity is 0");
  }
  run.until_steady = r.boolean("until_steady", false);
  run.steady_check = r.number("steady_check", 50.0, Range::positive());
  if (run.until_steady && wall_velocity == 0.0)
    throw InputError(r.pointer_of("until_steady") +
                     ": a steady state of shearing needs a moving bottom, but "
                     "/dem/walls/velocity is 0");
  r.finish();
  return run;
}

void read_stability(const JsonReader& r, StabilityConfig& s) {
  s.overlap_warning = r.number("overlap_warning", s.overlap_warning, Range::open_closed(0.0, 1.0));
  s.overlap_abort = r.number("overlap_abort", s.overlap_abort, Range::open_closed(0.0, 1.0));
  if (s.overlap_abort < s.overlap_warning)
    throw InputError(r.pointer_of("overlap_abort") + ": must be at least overlap_warning " + format(s.overlap_warning) +
                     ", got " + format(s.overlap_abort));
  r.finish();
}

// The box must hold the neighbour cells and the walls; the mass must fill it to a bed.
void check_box_fits_spheres(const JsonReader& dem, const SceneConfig& config, double d_max) {
  const double reach = d_max + config.contact.skin;
  if (config.box.length_x < 3.0 * reach) {
    throw InputError(dem.pointer_of("box") +
                     "/length_x: the periodic box must be at least 3 x (largest diameter + skin) = " +
                     format(3.0 * reach) + " long, got " + format(config.box.length_x));
  }
  if (config.box.width < 2.0 * d_max) {
    throw InputError(dem.pointer_of("box") + "/width: must be at least twice the largest diameter (" +
                     format(2.0 * d_max) + "), got " + format(config.box.width));
  }
}

// The wall lattice's spheres must not overlap, and its holes must hold back the smallest grain.
void check_wall_lattice(const JsonReader& dem, const SceneConfig& config) {
  const WallLattice lattice = wall_lattice(config);
  const std::string lattice_text = std::to_string(lattice.per_row) + " x " + std::to_string(lattice.rows) +
                                   ", spacing " + format(lattice.spacing_x) + " x " + format(lattice.spacing_y);
  const double closest = lattice_nearest_distance(lattice);
  if (closest < config.walls.sphere_diameter) {
    throw InputError(dem.pointer_of("walls") + ": the wall spheres of diameter " +
                     format(config.walls.sphere_diameter) + " overlap in the lattice (" + lattice_text +
                     "; nearest centres " + format(closest) + " apart); use fewer spheres per row or fewer rows");
  }
  const double hole = lattice_hole_radius(lattice, 0.5 * config.walls.sphere_diameter);
  const double smallest = 0.5 * (1.0 - config.mixture.polydispersity) * small_diameter();
  if (hole >= smallest) {
    throw InputError(dem.pointer_of("walls") + ": the wall lattice (" + lattice_text + ") lets a sphere of diameter " +
                     format(2.0 * hole) + " through, and the smallest grain is " + format(2.0 * smallest) +
                     "; use more spheres per row or more rows");
  }
}

void check_fill(const JsonReader& dem, const SceneConfig& config, double d_max) {
  const double fill = estimated_fill_height(config);
  if (fill > config.box.max_fill_height) {
    throw InputError(dem.pointer_of("mixture") + "/total_mass: " + format(config.mixture.total_mass) +
                     " of grains fill the " + format(config.box.length_x) + " x " + format(config.box.width) +
                     " box loosely to a height of " + format(fill) + ", above /dem/box/max_fill_height = " +
                     format(config.box.max_fill_height) + "; enlarge the box or reduce the mass");
  }
  if (estimated_bed_height(config) < 2.0 * d_max) {
    throw InputError(dem.pointer_of("mixture") + "/total_mass: " + format(config.mixture.total_mass) +
                     " makes a bed of only " + format(estimated_bed_height(config)) + " d in this box");
  }
}

}  // namespace

SceneConfig parse_scene_config(const JsonReader& dem) {
  SceneConfig config;
  read_box(dem.object_or_empty("box"), config.box);
  read_mixture(dem.object_or_empty("mixture"), config.mixture);
  read_walls(dem.object_or_empty("walls"), config.walls);
  read_contact(dem.object_or_empty("contact"), config.contact);
  read_settle(dem.object_or_empty("settle"), config.settle);
  config.run = read_run(dem.object_or_empty("run"), config.walls.velocity);
  read_stability(dem.object_or_empty("stability"), config.stability);
  config.threads = static_cast<int>(dem.integer("threads", 0, 0, 1024));

  // Cross-checks that need the whole scene.
  const double d_large_max = large_diameter(config) * (1.0 + config.mixture.polydispersity);
  const double d_max = std::max(d_large_max, config.walls.sphere_diameter);
  check_box_fits_spheres(dem, config, d_max);
  check_wall_lattice(dem, config);
  check_fill(dem, config, d_max);
  return config;
}

ContactConstants derive_contact_constants(const SceneConfig& config) {
  ContactConstants c;
  const double area = config.box.length_x * config.box.width;
  c.pressure = 2.0 * config.mixture.total_mass / area;  // load (= weight) plus weight, g = 1
  const double m_small = sphere_mass(small_diameter());
  const double meff_ss = 0.5 * m_small;
  c.kappa = config.contact.stiffness * c.pressure * small_diameter() / meff_ss;
  const double log_e = std::log(config.contact.restitution);
  c.collision_time = std::sqrt((std::numbers::pi * std::numbers::pi + log_e * log_e) / c.kappa);
  c.gamma = -2.0 * log_e / c.collision_time;
  c.kappa_t = config.contact.stiffness_ratio * c.kappa;
  c.gamma_t = config.contact.tangential_damping_ratio * c.gamma;
  c.dt = config.contact.dt_fraction * c.collision_time;
  return c;
}

}  // namespace granseg::dem
