#include "calibration/segregation_laws.hpp"

#include "common/errors.hpp"
#include "continuum/closures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace granseg::calibration {

namespace {

using continuum::asymmetry_factor;
using continuum::kinematic_segregation;
using continuum::shear_rate_segregation;
using continuum::temperature_segregation;

double start_S(double d_S, double R) { return continuum::default_shear_segregation(d_S, R); }
double start_S_T(double d_S, double R) { return continuum::default_shear_segregation(d_S, R); }
double start_kappa(double, double R) { return continuum::jing_f_k(R) / continuum::jing_f_g(R); }
double start_alpha(double, double) { return 0.2; }
// The temperature part of a two-term law starts neutral: the data decide its sign.
double start_zero(double, double) { return 0.0; }

const LawParameter S{"S", "d_S", ParameterDomain::positive, start_S};
const LawParameter S_T{"S_T", "1", ParameterDomain::any, start_S_T};
const LawParameter kappa{"kappa", "1", ParameterDomain::positive, start_kappa};
const LawParameter S_T_second{"S_T", "1", ParameterDomain::any, start_zero};
const LawParameter alpha{"alpha", "1", ParameterDomain::unit_interval, start_alpha};

Json term(const char* name, std::initializer_list<std::pair<const char*, double>> values) {
  Json t = {{"term", name}};
  for (const auto& [k, v] : values) t[k] = v;
  return t;
}

const std::vector<SegregationLaw> law_table = {
    {"shear_rate", "q = S gdot (Fan et al. 2014)", {S}, false, false,
     [](const double* p, const LocalState& s) { return shear_rate_segregation(p[0], s.gdot); },
     [](const double* p, Json& seg, Json&) { seg.push_back(term("shear_rate", {{"S", p[0]}})); }},
    {"shear_rate_asymmetric", "q = S gdot (1 - alpha c) (van der Vaart 2015)", {S, alpha}, false, false,
     [](const double* p, const LocalState& s) {
       return shear_rate_segregation(p[0], s.gdot) * asymmetry_factor(p[1], s.c);
     },
     [](const double* p, Json& seg, Json& f) {
       seg.push_back(term("shear_rate", {{"S", p[0]}}));
       f["asymmetry"] = {{"alpha", p[1]}};
     }},
    {"temperature", "q = S_T sqrt(T) (seed paper's collapse)", {S_T}, true, false,
     [](const double* p, const LocalState& s) { return temperature_segregation(p[0], s.T); },
     [](const double* p, Json& seg, Json&) { seg.push_back(term("temperature", {{"S_T", p[0]}})); }},
    {"temperature_asymmetric", "q = S_T sqrt(T) (1 - alpha c)", {S_T, alpha}, true, false,
     [](const double* p, const LocalState& s) {
       return temperature_segregation(p[0], s.T) * asymmetry_factor(p[1], s.c);
     },
     [](const double* p, Json& seg, Json& f) {
       seg.push_back(term("temperature", {{"S_T", p[0]}}));
       f["asymmetry"] = {{"alpha", p[1]}};
     }},
    {"shear_rate_temperature",
     "q = S gdot + S_T sqrt(T); S_T < 0 sends large grains down where the flow is slow but agitated", {S, S_T_second},
     true, false,
     [](const double* p, const LocalState& s) {
       return shear_rate_segregation(p[0], s.gdot) + temperature_segregation(p[1], s.T);
     },
     [](const double* p, Json& seg, Json&) {
       seg.push_back(term("shear_rate", {{"S", p[0]}}));
       seg.push_back(term("temperature", {{"S_T", p[1]}}));
     }},
    {"kinematic", "q = S (gdot + kappa l_p dgdot/dz) (Jing et al. 2021; inverse near the bottom)", {S, kappa},
     false, true,
     [](const double* p, const LocalState& s) {
       return kinematic_segregation(p[0], p[1], s.gdot, s.dgdot_dz, s.head);
     },
     [](const double* p, Json& seg, Json&) { seg.push_back(term("kinematic", {{"S", p[0]}, {"kappa", p[1]}})); }},
    {"kinematic_asymmetric", "q = S (gdot + kappa l_p dgdot/dz) (1 - alpha c)", {S, kappa, alpha}, false, true,
     [](const double* p, const LocalState& s) {
       return kinematic_segregation(p[0], p[1], s.gdot, s.dgdot_dz, s.head) * asymmetry_factor(p[2], s.c);
     },
     [](const double* p, Json& seg, Json& f) {
       seg.push_back(term("kinematic", {{"S", p[0]}, {"kappa", p[1]}}));
       f["asymmetry"] = {{"alpha", p[2]}};
     }},
};

}  // namespace

const std::vector<SegregationLaw>& segregation_laws() { return law_table; }

std::vector<std::string> segregation_law_names() {
  std::vector<std::string> names;
  for (const auto& law : law_table) names.emplace_back(law.name);
  return names;
}

const SegregationLaw& find_segregation_law(const std::string& name, const std::string& pointer) {
  for (const auto& law : law_table)
    if (name == law.name) return law;
  const auto names = segregation_law_names();
  const std::string hint = closest_name(name, names);
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw InputError(pointer + ": unknown segregation law '" + name + "'" +
                   (hint.empty() ? "" : " (did you mean '" + hint + "'?)") + "; known: " + known);
}

std::string list_segregation_laws() {
  std::ostringstream out;
  for (const auto& law : law_table) {
    out << law.name << ": " << law.help << "\n   parameters:";
    for (const auto& p : law.parameters) out << " " << p.name << " [" << p.unit << "]";
    out << "\n";
  }
  return out.str();
}

std::vector<double> law_start(const SegregationLaw& law, double d_S, double R) {
  std::vector<double> b;
  for (const auto& p : law.parameters) b.push_back(p.start(d_S, R));
  return b;
}

Json law_continuum_terms(const SegregationLaw& law, const std::vector<double>& values) {
  if (values.size() != law.parameters.size())
    throw std::invalid_argument(std::string("law ") + law.name + ": wrong number of parameter values");
  Json seg = Json::array();
  Json factors = Json::object();
  law.to_continuum(values.data(), seg, factors);
  return {{"segregation", seg}, {"factors", factors}};
}

FitResult fit_local_segregation(const std::vector<SegregationSample>& samples, const SegregationLaw& law,
                                double d_S, double R) {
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
  for (const auto& s : samples) have_T = have_T || s.state.T > 0;
  std::vector<LocalLawFit> out;
  for (const auto& law : law_table) {
    if (!names.empty() && std::find(names.begin(), names.end(), law.name) == names.end()) continue;
    LocalLawFit entry;
    entry.law = law.name;
    if (law.needs_temperature && !have_T) {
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

}  // namespace granseg::calibration
