#include "common/h5file.hpp"

#include "common/errors.hpp"
#include "common/h5_vlen_record.hpp"

#include <hdf5.h>

#include <mutex>

namespace granseg {

namespace {

// HDF5's default error stack prints to stderr; granseg reports its own messages instead.
// H5dont_atexit (before any other HDF5 call): every file is closed by its H5File, and HDF5's own
// clean-up at exit crashes (SIGSEGV in H5F__close_cb, HDF5 1.10) on a file whose close failed
// because the disk was full, turning the one clear message and exit 3 into a segfault.
void silence_hdf5() {
  static std::once_flag once;
  std::call_once(once, [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  });
}

// Closes an HDF5 handle of any kind when it goes out of scope.
class Handle {
 public:
  explicit Handle(hid_t id) : id_(id) {}
  // H5Idec_ref closes an identifier of any kind (file space, dataset, type, ...) at zero.
  ~Handle() {
    if (id_ >= 0) H5Idec_ref(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
};

hid_t check(hid_t id, const std::string& what, const std::string& file) {
  if (id < 0) throw RunError(file + ": HDF5 " + what + " failed");
  return id;
}

void check_status(herr_t status, const std::string& what, const std::string& file) {
  if (status < 0) throw RunError(file + ": HDF5 " + what + " failed");
}

// Reading is reading input: a file that HDF5 cannot read back (damaged, truncated, or not
// written by granseg) is bad input, not a failed run.
hid_t check_read(hid_t id, const std::string& what, const std::string& file) {
  if (id < 0) throw InputError(file + ": cannot read " + what + " (damaged HDF5 file?)");
  return id;
}

void check_read_status(herr_t status, const std::string& what, const std::string& file) {
  if (status < 0) throw InputError(file + ": cannot read " + what + " (damaged HDF5 file?)");
}

// Number of elements of a dataspace; InputError for a space HDF5 cannot describe.
std::size_t element_count(hid_t space, const std::string& what, const std::string& file) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) throw InputError(file + ": cannot read the shape of " + what + " (damaged HDF5 file?)");
  return static_cast<std::size_t>(n);
}

std::vector<hsize_t> to_hsize(const std::vector<std::size_t>& dims) {
  return std::vector<hsize_t>(dims.begin(), dims.end());
}

}  // namespace

H5File H5File::create(const std::string& path) {
  silence_hdf5();
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) throw RunError(path + ": cannot create HDF5 file");
  return H5File(id, path);
}

H5File H5File::open_read(const std::string& path) {
  silence_hdf5();
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path + ": not an HDF5 file (or missing)");
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw InputError(path + ": cannot open HDF5 file");
  return H5File(id, path);
}

H5File H5File::open_write(const std::string& path) {
  silence_hdf5();
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (id < 0) throw RunError(path + ": cannot open HDF5 file for writing");
  return H5File(id, path);
}

H5File::H5File(H5File&& other) noexcept : id_(other.id_), path_(std::move(other.path_)) { other.id_ = -1; }

H5File& H5File::operator=(H5File&& other) noexcept {
  if (this != &other) {
    if (id_ >= 0) H5Fclose(id_);
    id_ = other.id_;
    path_ = std::move(other.path_);
    other.id_ = -1;
  }
  return *this;
}

H5File::~H5File() {
  if (id_ >= 0) H5Fclose(id_);
}

bool H5File::exists(const std::string& object) const {
  // Walk the path one link at a time: H5Lexists fails when a parent is missing.
  std::size_t pos = 0;
  while (true) {
    pos = object.find('/', pos + 1);
    const std::string prefix = object.substr(0, pos);
    if (prefix.empty() || prefix == "/") {
      if (pos == std::string::npos) return true;
      continue;
    }
    if (H5Lexists(id_, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

void H5File::create_group(const std::string& group) {
  if (group.empty() || group == "/" || exists(group)) return;
  ensure_parent(group);
  Handle g(
      check(H5Gcreate2(id_, group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create group " + group, path_));
}

void H5File::ensure_parent(const std::string& name) {
  const std::size_t slash = name.find_last_of('/');
  if (slash == std::string::npos || slash == 0) return;
  create_group(name.substr(0, slash));
}

void H5File::write_raw(const std::string& name, hid_t type, const void* data, std::vector<std::size_t> dims) {
  ensure_parent(name);
  if (exists(name)) check_status(H5Ldelete(id_, name.c_str(), H5P_DEFAULT), "replace " + name, path_);
  const std::vector<hsize_t> hdims = to_hsize(dims);
  Handle space(dims.empty() ? H5Screate(H5S_SCALAR)
                            : H5Screate_simple(static_cast<int>(hdims.size()), hdims.data(), nullptr));
  Handle set(check(H5Dcreate2(id_, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   "create dataset " + name, path_));
  check_status(H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + name, path_);
}

void H5File::write(const std::string& name, const std::vector<double>& data, std::vector<std::size_t> dims) {
  if (dims.empty()) dims = {data.size()};
  write_raw(name, H5T_NATIVE_DOUBLE, data.data(), dims);
}

void H5File::write(const std::string& name, const std::vector<std::int64_t>& data, std::vector<std::size_t> dims) {
  if (dims.empty()) dims = {data.size()};
  write_raw(name, H5T_NATIVE_INT64, data.data(), dims);
}

void H5File::write_scalar(const std::string& name, double value) { write_raw(name, H5T_NATIVE_DOUBLE, &value, {}); }

void H5File::write_scalar(const std::string& name, std::int64_t value) {
  write_raw(name, H5T_NATIVE_INT64, &value, {});
}

void H5File::write_string(const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const char* text = value.c_str();
  write_raw(name, type.get(), &text, {});
}

void H5File::append_raw(const std::string& name, hid_t type, const void* data, std::vector<std::size_t> frame_dims) {
  std::vector<hsize_t> frame = to_hsize(frame_dims);
  std::vector<hsize_t> dims{0};
  dims.insert(dims.end(), frame.begin(), frame.end());
  const int rank = static_cast<int>(dims.size());
  if (!exists(name)) {
    ensure_parent(name);
    std::vector<hsize_t> max_dims = dims;
    max_dims[0] = H5S_UNLIMITED;
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    for (auto& c : chunk) c = c == 0 ? 1 : c;
    Handle space(H5Screate_simple(rank, dims.data(), max_dims.data()));
    Handle props(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(props.get(), rank, chunk.data());
    Handle set(check(H5Dcreate2(id_, name.c_str(), type, space.get(), H5P_DEFAULT, props.get(), H5P_DEFAULT),
                     "create dataset " + name, path_));
  }
  Handle set(check(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), "open " + name, path_));
  Handle old_space(H5Dget_space(set.get()));
  if (H5Sget_simple_extent_ndims(old_space.get()) != rank)
    throw RunError(path_ + ": " + name + ": frame shape changed");
  std::vector<hsize_t> current(rank);
  H5Sget_simple_extent_dims(old_space.get(), current.data(), nullptr);
  for (int i = 1; i < rank; ++i) {
    if (current[i] != dims[i]) throw RunError(path_ + ": " + name + ": frame shape changed");
  }
  std::vector<hsize_t> grown = current;
  grown[0] += 1;
  check_status(H5Dset_extent(set.get(), grown.data()), "extend " + name, path_);
  Handle file_space(H5Dget_space(set.get()));
  std::vector<hsize_t> start(rank, 0), count = dims;
  start[0] = current[0];
  count[0] = 1;
  H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle memory_space(H5Screate_simple(rank, count.data(), nullptr));
  check_status(H5Dwrite(set.get(), type, memory_space.get(), file_space.get(), H5P_DEFAULT, data), "append to " + name,
               path_);
}

void H5File::append(const std::string& name, const std::vector<double>& frame, std::vector<std::size_t> frame_dims) {
  if (frame_dims.empty()) frame_dims = {frame.size()};
  append_raw(name, H5T_NATIVE_DOUBLE, frame.data(), frame_dims);
}

void H5File::append(const std::string& name, const std::vector<std::int64_t>& frame,
                    std::vector<std::size_t> frame_dims) {
  if (frame_dims.empty()) frame_dims = {frame.size()};
  append_raw(name, H5T_NATIVE_INT64, frame.data(), frame_dims);
}

void H5File::set_attribute(const std::string& object, const std::string& attr, const std::string& value) {
  create_group(object);
  if (H5Aexists_by_name(id_, object.c_str(), attr.c_str(), H5P_DEFAULT) > 0) {
    H5Adelete_by_name(id_, object.c_str(), attr.c_str(), H5P_DEFAULT);
  }
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(check(H5Acreate_by_name(id_, object.c_str(), attr.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                   H5P_DEFAULT),
                 "create attribute " + attr, path_));
  const char* text = value.c_str();
  check_status(H5Awrite(a.get(), type.get(), &text), "write attribute " + attr, path_);
}

void H5File::set_attribute(const std::string& object, const std::string& attr, double value) {
  create_group(object);
  if (H5Aexists_by_name(id_, object.c_str(), attr.c_str(), H5P_DEFAULT) > 0) {
    H5Adelete_by_name(id_, object.c_str(), attr.c_str(), H5P_DEFAULT);
  }
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(check(H5Acreate_by_name(id_, object.c_str(), attr.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT),
                 "create attribute " + attr, path_));
  check_status(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + attr, path_);
}

std::string H5File::attribute_string(const std::string& object, const std::string& attr) const {
  if (!exists(object) || H5Aexists_by_name(id_, object.c_str(), attr.c_str(), H5P_DEFAULT) <= 0) {
    throw InputError(path_ + ": missing attribute " + object + "@" + attr);
  }
  const std::string what = "attribute " + object + "@" + attr;
  Handle a(check_read(H5Aopen_by_name(id_, object.c_str(), attr.c_str(), H5P_DEFAULT, H5P_DEFAULT), what, path_));
  // One string is read into one pointer: an attribute of any other size would overrun it.
  Handle space(check_read(H5Aget_space(a.get()), what, path_));
  if (element_count(space.get(), what, path_) != 1) throw InputError(path_ + ": " + what + " is not one string");
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  char* text = nullptr;
  check_read_status(H5Aread(a.get(), type.get(), &text), what, path_);
  std::string out = text ? text : "";
  H5free_memory(text);
  return out;
}

std::vector<std::size_t> H5File::dims(const std::string& name) const {
  if (!exists(name)) throw InputError(path_ + ": missing dataset " + name);
  Handle set(check_read(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), name, path_));
  Handle space(check_read(H5Dget_space(set.get()), name, path_));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw InputError(path_ + ": cannot read the shape of " + name + " (damaged HDF5 file?)");
  std::vector<hsize_t> d(static_cast<std::size_t>(rank));
  if (rank > 0) check_read_status(H5Sget_simple_extent_dims(space.get(), d.data(), nullptr), name, path_);
  return std::vector<std::size_t>(d.begin(), d.end());
}

void H5File::read_raw(const std::string& name, hid_t type, void* out) const {
  Handle set(check_read(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), name, path_));
  check_read_status(H5Dread(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out), name, path_);
}

std::size_t H5File::checked_element_count(const std::string& name, const std::vector<std::size_t>& dims,
                                          std::size_t element_size) const {
  // granseg writes no compression filter, so every element of a dataset it wrote is stored: a
  // shape that claims more bytes than the dataset stores (a damaged header, e.g. a flipped bit in
  // a dimension) is rejected before anything is allocated for it.
  std::size_t n = 1;
  for (auto v : dims)
    if (__builtin_mul_overflow(n, v, &n))
      throw InputError(path_ + ": " + name + ": shape too large (damaged HDF5 file?)");
  std::size_t bytes = 0;
  if (__builtin_mul_overflow(n, element_size, &bytes))
    throw InputError(path_ + ": " + name + ": shape too large (damaged HDF5 file?)");
  if (n > 0) {
    Handle set(check_read(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), name, path_));
    // HDF5 sizes its conversion buffer by the stored type's element size: a damaged datatype
    // message (2147278795-byte elements in a fuzzed DEM file) made it ask for 2 GB at once.
    // granseg stores 8-byte numbers.
    Handle type(check_read(H5Dget_type(set.get()), name, path_));
    const std::size_t type_size = H5Tget_size(type.get());
    if (type_size < 1 || type_size > 8)
      throw InputError(path_ + ": " + name + ": stored elements of " + std::to_string(type_size) +
                       " bytes, not numbers (damaged HDF5 file?)");
    const hsize_t stored = H5Dget_storage_size(set.get());
    if (stored < bytes) {
      throw InputError(path_ + ": " + name + ": its shape needs " + std::to_string(bytes) + " bytes, the file stores " +
                       std::to_string(stored) + " (damaged or truncated HDF5 file?)");
    }
  }
  return n;
}

std::vector<double> H5File::read_doubles(const std::string& name, std::vector<std::size_t>* dims_out) const {
  const std::vector<std::size_t> d = dims(name);
  const std::size_t n = checked_element_count(name, d, sizeof(double));
  std::vector<double> out(n);
  if (n > 0) read_raw(name, H5T_NATIVE_DOUBLE, out.data());
  if (dims_out) *dims_out = d;
  return out;
}

std::vector<std::int64_t> H5File::read_ints(const std::string& name, std::vector<std::size_t>* dims_out) const {
  const std::vector<std::size_t> d = dims(name);
  const std::size_t n = checked_element_count(name, d, sizeof(std::int64_t));
  std::vector<std::int64_t> out(n);
  if (n > 0) read_raw(name, H5T_NATIVE_INT64, out.data());
  if (dims_out) *dims_out = d;
  return out;
}

std::string H5File::read_string(const std::string& name) const {
  if (!exists(name)) throw InputError(path_ + ": missing dataset " + name);
  {
    // One string is read into one pointer: a dataset of any other size would overrun it.
    Handle set(check_read(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), name, path_));
    Handle space(check_read(H5Dget_space(set.get()), name, path_));
    if (element_count(space.get(), name, path_) != 1) throw InputError(path_ + ": " + name + " is not one string");
    check_string_length(set.get(), name);
  }
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  char* text = nullptr;
  read_raw(name, type.get(), &text);
  std::string out = text ? text : "";
  H5free_memory(text);
  return out;
}

void H5File::check_string_length(std::int64_t set, const std::string& name) const {
  // A dataset of another type has no such record; HDF5 then fails to convert it (read_raw).
  Handle type(check_read(H5Dget_type(set), name, path_));
  if (H5Tis_variable_str(type.get()) <= 0) return;
  // granseg writes every string as one contiguous scalar dataset: its record has a file offset.
  const haddr_t offset = H5Dget_offset(set);
  if (offset == HADDR_UNDEF)
    throw InputError(path_ + ": " + name + ": string not stored as granseg writes it (damaged HDF5 file?)");
  // A file open for writing may hold the record in HDF5's cache only.
  unsigned intent = 0;
  if (H5Fget_intent(id_, &intent) >= 0 && (intent & H5F_ACC_RDWR))
    check_status(H5Fflush(id_, H5F_SCOPE_LOCAL), "flush", path_);
  H5Sizes sizes;
  hsize_t file_size = 0;
  check_read_status(H5Fget_filesize(id_, &file_size), name, path_);
  sizes.file_size = file_size;
  Handle create(check_read(H5Fget_create_plist(id_), name, path_));
  std::size_t offset_bytes = 0, length_bytes = 0;
  check_read_status(H5Pget_sizes(create.get(), &offset_bytes, &length_bytes), name, path_);
  if (offset_bytes < 1 || offset_bytes > 8 || length_bytes < 1 || length_bytes > 8)
    throw InputError(path_ + ": superblock sizes of offsets and lengths beyond 8 bytes (damaged HDF5 file?)");
  sizes.offset_bytes = static_cast<unsigned>(offset_bytes);
  sizes.length_bytes = static_cast<unsigned>(length_bytes);
  check_vlen_string_record(path_, name, offset, sizes);
}

std::vector<std::string> H5File::members(const std::string& group) const {
  std::vector<std::string> names;
  if (!exists(group)) return names;
  Handle g(check_read(H5Gopen2(id_, group.c_str(), H5P_DEFAULT), "group " + group, path_));
  H5G_info_t info;
  check_read_status(H5Gget_info(g.get(), &info), "group " + group, path_);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) throw InputError(path_ + ": cannot read the members of " + group + " (damaged HDF5 file?)");
    std::string name(static_cast<std::size_t>(size), '\0');
    if (H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), static_cast<std::size_t>(size) + 1,
                           H5P_DEFAULT) < 0)
      throw InputError(path_ + ": cannot read the members of " + group + " (damaged HDF5 file?)");
    names.push_back(name);
  }
  return names;
}

// Checked: with a full disk the cached data fails to reach the file here, and a writer that
// renames the file into place afterwards (AtomicOutput) must learn of it first.
void H5File::flush() { check_status(H5Fflush(id_, H5F_SCOPE_GLOBAL), "flush (is the disk full?)", path_); }

}  // namespace granseg
