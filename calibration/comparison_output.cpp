#include "calibration/comparison_output.hpp"

#include "common/h5file.hpp"
#include "common/output_stamp.hpp"

#include <cmath>
#include <vector>

namespace granseg::calibration {

void write_comparison_h5(const std::string& path, const BedData& bed, const Comparison& cmp,
                         const std::string& preferred, const Json& resolved_case, std::uint64_t seed,
                         const Json& sources) {
  H5File f = H5File::create(path);
  write_output_stamp(f, resolved_case, seed);
  const std::size_t records = bed.records(), n = cmp.z.size();
  std::vector<double> time, dx;
  for (double t : bed.times) {
    time.push_back(t);
    dx.push_back(bed.U * t);
  }
  f.write("/comparison/z", cmp.z);
  f.write("/comparison/time", time);
  f.write("/comparison/dx", dx);
  f.write_scalar("/comparison/fit_end_time", cmp.fit_end_time);
  f.write_scalar("/comparison/fit_records", static_cast<std::int64_t>(cmp.fit_records));
  f.write("/comparison/dem/c", cmp.dem_c, {records, n});
  f.write("/comparison/dem/SI", cmp.dem_SI);
  f.write_scalar("/comparison/dem/bottom_peak", static_cast<std::int64_t>(cmp.dem_bottom_peak));
  f.write_scalar("/comparison/dem/heldout_noise_floor_rms", cmp.noise_floor_rms);
  f.write_scalar("/comparison/dem/skill_ceiling", cmp.skill_ceiling);
  f.write_scalar("/comparison/dem/realisations", static_cast<std::int64_t>(cmp.realisations));
  for (const auto& [name, value] : drift_entries(cmp.drift))
    if (std::isfinite(value)) f.write_scalar(std::string("/comparison/dem/kinematic_drift/") + name, value);
  f.set_attribute("/comparison", "preferred", preferred);
  f.set_attribute("/comparison", "z_offset_in_dem", bed.z_offset);
  if (!sources.empty()) f.write_string("/comparison/sources", sources.dump(2));
  for (const auto& law : cmp.laws) {
    const std::string base = "/comparison/candidates/" + law.name;
    f.write(base + "/c", law.c, {records, n});
    f.write(base + "/SI", law.SI);
    f.write(base + "/rms", law.rms);
    for (const auto& [name, value] : scalar_scores(law))
      if (std::isfinite(value)) f.write_scalar(base + "/scores/" + name, value);  // an unknown AIC stays out
    f.write_scalar(base + "/scores/bottom_peak", static_cast<std::int64_t>(law.bottom_peak));
  }
}

}  // namespace granseg::calibration
