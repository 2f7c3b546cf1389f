#pragma once
// The HDF5 file of a DEM run (layout: docs/formats.md, section 3) and its readers.
//   /h5md, /provenance/json, /parameters/{case,case_hash,seed}       (write_output_stamp)
//   /particles/flowing/{position,velocity,angular_velocity}/{step,time,value[T][N][3]}
//   /particles/flowing/{species,id}/{step,time,value[T][N]}          (int64; species 0 small, 1 large)
//   /particles/flowing/{radius,mass}/{step,time,value[T][N]}
//   /particles/flowing/box (attrs dimension, boundary) with edges/{step,time,value[T][3]} = (L, W, H)
//                         and cell/{step,time,value[T][5]} = (L, W, z_bottom, z_top, U)
//   /particles/walls/...                                             (same, when asked for)
//   /observables/profiles/z, /observables/profiles/<field>/{step,time,value[T][Nz]}
//   /observables/width_profiles/y, .../<field>/{step,time,value[T][Ny]}
//   /observables/map/{y,z}, /observables/map/<field>/{step,time,value[T][Ny][Nz]}
//   /observables/scalars/<name>/{step,time,value[T]}
//   /observables/displacements/{lags,lag_time,z}, .../{count,sum_dz,sum_dz2}/{step,time,value[T][2][L][Nz]}
// Everything is written under a temporary name and renamed by commit(): a run that fails leaves
// nothing under the target name. A non-finite number is never written (RunError instead).
// Crash safety: save_records() copies everything recorded so far (time series, snapshots, the
// grids and /run items) into a checkpoint before it is committed, and restore_records() puts it
// back, so the output of a resumed run holds the whole run, as an uninterrupted run's would.
#include "common/atomic_output.hpp"
#include "common/h5file.hpp"
#include "dem/coarse_grain.hpp"
#include "dem/frame.hpp"
#include "dem/observables.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace granseg::dem {

class DemOutputWriter {
 public:
  DemOutputWriter(std::filesystem::path target, const nlohmann::json& resolved_case, std::uint64_t seed);
  DemOutputWriter(const DemOutputWriter&) = delete;
  DemOutputWriter& operator=(const DemOutputWriter&) = delete;

  // Flowing particles to /particles/flowing, wall spheres to /particles/walls when `walls`.
  void write_snapshot(const Frame& frame, bool walls);
  // `group` is "profiles" (axis z) or "width_profiles" (axis y).
  void write_profile(const std::string& group, const CgProfile& profile, std::int64_t step, double time);
  void write_map(const CgMap& map, std::int64_t step, double time);
  void write_scalars(std::int64_t step, double time, const std::vector<std::pair<std::string, double>>& scalars);
  void write_displacements(std::int64_t step, double time, const DisplacementSums& sums);
  // Run information (settling report, threads, resume origin, overlap summary) under /run:
  // kept with the records and written by commit() (a later put of a name replaces it).
  void put(const std::string& name, double value);
  void put(const std::string& name, std::int64_t value);
  void put(const std::string& name, const std::string& value);
  void put(const std::string& name, const std::vector<std::int64_t>& values);
  void put(const std::string& name, const std::vector<double>& values);

  // A time series recorded so far (e.g. "/observables/scalars/SI", "/observables/profiles/c"):
  // its times and values ([records][frame] row-major); nullptr when there is none.
  struct SeriesView {
    const std::vector<double>* time;
    const std::vector<double>* value;
  };
  std::optional<SeriesView> series(const std::string& name) const;
  // A dataset written once (a grid such as "/observables/profiles/z"); nullptr when there is none.
  const std::vector<double>* grid(const std::string& name) const;

  // The records so far into `checkpoint` (under /granseg_dem_output/records), and back from one
  // into a fresh writer. restore_records returns false when the checkpoint holds none (written
  // by an earlier granseg); InputError when it holds broken ones.
  void save_records(H5File& checkpoint) const;
  bool restore_records(const H5File& checkpoint);

  // Writes the buffered time series, closes the file and renames it onto the target.
  void commit();
  const std::filesystem::path& target() const { return output_.target(); }

 private:
  struct Series {
    std::vector<std::int64_t> step;
    std::vector<double> time;
    std::vector<double> value;
    std::vector<std::size_t> frame_dims;
  };
  // A dataset written once (a grid, a /run item), or an attribute: held until commit().
  struct Static {
    std::vector<double> reals;
    std::vector<std::int64_t> ints;
    std::string text;
    enum class Kind { real, integer, text } kind = Kind::real;
    bool scalar = false;
  };
  struct Attribute {
    std::string text;
    double value = 0.0;
    bool is_text = true;
  };
  AtomicOutput output_;
  std::optional<H5File> file_;
  std::map<std::string, Series> series_;
  std::map<std::string, Static> statics_;
  std::map<std::pair<std::string, std::string>, Attribute> attributes_;  // (object, name)
  std::map<std::string, std::size_t> snapshot_counts_;
  void start_particle_group(const std::string& base);
  void add(const std::string& group, std::int64_t step, double time, const std::vector<double>& value,
           std::vector<std::size_t> frame_dims);
  void write_particles(const std::string& group, const Frame& frame, const std::vector<std::size_t>& which);
};

// Particle snapshots of a granseg DEM output back into Frames (time, step, cell, particles;
// wall spheres appended when the file has them and `with_walls`). InputError when the file is
// not a granseg DEM output or its snapshot datasets disagree in shape.
std::vector<Frame> read_snapshots(const std::string& path, bool with_walls = false);

// One profile time series of a granseg DEM output.
struct ProfileSeries {
  std::vector<double> coordinate;  // bin centres (z for profiles, y for width_profiles)
  std::vector<std::int64_t> step;
  std::vector<double> time;
  std::vector<double> value;  // row-major [T][bins]
  std::size_t bins() const { return coordinate.size(); }
};
ProfileSeries read_profile_series(const std::string& path, const std::string& group, const std::string& field);

}  // namespace granseg::dem
