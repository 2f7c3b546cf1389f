// The LAMMPS dump writer: every block parses back (with a small independent parser written here),
// numbers round-trip exactly, types follow the map, and a failed write leaves no file.
#include "common/errors.hpp"
#include "dem/lammps_dump.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

using granseg::dem::Frame;
using granseg::dem::LammpsDumpOptions;
using granseg::dem::LammpsDumpWriter;
using granseg::dem::Species;

namespace fs = std::filesystem;

// A frame of flowing and wall spheres with arbitrary (not round) numbers.
Frame make_frame(std::int64_t step, unsigned seed, bool with_omega) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Frame frame;
  frame.step = step;
  frame.time = 1e-4 * static_cast<double>(step) + 1.0 / 3.0;
  frame.cell = {20.0, 11.25, 0.0, 25.7, 2.0};
  const std::size_t n = 37;
  frame.resize(n);
  if (with_omega) {
    frame.wx.resize(n);
    frame.wy.resize(n);
    frame.wz.resize(n);
  }
  for (std::size_t i = 0; i < n; ++i) {
    frame.id[i] = static_cast<std::int64_t>(3 * i + 5);
    frame.species[i] = i < 6 ? Species::wall : (i % 2 ? Species::large : Species::small);
    const double d = frame.species[i] == Species::large ? 1.5 : 1.0;
    frame.radius[i] = 0.5 * d * (0.9 + 0.2 * unit(rng));
    frame.mass[i] = d * d * d;
    frame.x[i] = 20.0 * unit(rng);
    frame.y[i] = 0.5 + 10.0 * unit(rng);
    frame.z[i] = i < 3 ? 0.0 : (i < 6 ? 25.7 : 1.0 + 24.0 * unit(rng));
    frame.vx[i] = 2.0 * unit(rng) - 0.1;
    frame.vy[i] = 1e-7 * (unit(rng) - 0.5);
    frame.vz[i] = -3e-12 * unit(rng);
    if (with_omega) {
      frame.wx[i] = unit(rng) - 0.5;
      frame.wy[i] = 123.456 * unit(rng);
      frame.wz[i] = -unit(rng) * 1e-300;
    }
  }
  return frame;
}

// One parsed timestep block.
struct ParsedStep {
  bool has_time = false;
  double time = 0.0;
  long long timestep = -1;
  long long count = -1;
  std::string box_flags;
  double bounds[3][2] = {};
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

// A strict reader of the LAMMPS dump layout, independent of the writer's code.
std::vector<ParsedStep> parse_dump(const std::string& text) {
  std::istringstream in(text);
  std::vector<ParsedStep> steps;
  std::string line;
  auto next = [&](const char* what) {
    if (!std::getline(in, line)) throw std::runtime_error(std::string("missing ") + what);
    return line;
  };
  while (std::getline(in, line)) {
    ParsedStep step;
    if (line == "ITEM: TIME") {
      step.has_time = true;
      step.time = std::stod(next("time"));
      next("ITEM: TIMESTEP");
    }
    if (line != "ITEM: TIMESTEP") throw std::runtime_error("expected ITEM: TIMESTEP, got " + line);
    step.timestep = std::stoll(next("timestep"));
    if (next("NUMBER OF ATOMS") != "ITEM: NUMBER OF ATOMS") throw std::runtime_error(line);
    step.count = std::stoll(next("count"));
    next("BOX BOUNDS");
    const std::string prefix = "ITEM: BOX BOUNDS ";
    if (line.rfind(prefix, 0) != 0) throw std::runtime_error("expected BOX BOUNDS, got " + line);
    step.box_flags = line.substr(prefix.size());
    for (auto& bound : step.bounds) {
      std::istringstream b(next("bounds"));
      std::string extra;
      if (!(b >> bound[0] >> bound[1]) || (b >> extra)) throw std::runtime_error("bad bounds " + line);
    }
    std::istringstream header(next("ATOMS"));
    std::string word;
    header >> word;
    if (word != "ITEM:" || !(header >> word) || word != "ATOMS") throw std::runtime_error(line);
    while (header >> word) step.columns.push_back(word);
    for (long long k = 0; k < step.count; ++k) {
      std::istringstream row(next("atom row"));
      std::vector<double> values;
      std::string field;
      while (row >> field) {
        std::size_t used = 0;
        values.push_back(std::stod(field, &used));
        if (used != field.size()) throw std::runtime_error("not a number: " + field);
      }
      if (values.size() != step.columns.size()) throw std::runtime_error("row width: " + line);
      step.rows.push_back(values);
    }
    steps.push_back(step);
  }
  return steps;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

fs::path scratch_folder(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("granseg_test_lammps_dump_" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

int expected_type(Species s) { return s == Species::small ? 1 : (s == Species::large ? 2 : 3); }

TEST(LammpsDump, SeveralStepsParseBackExactly) {
  const fs::path folder = scratch_folder("steps");
  const fs::path target = folder / "run.dump";
  std::vector<Frame> frames = {make_frame(0, 1, true), make_frame(250, 2, true), make_frame(500, 3, true)};
  {
    LammpsDumpWriter writer(target);
    for (const auto& frame : frames) writer.write(frame);
    EXPECT_FALSE(fs::exists(target)) << "visible before commit";
    writer.commit();
    EXPECT_EQ(writer.steps_written(), frames.size());
  }
  const auto steps = parse_dump(read_text(target));
  ASSERT_EQ(steps.size(), frames.size());
  const std::vector<std::string> columns = {"id", "type", "radius", "x",      "y",      "z",
                                            "vx", "vy",   "vz",     "omegax", "omegay", "omegaz"};
  for (std::size_t s = 0; s < frames.size(); ++s) {
    const Frame& frame = frames[s];
    const ParsedStep& step = steps[s];
    EXPECT_TRUE(step.has_time);
    EXPECT_EQ(step.time, frame.time);
    EXPECT_EQ(step.timestep, frame.step);
    EXPECT_EQ(step.count, static_cast<long long>(frame.size()));
    EXPECT_EQ(step.box_flags, "pp ff ff");
    EXPECT_EQ(step.columns, columns);
    EXPECT_EQ(step.bounds[0][0], 0.0);
    EXPECT_EQ(step.bounds[0][1], frame.cell.length_x);
    EXPECT_EQ(step.bounds[1][0], 0.0);
    EXPECT_EQ(step.bounds[1][1], frame.cell.width);
    ASSERT_EQ(step.rows.size(), frame.size());
    for (std::size_t i = 0; i < frame.size(); ++i) {
      const auto& row = step.rows[i];
      EXPECT_EQ(row[0], static_cast<double>(frame.id[i]));
      EXPECT_EQ(row[1], expected_type(frame.species[i]));
      const double expected[] = {frame.radius[i], frame.x[i],  frame.y[i],  frame.z[i],  frame.vx[i],
                                 frame.vy[i],     frame.vz[i], frame.wx[i], frame.wy[i], frame.wz[i]};
      for (std::size_t k = 0; k < std::size(expected); ++k) {
        EXPECT_EQ(row[k + 2], expected[k]) << "step " << s << " particle " << i << " column " << columns[k + 2];
      }
      EXPECT_LE(step.bounds[2][0], row[5] - row[2]) << "sphere below the box";
      EXPECT_GE(step.bounds[2][1], row[5] + row[2]) << "sphere above the box";
    }
  }
  fs::remove_all(folder);
}

TEST(LammpsDump, OptionsDropWallsTimeAndSpin) {
  const Frame frame = make_frame(7, 9, true);
  LammpsDumpOptions options;
  options.include_walls = false;
  options.write_time = false;
  options.angular_velocity = false;
  options.types = {4, 7, 9};
  std::ostringstream out;
  granseg::dem::write_lammps_dump_step(out, frame, options);
  const auto steps = parse_dump(out.str());
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_FALSE(steps[0].has_time);
  EXPECT_EQ(steps[0].columns.size(), 9u);
  std::size_t flowing = 0;
  std::map<double, int> types;
  for (std::size_t i = 0; i < frame.size(); ++i) flowing += frame.species[i] != Species::wall;
  for (const auto& row : steps[0].rows) ++types[row[1]];
  EXPECT_EQ(steps[0].count, static_cast<long long>(flowing));
  EXPECT_EQ(types.count(9.0), 0u) << "a wall sphere was written";
  EXPECT_GT(types[4.0], 0);
  EXPECT_GT(types[7.0], 0);
}

TEST(LammpsDump, FrameWithoutAngularVelocityHasNoOmegaColumns) {
  const Frame frame = make_frame(3, 4, false);
  std::ostringstream out;
  granseg::dem::write_lammps_dump_step(out, frame, {});
  const auto steps = parse_dump(out.str());
  ASSERT_EQ(steps.size(), 1u);
  EXPECT_EQ(steps[0].columns.back(), "vz");
}

TEST(LammpsDump, NonFiniteValueIsRefusedAndLeavesNoFile) {
  const fs::path folder = scratch_folder("nan");
  const fs::path target = folder / "bad.dump";
  Frame bad = make_frame(10, 5, true);
  bad.vz[11] = std::numeric_limits<double>::quiet_NaN();
  {
    LammpsDumpWriter writer(target);
    writer.write(make_frame(0, 5, true));
    try {
      writer.write(bad);
      FAIL() << "a NaN velocity was written";
    } catch (const granseg::RunError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("step 10"), std::string::npos) << message;
      EXPECT_NE(message.find("id " + std::to_string(bad.id[11])), std::string::npos) << message;
      EXPECT_NE(message.find("vz"), std::string::npos) << message;
    }
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(folder)) << "temporary left behind";
  fs::remove_all(folder);
}

TEST(LammpsDump, RejectedStepLeavesStreamUnchanged) {
  Frame bad = make_frame(10, 6, true);
  bad.x[20] = std::numeric_limits<double>::infinity();
  std::ostringstream out;
  EXPECT_THROW(granseg::dem::write_lammps_dump_step(out, bad, {}), granseg::RunError);
  EXPECT_TRUE(out.str().empty());
}

TEST(LammpsDump, InconsistentFrameIsRefused) {
  Frame frame = make_frame(1, 7, false);
  frame.vx.pop_back();
  std::ostringstream out;
  EXPECT_THROW(granseg::dem::write_lammps_dump_step(out, frame, {}), granseg::RunError);
}

}  // namespace
