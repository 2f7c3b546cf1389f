#pragma once
// LAMMPS `dump custom` text output of Frames, for OVITO and for any tool that reads LAMMPS dumps
// (calibration/lammps_dump_reader reads it back). Each timestep is one standard block:
//   ITEM: TIME                  (optional, as `dump_modify time yes` writes it)
//   ITEM: TIMESTEP
//   ITEM: NUMBER OF ATOMS
//   ITEM: BOX BOUNDS pp ff ff
//   ITEM: ATOMS id type radius x y z vx vy vz [omegax omegay omegaz]
// Numbers are written in the shortest form that reads back to the same double, so a dump is an
// exact record of the frame's positions and velocities.
#include "common/atomic_output.hpp"
#include "dem/frame.hpp"

#include <filesystem>
#include <fstream>
#include <iosfwd>
#include <string>
#include <vector>

namespace granseg::dem {

// LAMMPS atom types of the three species. The defaults are the ones the export deck uses.
struct LammpsTypeMap {
  int small = 1;
  int large = 2;
  int wall = 3;
  int type_of(Species species) const;
};

// The box a dump step declares: x periodic over the cell, y between the side walls, z wide
// enough for every sphere of the step (bottom and top wall spheres included).
struct LammpsBox {
  double xlo = 0.0, xhi = 0.0;
  double ylo = 0.0, yhi = 0.0;
  double zlo = 0.0, zhi = 0.0;
};
LammpsBox lammps_box_of(const Frame& frame);

struct LammpsDumpOptions {
  LammpsTypeMap types;
  // omegax omegay omegaz columns, when the frame carries angular velocities.
  bool angular_velocity = true;
  // Wall spheres too (OVITO shows the rough walls; coarse-graining skips them by type).
  bool include_walls = true;
  // The ITEM: TIME block with the frame's physical time.
  bool write_time = true;
};

// The column names after "ITEM: ATOMS" for a frame written with these options.
std::vector<std::string> lammps_dump_columns(const Frame& frame, const LammpsDumpOptions& options);

// Writes one timestep block. Throws RunError on a frame whose arrays disagree in length or
// that holds a non-finite number (a dump never carries NaN).
void write_lammps_dump_step(std::ostream& out, const Frame& frame, const LammpsDumpOptions& options);

// A dump file of several timesteps, written under a temporary name and moved onto `target` by
// commit(); a writer destroyed before commit() leaves nothing under the target name.
class LammpsDumpWriter {
 public:
  explicit LammpsDumpWriter(std::filesystem::path target, LammpsDumpOptions options = {});
  LammpsDumpWriter(const LammpsDumpWriter&) = delete;
  LammpsDumpWriter& operator=(const LammpsDumpWriter&) = delete;

  void write(const Frame& frame);
  void commit();
  std::size_t steps_written() const { return steps_written_; }
  const std::filesystem::path& target() const { return output_.target(); }

 private:
  AtomicOutput output_;
  LammpsDumpOptions options_;
  std::ofstream stream_;
  std::size_t steps_written_ = 0;
};

}  // namespace granseg::dem
