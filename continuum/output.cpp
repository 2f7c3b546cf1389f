#include "continuum/output.hpp"

#include "common/atomic_output.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"

#include <cmath>

namespace granseg::continuum {

namespace {

void require_finite(const std::vector<double>& values, const char* name) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw RunError(std::string("refusing to write a non-finite ") + name + " (entry " + std::to_string(i) + ")");
    }
  }
}

void write_series(H5File& file, const std::string& name, const std::vector<double>& times,
                  const std::vector<double>& values) {
  file.write("/observables/scalars/" + name + "/time", times);
  file.write("/observables/scalars/" + name + "/value", values);
}

}  // namespace

void check_finite(const ContinuumResult& result) {
  require_finite(result.z, "cell centre");
  require_finite(result.times, "time");
  require_finite(result.profiles, "concentration");
  require_finite(result.SI, "SI");
  require_finite(result.COM_L, "COM_L");
  require_finite(result.COM_S, "COM_S");
}

void write_continuum_output(const std::string& path, const ContinuumResult& result, const nlohmann::json& resolved_case,
                            std::optional<std::uint64_t> seed) {
  check_finite(result);
  AtomicOutput out(path);
  {
    H5File file = H5File::create(out.temporary().string());
    write_output_stamp(file, resolved_case, seed);
    file.write("/observables/profiles/z", result.z);
    file.write("/observables/profiles/faces", result.faces);
    file.write("/observables/profiles/c/time", result.times);
    file.write("/observables/profiles/c/value", result.profiles, {result.records(), result.cells()});
    write_series(file, "SI", result.times, result.SI);
    write_series(file, "COM_L", result.times, result.COM_L);
    write_series(file, "COM_S", result.times, result.COM_S);
    file.write_string("/observables/run/mode", result.steady ? "steady" : "transient");
    file.write_scalar("/observables/run/steps", static_cast<std::int64_t>(result.stats.steps));
    file.write_scalar("/observables/run/stopped_early", static_cast<std::int64_t>(result.stopped_early ? 1 : 0));
    file.write_scalar("/observables/run/stop_time", result.stop_time);
    file.write_scalar("/observables/run/wall_seconds", result.stats.wall_seconds);
  }
  out.commit();
}

}  // namespace granseg::continuum
