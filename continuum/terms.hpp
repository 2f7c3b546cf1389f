#pragma once
// The one registry of closure terms. Each entry names a term, its parameters (range, default,
// help), the kinematic fields it reads and the function that evaluates it; the case file picks
// terms by name from here, `granseg solve --list-terms` prints list_terms(), and an unknown name
// fails with "unknown term 'x' (did you mean ...)".
//
// Every segregation term is a velocity scale q(z) that does not depend on c; the terms are summed
// and then multiplied by the optional factors (asymmetry in c, pressure weakening in z). Every
// diffusion term is D(z, c) = coefficient(z) * dbar(c)^exponent, times (1 - beta c) for the terms
// with a composition parameter beta (diffusion that falls where large grains collect).
#include "continuum/case.hpp"
#include "continuum/closures.hpp"

#include <optional>
#include <string>
#include <vector>

namespace granseg::continuum {

// Which kinematic fields a case needs; a field nobody reads is neither required nor computed.
struct FieldNeeds {
  bool shear_rate = false;
  bool shear_rate_gradient = false;
  bool temperature = false;
  bool pressure = false;
  bool solid_fraction = false;
  bool inertial_number = false;  // from gdot, p and phi
};

// to |= n, field by field: the fields a sum of closures needs.
void add_field_needs(FieldNeeds& to, const FieldNeeds& n);

// One parameter of a term or factor. The case file reads it with `range` and `default_value`;
// calibration fits it in the domain that `range` implies (positive, unit interval or free) from
// `fit_start`, and reports it in `unit`.
struct ParameterInfo {
  const char* name;
  const char* unit;
  const char* help;
  Range range;
  // Default from the mixture (d_S, R); nullptr means the parameter is required in a case file.
  double (*default_value)(double d_S, double R);
  // Where a fit starts; nullptr means default_value.
  double (*fit_start)(double d_S, double R) = nullptr;
  // q or D is linear in this parameter at fixed others: central differences of the closure (the
  // sensitivities and the band) are then exact to round-off, else second order in the step.
  bool linear = true;

  double start(double d_S, double R) const { return fit_start ? fit_start(d_S, R) : default_value(d_S, R); }
};

// What every row of the two term tables has: the name a case file uses, the help that
// `--list-terms` prints, the parameters, and the fields the term reads.
struct TermInfo {
  const char* name;
  const char* help;
  std::vector<ParameterInfo> parameters;
  FieldNeeds needs;
};

struct SegregationTermInfo : TermInfo {
  double (*q)(const double* parameters, const PointKinematics& point);
};

struct DiffusionTermInfo : TermInfo {
  double (*coefficient)(const double* parameters, const PointKinematics& point);
  int dbar_exponent;  // D = coefficient * dbar^dbar_exponent
  // Index of the parameter beta of D *= 1 - beta c, or -1 for a term without that factor.
  int composition_parameter = -1;
};

const std::vector<SegregationTermInfo>& segregation_terms();
const std::vector<DiffusionTermInfo>& diffusion_terms();
// The parameter of the asymmetry factor q *= 1 - alpha c (/continuum/factors/asymmetry/alpha).
const ParameterInfo& asymmetry_parameter();
// beta of the case's diffusion term (D *= 1 - beta c); 0 for a term without it.
double diffusion_composition(const ContinuumCase& spec);
// D of a diffusion term at one point, from the row alone: coefficient(parameters, point) *
// dbar^dbar_exponent, times 1 - beta c for a term with a composition parameter. For callers that
// need D itself (the calibration's plotted fits); the model's assembly keeps its own factors,
// since it also needs their derivatives.
double diffusion_value(const DiffusionTermInfo& info, const double* parameters, const PointKinematics& point,
                       double dbar, double c);

// InputError "<pointer>: unknown segregation term 'x' (did you mean 'y'?); known: ..."
const SegregationTermInfo& find_segregation_term(const std::string& name, const std::string& pointer);
const DiffusionTermInfo& find_diffusion_term(const std::string& name, const std::string& pointer);

// Human-readable table of every term, its parameters and defaults (for --list-terms).
std::string list_terms();

FieldNeeds required_fields(const ContinuumCase& spec);

}  // namespace granseg::continuum
