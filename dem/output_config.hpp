#pragma once
// What a DEM run computes and writes: the `dem/output` sub-block of the case file. Every key has
// a default; an interval of 0 switches that output off. Intervals are in simulated time
// (sqrt(d_S/g)); with the paper's U = 2 the shear displacement is dx = 2 t. Samples fall on the
// first step at or after each multiple k * interval of the shearing time, so a resumed run
// samples at exactly the same steps as an uninterrupted one.
//
//   "output": {
//     "kernel": "lucy", "kernel_width": 2,         coarse-graining kernel and support radius w
//     "bin_width": 0.25, "headroom": 2,           z bins from the bottom wall to the settled lid + headroom
//     "profiles":       {"interval": 2.5, "fields": "all" | "c,phi" | ["c", "phi", ...]},
//     "width_profiles": {"interval": 10, "fields": "c,phi", "bin_width": 0.25,
//                        "z_range": [0, 0]  (relative to the bottom wall; [0, 0] = whole height)},
//     "map":            {"interval": 0, "fields": "c,phi", "y_bin_width": 0.5, "z_bin_width": 0.5},
//     "scalars":        {"interval": 0.5},
//     "snapshots":      {"interval": 25, "walls": false},
//     "displacements":  {"sample_interval": 0.5, "lags": [1, 2, 4, 8, 16] (in samples),
//                        "bin_width": 1, "interval": 25 (how often the sums are written)},
//     "checkpoint":     {"interval": 100, "path": ""  (default: OUTPUT.checkpoint.h5)},
//     "lammps_dump":    {"interval": 0, "path": ""  (default: OUTPUT.lammpstrj)},
//     "progress":       {"seconds": 10}           plain-line rate when stderr is not a terminal
//   }
#include "common/json_input.hpp"
#include "dem/coarse_grain.hpp"

#include <string>
#include <utility>
#include <vector>

namespace granseg::dem {

struct FieldOutputConfig {
  double interval = 0.0;
  CgFieldSet fields;
  bool enabled() const { return interval > 0.0 && fields.any(); }
};

struct WidthProfileConfig : FieldOutputConfig {
  double bin_width = 0.25;
  std::pair<double, double> z_range{0.0, 0.0};  // above the bottom wall; hi <= lo: whole height
};

struct MapConfig : FieldOutputConfig {
  double y_bin_width = 0.5;
  double z_bin_width = 0.5;
};

struct SnapshotConfig {
  double interval = 25.0;
  bool walls = false;
};

struct DisplacementConfig {
  double sample_interval = 0.5;
  std::vector<int> lags{1, 2, 4, 8, 16};
  double bin_width = 1.0;
  double interval = 25.0;
  bool enabled() const { return sample_interval > 0.0 && interval > 0.0; }
};

struct DemOutputConfig {
  CgSettings cg;
  double bin_width = 0.25;
  double headroom = 2.0;
  FieldOutputConfig profiles;
  WidthProfileConfig width_profiles;
  MapConfig map;
  double scalar_interval = 0.5;
  SnapshotConfig snapshots;
  DisplacementConfig displacements;
  double checkpoint_interval = 100.0;
  std::string checkpoint_path;  // empty: derived from the output path
  double lammps_dump_interval = 0.0;
  std::string lammps_dump_path;  // empty: derived from the output path
  double progress_seconds = 10.0;

  // Whether any output computed at this sample needs the contact list.
  bool needs_contacts() const;
};

// Reads dem/output (absent: all defaults) and finishes it (unknown keys are errors).
DemOutputConfig parse_dem_output_config(const JsonReader& dem);

// A "fields" value: "all", a comma-separated string ("c,phi") or an array of names; errors name
// the offending element. `fallback` (same string forms) is used and recorded when key is absent.
CgFieldSet parse_field_list(const JsonReader& block, const std::string& key, const std::string& fallback);

}  // namespace granseg::dem
