#pragma once
// Checks, in the file's own bytes, the record of one variable-length string and the global heap
// collection that holds it, before HDF5 reads them: HDF5 1.10 trusts both (see the .cpp).
// Layout: HDF5 file format specification, "Variable-length data" (the record: length, heap
// collection address, object index) and "Global Heap" (the collection: "GCOL", version, size,
// then objects of index, reference count, reserved, size, data padded to 8 bytes).
#include <cstdint>
#include <string>

namespace granseg {

struct H5Sizes {
  std::uint64_t file_size = 0;
  unsigned offset_bytes = 8;  // superblock "size of offsets"
  unsigned length_bytes = 8;  // superblock "size of lengths"
};

// InputError naming `name` in `path` when the record at `record_offset` declares more bytes than
// the file or its heap object holds, or when its heap collection leaves the file or holds an
// object whose size would make HDF5's walk through the collection stand still or leave it.
void check_vlen_string_record(const std::string& path, const std::string& name, std::uint64_t record_offset,
                              const H5Sizes& sizes);

}  // namespace granseg
