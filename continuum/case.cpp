#include "continuum/case.hpp"

#include "common/errors.hpp"
#include "continuum/model.hpp"
#include "continuum/terms.hpp"

#include <cmath>
#include <sstream>

namespace granseg::continuum {

namespace {

[[noreturn]] void bad(const std::string& pointer, const std::string& message) {
  throw InputError(pointer + ": " + message);
}

// A {z, value} table: z strictly increasing and covering [0, H], values in range.
Table read_table(const JsonReader& reader, double H, Range value_range) {
  Table table;
  table.z = reader.increasing("z", 2);
  table.value = reader.numbers("value", value_range, 2);
  if (table.value.size() != table.z.size()) {
    bad(reader.pointer_of("value"), "expected " + std::to_string(table.z.size()) + " values (one per z), got " +
                                        std::to_string(table.value.size()));
  }
  if (table.z.front() > 0.0 || table.z.back() < H) {
    bad(reader.pointer_of("z"), "the table must cover [0, H] = [0, " + format_number(H) + "], got [" +
                                    format_number(table.z.front()) + ", " + format_number(table.z.back()) + "]");
  }
  return table;
}

GridSpec read_grid(const JsonReader& reader) {
  GridSpec grid;
  const std::string kind = reader.choice("kind", {"uniform", "stretched"}, std::string("uniform"));
  grid.kind = kind == "uniform" ? GridSpec::Kind::uniform : GridSpec::Kind::stretched;
  grid.cells = reader.integer("cells", 200, 3, 1000000);
  if (grid.kind == GridSpec::Kind::stretched) grid.ratio = reader.number("ratio", 1.02, Range::closed(0.5, 2.0));
  reader.finish();
  return grid;
}

InitialSpec read_initial(const JsonReader& reader, double H) {
  InitialSpec initial;
  const std::string kind =
      reader.choice("kind", {"inverse", "normal", "mixed", "step", "table"}, std::string("inverse"));
  if (kind == "inverse") initial.kind = InitialSpec::Kind::inverse;
  if (kind == "normal") initial.kind = InitialSpec::Kind::normal;
  if (kind == "mixed") initial.kind = InitialSpec::Kind::mixed;
  if (kind == "step") {
    initial.kind = InitialSpec::Kind::step;
    initial.step_z = reader.number("z", Range::open(0.0, H));
    initial.step_below = reader.number("below", Range::closed(0.0, 1.0));
  }
  if (kind == "table") {
    initial.kind = InitialSpec::Kind::table;
    initial.table = read_table(reader, H, Range::closed(0.0, 1.0));
  }
  reader.finish();
  return initial;
}

ShearRateSpec read_shear_rate(const JsonReader& reader, double H) {
  ShearRateSpec s;
  if (reader.choice("kind", {"exponential", "table"}) == "table") {
    s.kind = ShearRateSpec::Kind::table;
    s.table = read_table(reader, H, Range::non_negative());
  } else {
    s.gamma0 = reader.number("gamma0", 0.5, Range::non_negative());
    s.length = reader.number("length", 3.0, Range::positive());
    s.floor = reader.number("floor", 1e-3, Range::non_negative());
  }
  reader.finish();
  return s;
}

TemperatureSpec read_temperature(const JsonReader& reader, double H) {
  TemperatureSpec s;
  if (reader.choice("kind", {"power_of_shear", "table"}) == "table") {
    s.kind = TemperatureSpec::Kind::table;
    s.table = read_table(reader, H, Range::non_negative());
  } else {
    s.a = reader.number("a", 1.0, Range::positive());
    s.n = reader.number("n", 2.0, Range::positive());
  }
  reader.finish();
  return s;
}

PressureSpec read_pressure(const JsonReader& reader, double H) {
  PressureSpec s;
  if (reader.choice("kind", {"hydrostatic", "table"}) == "table") {
    s.kind = PressureSpec::Kind::table;
    s.table = read_table(reader, H, Range::non_negative());
  } else {
    s.load = reader.number("load", 0.0, Range::non_negative());
  }
  s.rho = reader.number("rho", 6.0 / M_PI, Range::positive());
  s.g = reader.number("g", 1.0, Range::positive());
  reader.finish();
  return s;
}

SolidFractionSpec read_solid_fraction(const JsonReader& reader, double H) {
  SolidFractionSpec s;
  if (reader.choice("kind", {"constant", "table"}) == "table") {
    s.kind = SolidFractionSpec::Kind::table;
    s.table = read_table(reader, H, Range::open(0.0, 1.0));
  } else {
    s.value = reader.number("value", 0.6, Range::open(0.0, 1.0));
  }
  reader.finish();
  return s;
}

template <class Info>
TermSpec read_term(const JsonReader& reader, const Info& info, double d_S, double R) {
  TermSpec term{info.name, {}};
  for (const auto& p : info.parameters) {
    term.parameters.push_back(p.default_value ? reader.number(p.name, p.default_value(d_S, R), p.range)
                                              : reader.number(p.name, p.range));
  }
  return term;
}

TimeSpec read_time(const JsonReader& reader) {
  TimeSpec time;
  time.t_end = reader.number("t_end", 1e4, Range::positive());
  const std::string spacing = reader.choice("spacing", {"log", "linear"}, std::string("log"));
  const double first = reader.number("first", time.t_end * 1e-6, Range::open(0.0, time.t_end));
  if (reader.has("outputs") && reader.raw("outputs").is_array()) {
    time.outputs = reader.increasing("outputs", 1);
    if (time.outputs.front() <= 0.0 || time.outputs.back() > time.t_end) {
      bad(reader.pointer_of("outputs"), "output times must lie in (0, t_end = " + format_number(time.t_end) +
                                            "], got [" + format_number(time.outputs.front()) + ", " +
                                            format_number(time.outputs.back()) + "]");
    }
    if (time.outputs.back() < time.t_end) time.outputs.push_back(time.t_end);
  } else {
    const long count = reader.integer("outputs", 50, 1, 100000);
    time.outputs = output_times(time.t_end, count, spacing == "log", first);
  }
  time.stop_tolerance = reader.number("stop_tolerance", 0.0, Range::non_negative());
  reader.finish();
  return time;
}

SolverSpec read_solver(const JsonReader& reader) {
  SolverSpec solver;
  solver.rtol = reader.number("rtol", 1e-8, Range::open(0.0, 1.0));
  solver.atol = reader.number("atol", 1e-12, Range::positive());
  solver.max_steps = reader.integer("max_steps", 200000, 1, 1000000000);
  solver.max_wall_seconds = reader.number("max_wall_seconds", 600.0, Range::positive());
  solver.max_order = reader.integer("max_order", 5, 1, 5);
  solver.setup_frequency = reader.integer("setup_frequency", 5, 1, 1000000);
  solver.jacobian_frequency = reader.integer("jacobian_frequency", 1, 1, 1000000);
  reader.finish();
  return solver;
}

// The fields the active terms need must be present; the message says which term needs it.
void require_fields(const ContinuumCase& spec, const std::string& kinematics_pointer) {
  const FieldNeeds needs = required_fields(spec);
  const auto missing = [&](const char* field) {
    bad(kinematics_pointer + "/" + field, "required key is missing (an active term or field uses it)");
  };
  if (needs.shear_rate && !spec.kinematics.shear_rate) missing("shear_rate");
  if (needs.temperature && !spec.kinematics.temperature) missing("temperature");
  if (needs.pressure && !spec.kinematics.pressure) missing("pressure");
  if (needs.solid_fraction && !spec.kinematics.solid_fraction) missing("solid_fraction");
}

void check_range(const std::string& pointer, double value, Range range) {
  if (!range.contains(value)) bad(pointer, "expected " + range.describe() + ", got " + format_number(value));
}

void check_table(const std::string& pointer, const Table& t, double H, Range range) {
  if (t.z.size() < 2 || t.z.size() != t.value.size()) {
    bad(pointer, "a table needs at least 2 points and as many values as z");
  }
  for (std::size_t i = 0; i < t.z.size(); ++i) {
    if (!std::isfinite(t.z[i]) || (i > 0 && !(t.z[i] > t.z[i - 1]))) {
      bad(pointer + "/z/" + std::to_string(i),
          "values must be finite and strictly increase, got " + format_number(t.z[i]));
    }
    check_range(pointer + "/value/" + std::to_string(i), t.value[i], range);
  }
  if (t.z.front() > 0.0 || t.z.back() < H) bad(pointer + "/z", "the table must cover [0, H]");
}

void check_time(const TimeSpec& t, const std::string& root);

}  // namespace

std::vector<double> output_times(double t_end, long count, bool log_spacing, double first) {
  std::vector<double> times(static_cast<std::size_t>(count));
  for (long k = 0; k < count; ++k) {
    const double s = count == 1 ? 1.0 : static_cast<double>(k) / static_cast<double>(count - 1);
    times[static_cast<std::size_t>(k)] = log_spacing ? (count == 1 ? t_end : first * std::pow(t_end / first, s))
                                                     : (count == 1 ? t_end : t_end * (k + 1) / count);
  }
  times.back() = t_end;
  return times;
}

ContinuumCase parse_continuum_case(const JsonReader& block) {
  ContinuumCase spec;
  spec.H = block.number("H", Range::positive());
  spec.R = block.number("R", Range::at_least(1.0));
  spec.d_S = block.number("d_S", 1.0, Range::positive());
  spec.grid = read_grid(block.object_or_empty("grid"));
  spec.initial = read_initial(block.object_or_empty("initial"), spec.H);
  if (spec.initial.kind == InitialSpec::Kind::table) {
    if (block.has("c_mean")) {
      bad(block.pointer_of("c_mean"), "must not be given with a table initial condition (the table sets the mass)");
    }
  } else {
    spec.c_mean = block.number("c_mean", Range::open(0.0, 1.0));
  }

  for (const auto& item : block.objects("segregation", 1)) {
    const std::string name = item.string("term");
    spec.segregation.push_back(read_term(item, find_segregation_term(name, item.pointer_of("term")), spec.d_S, spec.R));
    item.finish();
  }
  {
    const JsonReader diffusion = block.object("diffusion");
    const std::string name = diffusion.string("term");
    spec.diffusion = read_term(diffusion, find_diffusion_term(name, diffusion.pointer_of("term")), spec.d_S, spec.R);
    if (diffusion.has("d_mean")) spec.d_mean = diffusion.number("d_mean", Range::positive());
    diffusion.finish();
  }
  {
    const JsonReader factors = block.object_or_empty("factors");
    if (auto asym = factors.optional_object("asymmetry")) {
      spec.factors.asymmetry_alpha = asym->number("alpha", Range::closed(0.0, 1.0));
      asym->finish();
    }
    if (auto weak = factors.optional_object("pressure_weakening")) {
      spec.factors.pressure_reference = weak->number("p_ref", Range::positive());
      spec.factors.pressure_exponent = weak->number("beta", 1.0, Range::non_negative());
      weak->finish();
    }
    factors.finish();
  }
  const JsonReader kinematics = block.object_or_empty("kinematics");
  if (auto r = kinematics.optional_object("shear_rate")) spec.kinematics.shear_rate = read_shear_rate(*r, spec.H);
  if (auto r = kinematics.optional_object("temperature")) spec.kinematics.temperature = read_temperature(*r, spec.H);
  if (auto r = kinematics.optional_object("pressure")) spec.kinematics.pressure = read_pressure(*r, spec.H);
  if (auto r = kinematics.optional_object("solid_fraction"))
    spec.kinematics.solid_fraction = read_solid_fraction(*r, spec.H);
  kinematics.finish();
  require_fields(spec, kinematics.pointer());

  spec.mode = block.choice("mode", {"transient", "steady"}, std::string("transient")) == "steady"
                  ? ContinuumCase::Mode::steady
                  : ContinuumCase::Mode::transient;
  spec.time = read_time(block.object_or_empty("time"));
  spec.solver = read_solver(block.object_or_empty("solver"));
  block.finish();

  if (spec.initial.kind == InitialSpec::Kind::table) {
    spec.c_mean = DiscreteModel::initial_mean(spec);
    if (!(spec.c_mean > 0.0 && spec.c_mean < 1.0)) {
      bad(block.pointer() + "/initial/value",
          "the table's mean concentration must lie in (0, 1), got " + format_number(spec.c_mean));
    }
  }
  check_continuum_case(spec);
  return spec;
}

void check_continuum_case(const ContinuumCase& spec) {
  const std::string root = "/continuum";
  check_range(root + "/H", spec.H, Range::positive());
  check_range(root + "/R", spec.R, Range::at_least(1.0));
  check_range(root + "/d_S", spec.d_S, Range::positive());
  check_range(root + "/c_mean", spec.c_mean, Range::open(0.0, 1.0));
  if (spec.grid.cells < 3 || spec.grid.cells > 1000000)
    bad(root + "/grid/cells", "expected an integer in [3, 1000000], got " + std::to_string(spec.grid.cells));
  check_range(root + "/grid/ratio", spec.grid.ratio, Range::closed(0.5, 2.0));
  if (spec.grid.kind == GridSpec::Kind::stretched) {
    const double smallest_share =
        std::pow(std::min(spec.grid.ratio, 1.0 / spec.grid.ratio), static_cast<double>(spec.grid.cells));
    if (!(smallest_share > 1e-12)) {
      bad(root + "/grid/ratio", "cells of ratio " + format_number(spec.grid.ratio) + " over " +
                                    std::to_string(spec.grid.cells) + " cells span more than 12 decades");
    }
  }
  const auto& init = spec.initial;
  if (init.kind == InitialSpec::Kind::step) {
    check_range(root + "/initial/z", init.step_z, Range::open(0.0, spec.H));
    check_range(root + "/initial/below", init.step_below, Range::closed(0.0, 1.0));
    const double above = (spec.c_mean * spec.H - init.step_below * init.step_z) / (spec.H - init.step_z);
    if (!(above >= 0.0 && above <= 1.0)) {
      bad(root + "/initial/below", "with c_mean = " + format_number(spec.c_mean) +
                                       " the concentration above z would be " + format_number(above) +
                                       ", outside [0, 1]; got below = " + format_number(init.step_below));
    }
  }
  if (init.kind == InitialSpec::Kind::table)
    check_table(root + "/initial", init.table, spec.H, Range::closed(0.0, 1.0));
  if (init.kind == InitialSpec::Kind::cells) {
    if (init.cells.size() != static_cast<std::size_t>(spec.grid.cells)) {
      bad(root + "/initial/cells", "expected one value per cell (" + std::to_string(spec.grid.cells) + "), got " +
                                       std::to_string(init.cells.size()));
    }
    for (std::size_t i = 0; i < init.cells.size(); ++i) {
      check_range(root + "/initial/cells/" + std::to_string(i), init.cells[i], Range::closed(0.0, 1.0));
    }
  }
  const auto& k = spec.kinematics;
  const std::string kp = root + "/kinematics";
  if (k.shear_rate) {
    if (k.shear_rate->kind == ShearRateSpec::Kind::table) {
      check_table(kp + "/shear_rate", k.shear_rate->table, spec.H, Range::non_negative());
    } else {
      check_range(kp + "/shear_rate/gamma0", k.shear_rate->gamma0, Range::non_negative());
      check_range(kp + "/shear_rate/length", k.shear_rate->length, Range::positive());
      check_range(kp + "/shear_rate/floor", k.shear_rate->floor, Range::non_negative());
    }
  }
  if (k.temperature) {
    if (k.temperature->kind == TemperatureSpec::Kind::table) {
      check_table(kp + "/temperature", k.temperature->table, spec.H, Range::non_negative());
    } else {
      check_range(kp + "/temperature/a", k.temperature->a, Range::positive());
      check_range(kp + "/temperature/n", k.temperature->n, Range::positive());
    }
  }
  if (k.pressure) {
    if (k.pressure->kind == PressureSpec::Kind::table) {
      check_table(kp + "/pressure", k.pressure->table, spec.H, Range::non_negative());
    } else {
      check_range(kp + "/pressure/load", k.pressure->load, Range::non_negative());
    }
    check_range(kp + "/pressure/rho", k.pressure->rho, Range::positive());
    check_range(kp + "/pressure/g", k.pressure->g, Range::positive());
  }
  if (k.solid_fraction) {
    if (k.solid_fraction->kind == SolidFractionSpec::Kind::table) {
      check_table(kp + "/solid_fraction", k.solid_fraction->table, spec.H, Range::open(0.0, 1.0));
    } else {
      check_range(kp + "/solid_fraction/value", k.solid_fraction->value, Range::open(0.0, 1.0));
    }
  }
  if (spec.segregation.empty()) bad(root + "/segregation", "expected an array of at least 1 term");
  for (std::size_t i = 0; i < spec.segregation.size(); ++i) {
    const std::string p = root + "/segregation/" + std::to_string(i);
    const auto& info = find_segregation_term(spec.segregation[i].name, p + "/term");
    if (spec.segregation[i].parameters.size() != info.parameters.size()) bad(p, "wrong number of parameters");
    for (std::size_t j = 0; j < info.parameters.size(); ++j) {
      check_range(p + "/" + info.parameters[j].name, spec.segregation[i].parameters[j], info.parameters[j].range);
    }
  }
  {
    const std::string p = root + "/diffusion";
    const auto& info = find_diffusion_term(spec.diffusion.name, p + "/term");
    if (spec.diffusion.parameters.size() != info.parameters.size()) bad(p, "wrong number of parameters");
    for (std::size_t j = 0; j < info.parameters.size(); ++j) {
      check_range(p + "/" + info.parameters[j].name, spec.diffusion.parameters[j], info.parameters[j].range);
    }
    if (spec.d_mean) check_range(p + "/d_mean", *spec.d_mean, Range::positive());
  }
  check_range(root + "/factors/asymmetry/alpha", spec.factors.asymmetry_alpha, Range::closed(0.0, 1.0));
  if (spec.factors.pressure_reference) {
    check_range(root + "/factors/pressure_weakening/p_ref", *spec.factors.pressure_reference, Range::positive());
    check_range(root + "/factors/pressure_weakening/beta", spec.factors.pressure_exponent, Range::non_negative());
  }
  require_fields(spec, kp);
  if (spec.mode == ContinuumCase::Mode::transient) check_time(spec.time, root);
  check_range(root + "/solver/rtol", spec.solver.rtol, Range::open(0.0, 1.0));
  check_range(root + "/solver/atol", spec.solver.atol, Range::positive());
  if (spec.solver.max_steps < 1) bad(root + "/solver/max_steps", "expected an integer >= 1");
  check_range(root + "/solver/max_wall_seconds", spec.solver.max_wall_seconds, Range::positive());
  if (spec.solver.max_order < 1 || spec.solver.max_order > 5)
    bad(root + "/solver/max_order", "expected an integer in [1, 5]");
  if (spec.solver.setup_frequency < 1) bad(root + "/solver/setup_frequency", "expected an integer >= 1");
  if (spec.solver.jacobian_frequency < 1) bad(root + "/solver/jacobian_frequency", "expected an integer >= 1");
}

namespace {

void check_time(const TimeSpec& t, const std::string& root) {
  check_range(root + "/time/t_end", t.t_end, Range::positive());
  if (t.outputs.empty() || t.outputs.back() != t.t_end)
    bad(root + "/time/outputs", "the last output time must be t_end");
  for (std::size_t i = 0; i < t.outputs.size(); ++i) {
    if (!(t.outputs[i] > (i == 0 ? 0.0 : t.outputs[i - 1]))) {
      bad(root + "/time/outputs/" + std::to_string(i),
          "output times must be > 0 and strictly increase, got " + format_number(t.outputs[i]));
    }
  }
  check_range(root + "/time/stop_tolerance", t.stop_tolerance, Range::non_negative());
}

}  // namespace

}  // namespace granseg::continuum
