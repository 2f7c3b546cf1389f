// LAMMPS dumps as a granseg DEM file (calibration/dump_import.hpp, `granseg dem import-lammps`):
// a tiny granseg run's own dump, imported, calibrates as the dump itself does, holds what the
// readers need (profiles, scalars, sums, snapshots, the case), and bad input leaves no file.
#include "calibration/dump_import.hpp"

#include "calibration/closure_file.hpp"
#include "calibration/dem_profiles.hpp"
#include "calibration/lammps_dump_reader.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "dem/dem_output.hpp"
#include "dem/observables.hpp"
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

class DumpImport : public granseg::testing::TempFolderTest {
 protected:
  // The tiny run with a dump at every displacement sample and the DEM's default lags.
  void run_tiny_with_dump() {
    Json c = testing::tiny_case();
    c["dem"]["output"]["lammps_dump"] = {{"interval", 0.25}};
    c["dem"]["output"]["displacements"]["lags"] = {1, 2, 4, 8, 16};
    std::ofstream(dir / "case.json") << c.dump(2);
    const auto dem = run_granseg(dir, "dem case.json -o dem.h5 --threads 1");
    ASSERT_EQ(dem.status, 0) << dem.err;
    ASSERT_TRUE(fs::exists(dir / "dem.h5.lammpstrj"));
  }
  static constexpr const char* types = "--types small=1,large=2,wall=3";
};

double value(const Json& block, const std::string& name) { return block["parameters"][name]["value"].get<double>(); }

TEST_F(DumpImport, TheImportedFileCalibratesAsTheDumpItself) {
  run_tiny_with_dump();
  auto r = run_granseg(dir, std::string("dem import-lammps dem.h5.lammpstrj --case case.json ") + types +
                                " --snapshot-every 10 -o imported.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  // The same report settings on both routes (a DEM file stores no report block).
  r = run_granseg(dir, "calibrate imported.h5 --case case.json -o imported.json");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_granseg(dir, std::string("calibrate dem.h5.lammpstrj ") + types +
                           " --R 1.5 --wall-velocity 2 --case case.json -o dump.json");
  ASSERT_EQ(r.status, 0) << r.err;
  const Json a = read_closure_file((dir / "imported.json").string());
  const Json b = read_closure_file((dir / "dump.json").string());
  EXPECT_EQ(a["fits"]["fit_window"], b["fits"]["fit_window"]);
  EXPECT_EQ(a["mixture"], b["mixture"]);
  EXPECT_EQ(a["kinematics"], b["kinematics"]);
  EXPECT_EQ(a["segregation"]["law"], b["segregation"]["law"]);
  EXPECT_EQ(a["diffusion"]["law"], b["diffusion"]["law"]);
  // The same profiles and sums by two routes; only the bed edges' round-off differs (the mean phi
  // summed in another order), and each inverse fit stops within converged_step = 0.1 of its
  // standard errors of the optimum (least_squares.hpp): a quarter of an error between the two.
  const std::string law = a["segregation"]["law"].get<std::string>();
  for (const auto& [name, p] : a["segregation"]["parameters"].items())
    EXPECT_NEAR(p["value"].get<double>(), value(b["segregation"], name),
                0.25 * b["segregation"]["parameters"][name]["standard_error"].get<double>())
        << law << " " << name;
  // The diffusion is a linear fit of the same sums: equal to round-off.
  for (const auto& [name, p] : a["diffusion"]["parameters"].items())
    EXPECT_NEAR(p["value"].get<double>(), value(b["diffusion"], name), 1e-9 * std::abs(value(b["diffusion"], name)))
        << name;
}

TEST_F(DumpImport, TheFileHoldsTheCaseTheScalarsAndEveryNthSnapshot) {
  run_tiny_with_dump();
  const auto r = run_granseg(dir, std::string("dem import-lammps dem.h5.lammpstrj --case case.json ") + types +
                                      " --snapshot-every 10 -o imported.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string path = (dir / "imported.h5").string();
  const StoredDemCase stored = read_stored_dem_case(path);
  EXPECT_EQ(stored.seed, 7u);
  EXPECT_EQ(stored.resolved["dem"]["mixture"]["size_ratio"], 1.5);
  DumpReadOptions read;
  read.types = TypeMap::parse("small=1,large=2,wall=3", "--types");
  const std::vector<dem::Frame> frames = read_lammps_dump((dir / "dem.h5.lammpstrj").string(), read);
  const std::vector<dem::Frame> snapshots = dem::read_snapshots(path);
  ASSERT_EQ(snapshots.size(), (frames.size() + 9) / 10);
  EXPECT_EQ(snapshots[1].time, frames[10].time);
  std::vector<double> flowing_z;  // a snapshot holds the flowing particles (walls: write_snapshot's option)
  for (std::size_t i = 0; i < frames[10].size(); ++i)
    if (frames[10].species[i] != dem::Species::wall) flowing_z.push_back(frames[10].z[i]);
  EXPECT_EQ(snapshots[1].z, flowing_z);
  const H5File file = H5File::open_read(path);
  const std::vector<double> si = file.read_doubles("/observables/scalars/SI/value");
  ASSERT_EQ(si.size(), frames.size());
  EXPECT_DOUBLE_EQ(si[5], dem::compute_cell_scalars(frames[5]).si);
  EXPECT_NE(file.read_string("/run/source").find("dem.h5.lammpstrj"), std::string::npos);
  // Every profile field the bed reader needs, one record per frame.
  for (const char* field : {"c", "phi", "vx", "shear_rate", "T", "p", "I", "omega_L", "omega_S"}) {
    const dem::ProfileSeries s = dem::read_profile_series(path, "profiles", field);
    EXPECT_EQ(s.time.size(), frames.size()) << field;
  }
}

TEST_F(DumpImport, BadInputEndsInOneMessageAndNoFile) {
  run_tiny_with_dump();
  // A case of another cell: the dumps' box is refused.
  Json other = testing::tiny_case();
  other["dem"]["box"]["width"] = 6;
  std::ofstream(dir / "other.json") << other.dump(2);
  auto r = run_granseg(
      dir, std::string("dem import-lammps dem.h5.lammpstrj --case other.json ") + types + " -o imported.h5");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("dem.h5.lammpstrj"), std::string::npos) << r.err;
  // No --types.
  r = run_granseg(dir, "dem import-lammps dem.h5.lammpstrj --case case.json -o imported.h5");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--types is required"), std::string::npos) << r.err;
  // A damaged dump line.
  std::ofstream(dir / "bad.dump") << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\nxx\n";
  r = run_granseg(dir, std::string("dem import-lammps bad.dump --case case.json ") + types + " -o imported.h5");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("bad.dump"), std::string::npos) << r.err;
  // A key the case does not know.
  Json typo = testing::tiny_case();
  typo["dem"]["mixture"]["size_ration"] = 2;
  std::ofstream(dir / "typo.json") << typo.dump(2);
  r = run_granseg(dir, std::string("dem import-lammps dem.h5.lammpstrj --case typo.json ") + types + " -o imported.h5");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("size_ration"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "imported.h5"));
}

TEST(DumpImportFrames, FewerThanThreeFramesAreRefused) {
  dem::Frame f;
  f.cell.z_bottom = 0.0;
  f.cell.z_top = 10.0;
  DumpImportSettings s;
  s.source = "two.dump";
  try {
    import_frames({f, f}, Json::object(), 1, s, "never.h5");
    FAIL() << "two frames imported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two.dump: 2 frames"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists("never.h5"));
}

}  // namespace
}  // namespace granseg::calibration
