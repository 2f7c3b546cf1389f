#pragma once
// The DEM run loop driven from a case document, for the tests that run whole (tiny) cases: the
// tiny cell they share, the request `granseg dem` would build, and a scratch folder per test process.
#include "common/case_document.hpp"
#include "dem/dem_run.hpp"

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace granseg::dem::testing {

// A folder of its own for this test process under the system's temporary folder.
inline std::filesystem::path scratch_dir(const std::string& prefix) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / (prefix + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// A 6 x 5 cell of 150 mass units, stiffness 10000, settled for 1 to 2 time units on one thread:
// the scene of the tests that run whole cases. Each test adds its own dem/run and dem/output.
inline Json tiny_cell_case(const std::string& name, std::uint64_t seed) {
  Json c = Json::parse(R"({"schema": 1,
    "dem": {"box": {"length_x": 6, "width": 5},
            "mixture": {"size_ratio": 1.5, "mass_ratio": 1, "total_mass": 150, "start": "mixed"},
            "contact": {"stiffness": 10000, "dt_fraction": 0.02},
            "settle": {"min_time": 1, "max_time": 2}, "threads": 1}})");
  c["name"] = name;
  c["seed"] = seed;
  return c;
}

// Runs the case's dem block into `target` (resumed from `resume` when not empty).
inline DemRunReport run_case(const Json& source, const std::filesystem::path& target, const std::string& resume = "") {
  CaseDocument doc = CaseDocument::from_json(source, source.value("name", std::string("case")));
  const JsonReader dem = doc.block("dem");
  DemRunRequest request;
  request.scene = parse_scene_config(dem);
  request.output = parse_dem_output_config(dem);
  dem.finish();
  request.resolved_case = doc.resolved();
  request.seed = doc.seed();
  request.target = target;
  request.resume = resume;
  return run_dem_case(request);
}

}  // namespace granseg::dem::testing
