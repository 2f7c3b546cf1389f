#pragma once
// The candidate segregation-velocity laws the calibration compares, in ONE table: shear-rate and
// temperature driven, each with and without the concentration asymmetry factor, their sum with a
// temperature part of free sign (does the DEM send large grains to hotter or colder places?
// docs/closures.md leaves it to the data), and the kinematic (inverse, Jing et al. 2021) term with and
// without the asymmetry factor. Each law knows its parameters,
// their domains and defaults, its q(z, c), and how it is written as continuum case terms, so the
// local regression, the global inverse fit and the closure file all speak of the same laws.
//
// Local regression: with the flux of large particles relative to the bulk F = q c (1 - c), the
// species velocities relative to the bulk are omega_L = q (1 - c) and omega_S = -q c. Both are
// fitted together, sample by sample (z, t), by least squares; laws are ranked by AIC.
#include "calibration/least_squares.hpp"
#include "common/json_input.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

// The local state at one coarse-grained sample (z, t).
struct LocalState {
  double c = 0.0;         // large-particle concentration
  double gdot = 0.0;      // shear rate
  double dgdot_dz = 0.0;  // its gradient
  double T = 0.0;         // granular temperature
  double head = 0.0;      // pressure head l_p = p / (phi rho g)
};

enum class ParameterDomain { positive, unit_interval, any };

struct LawParameter {
  const char* name;
  const char* unit;
  ParameterDomain domain;
  double (*start)(double d_S, double R);  // published value or a neutral start
};

struct SegregationLaw {
  const char* name;
  const char* help;
  std::vector<LawParameter> parameters;
  bool needs_temperature;
  bool needs_kinematic;  // gradient of gdot and the pressure head
  double (*q)(const double* p, const LocalState& s);
  // The law as continuum terms: fills the "segregation" array and the "factors" object.
  void (*to_continuum)(const double* p, Json& segregation, Json& factors);
};

const std::vector<SegregationLaw>& segregation_laws();
// InputError "<pointer>: unknown segregation law 'x' (did you mean 'y'?); known: ..."
const SegregationLaw& find_segregation_law(const std::string& name, const std::string& pointer);
std::vector<std::string> segregation_law_names();
std::string list_segregation_laws();

// The law's start values (published defaults) for a mixture.
std::vector<double> law_start(const SegregationLaw& law, double d_S, double R);
// {"segregation": [...], "factors": {...}} for a continuum block.
Json law_continuum_terms(const SegregationLaw& law, const std::vector<double>& values);

struct SegregationSample {
  LocalState state;
  double omega_L = 0.0;
  double omega_S = 0.0;
  double weight_L = 1.0;  // 1 / sigma^2 of omega_L
  double weight_S = 1.0;
};

struct LocalLawFit {
  std::string law;
  FitResult fit;
  double delta_aic = 0.0;  // AIC minus the best identifiable law's AIC
};

// One law on the samples (the law's unused fields may be zero).
FitResult fit_local_segregation(const std::vector<SegregationSample>& samples, const SegregationLaw& law,
                                double d_S, double R);
// Every law in `names` (all laws when empty), with delta AIC; laws needing T are skipped (with a
// reason) when every sample has T = 0.
std::vector<LocalLawFit> fit_local_laws(const std::vector<SegregationSample>& samples, double d_S, double R,
                                        const std::vector<std::string>& names = {});

}  // namespace granseg::calibration
