#include "dem/steady_monitor.hpp"

#include "common/errors.hpp"

#include <optional>
#include <string>
#include "dem/dem_output.hpp"

namespace granseg::dem {

SteadyMonitor::SteadyMonitor(double wall_velocity, SteadySettings settings) : U_(wall_velocity), settings_(settings) {}

void SteadyMonitor::add_si(double time, double si) {
  si_x_.push_back(U_ * time);
  si_.push_back(si);
}

void SteadyMonitor::add_profile(double time, const CgProfile& profile) {
  if (profile_x_.empty()) {
    if (z_.size() != profile.grid.bins) z_ = profile.grid.centres();
    fields_ = profile.fields;
    values_.assign(cg_field_count, {});
  } else if (profile.fields != fields_ || profile.grid.bins != z_.size()) {
    throw RunError("steady monitor: the profile fields or bins changed during the run");
  }
  profile_x_.push_back(U_ * time);
  for (std::size_t f = 0; f < cg_field_count; ++f)
    if (fields_.test(f)) values_[f].insert(values_[f].end(), profile.values[f].begin(), profile.values[f].end());
}

SteadyAssessment SteadyMonitor::assess() const {
  const std::size_t c = static_cast<std::size_t>(CgField::c);
  const bool with_c = fields_.test(c) && !profile_x_.empty();
  return assess_steady(si_x_, si_, with_c ? profile_x_ : std::vector<double>{},
                       with_c ? values_[c] : std::vector<double>{}, with_c ? z_.size() : 0, settings_);
}

void SteadyMonitor::restore(const DemOutputWriter& writer) {
  if (const auto si = writer.series("/observables/scalars/SI"))
    for (std::size_t k = 0; k < si->time->size(); ++k) add_si((*si->time)[k], (*si->value)[k]);
  const auto c = writer.series("/observables/profiles/c");
  if (!c || c->time->empty()) return;
  const std::size_t records = c->time->size(), bins = c->value->size() / records;
  if (const std::vector<double>* z = writer.grid("/observables/profiles/z");
      z && z->size() == bins && profile_x_.empty())
    z_ = *z;
  CgProfile profile;
  profile.grid = CgGrid{0.0, static_cast<double>(bins), bins};
  std::vector<const std::vector<double>*> values(cg_field_count, nullptr);
  for (const auto& info : cg_field_table()) {
    const auto f = static_cast<std::size_t>(info.field);
    const auto view = writer.series(std::string("/observables/profiles/") + info.name);
    if (view && view->value->size() == c->value->size()) {
      values[f] = view->value;
      profile.fields.set(f);
    }
  }
  for (std::size_t k = 0; k < records; ++k) {
    for (std::size_t f = 0; f < cg_field_count; ++f)
      if (values[f])
        profile.values[f].assign(values[f]->begin() + static_cast<std::ptrdiff_t>(k * bins),
                                 values[f]->begin() + static_cast<std::ptrdiff_t>((k + 1) * bins));
    add_profile((*c->time)[k], profile);
  }
}

void SteadyMonitor::write(DemOutputWriter& writer) const {
  const SteadyAssessment a = assess();
  writer.put("/steady/steady", static_cast<std::int64_t>(a.steady));
  writer.put("/steady/judged", static_cast<std::int64_t>(a.judged));
  writer.put("/steady/verdict", describe_steady(a, settings_));
  writer.put("/steady/window_start", a.window_start);
  writer.put("/steady/window_end", a.window_end);
  writer.put("/steady/SI", a.value);
  writer.put("/steady/SI_error", a.value_error);
  writer.put("/steady/trend", a.trend);
  writer.put("/steady/trend_error", a.trend_error);
  writer.put("/steady/profile_chi2", a.profile_chi2);
  if (a.dx95_found) {
    writer.put("/steady/dx95", a.dx95);
    writer.put("/steady/dx95_error", a.dx95_error);
  }
  const std::size_t records = profile_x_.size() - std::min(a.profile_first, profile_x_.size());
  if (records < 2 * settings_.batches) return;
  writer.put("/steady/profiles/z", z_);
  for (std::size_t f = 0; f < cg_field_count; ++f) {
    if (!fields_.test(f)) continue;
    const ProfileMean pm =
        profile_batch_mean(values_[f], z_.size(), a.profile_first, profile_x_.size(), settings_.batches);
    const std::string base = "/steady/profiles/" + cg_field_names()[f];
    writer.put(base + "/mean", pm.mean);
    writer.put(base + "/standard_error", pm.standard_error);
  }
}

}  // namespace granseg::dem
