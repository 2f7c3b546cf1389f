#pragma once
// A small RAII layer over the HDF5 C API (Debian 12: HDF5 1.10), used by every granseg output.
// Paths are absolute HDF5 paths ("/observables/profiles/c/value"); missing parent groups are
// created on write. Datasets are double, int64 or variable-length strings; `append_*` grows a
// chunked dataset along its first axis, for time series written while a run goes on.
#include <cstdint>
#include <string>
#include <vector>

namespace granseg {

class H5File {
 public:
  static H5File create(const std::string& path);     // truncates
  static H5File open_read(const std::string& path);  // InputError if missing or not HDF5
  static H5File open_write(const std::string& path);
  H5File(H5File&& other) noexcept;
  H5File& operator=(H5File&& other) noexcept;
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;
  ~H5File();

  const std::string& path() const { return path_; }
  bool exists(const std::string& object) const;
  void create_group(const std::string& group);

  // Writes a whole dataset; `dims` defaults to 1D of data.size(). Row-major for 2D and 3D.
  void write(const std::string& name, const std::vector<double>& data, std::vector<std::size_t> dims = {});
  void write(const std::string& name, const std::vector<std::int64_t>& data, std::vector<std::size_t> dims = {});
  void write_scalar(const std::string& name, double value);
  void write_scalar(const std::string& name, std::int64_t value);
  void write_string(const std::string& name, const std::string& value);

  // Appends one frame of shape frame_dims to a dataset [n][frame_dims...] (created on first use).
  void append(const std::string& name, const std::vector<double>& frame, std::vector<std::size_t> frame_dims = {});
  void append(const std::string& name, const std::vector<std::int64_t>& frame,
              std::vector<std::size_t> frame_dims = {});

  void set_attribute(const std::string& object, const std::string& attr, const std::string& value);
  void set_attribute(const std::string& object, const std::string& attr, double value);
  std::string attribute_string(const std::string& object, const std::string& attr) const;

  std::vector<double> read_doubles(const std::string& name, std::vector<std::size_t>* dims = nullptr) const;
  std::vector<std::int64_t> read_ints(const std::string& name, std::vector<std::size_t>* dims = nullptr) const;
  std::string read_string(const std::string& name) const;
  std::vector<std::size_t> dims(const std::string& name) const;
  // Names of the members of a group.
  std::vector<std::string> members(const std::string& group) const;

  void flush();

 private:
  H5File(std::int64_t id, std::string path) : id_(id), path_(std::move(path)) {}
  std::int64_t id_ = -1;
  std::string path_;
  void ensure_parent(const std::string& name);
  void write_raw(const std::string& name, std::int64_t type, const void* data, std::vector<std::size_t> dims);
  void append_raw(const std::string& name, std::int64_t type, const void* data, std::vector<std::size_t> frame_dims);
  void read_raw(const std::string& name, std::int64_t type, void* out) const;
  // The element count of `dims`; InputError when it overflows or exceeds what the dataset stores.
  // The checks of common/h5_vlen_record.hpp on the one variable-length string of dataset `set`,
  // before HDF5 reads it.
  void check_string_length(std::int64_t set, const std::string& name) const;
  std::size_t checked_element_count(const std::string& name, const std::vector<std::size_t>& dims,
                                    std::size_t element_size) const;
};

}  // namespace granseg
