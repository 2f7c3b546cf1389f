#include "calibration/closure_case.hpp"

#include "calibration/closure_file.hpp"
#include "common/errors.hpp"

#include <cmath>

namespace granseg::calibration {

namespace {

// The mean of a piecewise-linear table over its span (trapezoids).
double table_mean(const Json& table) {
  const Json& z = table["z"];
  const Json& v = table["value"];
  double area = 0.0;
  for (std::size_t i = 1; i < z.size(); ++i)
    area += 0.5 * (v[i].get<double>() + v[i - 1].get<double>()) * (z[i].get<double>() - z[i - 1].get<double>());
  const double span = z.back().get<double>() - z.front().get<double>();
  return span > 0.0 ? area / span : v.front().get<double>();
}

}  // namespace

Json case_with_closure(const Json& case_source, const std::string& case_origin, const Json& closure,
                       const std::string& closure_origin) {
  const Json& fits = closure["fits"];
  Json block;
  if (fits.contains("continuum") && fits["continuum"].is_object()) {
    const Json& runnable = fits["continuum"];
    block = Json::object();
    for (const char* key : {"H", "d_S", "R", "kinematics", "segregation", "diffusion", "factors", "d_mean"})
      if (runnable.contains(key)) block[key] = runnable[key];
    if (runnable.contains("initial") && runnable["initial"].is_object() && runnable["initial"].contains("z"))
      block["c_mean"] = table_mean(runnable["initial"]);
  } else {
    block = closure_continuum_terms(closure, closure_origin);
    block["H"] = closure["mixture"]["H"];
    block["d_S"] = closure["mixture"]["d_S"];
    block["R"] = closure["mixture"]["R"];
  }
  if (!case_source.contains("continuum")) {
    Json merged = case_source;
    merged["continuum"] = block;
    return merged;
  }
  const Json& own = case_source["continuum"];
  if (!own.is_object()) throw InputError(case_origin + ": /continuum: expected an object");
  for (const auto& [key, value] : own.items()) {
    if (key == "segregation" || key == "diffusion" || key == "kinematics" || key == "factors")
      throw InputError(case_origin + ": /continuum/" + key + ": given by the closure " + closure_origin +
                       " (--closure runs the fitted law); remove it from the case");
    if ((key == "R" || key == "d_S") && value.is_number() && block.contains(key)) {
      const double mine = value.get<double>(), fitted = block[key].get<double>();
      if (std::fabs(mine - fitted) > 1e-9 * std::fabs(fitted))
        throw InputError(case_origin + ": /continuum/" + key + ": the case has " + format_number(mine) + ", but " +
                         closure_origin + " was fitted for " + key + " = " + format_number(fitted) +
                         " (a closure holds for the mixture it was fitted to)");
    }
    block[key] = value;
  }
  Json merged = case_source;
  merged["continuum"] = block;
  return merged;
}

CaseDocument load_case_with_closure(const std::string& case_path, const std::string& closure_path, Json& closure) {
  CaseDocument doc = CaseDocument::load(case_path);
  if (closure_path.empty()) return doc;
  closure = read_closure_file(closure_path);
  return CaseDocument::from_json(case_with_closure(doc.source(), case_path, closure, closure_path), case_path);
}

Json closure_provenance(const Json& closure, const std::string& closure_origin) {
  return {{"path", closure_origin},
          {"data_hash", closure["data_hash"]},
          {"segregation_law", closure["segregation"]["law"]},
          {"diffusion_law", closure["diffusion"]["law"]}};
}

}  // namespace granseg::calibration
