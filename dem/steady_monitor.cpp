#include "dem/steady_monitor.hpp"

#include "common/errors.hpp"
#include "common/h5file.hpp"

namespace granseg::dem {

SteadyMonitor::SteadyMonitor(double wall_velocity, SteadySettings settings) : U_(wall_velocity), settings_(settings) {}

void SteadyMonitor::add_si(double time, double si) {
  si_x_.push_back(U_ * time);
  si_.push_back(si);
}

void SteadyMonitor::add_profile(double time, const CgProfile& profile) {
  if (profile_x_.empty()) {
    z_ = profile.grid.centres();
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

void SteadyMonitor::write(H5File& file) const {
  const SteadyAssessment a = assess();
  file.write_scalar("/steady/steady", static_cast<std::int64_t>(a.steady));
  file.write_scalar("/steady/judged", static_cast<std::int64_t>(a.judged));
  file.write_string("/steady/verdict", describe_steady(a, settings_));
  file.write_scalar("/steady/window_start", a.window_start);
  file.write_scalar("/steady/window_end", a.window_end);
  file.write_scalar("/steady/SI", a.value);
  file.write_scalar("/steady/SI_error", a.value_error);
  file.write_scalar("/steady/trend", a.trend);
  file.write_scalar("/steady/trend_error", a.trend_error);
  file.write_scalar("/steady/profile_chi2", a.profile_chi2);
  if (a.dx95_found) {
    file.write_scalar("/steady/dx95", a.dx95);
    file.write_scalar("/steady/dx95_error", a.dx95_error);
  }
  const std::size_t records = profile_x_.size() - std::min(a.profile_first, profile_x_.size());
  if (records < 2 * settings_.batches) return;
  file.write("/steady/profiles/z", z_);
  for (std::size_t f = 0; f < cg_field_count; ++f) {
    if (!fields_.test(f)) continue;
    const ProfileMean pm = profile_batch_mean(values_[f], z_.size(), a.profile_first, profile_x_.size(), settings_.batches);
    const std::string base = "/steady/profiles/" + cg_field_names()[f];
    file.write(base + "/mean", pm.mean);
    file.write(base + "/standard_error", pm.standard_error);
  }
}

}  // namespace granseg::dem
