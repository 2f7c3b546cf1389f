#include "calibration/closure_predictions.hpp"

#include "calibration/closure_file.hpp"
#include "calibration/inverse_fit.hpp"
#include "calibration/segregation_laws.hpp"
#include "common/errors.hpp"

#include <algorithm>
#include <cmath>

namespace granseg::calibration {

namespace {

bool differs(double a, double b, double relative) {
  return std::abs(a - b) > relative * std::max(std::abs(a), std::abs(b));
}

void check_mixture(const Json& closure, const std::string& origin, const BedData& bed) {
  const Json& mixture = closure["mixture"];
  const double R = mixture["R"].get<double>(), d_S = mixture["d_S"].get<double>(), H = mixture["H"].get<double>();
  if (differs(R, bed.R, 1e-9))
    throw InputError(origin + ": /mixture/R: the closure was fitted for R = " + format_number(R) + ", but " +
                     bed.source + " holds a mixture with R = " + format_number(bed.R));
  if (differs(d_S, bed.d_S, 1e-9))
    throw InputError(origin + ": /mixture/d_S: the closure was fitted for d_S = " + format_number(d_S) + ", but " +
                     bed.source + " has d_S = " + format_number(bed.d_S));
  if (std::abs(H - bed.H) > closure_height_tolerance * bed.H)
    throw InputError(origin + ": /mixture/H: the closure was fitted for a bed of H = " + format_number(H) +
                     " d_S, but " + bed.source + " holds a bed of H = " + format_number(bed.H) + " d_S (more than " +
                     format_number(100 * closure_height_tolerance) + " % apart: another scene?)");
  const Json& fits = closure["fits"];
  if (fits.is_object() && fits.contains("bed") && fits["bed"].is_object() && fits["bed"].contains("U") &&
      fits["bed"]["U"].is_number()) {
    const double U = fits["bed"]["U"].get<double>();
    if (differs(U, bed.U, 1e-9))
      throw InputError(origin + ": /fits/bed/U: the closure was fitted at wall speed U = " + format_number(U) +
                       ", but " + bed.source + " was sheared at U = " + format_number(bed.U));
  }
}

// The continuum block every law shares, with the report's grid and tolerances.
Json base_block(const Json& closure, const std::string& origin, const BedCalibrationSettings& settings) {
  Json block;
  const Json& fits = closure["fits"];
  if (fits.is_object() && fits.contains("continuum")) {
    block = fits["continuum"];
    if (!block.is_object()) throw InputError(origin + ": /fits/continuum: expected a continuum block (object)");
  } else {
    block = closure_continuum_terms(closure, origin);
    block["H"] = closure["mixture"]["H"];
    block["d_S"] = closure["mixture"]["d_S"];
    block["R"] = closure["mixture"]["R"];
    block["c_mean"] = 0.5;  // replaced by the DEM's own profile in every prediction
    block["initial"] = {{"kind", "mixed"}};
    block["time"] = {{"t_end", 1.0}, {"outputs", 1}};
  }
  block["grid"] = {{"kind", "uniform"}, {"cells", settings.cells}};
  block["solver"] = {{"rtol", settings.rtol}, {"atol", settings.atol}};
  return block;
}

// The values of `law` stored in a fit entry: values_used when present, else parameters/*/value.
// Empty with a reason when a value is missing or null.
std::vector<double> stored_values(const Json& entry, const SegregationLaw& law, const std::string& pointer,
                                  std::string& reason) {
  if (!entry.is_object()) throw InputError(pointer + ": expected a fit (object), got " + describe_value(entry));
  const bool used = entry.contains("values_used");
  const Json& source = used ? entry["values_used"] : entry.contains("parameters") ? entry["parameters"] : Json();
  std::vector<double> values;
  for (const auto& p : law.parameters) {
    const std::string key = pointer + (used ? "/values_used/" : "/parameters/") + p.name;
    if (!source.is_object() || !source.contains(p.name)) throw InputError(key + ": missing");
    const Json& v = used ? source[p.name] : source[p.name].contains("value") ? source[p.name]["value"] : Json();
    if (v.is_null()) {
      const Json& quality = entry.contains("quality") ? entry["quality"] : Json();
      reason = "no finite value of " + std::string(p.name) +
               (quality.is_object() && quality.contains("reason") && quality["reason"].is_string()
                    ? " (" + quality["reason"].get<std::string>() + ")"
                    : std::string());
      return {};
    }
    if (!v.is_number()) throw InputError(key + ": expected a number, got " + describe_value(v));
    values.push_back(v.get<double>());
  }
  return values;
}

double stored_aic(const Json& entry) {
  if (entry.contains("quality") && entry["quality"].is_object() && entry["quality"].contains("aic") &&
      entry["quality"]["aic"].is_number())
    return entry["quality"]["aic"].get<double>();
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

ClosurePredictions predictions_from_closure(const Json& closure, const std::string& origin, const BedData& bed,
                                            const BedCalibrationSettings& settings) {
  check_mixture(closure, origin, bed);
  ClosurePredictions out;
  out.preferred = closure["segregation"]["law"].get<std::string>();

  const Json block = base_block(closure, origin, settings);
  continuum::ContinuumCase base;
  try {
    Json resolved;
    base = continuum::parse_continuum_case(JsonReader(block, "/fits/continuum", resolved));
  } catch (const InputError& e) {
    throw InputError(origin + ": " + e.what());
  }
  base.solver.max_wall_seconds = 120;  // as in the calibration's own runs

  // Which entries hold the candidates.
  const Json& fits = closure["fits"];
  Json entries = Json::object();
  std::string pointer;
  if (fits.is_object() && fits.contains("candidates") && fits["candidates"].is_object()) {
    entries = fits["candidates"];
    out.candidates_from = "fits/candidates";
  } else if (fits.is_object() && fits.contains("local_segregation") && fits["local_segregation"].is_object()) {
    entries = fits["local_segregation"];
    out.candidates_from = "fits/local_segregation";
  } else {
    entries[out.preferred] = closure["segregation"];
    out.candidates_from = "segregation";
  }
  pointer = "/" + out.candidates_from;
  for (const auto& [name, entry] : entries.items()) find_segregation_law(name, origin + ": " + pointer + "/" + name);

  const std::vector<std::string> wanted = settings.candidates.empty() ? segregation_law_names() : settings.candidates;
  for (std::size_t k = 0; k < wanted.size(); ++k) {
    const std::string& name = wanted[k];
    if (!entries.contains(name)) {
      if (settings.candidates.empty()) continue;
      std::string held;
      for (const auto& [n, e] : entries.items()) held += (held.empty() ? "" : ", ") + n;
      throw InputError("/report/candidates/" + std::to_string(k) + ": law \"" + name + "\" is not in " + origin +
                       " (its " + out.candidates_from + " hold: " + held + ")");
    }
    const SegregationLaw& law = find_segregation_law(name, pointer);
    std::string reason;
    const std::vector<double> values = stored_values(entries[name], law, origin + ": " + pointer + "/" + name, reason);
    if (values.empty()) {
      out.skipped.push_back(name + ": " + reason);
      continue;
    }
    continuum::ContinuumCase spec = law.continuum_case(base, values);
    try {
      continuum::check_continuum_case(spec);
    } catch (const InputError& e) {
      throw InputError(origin + ": " + pointer + "/" + name + ": the stored values do not make a valid case (" +
                       e.what() + ")");
    }
    out.candidates.push_back({name, spec, stored_aic(entries[name])});
  }
  if (out.candidates.empty())
    throw InputError(origin + ": " + pointer + ": no candidate law with finite values to predict with");
  return out;
}

}  // namespace granseg::calibration
