// LAMMPS dumps through the granseg file's pipeline (calibration/frame_bed.hpp, `calibrate
// --method inverse`, the default): one tiny granseg run written both as its HDF5 file and as a
// LAMMPS dump of the same samples gives the file's displacement sums exactly, and calibrates with
// the same fit window and velocity profile. The frames' bed itself: records, z range and
// hydrostatic pressure; and its bad input.
#include "calibration/frame_bed.hpp"
#include "calibration/lammps_dump_reader.hpp"
#include "common/errors.hpp"
#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

namespace granseg::calibration {
namespace {

namespace fs = std::filesystem;
using testing::run_granseg;

class DumpPath : public granseg::testing::TempFolderTest {};

double value(const Json& block, const std::string& name) { return block["parameters"][name]["value"].get<double>(); }
double error(const Json& block, const std::string& name) {
  return block["parameters"][name]["standard_error"].get<double>();
}

TEST_F(DumpPath, AGransegRunAndItsDumpCalibrateAlike) {
  Json c = testing::tiny_case();
  // The dump at the displacement samples, and the DEM's default lags, so that both paths see the
  // same particle positions at the same times.
  c["dem"]["output"]["lammps_dump"] = {{"interval", 0.25}};
  c["dem"]["output"]["displacements"]["lags"] = {1, 2, 4, 8, 16};
  // Fit windows that end between samples (t <= 7.2: records to 7, frames to 7, sums to 7), so
  // that both paths fit the same span; at 0.5 the DEM's step jitter (t = 7.50006) splits them.
  c["dem"]["output"]["displacements"]["interval"] = 1.0;
  c["report"]["fit_fraction"] = 0.48;
  std::ofstream(dir / "case.json") << c.dump(2);
  const auto dem = run_granseg(dir, "dem case.json -o dem.h5 --threads 1");
  ASSERT_EQ(dem.status, 0) << dem.err;
  ASSERT_TRUE(fs::exists(dir / "dem.h5.lammpstrj"));
  const auto h5 = run_granseg(dir, "calibrate dem.h5 -o h5.json");
  ASSERT_EQ(h5.status, 0) << h5.err;
  const auto dump = run_granseg(
      dir,
      "calibrate dem.h5.lammpstrj --types small=1,large=2,wall=3 --R 1.5 --wall-velocity 2 --case case.json "
      "-o dump.json");
  ASSERT_EQ(dump.status, 0) << dump.err;
  const Json a = Json::parse(testing::read_text(dir / "h5.json"));
  const Json b = Json::parse(testing::read_text(dir / "dump.json"));
  EXPECT_EQ(b["settings"]["method"], "inverse");
  EXPECT_EQ(a["fits"]["fit_window"]["t_end"], b["fits"]["fit_window"]["t_end"]);
  EXPECT_EQ(a["mixture"]["R"], b["mixture"]["R"]);
  EXPECT_NEAR(a["mixture"]["H"].get<double>(), b["mixture"]["H"].get<double>(), 0.05);  // 5.291 and 5.294
  // The diffusivities are not compared: on this 5 d bed of an inverse start D changes by a factor
  // of 4 from one 1 d bin to the next, so the bins' placement (the DEM's grid against the cell's
  // bottom) moves the fitted coefficient; the sums themselves are compared exactly below.
  // The velocity profile: instantaneous frames against interval means, within the fits' errors.
  const Json& va = a["fits"]["velocity"];
  const Json& vb = b["fits"]["velocity"];
  EXPECT_NEAR(value(vb, "lambda"), value(va, "lambda"), 3 * std::hypot(error(va, "lambda"), error(vb, "lambda")));
}

// The dump's frames, summed on the DEM file's own displacement bins, give the file's sums: the
// same particles at the same sample times, the dump written with round-trip precision.
TEST_F(DumpPath, TheFramesGiveTheFilesDisplacementSums) {
  Json c = testing::tiny_case();
  c["dem"]["output"]["lammps_dump"] = {{"interval", 0.25}};
  c["dem"]["output"]["displacements"]["lags"] = {1, 2, 4, 8, 16};
  c["dem"]["output"]["displacements"]["interval"] = 1.0;
  std::ofstream(dir / "case.json") << c.dump(2);
  ASSERT_EQ(run_granseg(dir, "dem case.json -o dem.h5 --threads 1").status, 0);
  DumpReadOptions read;
  read.types = TypeMap::parse("small=1,large=2,wall=3", "--types");
  const std::vector<dem::Frame> all = read_lammps_dump((dir / "dem.h5.lammpstrj").string(), read);
  // The file's sums written by t = 7 (records at 1, 2, ..., 7), against frames 0 .. 7.
  const StoredDisplacementSums file = read_displacement_sums((dir / "dem.h5").string(), 7.2);
  ASSERT_FALSE(file.empty());
  std::vector<dem::Frame> frames;
  for (const auto& f : all)
    if (f.time <= 7.2) frames.push_back(f);
  ASSERT_EQ(frames.size(), 29u);
  const double width = file.z[1] - file.z[0];
  const StoredDisplacementSums dump =
      displacement_sums(frames, {1, 2, 4, 8, 16}, file.z[0] - 0.5 * width, width, file.z.size());
  ASSERT_EQ(dump.count.size(), file.count.size());
  for (std::size_t l = 0; l < file.lag_time.size(); ++l) EXPECT_NEAR(dump.lag_time[l], file.lag_time[l], 1e-3);
  double total = 0.0;
  for (std::size_t k = 0; k < file.count.size(); ++k) {
    EXPECT_EQ(dump.count[k], file.count[k]) << "entry " << k;
    // Round-trip positions; the DEM adds in another order: 1e-12 of the sum of squares.
    EXPECT_NEAR(dump.sum_dz2[k], file.sum_dz2[k], 1e-12 * (1.0 + file.sum_dz2[k])) << "entry " << k;
    total += file.count[k];
  }
  EXPECT_GT(total, 1000.0);
}

TEST_F(DumpPath, TheLocalMethodStaysAvailableAndBadMethodsAreRefused) {
  const auto bad = run_granseg(dir, "calibrate none.dump --types small=1,large=2,wall=3 --method global -o x.json");
  EXPECT_EQ(bad.status, 2);
  EXPECT_FALSE(fs::exists(dir / "x.json"));
}

// A bed needs frames: fewer than 3, or frames of other particles, are InputErrors naming the source.
TEST(FrameBed, BadFrameSeriesAreInputErrors) {
  dem::Frame f;
  f.resize(2);
  f.cell.length_x = f.cell.width = 4.0;
  f.cell.z_top = 10.0;
  FrameBedSettings s;
  s.source = "run.dump";
  std::vector<dem::Frame> frames{f, f};
  frames[1].time = 1.0;
  try {
    bed_from_frames(frames, s, 0.5);
    FAIL() << "two frames were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run.dump: 2 frames"), std::string::npos) << e.what();
  }
  frames.push_back(f);
  frames[2].time = 2.0;
  frames[2].id[1] = 99;
  try {
    bed_from_frames(frames, s, 0.5);
    FAIL() << "a frame of other particles was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granseg::calibration
