#include "common/atomic_output.hpp"
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "common/output_stamp.hpp"
#include "common/provenance.hpp"
#include "tests/common/temp_folder_test.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace granseg {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) { return testing::fresh_temp_dir("granseg_test_common_" + name); }

TEST(H5File, WritesAndReadsDatasetsAndStrings) {
  const fs::path dir = fresh_dir("h5");
  const std::string path = (dir / "a.h5").string();
  {
    H5File f = H5File::create(path);
    f.write("/observables/profiles/z", std::vector<double>{0.5, 1.5, 2.5});
    f.write("/m", std::vector<double>{1, 2, 3, 4, 5, 6}, {2, 3});
    f.write("/ids", std::vector<std::int64_t>{7, 8});
    f.write_string("/text", "hello");
    f.set_attribute("/observables", "unit", "d");
    for (int t = 0; t < 3; ++t) f.append("/series/value", std::vector<double>{1.0 * t, 2.0 * t});
  }
  H5File f = H5File::open_read(path);
  EXPECT_EQ(f.read_doubles("/observables/profiles/z"), (std::vector<double>{0.5, 1.5, 2.5}));
  std::vector<std::size_t> dims;
  EXPECT_EQ(f.read_doubles("/m", &dims).size(), 6u);
  EXPECT_EQ(dims, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(f.read_ints("/ids"), (std::vector<std::int64_t>{7, 8}));
  EXPECT_EQ(f.read_string("/text"), "hello");
  EXPECT_EQ(f.attribute_string("/observables", "unit"), "d");
  EXPECT_EQ(f.dims("/series/value"), (std::vector<std::size_t>{3, 2}));
  EXPECT_DOUBLE_EQ(f.read_doubles("/series/value")[5], 4.0);
  EXPECT_TRUE(f.exists("/observables/profiles"));
  EXPECT_FALSE(f.exists("/observables/nothing/here"));
  EXPECT_THROW(f.read_doubles("/missing"), InputError);
}

TEST(H5File, OpenReadOfNonHdf5IsInputError) {
  const fs::path dir = fresh_dir("noth5");
  std::ofstream(dir / "x.h5") << "not hdf5";
  EXPECT_THROW(H5File::open_read((dir / "x.h5").string()), InputError);
  EXPECT_THROW(H5File::open_read((dir / "missing.h5").string()), InputError);
}

TEST(OutputStamp, StoresResolvedCaseAndProvenance) {
  const fs::path dir = fresh_dir("stamp");
  const std::string path = (dir / "s.h5").string();
  const nlohmann::json c = {{"schema", 1}, {"continuum", {{"H", 25.0}}}};
  {
    H5File f = H5File::create(path);
    write_output_stamp(f, c, 42);
  }
  H5File f = H5File::open_read(path);
  EXPECT_EQ(read_stamped_case(f), c);
  EXPECT_EQ(f.read_ints("/parameters/seed")[0], 42);
  const auto prov = nlohmann::json::parse(f.read_string("/provenance/json"));
  EXPECT_EQ(prov["program"], "granseg");
  EXPECT_EQ(prov["version"], program_version());
  EXPECT_EQ(f.attribute_string("/h5md/creator", "name"), "granseg");
}

TEST(AtomicOutput, NothingUnderTargetUntilCommit) {
  const fs::path dir = fresh_dir("atomic");
  const fs::path target = dir / "out.h5";
  {
    AtomicOutput out(target);
    std::ofstream(out.temporary()) << "partial";
    EXPECT_FALSE(fs::exists(target));
  }  // abandoned: the temporary must be gone too
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir));
  {
    AtomicOutput out(target);
    std::ofstream(out.temporary()) << "done";
    out.commit();
  }
  EXPECT_TRUE(fs::exists(target));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(AtomicOutput, DirectoryReplacesOlderReport) {
  const fs::path dir = fresh_dir("atomic_dir");
  const fs::path target = dir / "report";
  fs::create_directories(target / "old");
  {
    AtomicOutput out(target, true);
    std::ofstream(out.temporary() / "report.md") << "# r";
    out.commit();
  }
  EXPECT_TRUE(fs::exists(target / "report.md"));
  EXPECT_FALSE(fs::exists(target / "old"));
}

TEST(AtomicOutput, MissingFolderIsInputError) {
  EXPECT_THROW(AtomicOutput(fs::path("/nonexistent_granseg_dir/x.h5")), InputError);
}

TEST(Provenance, HashIsStableAndSensitive) {
  EXPECT_EQ(hash_text("abc"), hash_text("abc"));
  EXPECT_NE(hash_text("abc"), hash_text("abd"));
  EXPECT_EQ(hash_text("").size(), 16u);
}

}  // namespace
}  // namespace granseg
