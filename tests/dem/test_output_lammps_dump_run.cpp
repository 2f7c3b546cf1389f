// The LAMMPS dump a DEM run writes (dem/output lammps_dump): read back with a parser of the
// dump format written here, it holds one block per due step, and each block is the run's state
// at that step: the snapshots the same run stored in its HDF5 file at the same steps, and, for
// the last block, the state of the run's final checkpoint, to the last bit.
#include "common/case_document.hpp"
#include "dem/dem_output.hpp"
#include "dem/dem_run.hpp"
#include "dem/lammps_dump.hpp"
#include "dem/simulation.hpp"
#include "run_case_helpers.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace granseg::dem {
namespace {

namespace fs = std::filesystem;

Json dump_case() {
  Json c = testing::tiny_cell_case("dump", 4);
  c["dem"]["run"] = Json::parse(R"({"time": 0.6})");
  c["dem"]["output"] = Json::parse(R"({"profiles": {"interval": 0}, "width_profiles": {"interval": 0},
    "scalars": {"interval": 0}, "snapshots": {"interval": 0.2, "walls": true}, "displacements": {"interval": 0},
    "checkpoint": {"interval": 0}, "lammps_dump": {"interval": 0.2}})");
  return c;
}

// One block of a `dump custom` file: its time, step, box and per-atom rows by column name.
struct DumpBlock {
  double time = -1.0;
  std::int64_t step = -1;
  std::size_t atoms = 0;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  double column(std::size_t row, const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return rows[row][c];
    ADD_FAILURE() << "no column " << name;
    return 0.0;
  }
};

std::vector<DumpBlock> read_dump(const fs::path& path) {
  std::ifstream in(path);
  std::vector<DumpBlock> blocks;
  std::string line;
  while (std::getline(in, line)) {
    if (line == "ITEM: TIME") {
      blocks.emplace_back();
      in >> blocks.back().time;
    } else if (line == "ITEM: TIMESTEP") {
      if (blocks.empty() || blocks.back().step >= 0) blocks.emplace_back();
      in >> blocks.back().step;
    } else if (line == "ITEM: NUMBER OF ATOMS") {
      in >> blocks.back().atoms;
    } else if (line.rfind("ITEM: BOX BOUNDS", 0) == 0) {
      double skip;
      for (int k = 0; k < 6; ++k) in >> skip;
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      std::istringstream words(line.substr(11));
      for (std::string w; words >> w;) blocks.back().columns.push_back(w);
      for (std::size_t a = 0; a < blocks.back().atoms; ++a) {
        std::vector<double> row(blocks.back().columns.size());
        for (double& v : row) in >> v;
        blocks.back().rows.push_back(row);
      }
    }
  }
  return blocks;
}

// Every atom of the block against the frame (indexed by id): type, radius, position and
// velocity exactly (the dump writes round-trip numbers); omega when both have it.
void expect_block_is_frame(const DumpBlock& block, const Frame& frame, const std::string& label) {
  ASSERT_EQ(block.step, frame.step) << label;
  EXPECT_EQ(block.time, frame.time) << label;
  std::map<std::int64_t, std::size_t> at;
  for (std::size_t i = 0; i < frame.size(); ++i) at[frame.id[i]] = i;
  ASSERT_EQ(block.rows.size(), frame.size()) << label;
  const LammpsTypeMap types;
  for (std::size_t r = 0; r < block.rows.size(); ++r) {
    const auto id = static_cast<std::int64_t>(block.column(r, "id"));
    ASSERT_TRUE(at.count(id)) << label << ": id " << id;
    const std::size_t i = at[id];
    EXPECT_EQ(block.column(r, "type"), types.type_of(frame.species[i])) << label << " id " << id;
    EXPECT_EQ(block.column(r, "radius"), frame.radius[i]) << label << " id " << id;
    const double want[] = {frame.x[i], frame.y[i], frame.z[i], frame.vx[i], frame.vy[i], frame.vz[i]};
    const char* names[] = {"x", "y", "z", "vx", "vy", "vz"};
    for (int k = 0; k < 6; ++k)
      ASSERT_EQ(block.column(r, names[k]), want[k]) << label << " id " << id << " " << names[k];
    if (frame.has_angular_velocity()) {
      ASSERT_EQ(block.column(r, "omegax"), frame.wx[i]) << label << " id " << id;
      ASSERT_EQ(block.column(r, "omegay"), frame.wy[i]) << label << " id " << id;
      ASSERT_EQ(block.column(r, "omegaz"), frame.wz[i]) << label << " id " << id;
    }
  }
}

TEST(OutputLammpsDump, EveryDumpBlockIsTheRunsStateAtItsStep) {
  const fs::path dir = fs::temp_directory_path() / ("granseg_test_dump_run_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "run.h5";
  const DemRunReport report = testing::run_case(dump_case(), target);

  const fs::path dump = default_lammps_dump_path(target);
  ASSERT_TRUE(fs::is_regular_file(dump));
  const std::vector<DumpBlock> blocks = read_dump(dump);
  ASSERT_EQ(blocks.size(), 4u);  // t = 0, 0.2, 0.4, 0.6
  for (std::size_t k = 1; k < blocks.size(); ++k) EXPECT_GT(blocks[k].step, blocks[k - 1].step);

  // The snapshots of the same steps (walls included).
  const std::vector<Frame> snapshots = read_snapshots(target.string(), true);
  ASSERT_EQ(snapshots.size(), blocks.size());
  for (std::size_t k = 0; k < blocks.size(); ++k)
    expect_block_is_frame(blocks[k], snapshots[k], "block " + std::to_string(k) + " vs snapshot");

  // The last block is the state at the end of the run, kept in its final checkpoint.
  CaseDocument doc = CaseDocument::from_json(dump_case(), "dump");
  const Simulation end = Simulation::resume(report.checkpoint, parse_scene_config(doc.block("dem")));
  EXPECT_EQ(end.step_count(), report.end_step);
  Frame final_state;
  end.fill_frame(final_state, false);
  expect_block_is_frame(blocks.back(), final_state, "last block vs checkpoint");
  EXPECT_GT(final_state.time, 0.5);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace granseg::dem
