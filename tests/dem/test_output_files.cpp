// The DEM output file: layout written and read back, snapshots round-trip into Frames, nothing
// is left under the target name after a failure, and non-granseg files are refused clearly.
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "dem/dem_output.hpp"
#include "test_cg_frames.hpp"
#include "tests/common/input_error_of.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

using namespace granseg::dem;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granseg_test_output_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

Frame moving_frame(std::int64_t step, double time, std::uint64_t seed) {
  Frame f = test_frames::uniform_frame(60, 1.0, 15.0, seed);
  f.step = step;
  f.time = time;
  f.cell.z_bottom = 0.0;
  f.cell.z_top = 16.0;
  f.wx.assign(f.size(), 0.0);
  f.wy.assign(f.size(), 0.0);
  f.wz.assign(f.size(), 0.0);
  std::mt19937_64 rng(seed + 100);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.vx[i] = normal(rng), f.vy[i] = normal(rng), f.vz[i] = normal(rng);
    f.wx[i] = normal(rng), f.wy[i] = normal(rng), f.wz[i] = normal(rng);
  }
  f.species[3] = Species::wall;  // one wall sphere, kept apart from the flowing group
  return f;
}

const nlohmann::json test_case = {{"schema", 1}, {"name", "output-test"}, {"seed", 5}};

}  // namespace

TEST(OutputFiles, LayoutIsWrittenAndReadsBack) {
  const fs::path target = scratch("layout.h5");
  fs::remove(target);
  const Frame a = moving_frame(0, 0.0, 1), b = moving_frame(500, 2.5, 2);
  const CgGrid grid = CgGrid::with_spacing(0.0, 16.0, 0.5);
  CgFieldSet fields;
  fields.set(static_cast<std::size_t>(CgField::c)).set(static_cast<std::size_t>(CgField::phi));
  {
    DemOutputWriter writer(target, test_case, 5);
    for (const Frame* f : {&a, &b}) {
      writer.write_snapshot(*f, true);
      writer.write_profile("profiles", coarse_grain_profile(*f, CgAxis::z, grid, CgSettings{}, fields), f->step,
                           f->time);
      writer.write_scalars(f->step, f->time, named_scalars(compute_cell_scalars(*f)));
    }
    EXPECT_FALSE(fs::exists(target)) << "visible before commit";
    writer.commit();
  }
  ASSERT_TRUE(fs::exists(target));
  const auto file = granseg::H5File::open_read(target.string());
  EXPECT_EQ(granseg::read_stamped_case(file)["name"], "output-test");
  EXPECT_EQ(file.dims("/particles/flowing/position/value"), (std::vector<std::size_t>{2, 59, 3}));
  EXPECT_EQ(file.dims("/particles/walls/position/value"), (std::vector<std::size_t>{2, 1, 3}));
  EXPECT_EQ(file.read_ints("/particles/flowing/position/step"), (std::vector<std::int64_t>{0, 500}));
  EXPECT_EQ(file.dims("/observables/profiles/c/value"), (std::vector<std::size_t>{2, grid.bins}));
  EXPECT_EQ(file.read_doubles("/observables/profiles/z"), grid.centres());
  EXPECT_FALSE(file.exists("/observables/profiles/T"));
  EXPECT_EQ(file.read_doubles("/observables/scalars/SI/time"), (std::vector<double>{0.0, 2.5}));
  EXPECT_DOUBLE_EQ(file.read_doubles("/observables/scalars/SI/value")[1], compute_cell_scalars(b).si);

  const auto series = read_profile_series(target.string(), "profiles", "phi");
  const auto expected = coarse_grain_profile(b, CgAxis::z, grid, CgSettings{}, fields);
  ASSERT_EQ(series.value.size(), 2 * grid.bins);
  for (std::size_t k = 0; k < grid.bins; ++k) EXPECT_EQ(series.value[grid.bins + k], expected[CgField::phi][k]);

  // Snapshots come back as the same Frames (flowing first, then the wall spheres).
  const auto frames = read_snapshots(target.string(), true);
  ASSERT_EQ(frames.size(), 2u);
  const Frame& back = frames[1];
  EXPECT_EQ(back.step, 500);
  EXPECT_EQ(back.time, 2.5);
  EXPECT_EQ(back.cell.z_top, b.cell.z_top);
  ASSERT_EQ(back.size(), b.size());
  std::size_t k = 0;
  for (bool walls : {false, true}) {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if ((b.species[i] == Species::wall) != walls) continue;
      EXPECT_EQ(back.id[k], b.id[i]);
      EXPECT_EQ(back.species[k], b.species[i]);
      EXPECT_EQ(back.z[k], b.z[i]);
      EXPECT_EQ(back.vx[k], b.vx[i]);
      EXPECT_EQ(back.wz[k], b.wz[i]);
      EXPECT_EQ(back.radius[k], b.radius[i]);
      ++k;
    }
  }
  const auto flowing_only = read_snapshots(target.string());
  EXPECT_EQ(flowing_only[0].size(), b.size() - 1);
}

TEST(OutputFiles, NothingIsLeftAfterAFailure) {
  const fs::path target = scratch("failed.h5");
  fs::remove(target);
  {
    DemOutputWriter writer(target, test_case, 5);
    writer.write_snapshot(moving_frame(0, 0.0, 3), false);
    // Destroyed without commit(), as when the run throws.
  }
  EXPECT_FALSE(fs::exists(target));
  for (const auto& entry : fs::directory_iterator(target.parent_path()))
    EXPECT_EQ(entry.path().string().find("failed.h5"), std::string::npos) << entry.path();

  Frame bad = moving_frame(10, 0.1, 4);
  bad.vz[7] = std::nan("");
  DemOutputWriter writer(target, test_case, 5);
  EXPECT_THROW(writer.write_snapshot(bad, false), granseg::RunError);
  EXPECT_THROW(writer.write_scalars(1, 0.1, {{"SI", std::nan("")}}), granseg::RunError);
  EXPECT_FALSE(fs::exists(target));
}

TEST(OutputFiles, ReadersRefuseFilesThatAreNotDemOutputs) {
  const fs::path other = scratch("other.h5");
  {
    auto file = granseg::H5File::create(other.string());
    file.write("/something", std::vector<double>{1.0, 2.0});
  }
  try {
    read_snapshots(other.string());
    FAIL() << "no error";
  } catch (const granseg::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a granseg output"), std::string::npos) << e.what();
  }
  const fs::path text = scratch("not_hdf5.h5");
  {
    std::ofstream out(text);
    out << "hello\n";
  }
  EXPECT_THROW(read_snapshots(text.string()), granseg::InputError);
  // A granseg file without snapshots says so.
  const fs::path stamped = scratch("stamped.h5");
  {
    DemOutputWriter writer(stamped, test_case, 5);
    writer.write_scalars(0, 0.0, {{"SI", 0.5}});
    writer.commit();
  }
  try {
    read_snapshots(stamped.string());
    FAIL() << "no error";
  } catch (const granseg::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no /particles/flowing/position"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_profile_series(stamped.string(), "profiles", "c"), granseg::InputError);
}

// A time axis shorter than its steps (a damaged file; a bit cleared in its dimension passes the
// storage check, which only stops shapes that claim more than is stored): read_snapshots read
// time[t] beyond the array, and a profile series took the short axis as its record times.
namespace {

// Two records of the phi profile (and, with `snapshots`, two particle snapshots) in a fresh file:
// the start of the damaged-file tests below.
fs::path two_phi_records(const std::string& name, bool snapshots) {
  const fs::path target = scratch(name);
  fs::remove(target);
  const CgGrid grid = CgGrid::with_spacing(0.0, 16.0, 0.5);
  CgFieldSet fields;
  fields.set(static_cast<std::size_t>(CgField::phi));
  DemOutputWriter writer(target, test_case, 5);
  for (const Frame& f : {moving_frame(0, 0.0, 1), moving_frame(500, 2.5, 2)}) {
    if (snapshots) writer.write_snapshot(f, true);
    writer.write_profile("profiles", coarse_grain_profile(f, CgAxis::z, grid, CgSettings{}, fields), f.step, f.time);
  }
  writer.commit();
  return target;
}

}  // namespace

TEST(OutputFiles, ATimeAxisShorterThanTheStepsIsAnInputError) {
  const fs::path target = two_phi_records("short_time.h5", /*snapshots=*/true);
  ASSERT_EQ(read_snapshots(target.string()).size(), 2u);
  ASSERT_EQ(read_profile_series(target.string(), "profiles", "phi").time.size(), 2u);
  {
    auto file = granseg::H5File::open_write(target.string());
    file.write("/particles/flowing/position/time", std::vector<double>{0.0});
    file.write("/observables/profiles/phi/time", std::vector<double>{0.0});
  }
  const auto message = [](const auto& read) { return granseg::testing::input_error_of(read); };
  const std::string snapshots = message([&] { read_snapshots(target.string()); });
  EXPECT_NE(snapshots.find("/particles/flowing/position/time: shape disagrees with position"), std::string::npos)
      << snapshots;
  const std::string profiles = message([&] { read_profile_series(target.string(), "profiles", "phi"); });
  EXPECT_NE(profiles.find("/observables/profiles/phi/value: shape disagrees with its grid, steps and times"),
            std::string::npos)
      << profiles;
}

// A bin axis that does not increase (a damaged file, fuzz_dem_h5 finding 11): the bed reader cut
// the bins between two heights as one run by count and read past the axis's end.
TEST(OutputFiles, AProfileAxisThatDoesNotIncreaseIsAnInputError) {
  const fs::path target = two_phi_records("bad_axis.h5", /*snapshots=*/false);
  std::vector<double> z = read_profile_series(target.string(), "profiles", "phi").coordinate;
  ASSERT_GT(z.size(), 6u);
  z[5] = z[4];
  {
    auto file = granseg::H5File::open_write(target.string());
    file.write("/observables/profiles/z", z);
  }
  const std::string m =
      granseg::testing::input_error_of([&] { read_profile_series(target.string(), "profiles", "phi"); });
  EXPECT_NE(m.find("/observables/profiles/z: the bin centres must be finite and increase; entry 5 is 2.25 after 2.25"),
            std::string::npos)
      << m;
}
