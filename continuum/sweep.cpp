#include "continuum/sweep.hpp"

#include "common/atomic_output.hpp"
#include "common/case_document.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "continuum/output.hpp"

#include <omp.h>

#include <cmath>
#include <exception>
#include <optional>

namespace granseg::continuum {

std::vector<std::vector<double>> sweep_points(const SweepSpec& spec) {
  if (spec.parameters.empty()) throw InputError("sweep: no parameters to vary");
  for (const auto& p : spec.parameters) {
    if (p.values.empty()) throw InputError("sweep " + p.pointer + ": no values");
  }
  std::vector<std::vector<double>> points;
  if (spec.combine == SweepSpec::Combine::list) {
    const std::size_t n = spec.parameters.front().values.size();
    for (const auto& p : spec.parameters) {
      if (p.values.size() != n) {
        throw InputError("sweep " + p.pointer + ": a list sweep needs equal lengths, got " +
                         std::to_string(p.values.size()) + " values against " + std::to_string(n));
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> point;
      for (const auto& p : spec.parameters) point.push_back(p.values[i]);
      points.push_back(point);
    }
    return points;
  }
  std::size_t total = 1;
  for (const auto& p : spec.parameters) total *= p.values.size();
  points.reserve(total);
  for (std::size_t index = 0; index < total; ++index) {
    std::vector<double> point(spec.parameters.size());
    std::size_t rest = index;
    for (std::size_t k = spec.parameters.size(); k-- > 0;) {
      const auto& values = spec.parameters[k].values;
      point[k] = values[rest % values.size()];
      rest /= values.size();
    }
    points.push_back(point);
  }
  return points;
}

double time_to_95_percent(const std::vector<double>& times, const std::vector<double>& SI) {
  if (times.size() < 2) return 0.0;
  const double change = SI.back() - SI.front();
  if (change == 0.0) return 0.0;
  const double goal = 0.95 * std::fabs(change);
  for (std::size_t k = 1; k < times.size(); ++k) {
    const double now = std::fabs(SI[k] - SI.front());
    if (now >= goal) {
      const double before = std::fabs(SI[k - 1] - SI.front());
      const double share = now > before ? (goal - before) / (now - before) : 1.0;
      return times[k - 1] + std::clamp(share, 0.0, 1.0) * (times[k] - times[k - 1]);
    }
  }
  return times.back();
}

namespace {

struct PreparedPoint {
  ContinuumCase spec;
  nlohmann::json resolved;
};

PreparedPoint prepare(const SweepSpec& spec, const std::vector<double>& values, std::size_t index) {
  nlohmann::json document = spec.base_case;
  for (std::size_t k = 0; k < values.size(); ++k) {
    const std::string& pointer = spec.parameters[k].pointer;
    try {
      const nlohmann::json::json_pointer where(pointer);
      if (!document.contains(where)) {
        throw InputError("sweep point " + std::to_string(index) + ": " + pointer + " is not a key of the base case");
      }
      if (!document.at(where).is_number()) {
        throw InputError("sweep point " + std::to_string(index) + ": " + pointer + " is not a numeric key (it holds " +
                         describe_value(document.at(where)) + ")");
      }
      document[where] = values[k];
    } catch (const nlohmann::json::exception& e) {
      throw InputError("sweep: " + pointer + " is not a valid JSON pointer into the case (" + e.what() + ")");
    }
  }
  try {
    CaseDocument doc = CaseDocument::from_json(document, "sweep point " + std::to_string(index));
    PreparedPoint point{parse_continuum_case(doc.block("continuum")), {}};
    point.resolved = doc.resolved();
    return point;
  } catch (const InputError& e) {
    throw InputError(std::string("sweep point ") + std::to_string(index) + ": " + e.what());
  }
}

}  // namespace

SweepResult run_sweep(const SweepSpec& spec) {
  const std::vector<std::vector<double>> points = sweep_points(spec);
  const std::size_t count = points.size();
  const int threads = spec.threads > 0 ? spec.threads : omp_get_max_threads();

  std::vector<std::optional<PreparedPoint>> prepared(count);
  std::vector<std::exception_ptr> errors(count);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 16)
  for (std::size_t i = 0; i < count; ++i) {
    try {
      prepared[i] = prepare(spec, points[i], i);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);  // the lowest failing point, whatever the thread count
  }

  SweepResult result;
  for (const auto& p : spec.parameters) result.pointers.push_back(p.pointer);
  for (const auto& point : points) result.values.insert(result.values.end(), point.begin(), point.end());
  result.final_SI.assign(count, 0.0);
  result.t95.assign(count, 0.0);
  result.stop_time.assign(count, 0.0);
  result.steps.assign(count, 0);
  result.resolved_base = prepared.front()->resolved;
  bool steady = true, same_grid = true;
  const std::size_t cells = static_cast<std::size_t>(prepared.front()->spec.grid.cells);
  for (const auto& p : prepared) {
    steady = steady && p->spec.mode == ContinuumCase::Mode::steady;
    same_grid = same_grid && static_cast<std::size_t>(p->spec.grid.cells) == cells;
  }
  result.steady = steady;
  if (spec.keep_profiles && !same_grid)
    throw InputError("sweep: --profiles needs the same number of cells at every point");
  if (spec.keep_profiles) result.profiles.assign(count * cells, 0.0);
  std::vector<std::vector<double>> centres(count);

#pragma omp parallel num_threads(threads)
  {
    TransientSolver solver;  // one CVODE memory per thread, re-initialised point after point
#pragma omp for schedule(dynamic, 1)
    for (std::size_t i = 0; i < count; ++i) {
      try {
        const ContinuumCase& point = prepared[i]->spec;
        ContinuumResult r = point.mode == ContinuumCase::Mode::steady ? solve_steady(point) : solver.run(point);
        check_finite(r);
        result.final_SI[i] = r.SI.back();
        result.t95[i] = r.steady ? 0.0 : time_to_95_percent(r.times, r.SI);
        result.stop_time[i] = r.steady ? 0.0 : r.stop_time;
        result.steps[i] = r.stats.steps;
        if (spec.keep_profiles)
          std::copy(r.profile(r.records() - 1), r.profile(r.records() - 1) + cells,
                    result.profiles.begin() + i * cells);
        if (i == 0) centres[0] = r.z;
      } catch (const InputError& e) {
        errors[i] = std::make_exception_ptr(InputError("sweep point " + std::to_string(i) + ": " + e.what()));
      } catch (const RunError& e) {
        errors[i] = std::make_exception_ptr(RunError("sweep point " + std::to_string(i) + ": " + e.what()));
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  }
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  if (same_grid) result.z = centres[0];
  return result;
}

void write_sweep_output(const std::string& path, const SweepResult& result, std::uint64_t seed) {
  const auto finite = [](const std::vector<double>& v, const char* name) {
    for (double x : v) {
      if (!std::isfinite(x)) throw RunError(std::string("refusing to write a non-finite sweep ") + name);
    }
  };
  finite(result.values, "parameter value");
  finite(result.final_SI, "final SI");
  finite(result.t95, "t95");
  finite(result.stop_time, "stop time");
  finite(result.profiles, "profile");
  AtomicOutput out(path);
  {
    H5File file = H5File::create(out.temporary().string());
    write_output_stamp(file, result.resolved_base, seed);
    std::string names;
    for (const auto& p : result.pointers) names += (names.empty() ? "" : "\n") + p;
    file.write_string("/sweep/parameters/names", names);
    file.write("/sweep/parameters/values", result.values, {result.points(), result.pointers.size()});
    file.write("/sweep/final_SI", result.final_SI);
    file.write("/sweep/t95", result.t95);
    file.write("/sweep/stop_time", result.stop_time);
    file.write("/sweep/steps", result.steps);
    file.write_string("/sweep/mode", result.steady ? "steady" : "transient");
    if (!result.profiles.empty()) {
      file.write("/sweep/profiles/z", result.z);
      file.write("/sweep/profiles/value", result.profiles, {result.points(), result.z.size()});
    }
  }
  out.commit();
}

}  // namespace granseg::continuum
