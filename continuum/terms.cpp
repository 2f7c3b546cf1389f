#include "continuum/terms.hpp"

#include "common/errors.hpp"
#include "common/name_lookup.hpp"

#include <sstream>

namespace granseg::continuum {

namespace {

double shear_default_S(double d_S, double R) { return default_shear_segregation(d_S, R); }
// A fit of S_T starts from the number of the published S at d_S = 1, since sqrt(T) ~ gdot d_S.
double temperature_start_S_T(double, double R) { return default_shear_segregation(1.0, R); }
double jing_default_kappa(double, double R) { return jing_f_k(R) / jing_f_g(R); }
double default_A(double, double) { return default_shear_diffusivity; }
double asymmetry_start_alpha(double, double) { return 0.2; }
// Half the factor-of-3 fall of B from mixed to large-rich layers in the 8 d bed
// (bench/steady/results/diagnosis.md).
double composition_start_beta(double, double) { return 0.3; }
// beta < 1 keeps D > 0 in a layer of large grains only, so the steady logit stays finite.
Range composition_range() { return Range::closed(0.0, 0.95); }
ParameterInfo composition_beta() {
  return {"beta",
          "1",
          "D falls with the large-grain fraction: D *= 1 - beta c",
          composition_range(),
          nullptr,
          composition_start_beta};
}
// Mid-range of the inertial numbers of the seed cell's sheared layer (0.01 to 0.08).
double inertial_start_I_0(double, double) { return 0.05; }

FieldNeeds needs_shear() { return {true, false, false, false, false, false}; }
FieldNeeds needs_temperature() { return {false, false, true, false, false, false}; }
FieldNeeds needs_kinematic() { return {true, true, false, true, true, false}; }
FieldNeeds needs_inertial() { return {true, false, false, true, true, true}; }

}  // namespace

const std::vector<SegregationTermInfo>& segregation_terms() {
  static const std::vector<SegregationTermInfo> table = {
      {{"shear_rate",
        "q = S gdot (Fan et al. 2014, Schlick et al. 2015)",
        {{"S", "d_S", "segregation length, default 0.26 d_S ln R", Range::non_negative(), shear_default_S}},
        needs_shear()},
       [](const double* p, const PointKinematics& k) { return shear_rate_segregation(p[0], k.gdot); }},
      {{"temperature",
        "q = S_T sqrt(T) (seed paper: omega collapses with sqrt(T))",
        {{"S_T", "1", "velocity per sqrt(T); either sign", Range::any(), nullptr, temperature_start_S_T}},
        needs_temperature()},
       [](const double* p, const PointKinematics& k) { return temperature_segregation(p[0], k.T); }},
      {{"kinematic",
        "q = S gdot [1 + kappa l_p dln(gdot)/dz], l_p = p/(phi rho g) (Jing et al. 2021); pushes large "
        "particles down where l_p > lambda/kappa",
        {{"S", "d_S", "segregation length, default 0.26 d_S ln R", Range::non_negative(), shear_default_S},
         {"kappa", "1", "kinematic over gravity factor, default f_k(R)/f_g(R)", Range::non_negative(),
          jing_default_kappa}},
        needs_kinematic()},
       [](const double* p, const PointKinematics& k) {
         return kinematic_segregation(p[0], p[1], k.gdot, k.dgdot_dz, k.head);
       }},
      {{"inertial",
        "q = S gdot I / (I + I_0): the shear-rate law, weakened where the flow is quasi-static (I << I_0)",
        {{"S", "d_S", "segregation length, default 0.26 d_S ln R", Range::non_negative(), shear_default_S},
         {"I_0", "1", "inertial number below which segregation weakens", Range::positive(), nullptr, inertial_start_I_0,
          false}},
        needs_inertial()},
       [](const double* p, const PointKinematics& k) { return inertial_segregation(p[0], p[1], k.gdot, k.I); }},
  };
  return table;
}

const std::vector<DiffusionTermInfo>& diffusion_terms() {
  static const std::vector<DiffusionTermInfo> table = {
      {{"shear_rate",
        "D = A gdot dbar^2 (Utter & Behringer 2004, Fan et al. 2014)",
        {{"A", "1", "dimensionless diffusivity", Range::positive(), default_A}},
        needs_shear()},
       [](const double* p, const PointKinematics& k) { return p[0] * k.gdot; },
       2},
      {{"temperature",
        "D = B dbar sqrt(T) (kinetic-theory scaling, Artoni et al. 2021)",
        {{"B", "1", "dimensionless diffusivity", Range::positive(), nullptr}},
        needs_temperature()},
       [](const double* p, const PointKinematics& k) { return p[0] * std::sqrt(k.T); },
       1},
      {{"shear_rate_composition",
        "D = A gdot dbar^2 (1 - beta c): the shear-rate law, falling where large grains collect",
        {{"A", "1", "dimensionless diffusivity at c = 0", Range::positive(), default_A}, composition_beta()},
        needs_shear()},
       [](const double* p, const PointKinematics& k) { return p[0] * k.gdot; },
       2,
       1},
      {{"temperature_composition",
        "D = B dbar sqrt(T) (1 - beta c): the temperature law, falling where large grains collect (MSD "
        "diffusivity of the 8 d bed)",
        {{"B", "1", "dimensionless diffusivity at c = 0", Range::positive(), nullptr}, composition_beta()},
        needs_temperature()},
       [](const double* p, const PointKinematics& k) { return p[0] * std::sqrt(k.T); },
       1,
       1},
  };
  return table;
}

double diffusion_value(const DiffusionTermInfo& info, const double* parameters, const PointKinematics& point,
                       double dbar, double c) {
  const double D = info.coefficient(parameters, point) * dbar_power(dbar, info.dbar_exponent);
  return info.composition_parameter < 0 ? D : D * composition_factor(parameters[info.composition_parameter], c);
}

const ParameterInfo& asymmetry_parameter() {
  static const ParameterInfo alpha{
      "alpha", "1", "asymmetry: q *= 1 - alpha c", Range::closed(0.0, 1.0), nullptr, asymmetry_start_alpha};
  return alpha;
}

double diffusion_composition(const ContinuumCase& spec) {
  const auto& info = find_diffusion_term(spec.diffusion.name, "/continuum/diffusion/term");
  if (info.composition_parameter < 0) return 0.0;
  const auto k = static_cast<std::size_t>(info.composition_parameter);
  if (k >= spec.diffusion.parameters.size())
    throw InputError("/continuum/diffusion: the " + spec.diffusion.name + " term needs its parameter " +
                     info.parameters[k].name);
  return spec.diffusion.parameters[k];
}

namespace {

template <class Info>
void list_family(std::ostringstream& out, const char* title, const std::vector<Info>& table) {
  out << title << "\n";
  for (const auto& info : table) {
    out << "  " << info.name << ": " << info.help << "\n";
    for (const auto& p : info.parameters) {
      out << "      " << p.name << " (" << p.range.describe() << "): " << p.help;
      if (p.default_value) {
        out << "; default at R = 1.5, d_S = 1: " << p.default_value(1.0, 1.5);
      } else {
        out << "; required";
      }
      out << "\n";
    }
  }
}

}  // namespace

const SegregationTermInfo& find_segregation_term(const std::string& name, const std::string& pointer) {
  return find_named(segregation_terms(), name, "segregation term", pointer);
}

const DiffusionTermInfo& find_diffusion_term(const std::string& name, const std::string& pointer) {
  return find_named(diffusion_terms(), name, "diffusion term", pointer);
}

std::string list_terms() {
  std::ostringstream out;
  list_family(out, "segregation terms (list under /continuum/segregation, summed):", segregation_terms());
  list_family(out, "diffusion terms (one, /continuum/diffusion; optional d_mean fixes dbar):", diffusion_terms());
  out << "factors (/continuum/factors):\n"
      << "  asymmetry {alpha in [0, 1]}: q *= 1 - alpha c\n"
      << "  pressure_weakening {p_ref > 0, beta >= 0 (1)}: q *= (1 + p/p_ref)^-beta\n";
  return out.str();
}

void add_field_needs(FieldNeeds& to, const FieldNeeds& n) {
  to.shear_rate |= n.shear_rate;
  to.shear_rate_gradient |= n.shear_rate_gradient;
  to.temperature |= n.temperature;
  to.pressure |= n.pressure;
  to.solid_fraction |= n.solid_fraction;
  to.inertial_number |= n.inertial_number;
}

FieldNeeds required_fields(const ContinuumCase& spec) {
  FieldNeeds needs;
  for (const auto& term : spec.segregation) {
    for (const auto& info : segregation_terms()) {
      if (term.name == info.name) add_field_needs(needs, info.needs);
    }
  }
  for (const auto& info : diffusion_terms()) {
    if (spec.diffusion.name == info.name) add_field_needs(needs, info.needs);
  }
  if (spec.factors.pressure_reference) needs.pressure = true;
  // Derived fields pull in what they are computed from.
  if (needs.temperature && spec.kinematics.temperature &&
      spec.kinematics.temperature->kind == TemperatureSpec::Kind::power_of_shear) {
    needs.shear_rate = true;
  }
  if (needs.pressure &&
      (!spec.kinematics.pressure || spec.kinematics.pressure->kind == PressureSpec::Kind::hydrostatic)) {
    needs.solid_fraction = true;
  }
  return needs;
}

}  // namespace granseg::continuum
