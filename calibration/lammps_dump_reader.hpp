#pragma once
// Reads LAMMPS `dump custom` text files into dem::Frame, so that calibration runs the same
// observables on LAMMPS output as on granseg's own DEM. Columns may come in any order; positions
// as x/xu/xs/xsu, size as radius or diameter, optional omegax.. and mass. One or several
// timesteps per file, one or several files. Every malformed input ends in one InputError that
// names the file and line (truncated step, missing column, wrong atom count, non-numeric field,
// box mismatch or tilt, unmapped type, duplicate id, ITEM out of order).
#include "common/json_input.hpp"
#include "dem/frame.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace granseg::calibration {

// Which LAMMPS atom types are small, large and wall particles.
struct TypeMap {
  std::map<long, dem::Species> species;

  // "small=1,large=2,wall=3,4" (a role may list several types); `origin` names the source.
  static TypeMap parse(const std::string& text, const std::string& origin);
  // {"small": [1], "large": [2], "wall": [3, 4]} (a role may also be one integer).
  static TypeMap from_json(const JsonReader& reader);
  bool empty() const { return species.empty(); }
};

struct DumpReadOptions {
  TypeMap types;
  // Material density for the mass when the dump has no mass column (granseg units: m(d=1) = 1).
  double density = 6.0 / 3.141592653589793;
  // Physical time of one LAMMPS timestep, used when the dump has no ITEM: TIME.
  double timestep = 1.0;
  // Bottom wall speed U recorded in the frames' CellGeometry.
  double wall_velocity = 0.0;
  // When set, the periodic length and the width of every box must match these.
  std::optional<double> expected_length_x;
  std::optional<double> expected_width;
  double box_tolerance = 1e-6;  // relative
};

// Reads every timestep of every file, frames ordered by timestep, particles ordered by id.
// The same timestep in two places, or files with different atom sets, is an error.
std::vector<dem::Frame> read_lammps_dumps(const std::vector<std::string>& paths, const DumpReadOptions& options);
std::vector<dem::Frame> read_lammps_dump(const std::string& path, const DumpReadOptions& options);

// Expands shell-style patterns ("run/dump.*.txt") into the existing files they match, sorted;
// a pattern that matches nothing is an InputError. Plain paths pass through unchanged.
std::vector<std::string> expand_dump_paths(const std::vector<std::string>& patterns);

// The dumps as messages and provenance name them: the first path, and how many more there are.
std::string describe_dump_paths(const std::vector<std::string>& paths);

}  // namespace granseg::calibration
