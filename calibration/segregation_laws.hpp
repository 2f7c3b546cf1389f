#pragma once
// The candidate segregation-velocity laws the calibration compares. A candidate is a row
// {name, continuum terms, asymmetry}: the sum of one or more segregation terms of the continuum's
// term table (continuum/terms.cpp), optionally times the asymmetry factor 1 - alpha c. Its
// parameters, their domains, units and start values and its q(z, c) all come from that table, so
// a law fitted here is the law the continuum runs (docs/closures.md). The candidates: shear-rate
// and temperature driven, each with and without the asymmetry factor; their sum with a temperature
// part of free sign (does the DEM send large grains to hotter or colder places? the data decide);
// and the kinematic (inverse, Jing et al. 2021) term with and without the asymmetry factor.
//
// Local regression: with the flux of large particles relative to the bulk F = q c (1 - c), the
// species velocities relative to the bulk are omega_L = q (1 - c) and omega_S = -q c. Both are
// fitted together, sample by sample (z, t), by least squares; laws are ranked by AIC.
#include "calibration/least_squares.hpp"
#include "common/json_input.hpp"
#include "continuum/case.hpp"
#include "continuum/terms.hpp"

#include <string>
#include <vector>

namespace granseg::calibration {

// The local state at one coarse-grained sample (z, t): the concentration and what the
// continuum's terms read at that height.
struct LocalState {
  double c = 0.0;                         // large-particle concentration
  continuum::PointKinematics kinematics;  // gdot, dgdot/dz, T, p, phi, pressure head
};

// How a fit moves a parameter: through log (positive), logit (unit interval) or freely.
enum class ParameterDomain { positive, unit_interval, any };

// The fit variable theta of a parameter and back: v = exp(theta) (positive), 1 / (1 + exp(-theta))
// (unit interval) or theta, so that no trial step of a fit leaves the continuum's valid range.
// to_theta keeps v off the domain's edges (1e-12 for ln, 1e-6 for the logit).
double to_natural(ParameterDomain d, double theta);
double natural_derivative(ParameterDomain d, double theta);  // dv/dtheta
double to_theta(ParameterDomain d, double v);

struct LawParameter {
  const char* name;
  const char* unit;
  ParameterDomain domain;
  bool linear;                           // q is linear in it (continuum::ParameterInfo::linear)
  const continuum::ParameterInfo* info;  // its row in the continuum's term table
  bool neutral_start;                    // starts at 0 instead of the table's start
};

// A candidate resolved against the continuum's term table.
struct SegregationLaw {
  const char* name;
  const char* help;
  std::vector<const continuum::SegregationTermInfo*> terms;
  bool asymmetry = false;  // last parameter: alpha of q *= 1 - alpha c
  // Each term's parameters in order, then alpha. A free-sign parameter of a term after the first
  // starts at 0 (neutral: the data decide its sign); the others at the table's start.
  std::vector<LawParameter> parameters;
  continuum::FieldNeeds needs;

  // The velocity scale at one sample, by the continuum's own term functions.
  double q(const double* values, const LocalState& s) const;
  // `base` with this law's terms and asymmetry factor (other fields kept); std::invalid_argument
  // on a wrong number of values.
  continuum::ContinuumCase continuum_case(const continuum::ContinuumCase& base,
                                          const std::vector<double>& values) const;
};

const std::vector<SegregationLaw>& segregation_laws();
// InputError "<pointer>: unknown segregation law 'x' (did you mean 'y'?); known: ..."
const SegregationLaw& find_segregation_law(const std::string& name, const std::string& pointer);
std::vector<std::string> segregation_law_names();
std::string list_segregation_laws();

// The law's start values (published defaults) for a mixture.
std::vector<double> law_start(const SegregationLaw& law, double d_S, double R);
// {"segregation": [...], "factors": {...}} for a continuum block (closure files, case files).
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
FitResult fit_local_segregation(const std::vector<SegregationSample>& samples, const SegregationLaw& law, double d_S,
                                double R);
// Every law in `names` (all laws when empty), with delta AIC; laws needing T are skipped (with a
// reason) when every sample has T = 0.
std::vector<LocalLawFit> fit_local_laws(const std::vector<SegregationSample>& samples, double d_S, double R,
                                        const std::vector<std::string>& names = {});

}  // namespace granseg::calibration
