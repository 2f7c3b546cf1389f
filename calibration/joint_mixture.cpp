#include "calibration/joint_mixture.hpp"

#include "calibration/segregation_laws.hpp"
#include "common/errors.hpp"
#include "common/json_input.hpp"

#include <cmath>
#include <set>

namespace granseg::calibration {

namespace {

[[noreturn]] void refuse(const JointMixture& m, const std::string& reason) {
  throw InputError("joint fit: mixture '" + m.name + "': " + reason);
}

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({std::abs(a), std::abs(b), 1.0}); }

void check_one(const JointMixture& m, const JointMixture& first) {
  if (m.law.empty()) refuse(m, "no segregation law given");
  if (!(m.R > 1.0))
    refuse(m, "size ratio R = " + format_number(m.R, 10) + " (need R > 1: S = s ln R and a segregating mixture)");
  if (!(m.mass_ratio > 0.0) || !std::isfinite(m.mass_ratio))
    refuse(m, "mass ratio M = " + format_number(m.mass_ratio, 10) + " (need M > 0)");
  try {
    find_segregation_law(m.law, "law");
    check_observed(m.observed, m.base.H);
  } catch (const InputError& e) {
    refuse(m, e.what());
  }
  const std::size_t records = m.window_records();
  if (records < 2 || records > m.observed.records())
    refuse(m, "fit window of " + std::to_string(records) + " records outside the 2.." +
                  std::to_string(m.observed.records()) + " observed");
  if (m.law != first.law)
    refuse(m, "law '" + m.law + "' differs from mixture '" + first.name + "''s '" + first.law +
                  "' (one law is pooled at a time)");
  const std::string difference = geometry_difference(first.geometry, m.geometry);
  if (!difference.empty()) refuse(m, "scene geometry differs from mixture '" + first.name + "''s: " + difference);
  const auto& law = find_segregation_law(m.law, "law");
  if (m.start && m.start->size() != law.parameters.size())
    refuse(m, std::to_string(m.start->size()) + " start values for the " + std::to_string(law.parameters.size()) +
                  " parameters of " + m.law);
  if (m.start)
    for (double v : *m.start)
      if (!std::isfinite(v)) refuse(m, "a start value is not finite");
}

}  // namespace

bool same_ratio(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }

MixtureGeometry mixture_geometry(const dem::SceneConfig& scene) {
  return {scene.box.length_x, scene.box.width, scene.walls.velocity, scene.mixture.total_mass,
          scene.walls.sphere_diameter};
}

std::string geometry_difference(const MixtureGeometry& a, const MixtureGeometry& b) {
  const struct {
    const char* name;
    double a, b;
  } rows[] = {{"length_x", a.length_x, b.length_x},
              {"width", a.width, b.width},
              {"wall velocity", a.wall_velocity, b.wall_velocity},
              {"total mass", a.total_mass, b.total_mass},
              {"wall sphere diameter", a.wall_sphere_diameter, b.wall_sphere_diameter}};
  for (const auto& row : rows)
    if (!same(row.a, row.b))
      return std::string(row.name) + " " + format_number(row.b, 10) + " vs " + format_number(row.a, 10);
  return {};
}

JointMixture joint_mixture(const std::string& name, const std::string& law, const BedData& bed, const Calibration& cal,
                           const dem::SceneConfig& scene) {
  if (const Candidate* cand = cal.candidate(law)) {
    JointMixture m;
    m.name = name;
    m.law = law;
    m.R = bed.R;
    m.mass_ratio = scene.mixture.mass_ratio;
    m.geometry = mixture_geometry(scene);
    m.base = cand->spec;
    m.observed = ObservedProfiles{bed.times, bed.z, bed.c};
    m.fit_records = cal.fit_records;
    if (cand->fit.identifiable) m.start = cand->values;
    return m;
  }
  throw InputError("joint fit: mixture '" + name + "': its calibration has no candidate '" + law + "'");
}

void check_poolable(const std::vector<JointMixture>& mixtures) {
  if (mixtures.size() < 2)
    throw InputError("joint fit: need at least 2 mixtures, got " + std::to_string(mixtures.size()));
  std::set<std::string> names;
  for (const auto& m : mixtures) {
    if (m.name.empty()) refuse(m, "a mixture has no name");
    if (!names.insert(m.name).second) refuse(m, "the name is given twice");
    check_one(m, mixtures.front());
  }
}

}  // namespace granseg::calibration
