#pragma once
// Parameter sweeps: a base case, numeric keys addressed by JSON pointer, values combined as a
// grid (cartesian product, first parameter slowest) or a list (zipped). Every point is a full
// case re-parsed and validated, so a bad value names its pointer; points run in parallel with
// OpenMP; results come back in point order, identical for any thread count.
#include "continuum/solver.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace granseg::continuum {

struct SweepParameter {
  std::string pointer;  // e.g. /continuum/segregation/0/S
  std::vector<double> values;
};

struct SweepSpec {
  nlohmann::json base_case;  // a whole case document (schema, name, continuum, ...)
  std::vector<SweepParameter> parameters;
  enum class Combine { grid, list };
  Combine combine = Combine::grid;
  bool keep_profiles = false;
  int threads = 0;  // 0 = all (omp_get_max_threads)
};

struct SweepResult {
  std::vector<std::string> pointers;
  std::vector<double> values;       // [points][parameters]
  std::vector<double> final_SI;     // [points]
  std::vector<double> t95;          // time to 95 % of the final SI change; 0 for steady
  std::vector<double> stop_time;    // end of each run (t_end or the early stop); 0 for steady
  std::vector<std::int64_t> steps;  // CVODE steps (0 for steady)
  std::vector<double> z;            // cell centres (when all points share one grid)
  std::vector<double> profiles;     // [points][cells] final profiles when keep_profiles
  bool steady = false;
  nlohmann::json resolved_base;  // the resolved case of point 0
  std::size_t points() const { return final_SI.size(); }
};

// The value sets of all points, [points][parameters]; InputError for unequal list lengths.
std::vector<std::vector<double>> sweep_points(const SweepSpec& spec);

// Validates every point first (InputError naming the point and pointer), then runs them.
SweepResult run_sweep(const SweepSpec& spec);

// /sweep/parameters/{names, values[P][K]}, /sweep/{final_SI, t95, stop_time, steps},
// /sweep/profiles/{z, value[P][N]} when kept, plus the stamp of the base case; atomic.
void write_sweep_output(const std::string& path, const SweepResult& result, std::uint64_t seed);

// The time at which |SI - SI(0)| first reaches 95 % of |SI_final - SI(0)| (linear between records).
double time_to_95_percent(const std::vector<double>& times, const std::vector<double>& SI);

}  // namespace granseg::continuum
