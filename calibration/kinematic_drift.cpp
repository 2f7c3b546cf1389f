#include "calibration/kinematic_drift.hpp"

#include "common/json_input.hpp"

#include <cmath>

namespace granseg::calibration {

std::vector<std::pair<const char*, double>> drift_entries(const KinematicDrift& drift) {
  return {{"shear_rate", drift.shear_rate},
          {"velocity", drift.velocity},
          {"temperature", drift.temperature},
          {"solid_fraction", drift.solid_fraction}};
}

std::string describe_drift(const KinematicDrift& drift) {
  std::string text;
  for (const auto& [name, value] : drift_entries(drift))
    if (std::isfinite(value)) text += std::string(text.empty() ? "" : ", ") + name + " " + format_number(value, 3);
  return text;
}

KinematicDrift kinematic_drift(const BedData& bed, std::size_t fit_records) {
  const std::size_t records = bed.records(), nb = bed.bins();
  const auto drift = [&](const std::vector<double>& field) {
    if (fit_records < 2 || fit_records >= records || nb == 0 || field.size() != records * nb)
      return std::numeric_limits<double>::quiet_NaN();
    double change = 0.0, level = 0.0;
    for (std::size_t j = 0; j < nb; ++j) {
      double early = 0.0, late = 0.0;
      for (std::size_t k = 1; k < fit_records; ++k) early += field[k * nb + j];
      for (std::size_t k = fit_records; k < records; ++k) late += field[k * nb + j];
      early /= static_cast<double>(fit_records - 1);
      late /= static_cast<double>(records - fit_records);
      change += (late - early) * (late - early);
      level += early * early;
    }
    return level > 0.0 ? std::sqrt(change / level) : std::numeric_limits<double>::quiet_NaN();
  };
  KinematicDrift d;
  d.shear_rate = drift(bed.shear_rate);
  d.velocity = drift(bed.vx);
  d.temperature = drift(bed.T);
  d.solid_fraction = drift(bed.phi);
  return d;
}

}  // namespace granseg::calibration
