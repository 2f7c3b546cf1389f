#include "calibration/closure_file.hpp"

#include "calibration/segregation_laws.hpp"
#include "common/atomic_output.hpp"
#include "common/errors.hpp"
#include "common/provenance.hpp"
#include "continuum/terms.hpp"

#include <cmath>
#include <fstream>

namespace granseg::calibration {

namespace {

// The diffusion laws a closure file may name: the continuum's diffusion terms.
std::vector<std::string> diffusion_law_names() {
  std::vector<std::string> names;
  for (const auto& term : continuum::diffusion_terms()) names.emplace_back(term.name);
  return names;
}

std::vector<std::string> diffusion_parameter_names(const std::string& law) {
  std::vector<std::string> names;
  for (const auto& p : continuum::find_diffusion_term(law, "/diffusion/law").parameters) names.emplace_back(p.name);
  return names;
}

std::vector<std::string> segregation_parameter_names(const std::string& law) {
  std::vector<std::string> names;
  for (const auto& p : find_segregation_law(law, "/segregation/law").parameters) names.emplace_back(p.name);
  return names;
}

// Any non-finite number anywhere in the document (a NaN must never be written as a result).
void require_finite(const Json& j, const std::string& pointer) {
  if (j.is_number_float() && !std::isfinite(j.get<double>()))
    throw RunError("closure: " + (pointer.empty() ? std::string("/") : pointer) + " is not finite");
  if (j.is_object())
    for (const auto& [k, v] : j.items()) require_finite(v, pointer + "/" + k);
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) require_finite(j[i], pointer + "/" + std::to_string(i));
}

Json fit_block(const std::string& law, const FitResult& fit) {
  Json block = fit.to_json();
  block["law"] = law;
  return block;
}

Json table_json(const Table1D& t) { return {{"z", t.z}, {"value", t.value}}; }

void validate_fit_block(const JsonReader& r, const std::vector<std::string>& names, bool optional_values) {
  r.string("model", "");
  const JsonReader params = r.object("parameters");
  for (const auto& name : names) {
    const JsonReader p = params.object(name);
    const bool is_null = p.has("value") && p.raw("value").is_null();
    if (!(is_null && optional_values)) p.number("value");
    if (!(p.has("standard_error") && p.raw("standard_error").is_null() && optional_values))
      p.number("standard_error", Range::non_negative());
    p.string("unit");
    if (p.has("realisation_standard_error")) p.number("realisation_standard_error", Range::non_negative());
    p.finish();
  }
  params.finish();
  const Json& order = r.raw("parameter_order");
  if (!order.is_array() || order.size() != names.size())
    r.fail("parameter_order", "an array of the " + std::to_string(names.size()) + " parameter names", order);
  for (std::size_t k = 0; k < names.size(); ++k)
    if (order[k] != names[k]) r.fail("parameter_order", "the law's parameters in order", order);
  const Json& cov = r.raw("covariance");
  bool square = cov.is_array() && cov.size() == names.size();
  for (std::size_t k = 0; square && k < cov.size(); ++k) {
    square = cov[k].is_array() && cov[k].size() == names.size();
    for (std::size_t m = 0; square && m < cov[k].size(); ++m)
      square = cov[k][m].is_number() || (optional_values && cov[k][m].is_null());
  }
  if (!square)
    r.fail("covariance",
           "a " + std::to_string(names.size()) + " x " + std::to_string(names.size()) + " array of numbers", cov);
  const JsonReader q = r.object("quality");
  q.integer("n", 0, std::numeric_limits<long>::max());
  for (const char* key : {"rss", "r_squared", "aic"})
    if (!(q.has(key) && q.raw(key).is_null())) q.number(key);
  q.boolean("identifiable", false);
  q.string("reason", "");
  q.finish();
}

void validate_table(const JsonReader& kin, const char* key, Range range) {
  const auto t = kin.optional_object(key);
  if (!t) return;
  const auto z = t->increasing("z", 2);
  const auto v = t->numbers("value", range, 2);
  if (v.size() != z.size()) t->fail("value", "as many values as z (" + std::to_string(z.size()) + ")", t->raw("value"));
  t->finish();
}

void validate_document(const Json& closure) {
  Json resolved;
  const JsonReader root(closure, "", resolved);
  if (root.integer("schema", 1, 1000) != closure_schema_version)
    root.fail("schema", "schema version " + std::to_string(closure_schema_version), closure["schema"]);
  if (root.string("kind") != "granseg.closure") root.fail("kind", "\"granseg.closure\"", closure["kind"]);
  const JsonReader mixture = root.object("mixture");
  mixture.number("d_S", Range::positive());
  mixture.number("R", Range::at_least(1.0));
  mixture.number("H", Range::positive());
  mixture.finish();

  const JsonReader seg = root.object("segregation");
  const std::string law = seg.choice("law", segregation_law_names());
  const JsonReader q = seg.object("quality");
  const bool seg_ok = q.boolean("identifiable", false);
  validate_fit_block(seg, segregation_parameter_names(law), !seg_ok);
  seg.finish();

  const JsonReader dif = root.object("diffusion");
  const std::string dlaw = dif.choice("law", diffusion_law_names());
  const bool dif_ok = dif.object("quality").boolean("identifiable", false);
  validate_fit_block(dif, diffusion_parameter_names(dlaw), !dif_ok);
  dif.finish();

  const JsonReader kin = root.object("kinematics");
  validate_table(kin, "shear_rate", Range::non_negative());
  validate_table(kin, "temperature", Range::non_negative());
  validate_table(kin, "pressure", Range::non_negative());
  validate_table(kin, "solid_fraction", Range::open(0.0, 1.0));
  kin.finish();

  root.raw("fits");
  const std::string hash = root.string("data_hash");
  if (hash.size() != 16 || hash.find_first_not_of("0123456789abcdef") != std::string::npos)
    root.fail("data_hash", "16 hex digits (hash_text of the data)", closure["data_hash"]);
  if (!root.raw("settings").is_object()) root.fail("settings", "an object", closure["settings"]);
  if (!root.raw("provenance").is_object()) root.fail("provenance", "an object", closure["provenance"]);
  root.finish();
}

}  // namespace

Json make_closure_json(const ClosureContent& c) {
  Json kin = Json::object();
  if (!c.shear_rate.z.empty()) kin["shear_rate"] = table_json(c.shear_rate);
  if (!c.temperature.z.empty()) kin["temperature"] = table_json(c.temperature);
  if (!c.pressure.z.empty()) kin["pressure"] = table_json(c.pressure);
  if (!c.solid_fraction.z.empty()) kin["solid_fraction"] = table_json(c.solid_fraction);
  Json closure = {{"schema", closure_schema_version},
                  {"kind", "granseg.closure"},
                  {"mixture", {{"d_S", c.d_S}, {"R", c.R}, {"H", c.H}}},
                  {"segregation", fit_block(c.segregation_law, c.segregation)},
                  {"diffusion", fit_block(c.diffusion_law, c.diffusion)},
                  {"kinematics", kin},
                  {"fits", c.fits},
                  {"data_hash", c.data_hash},
                  {"settings", c.settings},
                  {"provenance", provenance_json()}};
  require_finite(closure, "");
  return closure;
}

void validate_closure(const Json& closure, const std::string& origin) {
  try {
    validate_document(closure);
  } catch (const InputError& e) {
    throw InputError(origin + ": " + e.what());
  }
}

void write_closure_file(const std::string& path, const Json& closure) {
  require_finite(closure, "");
  validate_closure(closure, path);
  AtomicOutput out(path);
  {
    std::ofstream file(out.temporary());
    file << closure.dump(2) << "\n";
    if (!file) throw RunError(path + ": cannot write the closure file");
  }
  out.commit();
}

Json read_closure_file(const std::string& path) {
  const Json closure = read_json_file(path);
  validate_closure(closure, path);
  return closure;
}

Json closure_continuum_terms(const Json& closure, const std::string& origin) {
  validate_closure(closure, origin);
  const auto values_of = [&](const char* block, const std::vector<std::string>& names) {
    const Json& b = closure[block];
    if (!b["quality"]["identifiable"].get<bool>())
      throw InputError(origin + ": /" + block + ": the " + b["law"].get<std::string>() + " fit is not identifiable (" +
                       b["quality"]["reason"].get<std::string>() + "); it cannot drive a continuum run");
    std::vector<double> v;
    for (const auto& n : names) v.push_back(b["parameters"][n]["value"].get<double>());
    return v;
  };
  const std::string law = closure["segregation"]["law"];
  Json out = law_continuum_terms(find_segregation_law(law, origin + ": /segregation/law"),
                                 values_of("segregation", segregation_parameter_names(law)));
  const std::string dlaw = closure["diffusion"]["law"];
  const auto dnames = diffusion_parameter_names(dlaw);
  const auto d = values_of("diffusion", dnames);
  out["diffusion"] = {{"term", dlaw}};
  for (std::size_t k = 0; k < dnames.size(); ++k) out["diffusion"][dnames[k]] = d[k];
  Json kin = Json::object();
  for (const auto& [key, table] : closure["kinematics"].items())
    kin[key] = {{"kind", "table"}, {"z", table["z"]}, {"value", table["value"]}};
  out["kinematics"] = kin;
  return out;
}

}  // namespace granseg::calibration
