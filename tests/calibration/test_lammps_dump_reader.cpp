#include "calibration/lammps_dump_reader.hpp"
#include "tests/common/temp_folder_test.hpp"

#include "common/errors.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;

class DumpFiles : public granseg::testing::TempFolderTest {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const auto path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
  }

  static DumpReadOptions options() {
    DumpReadOptions o;
    o.types = TypeMap::parse("small=1,large=2,wall=3", "test");
    o.timestep = 0.001;
    return o;
  }

  // The message must name the file and the line, and say what is wrong.
  void expect_error(const std::string& path, long line, const std::string& fragment,
                    const DumpReadOptions& opts = options()) {
    try {
      read_lammps_dumps({path}, opts);
      FAIL() << "no error for " << path;
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path + ":" + std::to_string(line) + ":"), std::string::npos) << msg;
      EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
    }
  }
};

// A standard step: 2 wall particles at z=0 and z=10, one small, one large.
std::string step_text(long step, const std::string& columns = "id type radius x y z vx vy vz", double shift = 0.0) {
  std::ostringstream s;
  s << "ITEM: TIMESTEP\n"
    << step << "\nITEM: NUMBER OF ATOMS\n4\nITEM: BOX BOUNDS pp ff fm\n"
    << "-10 10\n0 11.25\n-1 11\nITEM: ATOMS " << columns << "\n";
  if (columns == "id type radius x y z vx vy vz") {
    s << "3 1 0.5 1.5 2 " << 3 + shift << " 0.1 0 0.01\n";
    s << "1 3 0.5 0 5 0 2 0 0\n";
    s << "4 2 0.75 -9.5 3 " << 4 + shift << " 0.2 0 -0.02\n";
    s << "2 3 0.5 0 5 10 0 0 0\n";
  }
  return s.str();
}

// A standard step with the first `from` in its text replaced by `to`: one defect for the reader.
std::string step_with(long step, const std::string& from, const std::string& to) {
  std::string text = step_text(step);
  text.replace(text.find(from), from.size(), to);
  return text;
}

TEST_F(DumpFiles, ReadsStandardLayoutSortedById) {
  const auto path = write("a.dump", step_text(0) + step_text(100, "id type radius x y z vx vy vz", 0.5));
  const auto frames = read_lammps_dumps({path}, options());
  ASSERT_EQ(frames.size(), 2u);
  const auto& f = frames[1];
  EXPECT_EQ(f.step, 100);
  EXPECT_DOUBLE_EQ(f.time, 0.1);
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f.id, (std::vector<std::int64_t>{1, 2, 3, 4}));
  EXPECT_EQ(f.species[0], dem::Species::wall);
  EXPECT_EQ(f.species[2], dem::Species::small);
  EXPECT_EQ(f.species[3], dem::Species::large);
  EXPECT_DOUBLE_EQ(f.z[2], 3.5);
  EXPECT_DOUBLE_EQ(f.x[2], 11.5);  // measured from the box's lower side
  EXPECT_DOUBLE_EQ(f.x[3], 0.5);
  EXPECT_DOUBLE_EQ(f.vz[3], -0.02);
  EXPECT_DOUBLE_EQ(f.radius[3], 0.75);
  EXPECT_NEAR(f.mass[2], 1.0, 1e-12);              // m(d=1) = 1
  EXPECT_NEAR(f.mass[3], 1.5 * 1.5 * 1.5, 1e-12);  // m ~ d^3
  EXPECT_DOUBLE_EQ(f.cell.length_x, 20.0);
  EXPECT_DOUBLE_EQ(f.cell.width, 11.25);
  EXPECT_DOUBLE_EQ(f.cell.z_bottom, 0.0);  // wall sphere centres, not the box margins
  EXPECT_DOUBLE_EQ(f.cell.z_top, 10.0);
  EXPECT_FALSE(f.has_angular_velocity());
}

TEST_F(DumpFiles, ReadsAnyColumnOrderWithAlternativeNames) {
  const std::string text =
      "ITEM: UNITS\nlj\nITEM: TIME\n2.5\nITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n2\n"
      "ITEM: BOX BOUNDS pp ff ff\n0 20\n0 11.25\n0 30\n"
      "ITEM: ATOMS vz omegax zu type diameter mass xs yu id vx vy omegay omegaz\n"
      "0.5 1 4 2 1.5 3.0 0.25 2 9 0.1 0.2 2 3\n"
      "-0.5 4 6 1 1.0 1.0 0.5 3 8 0.3 0.4 5 6\n";
  const auto frames = read_lammps_dumps({write("b.dump", text)}, options());
  ASSERT_EQ(frames.size(), 1u);
  const auto& f = frames[0];
  EXPECT_DOUBLE_EQ(f.time, 2.5);
  EXPECT_EQ(f.id, (std::vector<std::int64_t>{8, 9}));
  EXPECT_EQ(f.species[1], dem::Species::large);
  EXPECT_DOUBLE_EQ(f.radius[1], 0.75);
  EXPECT_DOUBLE_EQ(f.mass[1], 3.0);
  EXPECT_DOUBLE_EQ(f.x[1], 5.0);  // scaled xs = 0.25 of 20
  EXPECT_DOUBLE_EQ(f.x[0], 10.0);
  EXPECT_DOUBLE_EQ(f.z[0], 6.0);
  EXPECT_DOUBLE_EQ(f.vz[0], -0.5);
  EXPECT_DOUBLE_EQ(f.vy[1], 0.2);
  ASSERT_TRUE(f.has_angular_velocity());
  EXPECT_DOUBLE_EQ(f.wx[0], 4.0);
  EXPECT_DOUBLE_EQ(f.wz[1], 3.0);
}

TEST_F(DumpFiles, OneFilePerStepThroughAPatternIsOrderedByTimestep) {
  write("run.2000.dump", step_text(2000));
  write("run.500.dump", step_text(500));
  write("run.10000.dump", step_text(10000));
  const auto paths = expand_dump_paths({(dir / "run.*.dump").string()});
  ASSERT_EQ(paths.size(), 3u);
  const auto frames = read_lammps_dumps(paths, options());
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].step, 500);
  EXPECT_EQ(frames[1].step, 2000);
  EXPECT_EQ(frames[2].step, 10000);
  EXPECT_THROW(expand_dump_paths({(dir / "nothing.*").string()}), InputError);
  // Messages and /run/source name the series by its first file and the count of the others.
  EXPECT_EQ(describe_dump_paths({paths[0]}), paths[0]);
  EXPECT_EQ(describe_dump_paths(paths), paths[0] + " (and 2 more)");
}

TEST_F(DumpFiles, TypeMapFromTextAndJson) {
  const auto map = TypeMap::parse("small=1,large=2,wall=3,4", "--types");
  EXPECT_EQ(map.species.at(4), dem::Species::wall);
  EXPECT_EQ(map.species.size(), 4u);
  EXPECT_THROW(TypeMap::parse("smal=1", "--types"), InputError);
  EXPECT_THROW(TypeMap::parse("small=1,large=1", "--types"), InputError);
  EXPECT_THROW(TypeMap::parse("small=x", "--types"), InputError);
  Json resolved;
  const Json src = Json::parse(R"({"small": 1, "large": [2], "wall": [3, 4]})");
  const auto from_json = TypeMap::from_json(JsonReader(src, "/calibration/types", resolved));
  EXPECT_EQ(from_json.species, map.species);
  const Json bad = Json::parse(R"({"small": 1, "lage": 2})");
  try {
    TypeMap::from_json(JsonReader(bad, "/calibration/types", resolved));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/calibration/types/lage"), std::string::npos) << e.what();
  }
}

TEST_F(DumpFiles, TruncatedStepNamesTheLastLine) {
  std::string text = step_text(0);
  text = text.substr(0, text.rfind("2 3 0.5"));  // drop the last atom line
  expect_error(write("t.dump", text), 12, "truncated step");
  expect_error(write("t2.dump", "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n"), 3, "truncated");
}

TEST_F(DumpFiles, MissingColumn) {
  std::string text = step_text(0);
  const auto at = text.find("radius ");
  text.erase(at, 7);
  expect_error(write("m.dump", text), 9, "missing column \"radius\"");
}

TEST_F(DumpFiles, WrongAtomCount) {
  expect_error(write("w.dump", step_with(0, "ATOMS\n4", "ATOMS\n5") + step_text(100)), 14, "wrong atom count");
}

TEST_F(DumpFiles, NonNumericField) {
  expect_error(write("n.dump", step_with(0, "0.2 0 -0.02", "0.x 0 -0.02")), 12, "\"0.x\"");
}

TEST_F(DumpFiles, FieldCountOnAnAtomLine) {
  expect_error(write("f.dump", step_with(0, "1 3 0.5 0 5 0 2 0 0", "1 3 0.5 0 5 0 2 0")), 11,
               "expected 9 fields, got 8");
}

TEST_F(DumpFiles, BoxThatDoesNotMatchTheCase) {
  auto opts = options();
  opts.expected_width = 10.0;
  expect_error(write("bc.dump", step_text(0)), 5, "does not match the case", opts);
}

TEST_F(DumpFiles, BoxThatDoesNotMatchTheOtherSteps) {
  const auto a = write("b1.dump", step_text(0));
  const auto b = write("b2.dump", step_with(100, "0 11.25", "0 12.00"));
  try {
    read_lammps_dumps({a, b}, options());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(b + ": timestep 100"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not match the box"), std::string::npos) << e.what();
  }
}

TEST_F(DumpFiles, TiltedBox) {
  const std::string tilted = step_with(0, "BOX BOUNDS pp ff fm\n-10 10", "BOX BOUNDS xy xz yz pp ff fm\n-10 10 0.5");
  expect_error(write("tilt.dump", tilted), 5, "triclinic");
}

TEST_F(DumpFiles, TypeWithNoMapping) {
  expect_error(write("ty.dump", step_with(0, "4 2 0.75", "4 7 0.75")), 12, "atom type 7 has no mapping");
}

TEST_F(DumpFiles, DuplicateId) {
  expect_error(write("d.dump", step_with(0, "2 3 0.5 0 5 10", "3 3 0.5 0 5 10")), 13,
               "duplicate atom id 3 (first at line 10)");
}

TEST_F(DumpFiles, ItemOutOfOrderOrMissing) {
  std::string text = step_text(0);
  const auto box = text.find("ITEM: BOX");
  const auto atoms = text.find("ITEM: ATOMS");
  text.erase(box, atoms - box);  // no BOX BOUNDS item
  expect_error(write("o.dump", text), 5, "expected \"ITEM: BOX BOUNDS\"");
  expect_error(write("junk.dump", "hello\n"), 1, "expected an \"ITEM:\" line");
}

TEST_F(DumpFiles, TimestepsThatDoNotIncrease) {
  expect_error(write("s.dump", step_text(100) + step_text(50)), 14, "steps must increase");
}

TEST_F(DumpFiles, DifferentAtomSetsAcrossFiles) {
  const auto a = write("s1.dump", step_text(0));
  const auto b = write("s2.dump", step_with(100, "4 2 0.75", "5 2 0.75"));
  EXPECT_THROW(read_lammps_dumps({a, b}, options()), InputError);
}

}  // namespace
}  // namespace granseg::calibration
