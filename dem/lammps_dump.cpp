#include "dem/lammps_dump.hpp"

#include "common/errors.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <ostream>
#include <utility>

namespace granseg::dem {

namespace {

// Shortest text that parses back to the same double (std::to_chars round-trip guarantee).
void put_number(std::string& line, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  line.append(buffer, result.ptr);
}

void put_integer(std::string& line, std::int64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  line.append(buffer, result.ptr);
}

void check_frame(const Frame& frame) {
  const std::size_t n = frame.size();
  const bool consistent = frame.species.size() == n && frame.radius.size() == n && frame.x.size() == n &&
                          frame.y.size() == n && frame.z.size() == n && frame.vx.size() == n && frame.vy.size() == n &&
                          frame.vz.size() == n;
  if (!consistent) {
    throw RunError("LAMMPS dump: frame at step " + std::to_string(frame.step) +
                   " has particle arrays of different lengths");
  }
}

[[noreturn]] void reject_non_finite(const Frame& frame, std::size_t i, const char* column) {
  throw RunError("LAMMPS dump: step " + std::to_string(frame.step) + ", particle id " + std::to_string(frame.id[i]) +
                 ": " + column + " is not finite; a dump never carries NaN or inf");
}

}  // namespace

int LammpsTypeMap::type_of(Species species) const {
  switch (species) {
    case Species::small:
      return small;
    case Species::large:
      return large;
    case Species::wall:
      return wall;
  }
  throw RunError("LAMMPS dump: species code " + std::to_string(static_cast<int>(species)) + " has no LAMMPS type");
}

LammpsBox lammps_box_of(const Frame& frame) {
  LammpsBox box;
  box.xlo = 0.0;
  box.xhi = frame.cell.length_x;
  box.ylo = 0.0;
  box.yhi = frame.cell.width;
  box.zlo = frame.cell.z_bottom;
  box.zhi = frame.cell.z_top;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    box.zlo = std::min(box.zlo, frame.z[i] - frame.radius[i]);
    box.zhi = std::max(box.zhi, frame.z[i] + frame.radius[i]);
  }
  return box;
}

std::vector<std::string> lammps_dump_columns(const Frame& frame, const LammpsDumpOptions& options) {
  std::vector<std::string> columns = {"id", "type", "radius", "x", "y", "z", "vx", "vy", "vz"};
  if (options.angular_velocity && frame.has_angular_velocity()) {
    columns.insert(columns.end(), {"omegax", "omegay", "omegaz"});
  }
  return columns;
}

void write_lammps_dump_step(std::ostream& out, const Frame& frame, const LammpsDumpOptions& options) {
  check_frame(frame);
  const bool with_omega = options.angular_velocity && frame.has_angular_velocity();
  std::size_t count = 0;
  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (options.include_walls || frame.species[i] != Species::wall) ++count;
  }
  const LammpsBox box = lammps_box_of(frame);

  // The whole block is built before any of it is written, so a rejected frame leaves the
  // stream as it was.
  std::string text;
  if (options.write_time) {
    text += "ITEM: TIME\n";
    put_number(text, frame.time);
    text += '\n';
  }
  text += "ITEM: TIMESTEP\n";
  put_integer(text, frame.step);
  text += "\nITEM: NUMBER OF ATOMS\n";
  put_integer(text, static_cast<std::int64_t>(count));
  text += "\nITEM: BOX BOUNDS pp ff ff\n";
  for (const auto& [lo, hi] : {std::pair{box.xlo, box.xhi}, std::pair{box.ylo, box.yhi}, std::pair{box.zlo, box.zhi}}) {
    put_number(text, lo);
    text += ' ';
    put_number(text, hi);
    text += '\n';
  }
  text += "ITEM: ATOMS";
  for (const auto& column : lammps_dump_columns(frame, options)) text += ' ' + column;
  text += '\n';

  for (std::size_t i = 0; i < frame.size(); ++i) {
    if (!options.include_walls && frame.species[i] == Species::wall) continue;
    const double values[] = {frame.radius[i], frame.x[i],  frame.y[i], frame.z[i],
                             frame.vx[i],     frame.vy[i], frame.vz[i]};
    static constexpr const char* names[] = {"radius", "x", "y", "z", "vx", "vy", "vz"};
    put_integer(text, frame.id[i]);
    text += ' ';
    put_integer(text, options.types.type_of(frame.species[i]));
    for (std::size_t k = 0; k < std::size(values); ++k) {
      if (!std::isfinite(values[k])) reject_non_finite(frame, i, names[k]);
      text += ' ';
      put_number(text, values[k]);
    }
    if (with_omega) {
      const double omega[] = {frame.wx[i], frame.wy[i], frame.wz[i]};
      for (double w : omega) {
        if (!std::isfinite(w)) reject_non_finite(frame, i, "omega");
        text += ' ';
        put_number(text, w);
      }
    }
    text += '\n';
  }
  out << text;
  if (!out) throw RunError("LAMMPS dump: write failed at step " + std::to_string(frame.step));
}

LammpsDumpWriter::LammpsDumpWriter(std::filesystem::path target, LammpsDumpOptions options)
    : output_(std::move(target)), options_(options) {
  stream_.open(output_.temporary(), std::ios::out | std::ios::trunc);
  if (!stream_) throw RunError(output_.temporary().string() + ": cannot open for writing");
}

void LammpsDumpWriter::write(const Frame& frame) {
  write_lammps_dump_step(stream_, frame, options_);
  ++steps_written_;
}

void LammpsDumpWriter::commit() {
  stream_.close();
  if (stream_.fail()) throw RunError(output_.temporary().string() + ": write failed on close");
  output_.commit();
}

}  // namespace granseg::dem
