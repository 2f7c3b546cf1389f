#include "calibration/study_case.hpp"

#include "calibration/dem_profiles.hpp"
#include "common/errors.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

namespace granseg::calibration {

namespace {

std::string text_of(const Json* j) { return j ? j->dump() : std::string("(not set)"); }

// The number at `pointer` of `doc`, `fallback` when absent; InputError when it is not a number.
double number_at(const Json& doc, const std::string& pointer, double fallback, const std::string& origin) {
  const Json::json_pointer p(pointer);
  if (!doc.contains(p)) return fallback;
  const Json& v = doc.at(p);
  if (!v.is_number()) throw InputError(origin + ": " + pointer + ": expected a number, got " + v.dump());
  return v.get<double>();
}

// Sets `pointer` of `doc` to `value` and records the change when it is one.
void substitute(Json& doc, const std::string& pointer, const Json& value, std::vector<std::string>& record) {
  const Json::json_pointer p(pointer);
  const Json* before = doc.contains(p) ? &doc.at(p) : nullptr;
  if (before && *before == value) return;
  record.push_back(pointer + ": " + text_of(before) + " -> " + value.dump());
  doc[p] = value;
}

void remove_key(Json& doc, const std::string& pointer, std::vector<std::string>& record) {
  const Json::json_pointer p(pointer);
  if (!doc.contains(p)) return;
  record.push_back(pointer + ": " + doc.at(p).dump() + " -> (removed)");
  doc[p.parent_pointer()].erase(p.back());
}

// The keys the study sets itself, or that may differ between the mixtures of one study.
bool study_owned(const std::string& pointer) {
  static const std::set<std::string> owned = {"/name", "/seed", "/dem/mixture/size_ratio", "/dem/mixture/mass_ratio",
                                              "/dem/mixture/start"};
  for (const char* prefix : {"/dem/run", "/dem/output", "/report"})
    if (pointer.rfind(prefix, 0) == 0) return true;
  return owned.count(pointer) > 0;
}

void flatten(const Json& j, const std::string& at, std::map<std::string, Json>& out) {
  if (j.is_object() && !j.empty()) {
    for (const auto& [key, value] : j.items()) flatten(value, at + "/" + key, out);
  } else {
    out[at] = j;
  }
}

}  // namespace

StudyMixture study_mixture(const Json& paper_case, const std::string& origin, const StudySettings& settings) {
  if (!paper_case.is_object() || !paper_case.contains("dem") || !paper_case["dem"].is_object())
    throw InputError(origin + ": a study case needs a dem block (the scene of its calibration run)");
  if (!(settings.calibration_shear > 0.0) || !std::isfinite(settings.calibration_shear))
    throw InputError("study: the calibration shear must be a positive number of d_S, got " +
                     format_number(settings.calibration_shear, 6));
  if (settings.stiffness < 0.0 || !std::isfinite(settings.stiffness))
    throw InputError("study: the stiffness must be a positive k_n/(P d), got " + format_number(settings.stiffness, 6));
  StudyMixture m;
  m.origin = origin;
  m.paper_case = paper_case;
  m.name = paper_case.value("name", std::string());
  if (m.name.empty()) throw InputError(origin + ": a study case needs a name (its folder in the study)");
  m.size_ratio = number_at(paper_case, "/dem/mixture/size_ratio", 1.5, origin);
  m.mass_ratio = number_at(paper_case, "/dem/mixture/mass_ratio", 1.0, origin);
  const double U = number_at(paper_case, "/dem/walls/velocity", 2.0, origin);
  if (U == 0.0) throw InputError(origin + ": /dem/walls/velocity is 0: a study shears its mixtures");

  Json c = paper_case;
  std::vector<std::string>& record = m.substitutions;
  substitute(c, "/dem/mixture/start", "mixed", record);
  substitute(c, "/dem/run/shear_displacement", settings.calibration_shear, record);
  remove_key(c, "/dem/run/time", record);
  remove_key(c, "/dem/run/until_steady", record);
  remove_key(c, "/dem/run/steady_check", record);
  if (settings.stiffness > 0.0) substitute(c, "/dem/contact/stiffness", settings.stiffness, record);
  // Output for a run of T = calibration_shear / U time units: 200 profile records for the fit, a
  // scalar series 4 times finer, a width map every tenth of the run (the y-z maps), snapshots at
  // the start and every quarter, displacement samples often enough for the MSD fit's lags.
  const double T = settings.calibration_shear / std::abs(U);
  const std::pair<const char*, double> intervals[] = {
      {"/dem/output/profiles/interval", T / 200.0},      {"/dem/output/scalars/interval", T / 800.0},
      {"/dem/output/width_profiles/interval", T / 10.0}, {"/dem/output/snapshots/interval", T / 4.0},
      {"/dem/output/displacements/interval", T / 20.0},  {"/dem/output/displacements/sample_interval", T / 400.0},
      {"/dem/output/checkpoint/interval", T / 4.0},
  };
  for (const auto& [pointer, value] : intervals) substitute(c, pointer, value, record);
  substitute(c, "/dem/output/profiles/fields", "all", record);
  m.calibration_case = std::move(c);
  return m;
}

void check_study_poolable(const std::vector<StudyMixture>& mixtures) {
  if (mixtures.empty()) throw InputError("study: give at least one case file");
  std::map<std::string, Json> first;
  flatten(mixtures.front().paper_case, "", first);
  std::map<std::string, const StudyMixture*> names;
  std::map<std::pair<double, double>, const StudyMixture*> mixes;
  for (const StudyMixture& m : mixtures) {
    if (const auto [it, fresh] = names.emplace(m.name, &m); !fresh)
      throw InputError(m.origin + ": the name '" + m.name + "' is also that of " + it->second->origin +
                       " (each mixture needs its own folder)");
    std::map<std::string, Json> keys;
    flatten(m.paper_case, "", keys);
    for (const auto* side : {&first, &keys}) {
      for (const auto& entry : *side) {
        const std::string& pointer = entry.first;
        if (study_owned(pointer)) continue;
        const auto a = first.find(pointer), b = keys.find(pointer);
        const Json* va = a == first.end() ? nullptr : &a->second;
        const Json* vb = b == keys.end() ? nullptr : &b->second;
        if (va && vb && *va == *vb) continue;
        throw InputError(m.origin + ": " + pointer + " is " + text_of(vb) + ", but " + text_of(va) + " in " +
                         mixtures.front().origin +
                         "; a study holds mixtures of one scene side by side, differing in size and mass ratio only");
      }
    }
    if (const auto [it, fresh] = mixes.emplace(std::pair{m.size_ratio, m.mass_ratio}, &m); !fresh)
      throw InputError(m.origin + ": the same mixture (R = " + format_number(m.size_ratio, 6) +
                       ", M = " + format_number(m.mass_ratio, 6) + ") as " + it->second->origin);
  }
}

Json study_record(const StudyMixture& m) {
  Json out{{"paper_case", m.paper_case},
           {"calibration_case", m.calibration_case},
           {"substitutions", m.substitutions},
           {"size_ratio", m.size_ratio},
           {"mass_ratio", m.mass_ratio}};
  if (!m.dem_file.empty()) out["dem_file"] = m.dem_file;
  return out;
}

std::uint64_t check_study_dem_file(const std::string& dem_path, const Json& resolved_dem, const std::string& origin) {
  std::error_code ignored;
  if (!std::filesystem::is_regular_file(dem_path, ignored))
    throw InputError("study: " + dem_path + " (given for " + origin + "): no such file");
  if (!is_hdf5_file(dem_path))
    throw InputError(
        "study: " + dem_path + " (given for " + origin +
        ") is not a granseg DEM file (HDF5); make one from LAMMPS dumps with `granseg dem import-lammps DUMPS "
        "--case CASE.json --types ... -o dem.h5`");
  const StoredDemCase stored = read_stored_dem_case(dem_path);
  if (!stored.resolved.contains("dem")) throw InputError("study: " + dem_path + ": its stored case has no dem block");
  std::map<std::string, Json> want, got;
  flatten(resolved_dem, "", want);
  flatten(stored.resolved["dem"], "", got);
  // What does not change a mixture's physics: how long it ran, what it wrote, on how many threads,
  // and where it would have stopped as unstable.
  auto free_key = [](const std::string& pointer) {
    for (const char* prefix : {"/run", "/output", "/threads", "/stability"})
      if (pointer.rfind(prefix, 0) == 0) return true;
    return false;
  };
  for (const auto* side : {&want, &got})
    for (const auto& entry : *side) {
      if (free_key(entry.first)) continue;
      const auto a = want.find(entry.first), b = got.find(entry.first);
      const Json* va = a == want.end() ? nullptr : &a->second;
      const Json* vb = b == got.end() ? nullptr : &b->second;
      if (va && vb && *va == *vb) continue;
      throw InputError("study: " + dem_path + ": /dem" + entry.first + " is " + text_of(vb) + ", but " + text_of(va) +
                       " in the calibration case of " + origin + " (a DEM file replaces the run of the same scene)");
    }
  return stored.seed;
}

}  // namespace granseg::calibration
