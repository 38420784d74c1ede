#include "hdf5_file.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <stdexcept>
#include <utility>

namespace fdemcl::h5 {

namespace fs = std::filesystem;

namespace {

// How each element type is stored in the file, held in memory, and which class a reader accepts.
template <typename T> struct Type;
template <> struct Type<double> {
  static hid_t stored() { return H5T_IEEE_F64LE; }
  static hid_t native() { return H5T_NATIVE_DOUBLE; }
  static constexpr H5T_class_t type_class = H5T_FLOAT;
  static constexpr std::string_view name = "floating-point";
};
template <> struct Type<std::int32_t> {
  static hid_t stored() { return H5T_STD_I32LE; }
  static hid_t native() { return H5T_NATIVE_INT32; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
  static constexpr std::string_view name = "integer";
};

void check_status(herr_t status, const fs::path& file, std::string_view call) {
  if (status < 0) fail(file, fmt::format("{} failed", call));
}

// Checks the identifier an H5*create/open call returned and takes ownership of it.
Handle checked(hid_t id, Handle::Close close, const fs::path& file, std::string_view call) {
  if (id < 0) fail(file, fmt::format("{} failed", call));
  return Handle(id, close);
}

// Failures become exceptions with our own message; HDF5's stack dump on stderr is noise.
void quiet_errors(const fs::path& file) {
  check_status(H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), file, "H5Eset_auto2");
}

} // namespace

void fail(const fs::path& file, std::string_view what) {
  throw std::runtime_error(fmt::format("{}: {}", file.string(), what));
}

Handle::Handle(Handle&& other) noexcept
    : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    close();
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
    close_ = other.close_;
  }
  return *this;
}

herr_t Handle::close() {
  if (id_ < 0) return 0;
  return close_(std::exchange(id_, H5I_INVALID_HID));
}

File::File(Handle file, Handle link_create, fs::path path, fs::path shown_as)
    : file_(std::move(file)), link_create_(std::move(link_create)), path_(std::move(path)),
      shown_as_(std::move(shown_as)) {}

File File::create(const fs::path& path, const fs::path& shown_as) {
  quiet_errors(shown_as);
  Handle file = checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                        shown_as, "H5Fcreate");
  Handle lcpl =
      checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, shown_as, "H5Pcreate(H5P_LINK_CREATE)");
  check_status(H5Pset_create_intermediate_group(lcpl.get(), 1), shown_as,
               "H5Pset_create_intermediate_group");
  return File(std::move(file), std::move(lcpl), path, shown_as);
}

File File::open(const fs::path& path) {
  quiet_errors(path);
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "not an HDF5 file");
  Handle file =
      checked(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, path, "H5Fopen");
  return File(std::move(file), Handle(), path, path);
}

void File::close() {
  const bool written = link_create_.get() >= 0;
  link_create_.close(); // a property list, not a file object, but closed first all the same
  check_status(file_.close(), shown_as_, "H5Fclose");
  // Read back what was written: H5Fopen compares the file's size with the end of data its
  // superblock records, so a file a full disk cut short is found here, before it is renamed.
  if (written)
    checked(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, shown_as_,
            "H5Fopen of the file just written (truncated: is the disk full?)");
}

template <typename T>
void File::write_array(const std::string& name, std::vector<hsize_t> dims, const T* data) {
  const Handle space = checked(H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose,
                               shown_as_, "H5Screate_simple for " + name);
  const Handle dataset =
      checked(H5Dcreate2(file_.get(), name.c_str(), Type<T>::stored(), space.get(),
                         link_create_.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Dclose, shown_as_, "H5Dcreate2 for " + name);
  // HDF5 rejects a null buffer, which is what an empty vector hands out; nothing to write then.
  hsize_t count = 1;
  for (const hsize_t d : dims)
    count *= d;
  if (count == 0) return;
  check_status(H5Dwrite(dataset.get(), Type<T>::native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
               shown_as_, "H5Dwrite for " + name);
}

template void File::write_array(const std::string&, std::vector<hsize_t>, const double*);
template void File::write_array(const std::string&, std::vector<hsize_t>, const std::int32_t*);

void File::write_attribute(const std::string& key, const std::string& value) {
  const std::string what = " for attribute " + key;
  const Handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, shown_as_, "H5Tcopy" + what);
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), shown_as_, "H5Tset_size" + what);
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), shown_as_, "H5Tset_cset" + what);
  const Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, shown_as_, "H5Screate" + what);
  const Handle attribute = checked(
      H5Acreate2(file_.get(), key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose, shown_as_, "H5Acreate2" + what);
  const char* text = value.c_str();
  check_status(H5Awrite(attribute.get(), type.get(), &text), shown_as_, "H5Awrite" + what);
}

void File::write_attribute(const std::string& key, double value) {
  const std::string what = " for attribute " + key;
  const Handle space = checked(H5Screate(H5S_SCALAR), H5Sclose, shown_as_, "H5Screate" + what);
  const Handle attribute = checked(
      H5Acreate2(file_.get(), key.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose, shown_as_, "H5Acreate2" + what);
  check_status(H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &value), shown_as_, "H5Awrite" + what);
}

template <typename T>
std::vector<T> File::read_array(const std::string& name, std::size_t columns) const {
  const std::string path = "/" + name;
  const int rank = columns == 0 ? 1 : 2;
  const std::string shape = columns == 0 ? "n" : fmt::format("n x {}", columns);
  if (H5Lexists(file_.get(), name.c_str(), H5P_DEFAULT) <= 0)
    fail(shown_as_, fmt::format("missing dataset {} ({} {})", path, shape, Type<T>::name));
  const Handle dataset = checked(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose,
                                 shown_as_, "H5Dopen2 for " + path + " (is it a dataset?)");
  const Handle type =
      checked(H5Dget_type(dataset.get()), H5Tclose, shown_as_, "H5Dget_type for " + path);
  if (H5Tget_class(type.get()) != Type<T>::type_class)
    fail(shown_as_, fmt::format("{} is not {} data", path, Type<T>::name));
  const Handle space =
      checked(H5Dget_space(dataset.get()), H5Sclose, shown_as_, "H5Dget_space for " + path);
  const int found = H5Sget_simple_extent_ndims(space.get());
  if (found != rank)
    fail(shown_as_, fmt::format("{} has rank {}, expected {} ({})", path, found, rank, shape));
  hsize_t dims[2] = {0, 0};
  check_status(H5Sget_simple_extent_dims(space.get(), dims, nullptr), shown_as_,
               "H5Sget_simple_extent_dims for " + path);
  if (rank == 2 && dims[1] != columns)
    fail(shown_as_,
         fmt::format("{} has shape {} x {}, expected {}", path, dims[0], dims[1], shape));
  std::vector<T> values(std::size_t(dims[0]) * (columns == 0 ? 1 : columns));
  if (!values.empty())
    check_status(
        H5Dread(dataset.get(), Type<T>::native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
        shown_as_, "H5Dread for " + path);
  return values;
}

template std::vector<double> File::read_array(const std::string&, std::size_t) const;
template std::vector<std::int32_t> File::read_array(const std::string&, std::size_t) const;

double File::read_number_attribute(const std::string& key) const {
  const std::string what = " for attribute " + key;
  if (H5Aexists(file_.get(), key.c_str()) <= 0)
    fail(shown_as_, fmt::format("missing attribute '{}' on the root", key));
  const Handle attribute = checked(H5Aopen(file_.get(), key.c_str(), H5P_DEFAULT), H5Aclose,
                                   shown_as_, "H5Aopen" + what);
  const Handle type =
      checked(H5Aget_type(attribute.get()), H5Tclose, shown_as_, "H5Aget_type" + what);
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_FLOAT && type_class != H5T_INTEGER)
    fail(shown_as_, fmt::format("attribute '{}' is not a number", key));
  const Handle space =
      checked(H5Aget_space(attribute.get()), H5Sclose, shown_as_, "H5Aget_space" + what);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count != 1)
    fail(shown_as_, fmt::format("attribute '{}' has {} values, expected 1", key, count));
  double value = 0.0;
  check_status(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), shown_as_, "H5Aread" + what);
  return value;
}

bool File::has(const std::string& name) const {
  // H5Lexists checks one link: every group on the way must exist first
  for (std::size_t slash = name.find('/'); slash != std::string::npos;
       slash = name.find('/', slash + 1))
    if (H5Lexists(file_.get(), name.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) return false;
  return H5Lexists(file_.get(), name.c_str(), H5P_DEFAULT) > 0;
}

std::string File::read_string_attribute(const std::string& key) const {
  const std::string what = " for attribute " + key;
  if (H5Aexists(file_.get(), key.c_str()) <= 0)
    fail(shown_as_, fmt::format("missing attribute '{}' on the root", key));
  const Handle attribute = checked(H5Aopen(file_.get(), key.c_str(), H5P_DEFAULT), H5Aclose,
                                   shown_as_, "H5Aopen" + what);
  const Handle stored =
      checked(H5Aget_type(attribute.get()), H5Tclose, shown_as_, "H5Aget_type" + what);
  if (H5Tget_class(stored.get()) != H5T_STRING || H5Tis_variable_str(stored.get()) <= 0)
    fail(shown_as_, fmt::format("attribute '{}' is not a variable-length string", key));
  const Handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, shown_as_, "H5Tcopy" + what);
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), shown_as_, "H5Tset_size" + what);
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), shown_as_, "H5Tset_cset" + what);
  char* text = nullptr;
  check_status(H5Aread(attribute.get(), type.get(), &text), shown_as_, "H5Aread" + what);
  std::string value = text ? text : "";
  H5free_memory(text);
  return value;
}

} // namespace fdemcl::h5
