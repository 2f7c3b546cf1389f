// Damaged HDF5 input (the fuzzing of the DEM reader, tests/calibration/test_fuzz_inputs.cpp, feeds
// truncated and bit-flipped files): every read problem is an InputError (bad input, exit 2), a
// shape that claims more than the dataset stores is rejected before anything is allocated for it,
// and a string is read only from a dataset or attribute of exactly one element.
#include "common/errors.hpp"
#include "common/h5file.hpp"
#include "tests/common/input_error_of.hpp"
#include "tests/common/temp_folder_test.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/resource.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>

namespace granseg {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) { return testing::fresh_temp_dir("granseg_test_damaged_" + name); }

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string message_of(const std::function<void()>& read) { return testing::input_error_of(read); }

// A dimension of 1000 elements rewritten to 2^40 in the dataspace message: 8 TB of doubles that
// the file does not hold. Before the storage check, read_doubles sized a vector by it
// (std::bad_alloc, or an allocation failure under AddressSanitizer).
TEST(H5DamagedFile, ShapeBeyondTheStoredBytesIsAnInputErrorBeforeAnyAllocation) {
  const fs::path dir = fresh_dir("shape");
  const fs::path good = dir / "good.h5";
  {
    H5File f = H5File::create(good.string());
    f.write("/values", std::vector<double>(1000, 1.5));
  }
  const std::string bytes = read_bytes(good);
  std::string dim(8, '\0');
  const std::uint64_t thousand = 1000, huge = std::uint64_t{1} << 40;
  std::memcpy(dim.data(), &thousand, 8);  // little endian, as HDF5 stores it on x86-64
  std::size_t patched = 0, rejected_for_shape = 0;
  for (std::size_t at = bytes.find(dim); at != std::string::npos; at = bytes.find(dim, at + 1)) {
    std::string damaged = bytes;
    std::memcpy(damaged.data() + at, &huge, 8);
    const fs::path bad = dir / ("bad_" + std::to_string(at) + ".h5");
    write_bytes(bad, damaged);
    ++patched;
    const std::string message = message_of([&] {
      const H5File f = H5File::open_read(bad.string());
      const std::vector<double> values = f.read_doubles("/values");
      // A patch that did not hit the shape leaves the data as it was.
      EXPECT_EQ(values.size(), 1000u);
    });
    if (message.find("the file stores") != std::string::npos) ++rejected_for_shape;
  }
  ASSERT_GT(patched, 0u) << "the dimension 1000 is not in the file as a little-endian 64-bit integer";
  EXPECT_GE(rejected_for_shape, 1u) << "no patched dimension was caught by the storage check";
}

// A string dataset or attribute of two elements would be read into one pointer: an overrun inside
// the HDF5 library, where AddressSanitizer does not see it.
TEST(H5DamagedFile, StringOfMoreThanOneElementIsAnInputError) {
  const fs::path dir = fresh_dir("strings");
  const fs::path path = dir / "two.h5";
  {
    H5File f = H5File::create(path.string());
    f.write_string("/one", "hello");
  }
  {
    const hid_t file = H5Fopen(path.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hsize_t two = 2;
    const hid_t space = H5Screate_simple(1, &two, nullptr);
    const char* texts[2] = {"a", "b"};
    const hid_t set = H5Dcreate2(file, "/two", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, texts);
    const hid_t attr = H5Acreate2(set, "unit", type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, type, texts);
    H5Aclose(attr);
    H5Dclose(set);
    H5Sclose(space);
    H5Tclose(type);
    H5Fclose(file);
  }
  const H5File f = H5File::open_read(path.string());
  EXPECT_EQ(f.read_string("/one"), "hello");
  EXPECT_NE(message_of([&] { f.read_string("/two"); }).find("/two is not one string"), std::string::npos);
  EXPECT_NE(message_of([&] { f.attribute_string("/two", "unit"); }).find("/two@unit is not one string"),
            std::string::npos);
}

// HDF5 cannot convert a number dataset to a string: a read failure of an input file, so InputError
// (it was a RunError, exit 3, as if the run had failed).
TEST(H5DamagedFile, ReadFailureIsAnInputErrorNamingTheDataset) {
  const fs::path dir = fresh_dir("read_failure");
  const fs::path path = dir / "numbers.h5";
  {
    H5File f = H5File::create(path.string());
    f.write_scalar("/number", 2.5);
  }
  const H5File f = H5File::open_read(path.string());
  const std::string message = message_of([&] { f.read_string("/number"); });
  EXPECT_NE(message.find("cannot read /number"), std::string::npos) << message;
}

// The traced slow DEM-file mutant: one flipped bit (bit 30) in the length that a variable-length
// string's record declares. HDF5 trusts it and allocates and fills 2 x 1 GB before reading the
// 1700 bytes the heap holds (12 s and 2.7 GB in the fuzzer), then returns the string as if nothing
// were wrong. The length is now checked against the file's size before HDF5 reads it.
TEST(H5DamagedFile, StringLengthBeyondTheFileIsAnInputErrorBeforeAnyAllocation) {
  const fs::path dir = fresh_dir("string_length");
  const fs::path good = dir / "good.h5", bad = dir / "bad.h5";
  std::string text;
  for (int i = 0; i < 100; ++i) text += "{\"dem\": {\"x\": 1}}";
  haddr_t offset = HADDR_UNDEF;
  {
    H5File f = H5File::create(good.string());
    f.write_string("/parameters/case", text);
  }
  {
    const hid_t file = H5Fopen(good.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t set = H5Dopen2(file, "/parameters/case", H5P_DEFAULT);
    offset = H5Dget_offset(set);
    H5Dclose(set);
    H5Fclose(file);
  }
  ASSERT_NE(offset, HADDR_UNDEF);
  std::string bytes = read_bytes(good);
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + offset, 4);  // little endian, as HDF5 stores it
  ASSERT_EQ(length, text.size()) << "the record does not start with the string's length";
  length |= std::uint32_t{1} << 30;
  std::memcpy(bytes.data() + offset, &length, 4);
  write_bytes(bad, bytes);

  EXPECT_EQ(H5File::open_read(good.string()).read_string("/parameters/case"), text);
  rusage before{};
  getrusage(RUSAGE_SELF, &before);
  const H5File f = H5File::open_read(bad.string());
  const std::string message = message_of([&] { f.read_string("/parameters/case"); });
  rusage after{};
  getrusage(RUSAGE_SELF, &after);
  EXPECT_NE(message.find("/parameters/case: declares a string of 1073743524 bytes in a file of"), std::string::npos)
      << message;
  // The peak resident size (kB): without the check it grows by about 2 GB here; a test program's
  // own growth between two such calls is a few MB.
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 100 * 1024);
}

// The traced dem_h5 hang: a global heap collection whose free-space object (index 0) has a size
// of 0. HDF5 1.10.8 steps through a collection by each object's size, so its decoding stood still
// for ever (in H5HG_read, under read_stamped_case). The collection is now walked first.
TEST(H5DamagedFile, AHeapObjectOfSizeZeroIsAnInputErrorNotAHang) {
  const fs::path dir = fresh_dir("heap_walk");
  const fs::path good = dir / "good.h5", bad = dir / "bad.h5";
  {
    H5File f = H5File::create(good.string());
    f.write_string("/text", "hello");
  }
  std::string bytes = read_bytes(good);
  const std::size_t heap = bytes.find("GCOL");
  ASSERT_NE(heap, std::string::npos);
  // The collection: a 16-byte header, object 1 ("hello": a 16-byte header and 8 bytes of data),
  // then the free space, object 0, whose size field follows its 8-byte index/count/reserved part.
  std::uint16_t index = 1;
  std::uint64_t size = 0;
  std::memcpy(&index, bytes.data() + heap + 16, 2);
  std::memcpy(&size, bytes.data() + heap + 24, 8);
  ASSERT_EQ(index, 1);
  ASSERT_EQ(size, 5u);
  const std::size_t free_space = heap + 16 + 16 + 8;
  std::memcpy(&index, bytes.data() + free_space, 2);
  ASSERT_EQ(index, 0) << "no free-space object after \"hello\"";
  size = 0;
  std::memcpy(bytes.data() + free_space + 8, &size, 8);
  write_bytes(bad, bytes);

  EXPECT_EQ(H5File::open_read(good.string()).read_string("/text"), "hello");
  const H5File f = H5File::open_read(bad.string());
  const std::string message = message_of([&] { f.read_string("/text"); });
  EXPECT_NE(message.find("/text: its global heap collection at byte " + std::to_string(heap) + ": object 0 at byte " +
                         std::to_string(free_space) + " has a size of 0, which does not fit the collection"),
            std::string::npos)
      << message;
}

// A damaged datatype message: a double dataset whose elements claim 2^31 - 65536 bytes. HDF5
// sizes its conversion buffer by that and asked for 2 GB at once (a fuzzed DEM file's
// /observables/profiles/shear_rate/time). Now refused before the read.
TEST(H5DamagedFile, AStoredElementSizeBeyondANumberIsAnInputError) {
  const fs::path dir = fresh_dir("type_size");
  const fs::path good = dir / "good.h5", bad = dir / "bad.h5";
  {
    H5File f = H5File::create(good.string());
    f.write("/values", std::vector<double>(16, 2.5));
  }
  std::string bytes = read_bytes(good);
  // The datatype message of IEEE F64LE: class 1 version 1, bit field 0x20 0x3f 0x00, size 8.
  const std::string f64("\x11\x20\x3f\x00\x08\x00\x00\x00", 8);
  const std::size_t at = bytes.find(f64);
  ASSERT_NE(at, std::string::npos);
  const std::uint32_t huge = 0x7fff0000u;
  std::memcpy(bytes.data() + at + 4, &huge, 4);
  write_bytes(bad, bytes);
  EXPECT_EQ(H5File::open_read(good.string()).read_doubles("/values").size(), 16u);
  const H5File f = H5File::open_read(bad.string());
  const std::string message = message_of([&] { f.read_doubles("/values"); });
  EXPECT_NE(message.find("/values: stored elements of 2147418112 bytes, not numbers"), std::string::npos) << message;
}

}  // namespace
}  // namespace granseg
