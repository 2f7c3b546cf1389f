// The study's y-z maps from a DEM file (calibration/study_horizontal.hpp): a file with too few
// snapshots, or none (a run with snapshots off, a file given with --dem), is not measured and
// says why under the name the user knows, instead of failing the study.
#include "calibration/study_horizontal.hpp"

#include "tests/common/temp_folder_test.hpp"
#include "tiny_run_cache.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace granseg::calibration {
namespace {

using testing::run_granseg;

class StudyHorizontal : public granseg::testing::TempFolderTest {
 protected:
  void run_tiny(double snapshot_interval) {
    Json c = testing::tiny_case();
    c["dem"]["output"]["snapshots"]["interval"] = snapshot_interval;
    std::ofstream(dir / "case.json") << c.dump(2);
    const auto r = run_granseg(dir, "dem case.json -o dem.h5 --threads 1");
    ASSERT_EQ(r.status, 0) << r.err;
  }
};

TEST_F(StudyHorizontal, AFileWithoutSnapshotsIsNotMeasuredAndSaysSo) {
  run_tiny(0.0);
  const MixtureHorizontal h = measure_horizontal((dir / "dem.h5").string(), "given.h5");
  EXPECT_FALSE(h.measured);
  EXPECT_EQ(h.snapshots, 0u);
  EXPECT_NE(h.reason.find("given.h5 holds no particle snapshots"), std::string::npos) << h.reason;
}

TEST_F(StudyHorizontal, TwoSnapshotsAreTooFewForABaselineAndAWindow) {
  run_tiny(10.0);  // the tiny run shears for 15 time units: snapshots at 0 and 10
  const MixtureHorizontal h = measure_horizontal((dir / "dem.h5").string(), "given.h5");
  EXPECT_FALSE(h.measured);
  EXPECT_EQ(h.snapshots, 2u);
  EXPECT_NE(h.reason.find("given.h5 holds 2 particle snapshot(s)"), std::string::npos) << h.reason;
}

TEST_F(StudyHorizontal, EnoughSnapshotsAreMeasured) {
  run_tiny(2.5);
  const MixtureHorizontal h = measure_horizontal((dir / "dem.h5").string(), "given.h5");
  EXPECT_TRUE(h.measured) << h.reason;
  EXPECT_GE(h.snapshots, 3u);
}

}  // namespace
}  // namespace granseg::calibration
