// The DEM file reader of calibration/dem_profiles: damaged displacement sums are refused with a
// message naming the dataset.
#include "calibration/dem_profiles.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "tests/common/temp_folder_test.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace granseg::calibration {
namespace {

// Displacement sums of one record, two species, one lag and two bins, with `count` in one cell.
std::string write_sums(const std::filesystem::path& path, double count) {
  H5File f = H5File::create(path.string());
  const std::string base = "/observables/displacements";
  f.write(base + "/z", std::vector<double>{0.5, 1.5});
  f.write(base + "/lag_time", std::vector<double>{1.0});
  f.write(base + "/count/time", std::vector<double>{10.0});
  f.write(base + "/count/value", std::vector<double>{40, count, 40, 40}, {1, 2, 1, 2});
  f.write(base + "/sum_dz/value", std::vector<double>{0.1, 0.2, 0.3, 0.4}, {1, 2, 1, 2});
  f.write(base + "/sum_dz2/value", std::vector<double>{1, 2, 3, 4}, {1, 2, 1, 2});
  return path.string();
}

std::string message_of(const std::string& path) {
  try {
    read_displacement_sums(path, 100.0);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A fuzzed DEM file held a count of 1.5e161, which diffusion_from_sums converted to size_t
// (undefined behaviour, reported by UndefinedBehaviorSanitizer). Counts are whole numbers.
TEST(DemProfiles, DisplacementCountsMustBeWholeNumbersASizeTHolds) {
  const auto dir = testing::fresh_temp_dir("granseg_test_dem_profiles");
  const StoredDisplacementSums good = read_displacement_sums(write_sums(dir / "good.h5", 40), 100.0);
  EXPECT_EQ(good.count, (std::vector<double>{40, 40, 40, 40}));
  for (double bad : {1.5e161, -1.0, 2.5}) {
    const std::string message = message_of(write_sums(dir / "bad.h5", bad));
    EXPECT_NE(message.find("/observables/displacements/count/value: "), std::string::npos) << bad << ": " << message;
    EXPECT_NE(message.find(" is not a count of displacements"), std::string::npos) << bad << ": " << message;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace granseg::calibration
