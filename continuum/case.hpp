#pragma once
// The continuum case: every input of one 1D segregation-diffusion run as plain, validated structs.
// parse_continuum_case() builds it from the "continuum" block of a case file (schema in
// continuum/CASE.md); C++ callers (calibration fits) may fill the structs directly and call
// check_continuum_case(), which applies the same range checks with the same messages.
#include "common/json_input.hpp"

#include <optional>
#include <string>
#include <vector>

namespace granseg::continuum {

// A tabulated profile f(z), interpolated with a GSL Steffen spline (monotone, no overshoot).
struct Table {
  std::vector<double> z;
  std::vector<double> value;
};

struct GridSpec {
  enum class Kind { uniform, stretched };
  Kind kind = Kind::uniform;
  long cells = 200;
  // stretched: each cell is `ratio` times the one below it (ratio < 1 refines the top).
  double ratio = 1.0;
};

struct InitialSpec {
  enum class Kind { inverse, normal, mixed, step, table, cells };
  Kind kind = Kind::inverse;
  double step_z = 0.0;        // step: interface height
  double step_below = 1.0;    // step: c below the interface; c above follows from c_mean
  Table table;                // table: c(z) at cell centres; c_mean follows from it
  std::vector<double> cells;  // cells (C++ only): one value per cell, used as given
};

struct ShearRateSpec {
  enum class Kind { exponential, table };
  Kind kind = Kind::exponential;
  double gamma0 = 0.5, length = 3.0, floor = 1e-3;  // gdot = gamma0 exp(-z/length) + floor
  Table table;
};

struct TemperatureSpec {
  enum class Kind { power_of_shear, table };
  Kind kind = Kind::power_of_shear;
  double a = 1.0, n = 2.0;  // T = a gdot^n
  Table table;
};

struct SolidFractionSpec {
  enum class Kind { constant, table };
  Kind kind = Kind::constant;
  double value = 0.6;
  Table table;
};

struct PressureSpec {
  enum class Kind { hydrostatic, table };
  Kind kind = Kind::hydrostatic;
  double load = 0.0;  // hydrostatic: p(z) = load + rho g int_z^H phi dz'
  Table table;
  double rho = 1.9098593171027440;  // 6/pi: mass 1 for d = 1
  double g = 1.0;
};

// The kinematic inputs; a field is present only when the case gives it. Which fields the active
// terms need is decided by required_fields() in continuum/terms.hpp.
struct KinematicsSpec {
  std::optional<ShearRateSpec> shear_rate;
  std::optional<TemperatureSpec> temperature;
  std::optional<PressureSpec> pressure;
  std::optional<SolidFractionSpec> solid_fraction;
};

// One segregation or diffusion term: a registry name and its resolved parameter values, in the
// order the registry lists them (see continuum/terms.hpp).
struct TermSpec {
  std::string name;
  std::vector<double> parameters;
};

struct FactorsSpec {
  double asymmetry_alpha = 0.0;              // q *= (1 - alpha c); 0 = off
  std::optional<double> pressure_reference;  // q *= (1 + p/p_ref)^-beta when set
  double pressure_exponent = 1.0;
};

struct TimeSpec {
  double t_end = 1e4;
  std::vector<double> outputs;  // increasing, in (0, t_end], last == t_end
  double stop_tolerance = 0.0;  // stop when max|dc/dt| < this; 0 = never
};

struct SolverSpec {
  double rtol = 1e-8;
  double atol = 1e-12;
  long max_steps = 200000;  // over the whole run
  double max_wall_seconds = 600;
  long max_order = 5;           // BDF order limit
  long setup_frequency = 5;     // steps between Newton-matrix updates
  long jacobian_frequency = 1;  // steps between Jacobian evaluations
};

struct ContinuumCase {
  double H = 25.0;
  double c_mean = 0.5;
  double d_S = 1.0;
  double R = 1.5;
  GridSpec grid;
  InitialSpec initial;
  KinematicsSpec kinematics;
  std::vector<TermSpec> segregation;  // summed
  TermSpec diffusion;
  std::optional<double> d_mean;  // fixed dbar; unset = concentration-weighted
  FactorsSpec factors;
  enum class Mode { transient, steady };
  Mode mode = Mode::transient;
  TimeSpec time;
  SolverSpec solver;

  double d_L() const { return R * d_S; }
};

// Reads and validates the "continuum" block; calls finish() on every object it reads. For a
// table initial condition c_mean is derived from the table (and recorded in the resolved case).
ContinuumCase parse_continuum_case(const granseg::JsonReader& block);

// The checks of parse_continuum_case for a case built in C++ (messages use /continuum/...).
void check_continuum_case(const ContinuumCase& spec);

// Output times: `count` values from t_end*first_fraction to t_end, log or linear spacing.
std::vector<double> output_times(double t_end, long count, bool log_spacing, double first);

}  // namespace granseg::continuum
