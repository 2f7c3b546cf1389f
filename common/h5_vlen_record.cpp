#include "common/h5_vlen_record.hpp"

#include "common/errors.hpp"

#include <fstream>
#include <optional>
#include <vector>

namespace granseg {

namespace {

std::uint64_t little_endian(const unsigned char* bytes, unsigned count) {
  std::uint64_t value = 0;
  for (unsigned i = count; i-- > 0;) value = (value << 8) | bytes[i];
  return value;
}

std::uint64_t align8(std::uint64_t n) { return (n + 7) / 8 * 8; }

}  // namespace

// Why: HDF5 1.10.8 allocates and zero-fills a buffer of the record's length, and another for the
// result, before it reads the heap object, whatever that holds (one flipped bit, bit 30, of a DEM
// file's /parameters/case length: 2 x 1 GB, 12 s and 2.7 GB peak in the fuzzer). And its decoding
// of a collection steps from object to object by each object's size: a free-space object (index
// 0) of size 0 makes that loop stand still for ever (a fuzzed DEM file hung in H5HG_read).
void check_vlen_string_record(const std::string& path, const std::string& name, std::uint64_t record_offset,
                              const H5Sizes& sizes) {
  const auto damaged = [&](const std::string& what) {
    return InputError(path + ": " + name + ": " + what + " (damaged HDF5 file?)");
  };
  std::ifstream in(path, std::ios::binary);
  const auto read = [&](std::uint64_t offset, std::uint64_t count, const std::string& what) {
    if (offset > sizes.file_size || count > sizes.file_size - offset)
      throw damaged(what + " at byte " + std::to_string(offset) + " lies beyond the file");
    std::vector<unsigned char> bytes(count);
    in.seekg(static_cast<std::streamoff>(offset));
    if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(count)))
      throw damaged("cannot read its " + what);
    return bytes;
  };
  const unsigned oa = sizes.offset_bytes, ln = sizes.length_bytes;
  const auto record = read(record_offset, 4 + oa + 4, "string record");
  const std::uint64_t length = little_endian(record.data(), 4);
  const std::uint64_t heap = little_endian(record.data() + 4, oa);
  const std::uint64_t index = little_endian(record.data() + 4 + oa, 4);
  if (length > sizes.file_size)
    throw damaged("declares a string of " + std::to_string(length) + " bytes in a file of " +
                  std::to_string(sizes.file_size));
  if (length == 0) return;  // HDF5 reads no heap object for an empty string

  const std::uint64_t header_bytes = align8(8 + ln), object_header = 8 + ln;
  const auto header = read(heap, header_bytes, "global heap collection");
  const std::string at = "its global heap collection at byte " + std::to_string(heap);
  if (std::string(header.begin(), header.begin() + 4) != "GCOL" || header[4] != 1)
    throw damaged(at + " is not one (no GCOL version 1)");
  const std::uint64_t size = little_endian(header.data() + 8, ln);
  if (size < header_bytes) throw damaged(at + " has a size of " + std::to_string(size));
  const auto chunk = read(heap, size, "global heap collection");
  std::optional<std::uint64_t> object_size;
  for (std::uint64_t p = header_bytes; p < size;) {
    if (object_header > size - p) break;  // too small for an object: free space, as HDF5 takes it
    const std::uint64_t object = little_endian(chunk.data() + p, 2);
    const std::uint64_t bytes = little_endian(chunk.data() + p + 8, ln);
    // Object 0 is the free space, whose size counts its header; the others' sizes do not.
    const std::uint64_t need = object == 0 ? bytes : (bytes > size ? size + 1 : object_header + align8(bytes));
    if (need == 0 || need > size - p)
      throw damaged(at + ": object " + std::to_string(object) + " at byte " + std::to_string(heap + p) +
                    " has a size of " + std::to_string(bytes) + ", which does not fit the collection");
    if (object == index && object != 0) object_size = bytes;
    p += need;
  }
  if (!object_size) throw damaged(at + " holds no object " + std::to_string(index));
  if (length > *object_size)
    throw damaged("declares a string of " + std::to_string(length) + " bytes, its heap object holds " +
                  std::to_string(*object_size));
}

}  // namespace granseg
