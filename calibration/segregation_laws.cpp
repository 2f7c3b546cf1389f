#include "calibration/segregation_laws.hpp"

#include "common/errors.hpp"
#include "continuum/closures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace granseg::calibration {

namespace {

// One candidate: a name, the continuum terms it sums, and whether q carries 1 - alpha c. Adding a
// candidate on existing terms is one row here; a new term is one row in continuum/terms.cpp.
struct CandidateRow {
  const char* name;
  const char* help;
  std::vector<const char*> terms;
  bool asymmetry;
};

const std::vector<CandidateRow>& candidate_rows() {
  static const std::vector<CandidateRow> rows = {
      {"shear_rate", "q = S gdot (Fan et al. 2014)", {"shear_rate"}, false},
      {"shear_rate_asymmetric", "q = S gdot (1 - alpha c) (van der Vaart 2015)", {"shear_rate"}, true},
      {"temperature", "q = S_T sqrt(T) (seed paper's collapse)", {"temperature"}, false},
      {"temperature_asymmetric", "q = S_T sqrt(T) (1 - alpha c)", {"temperature"}, true},
      {"shear_rate_temperature",
       "q = S gdot + S_T sqrt(T); S_T < 0 sends large grains down where the flow is slow but agitated",
       {"shear_rate", "temperature"},
       false},
      {"kinematic",
       "q = S (gdot + kappa l_p dgdot/dz) (Jing et al. 2021; inverse near the bottom)",
       {"kinematic"},
       false},
      {"kinematic_asymmetric", "q = S (gdot + kappa l_p dgdot/dz) (1 - alpha c)", {"kinematic"}, true},
      {"inertial", "q = S gdot I / (I + I_0) (weakened where the flow is quasi-static)", {"inertial"}, false},
  };
  return rows;
}

ParameterDomain fit_domain(const continuum::ParameterInfo& p) {
  const Range& r = p.range;
  if (r.lo == 0.0 && r.hi == 1.0) return ParameterDomain::unit_interval;
  if (r.lo == 0.0 && std::isinf(r.hi)) return ParameterDomain::positive;
  if (std::isinf(r.lo) && std::isinf(r.hi)) return ParameterDomain::any;
  throw std::logic_error(std::string("parameter ") + p.name + ": no fit domain for the range " + r.describe());
}

void add_parameter(SegregationLaw& law, const continuum::ParameterInfo& p, bool neutral_start) {
  law.parameters.push_back({p.name, p.unit, fit_domain(p), p.linear, &p, neutral_start});
}

SegregationLaw resolve(const CandidateRow& row) {
  SegregationLaw law{row.name, row.help, {}, row.asymmetry, {}, {}};
  for (std::size_t t = 0; t < row.terms.size(); ++t) {
    const auto& term = continuum::find_segregation_term(row.terms[t], std::string("candidate ") + row.name);
    law.terms.push_back(&term);
    continuum::add_field_needs(law.needs, term.needs);
    for (const auto& p : term.parameters) add_parameter(law, p, t > 0 && fit_domain(p) == ParameterDomain::any);
  }
  if (row.asymmetry) add_parameter(law, continuum::asymmetry_parameter(), false);
  return law;
}

std::vector<SegregationLaw> resolve_all() {
  std::vector<SegregationLaw> laws;
  for (const auto& row : candidate_rows()) laws.push_back(resolve(row));
  return laws;
}

void check_count(const SegregationLaw& law, std::size_t count) {
  if (count != law.parameters.size())
    throw std::invalid_argument(std::string("law ") + law.name + ": " + std::to_string(count) +
                                " parameter values for " + std::to_string(law.parameters.size()) + " parameters");
}

}  // namespace

double SegregationLaw::q(const double* values, const LocalState& s) const {
  // The same sum, in the same order, as the continuum's closure_scales(); then the factor.
  double sum = 0.0;
  std::size_t offset = 0;
  for (const auto* term : terms) {
    sum += term->q(values + offset, s.kinematics);
    offset += term->parameters.size();
  }
  return asymmetry ? sum * continuum::asymmetry_factor(values[offset], s.c) : sum;
}

continuum::ContinuumCase SegregationLaw::continuum_case(const continuum::ContinuumCase& base,
                                                        const std::vector<double>& values) const {
  check_count(*this, values.size());
  continuum::ContinuumCase spec = base;
  spec.segregation.clear();
  std::size_t offset = 0;
  for (const auto* term : terms) {
    const auto first = values.begin() + static_cast<std::ptrdiff_t>(offset);
    spec.segregation.push_back({term->name, {first, first + static_cast<std::ptrdiff_t>(term->parameters.size())}});
    offset += term->parameters.size();
  }
  spec.factors.asymmetry_alpha = asymmetry ? values[offset] : 0.0;
  return spec;
}

const std::vector<SegregationLaw>& segregation_laws() {
  static const std::vector<SegregationLaw> laws = resolve_all();
  return laws;
}

std::vector<std::string> segregation_law_names() {
  std::vector<std::string> names;
  for (const auto& law : segregation_laws()) names.emplace_back(law.name);
  return names;
}

const SegregationLaw& find_segregation_law(const std::string& name, const std::string& pointer) {
  return find_named(segregation_laws(), name, "segregation law", pointer);
}

std::string list_segregation_laws() {
  std::ostringstream out;
  for (const auto& law : segregation_laws()) {
    out << law.name << ": " << law.help << "\n   parameters:";
    for (const auto& p : law.parameters) out << " " << p.name << " [" << p.unit << "]";
    out << "\n";
  }
  return out.str();
}

std::vector<double> law_start(const SegregationLaw& law, double d_S, double R) {
  std::vector<double> b;
  for (const auto& p : law.parameters) b.push_back(p.neutral_start ? 0.0 : p.info->start(d_S, R));
  return b;
}

Json law_continuum_terms(const SegregationLaw& law, const std::vector<double>& values) {
  const continuum::ContinuumCase spec = law.continuum_case(continuum::ContinuumCase{}, values);
  Json seg = Json::array();
  for (std::size_t t = 0; t < spec.segregation.size(); ++t) {
    Json term = {{"term", spec.segregation[t].name}};
    for (std::size_t k = 0; k < law.terms[t]->parameters.size(); ++k)
      term[law.terms[t]->parameters[k].name] = spec.segregation[t].parameters[k];
    seg.push_back(term);
  }
  Json factors = Json::object();
  if (law.asymmetry) factors["asymmetry"] = {{"alpha", spec.factors.asymmetry_alpha}};
  return {{"segregation", seg}, {"factors", factors}};
}

FitResult fit_local_segregation(const std::vector<SegregationSample>& samples, const SegregationLaw& law, double d_S,
                                double R) {
  std::vector<std::string> names, units;
  for (const auto& p : law.parameters) {
    names.emplace_back(p.name);
    units.emplace_back(p.unit);
  }
  const std::size_t n = 2 * samples.size();
  NonlinearOptions options;
  double mean = 0.0, wsum = 0.0;
  for (const auto& s : samples) {
    mean += s.weight_L * s.omega_L + s.weight_S * s.omega_S;
    wsum += s.weight_L + s.weight_S;
  }
  mean = wsum > 0 ? mean / wsum : 0.0;
  for (const auto& s : samples)
    options.total_sum_of_squares +=
        s.weight_L * (s.omega_L - mean) * (s.omega_L - mean) + s.weight_S * (s.omega_S - mean) * (s.omega_S - mean);
  const auto residual = [&](const std::vector<double>& b, std::vector<double>& r) {
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const auto& s = samples[k];
      const double q = law.q(b.data(), s.state);
      r[2 * k] = std::sqrt(s.weight_L) * (s.omega_L - q * (1.0 - s.state.c));
      r[2 * k + 1] = std::sqrt(s.weight_S) * (s.omega_S + q * s.state.c);
    }
  };
  return nonlinear_fit(residual, n, law_start(law, d_S, R), names, units, std::string(law.name) + ": " + law.help,
                       options);
}

std::vector<LocalLawFit> fit_local_laws(const std::vector<SegregationSample>& samples, double d_S, double R,
                                        const std::vector<std::string>& names) {
  bool have_T = false;
  for (const auto& s : samples) have_T = have_T || s.state.kinematics.T > 0;
  std::vector<LocalLawFit> out;
  for (const auto& law : segregation_laws()) {
    if (!names.empty() && std::find(names.begin(), names.end(), law.name) == names.end()) continue;
    LocalLawFit entry;
    entry.law = law.name;
    if (law.needs.temperature && !have_T) {
      entry.fit.model = law.help;
      entry.fit.reason = "no temperature in the data";
    } else {
      entry.fit = fit_local_segregation(samples, law, d_S, R);
    }
    out.push_back(std::move(entry));
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& e : out)
    if (e.fit.identifiable) best = std::min(best, e.fit.aic);
  for (auto& e : out) e.delta_aic = e.fit.identifiable ? e.fit.aic - best : std::numeric_limits<double>::infinity();
  return out;
}

double to_natural(ParameterDomain d, double theta) {
  switch (d) {
    case ParameterDomain::positive:
      return std::exp(theta);
    case ParameterDomain::unit_interval:
      return 1.0 / (1.0 + std::exp(-theta));
    case ParameterDomain::any:
      break;
  }
  return theta;
}

double natural_derivative(ParameterDomain d, double theta) {
  const double v = to_natural(d, theta);
  switch (d) {
    case ParameterDomain::positive:
      return v;
    case ParameterDomain::unit_interval:
      return v * (1.0 - v);
    case ParameterDomain::any:
      break;
  }
  return 1.0;
}

double to_theta(ParameterDomain d, double v) {
  switch (d) {
    case ParameterDomain::positive:
      return std::log(std::max(v, 1e-12));
    case ParameterDomain::unit_interval: {
      const double u = std::clamp(v, 1e-6, 1.0 - 1e-6);
      return std::log(u / (1.0 - u));
    }
    case ParameterDomain::any:
      break;
  }
  return v;
}

}  // namespace granseg::calibration
