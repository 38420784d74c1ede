// The HDF5 layer under histories.h5 and state.h5: identifiers that close themselves, a file that
// writes and reads whole datasets and scalar attributes, and errors (std::runtime_error) that
// name the file and the object, e.g. "DIR/histories.h5: H5Dcreate2 for energy/kinetic failed".
// HDF5's own error stack on stderr is switched off: our messages say it better.
#pragma once

#include <hdf5.h>

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace fdemcl::h5 {

// Owns an HDF5 identifier and closes it with the function it came from. The destructor closes
// quietly (it may run during unwinding); close() returns the status, for the closes that flush.
class Handle {
public:
  using Close = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Close close) : id_(id), close_(close) {}
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close(); }

  hid_t get() const { return id_; }
  herr_t close();

private:
  hid_t id_ = H5I_INVALID_HID;
  Close close_ = nullptr;
};

// An open HDF5 file. Datasets are written and read whole, row-major; element types are double
// (stored as IEEE little-endian 64-bit) and std::int32_t (stored as 32-bit little-endian).
class File {
public:
  // A new (or truncated) file at `path`; errors name `shown_as`, the path the user knows (the
  // target of an atomic write rather than its temporary).
  static File create(const std::filesystem::path& path, const std::filesystem::path& shown_as);
  // An existing file, read only; "not an HDF5 file" when it is something else.
  static File open(const std::filesystem::path& path);

  // Dataset `name` (a path: missing groups are created) of `values.size()` elements.
  template <typename T> void write_vector(const std::string& name, const std::vector<T>& values) {
    write_array(name, {values.size()}, values.data());
  }
  // Dataset `name` of rows.size() x N elements.
  template <typename T, std::size_t N>
  void write_rows(const std::string& name, const std::vector<std::array<T, N>>& rows) {
    std::vector<T> flat;
    flat.reserve(N * rows.size());
    for (const auto& row : rows)
      flat.insert(flat.end(), row.begin(), row.end());
    write_array(name, {rows.size(), N}, flat.data());
  }
  // Dataset `name` of flat.size() / columns rows x `columns` elements (rank 1 when columns is 1),
  // from row-major `flat`.
  template <typename T>
  void write_table(const std::string& name, const std::vector<T>& flat, std::size_t columns) {
    if (columns <= 1)
      write_array(name, {flat.size()}, flat.data());
    else
      write_array(name, {flat.size() / columns, columns}, flat.data());
  }
  // Scalar attributes on the root. Strings are variable-length UTF-8, so h5py reads them as str.
  void write_attribute(const std::string& key, const std::string& value);
  void write_attribute(const std::string& key, double value);

  // Rank-1 dataset /name. Throws when it is missing, of another rank or of another class (any
  // integer or floating-point width is accepted: HDF5 converts).
  template <typename T> std::vector<T> read_vector(const std::string& name) const {
    return read_array<T>(name, 0);
  }
  // Dataset /name of shape n x N.
  template <typename T, std::size_t N>
  std::vector<std::array<T, N>> read_rows(const std::string& name) const {
    const std::vector<T> flat = read_array<T>(name, N);
    std::vector<std::array<T, N>> rows(flat.size() / N);
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (std::size_t k = 0; k < N; ++k)
        rows[r][k] = flat[N * r + k];
    return rows;
  }
  // Dataset /name written by write_table with `columns`, row-major.
  template <typename T>
  std::vector<T> read_table(const std::string& name, std::size_t columns) const {
    return read_array<T>(name, columns <= 1 ? 0 : columns);
  }
  // Whether /name exists (a dataset or a group).
  bool has(const std::string& name) const;
  // A numeric scalar attribute on the root, as a double.
  double read_number_attribute(const std::string& key) const;
  // A string scalar attribute on the root (as write_attribute writes it).
  std::string read_string_attribute(const std::string& key) const;

  // Closes the file and reports a failed final flush, which the destructor cannot; a file opened
  // for writing is then opened again to check that it reads back. Every object the calls above
  // open is closed before they return, so this really closes the file.
  void close();

  const std::filesystem::path& shown_as() const { return shown_as_; }

private:
  File(Handle file, Handle link_create, std::filesystem::path path, std::filesystem::path shown_as);

  template <typename T>
  void write_array(const std::string& name, std::vector<hsize_t> dims, const T* data);
  // rank 1 when columns == 0, else rows x columns
  template <typename T>
  std::vector<T> read_array(const std::string& name, std::size_t columns) const;

  Handle file_;
  Handle link_create_; // creates intermediate groups ("monitor/A/vx")
  std::filesystem::path path_, shown_as_;
};

// Throws std::runtime_error("FILE: what").
[[noreturn]] void fail(const std::filesystem::path& file, std::string_view what);

} // namespace fdemcl::h5
