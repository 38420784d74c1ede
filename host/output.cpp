// Output files (DESIGN.md "Outputs"). Every writer goes through write_atomically, so readers (and
// a run killed half way) only ever see a complete old file or a complete new one.
#include "output.hpp"

#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace fdemcl {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Atomic writes

void write_atomically(const fs::path& file, const std::function<void(const fs::path& tmp)>& write) {
  if (file.filename().empty())
    throw std::invalid_argument(fmt::format("'{}': not a file name", file.string()));
  const fs::path parent = file.parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  // Same folder as the target so rename(2) stays on one file system and is atomic; the pid keeps
  // two runs writing into the same folder from clobbering each other's temporary.
  const fs::path tmp =
      parent / fmt::format(".{}.tmp{}", file.filename().string(), static_cast<long>(::getpid()));
  try {
    write(tmp);
    fs::rename(tmp, file);
  } catch (...) {
    std::error_code ignored; // the original error is the one worth reporting
    fs::remove(tmp, ignored);
    throw;
  }
}

namespace {

// Streams text to `tmp`; errors name `file`, the path the user knows about.
class TextFile {
public:
  TextFile(const fs::path& tmp, const fs::path& file) : file_(file), out_(tmp, std::ios::binary) {
    if (!out_) throw std::runtime_error(fmt::format("{}: cannot open for writing", file_.string()));
  }

  void write(std::string_view text) { out_.write(text.data(), std::streamsize(text.size())); }

  // Close explicitly: a full disk often only shows when the last buffer is flushed.
  void close() {
    out_.close();
    if (!out_) throw std::runtime_error(fmt::format("{}: write failed", file_.string()));
  }

private:
  fs::path file_;
  std::ofstream out_;
};

void write_text_file(const fs::path& file, std::string_view text) {
  write_atomically(file, [&](const fs::path& tmp) {
    TextFile out(tmp, file);
    out.write(text);
    out.close();
  });
}

// Shortest text that reads back to the same double ("0.1", not "0.10000000000000001").
void append_number(fmt::memory_buffer& buffer, double value) {
  fmt::format_to(std::back_inserter(buffer), "{}", value);
}

} // namespace

// ---------------------------------------------------------------------------------------------
// Histories

std::size_t Histories::add(const std::string& name) {
  series.emplace_back(name, std::vector<double>{});
  return series.size() - 1;
}

namespace {

// Owns an HDF5 identifier. The destructor closes quietly (it may run during unwinding);
// the file itself is closed through release() so that a failed final flush is reported.
class H5Handle {
public:
  using Close = herr_t (*)(hid_t);
  H5Handle(hid_t id, Close close) : id_(id), close_(close) {}
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  ~H5Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  herr_t release() {
    const herr_t status = close_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

private:
  hid_t id_;
  Close close_;
};

void check_status(herr_t status, const fs::path& file, std::string_view call) {
  if (status < 0) throw std::runtime_error(fmt::format("{}: {} failed", file.string(), call));
}

// Checks the identifier an H5*create/open call returned and takes ownership of it.
H5Handle checked_handle(hid_t id, H5Handle::Close close, const fs::path& file,
                        std::string_view call) {
  if (id < 0) throw std::runtime_error(fmt::format("{}: {} failed", file.string(), call));
  return H5Handle(id, close);
}

// HDF5 would quietly read "a//b" as "a/b" and "/a" as absolute, which then disagrees with the
// CSV column name; reject such names instead.
void check_series_name(const std::string& name, const fs::path& file) {
  if (name.empty() || name.front() == '/' || name.back() == '/' ||
      name.find("//") != std::string::npos)
    throw std::invalid_argument(fmt::format(
        "{}: series name '{}': expected a path like \"monitor/A/vx\"", file.string(), name));
}

void check_histories(const Histories& histories, const fs::path& file) {
  for (const auto& [name, values] : histories.series) {
    check_series_name(name, file);
    if (values.size() != histories.time.size())
      throw std::invalid_argument(fmt::format("{}: series '{}' has {} values for {} times",
                                              file.string(), name, values.size(),
                                              histories.time.size()));
  }
}

// One dataset of `rank` dimensions `dims` at `path`, stored as `file_type`, from `data` laid out
// as `memory_type`; the link-creation list makes the intermediate groups.
void write_array(hid_t file_id, hid_t lcpl, const std::string& path, hid_t file_type,
                 hid_t memory_type, int rank, const hsize_t* dims, const void* data,
                 const fs::path& file) {
  const H5Handle space = checked_handle(H5Screate_simple(rank, dims, nullptr), H5Sclose, file,
                                        "H5Screate_simple for " + path);
  const H5Handle dataset = checked_handle(
      H5Dcreate2(file_id, path.c_str(), file_type, space.get(), lcpl, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, file, "H5Dcreate2 for " + path);
  // HDF5 rejects a null buffer, which is what an empty vector hands out; nothing to write then.
  hsize_t count = 1;
  for (int d = 0; d < rank; ++d)
    count *= dims[d];
  if (count == 0) return;
  check_status(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file,
               "H5Dwrite for " + path);
}

// One 1-D double dataset at `path`.
void write_dataset(hid_t file_id, hid_t lcpl, const std::string& path,
                   const std::vector<double>& values, const fs::path& file) {
  const hsize_t dims[1] = {values.size()};
  write_array(file_id, lcpl, path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, dims, values.data(), file);
}

// Variable-length UTF-8 strings, so h5py reads them as str rather than bytes.
void write_string_attribute(hid_t location, const std::string& key, const std::string& value,
                            const fs::path& file) {
  const H5Handle type =
      checked_handle(H5Tcopy(H5T_C_S1), H5Tclose, file, "H5Tcopy for attribute " + key);
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), file, "H5Tset_size for attribute " + key);
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), file, "H5Tset_cset for attribute " + key);
  const H5Handle space =
      checked_handle(H5Screate(H5S_SCALAR), H5Sclose, file, "H5Screate for attribute " + key);
  const H5Handle attribute = checked_handle(
      H5Acreate2(location, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose, file, "H5Acreate2 for attribute " + key);
  const char* text = value.c_str();
  check_status(H5Awrite(attribute.get(), type.get(), &text), file, "H5Awrite for attribute " + key);
}

void write_histories_h5(const fs::path& tmp, const fs::path& file, const Histories& histories,
                        const Attributes& attributes) {
  // Failures become exceptions with our own message; HDF5's stack dump on stderr is noise.
  check_status(H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), file, "H5Eset_auto2");
  H5Handle h5 = checked_handle(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                               H5Fclose, file, "H5Fcreate");
  {
    const H5Handle lcpl =
        checked_handle(H5Pcreate(H5P_LINK_CREATE), H5Pclose, file, "H5Pcreate(H5P_LINK_CREATE)");
    check_status(H5Pset_create_intermediate_group(lcpl.get(), 1), file,
                 "H5Pset_create_intermediate_group");
    write_dataset(h5.get(), lcpl.get(), "time", histories.time, file);
    for (const auto& [name, values] : histories.series)
      write_dataset(h5.get(), lcpl.get(), name, values, file);
    for (const auto& [key, value] : attributes)
      write_string_attribute(h5.get(), key, value, file);
  } // every object inside is closed here, so H5Fclose below really closes and flushes the file
  check_status(h5.release(), file, "H5Fclose");
}

std::string csv_column(std::string name) {
  for (char& c : name)
    if (c == '/') c = '_';
  return name;
}

// A newline in an attribute would start a line that is neither a comment nor a row.
std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

void write_histories_csv(const fs::path& tmp, const fs::path& file, const Histories& histories,
                         const Attributes& attributes) {
  TextFile out(tmp, file);
  fmt::memory_buffer buffer;
  auto text = std::back_inserter(buffer);
  for (const auto& [key, value] : attributes)
    fmt::format_to(text, "# {}: {}\n", one_line(key), one_line(value));
  fmt::format_to(text, "time");
  for (const auto& series : histories.series)
    fmt::format_to(text, ",{}", csv_column(series.first));
  fmt::format_to(text, "\n");
  for (std::size_t row = 0; row < histories.time.size(); ++row) {
    append_number(buffer, histories.time[row]);
    for (const auto& series : histories.series) {
      buffer.push_back(',');
      append_number(buffer, series.second[row]);
    }
    buffer.push_back('\n');
    // Long runs make long files; hand the text over in pieces instead of holding it all.
    if (buffer.size() > (1u << 20)) {
      out.write({buffer.data(), buffer.size()});
      buffer.clear();
    }
  }
  out.write({buffer.data(), buffer.size()});
  out.close();
}

} // namespace

void write_histories(const fs::path& dir, const Histories& histories,
                     const Attributes& attributes) {
  const fs::path h5 = dir / "histories.h5";
  const fs::path csv = dir / "histories.csv";
  check_histories(histories, h5);
  write_atomically(
      h5, [&](const fs::path& tmp) { write_histories_h5(tmp, h5, histories, attributes); });
  write_atomically(
      csv, [&](const fs::path& tmp) { write_histories_csv(tmp, csv, histories, attributes); });
}

// ---------------------------------------------------------------------------------------------
// Frames

namespace {

void check_size(std::size_t size, std::size_t expected, std::string_view what, std::string_view per,
                const fs::path& file) {
  if (size != expected)
    throw std::invalid_argument(fmt::format("{}: {} has {} entries, expected one per {} ({})",
                                            file.string(), what, size, per, expected));
}

void check_frame(const Frame& frame, const fs::path& file) {
  const std::size_t points = frame.points.size(), triangles = frame.triangles.size();
  check_size(frame.displacement.size(), points, "displacement", "point", file);
  check_size(frame.velocity.size(), points, "velocity", "point", file);
  check_size(frame.stress.size(), triangles, "stress", "triangle", file);
  check_size(frame.material.size(), triangles, "material", "triangle", file);
  if (!frame.fragment.empty())
    check_size(frame.fragment.size(), triangles, "fragment", "triangle", file);
  // VTK would write an out-of-range index without complaint and ParaView would then crash.
  for (std::size_t t = 0; t < triangles; ++t)
    for (const std::int32_t p : frame.triangles[t])
      if (p < 0 || static_cast<std::size_t>(p) >= points)
        throw std::invalid_argument(fmt::format("{}: triangle {} uses point {}, expected 0..{}",
                                                file.string(), t, p, points - 1));
}

// 2-D vectors as 3-component arrays (z = 0): ParaView only draws glyphs and warps for 3 components.
vtkSmartPointer<vtkDoubleArray> vector_array(const char* name,
                                             const std::vector<std::array<double, 2>>& values) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(3);
  array->SetNumberOfTuples(vtkIdType(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double tuple[3] = {values[i][0], values[i][1], 0.0};
    array->SetTypedTuple(vtkIdType(i), tuple);
  }
  return array;
}

vtkSmartPointer<vtkDoubleArray> stress_array(const std::vector<std::array<double, 3>>& values) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName("stress");
  array->SetNumberOfComponents(3);
  array->SetComponentName(0, "sxx");
  array->SetComponentName(1, "syy");
  array->SetComponentName(2, "sxy");
  array->SetNumberOfTuples(vtkIdType(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    array->SetTypedTuple(vtkIdType(i), values[i].data());
  return array;
}

vtkSmartPointer<vtkIntArray> int_array(const char* name, const std::vector<std::int32_t>& values) {
  auto array = vtkSmartPointer<vtkIntArray>::New();
  array->SetName(name);
  array->SetNumberOfValues(vtkIdType(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    array->SetValue(vtkIdType(i), values[i]);
  return array;
}

vtkSmartPointer<vtkCellArray> triangle_cells(const std::vector<std::array<std::int32_t, 3>>& tri) {
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(vtkIdType(tri.size() + 1));
  connectivity->SetNumberOfValues(vtkIdType(3 * tri.size()));
  for (std::size_t t = 0; t <= tri.size(); ++t)
    offsets->SetValue(vtkIdType(t), vtkIdType(3 * t));
  for (std::size_t t = 0; t < tri.size(); ++t)
    for (std::size_t k = 0; k < 3; ++k)
      connectivity->SetValue(vtkIdType(3 * t + k), tri[t][k]);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets.Get(), connectivity.Get());
  return cells;
}

// ParaView shows "TimeValue" as the time of a lone .vtu opened without the .pvd.
void add_time(vtkUnstructuredGrid& grid, double value) {
  vtkNew<vtkDoubleArray> time;
  time->SetName("TimeValue");
  time->InsertNextValue(value);
  grid.GetFieldData()->AddArray(time);
}

vtkSmartPointer<vtkUnstructuredGrid> frame_grid(const Frame& frame) {
  // vtkPoints stores float unless told otherwise; positions need double to resolve small
  // displacements on large coordinates.
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetData(vector_array("Points", frame.points));

  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(points);
  grid->SetCells(VTK_TRIANGLE, triangle_cells(frame.triangles));
  grid->GetPointData()->AddArray(vector_array("displacement", frame.displacement));
  grid->GetPointData()->AddArray(vector_array("velocity", frame.velocity));
  grid->GetCellData()->AddArray(stress_array(frame.stress));
  grid->GetCellData()->AddArray(int_array("material", frame.material));
  if (!frame.fragment.empty()) grid->GetCellData()->AddArray(int_array("fragment", frame.fragment));
  add_time(*grid, frame.time);
  return grid;
}

void check_joint_frame(const JointFrame& frame, const fs::path& file) {
  const std::size_t joints = frame.state.size();
  if (frame.points.size() != 4 * joints)
    throw std::invalid_argument(fmt::format("{}: points has {} entries, expected 4 per joint ({})",
                                            file.string(), frame.points.size(), 4 * joints));
  check_size(frame.damage.size(), joints, "damage", "joint", file);
  check_size(frame.opening.size(), joints, "opening", "joint", file);
  check_size(frame.mode.size(), joints, "mode", "joint", file);
}

vtkSmartPointer<vtkDoubleArray> opening_array(const std::vector<std::array<double, 2>>& values) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName("opening");
  array->SetNumberOfComponents(2);
  array->SetComponentName(0, "normal");
  array->SetComponentName(1, "slip");
  array->SetNumberOfTuples(vtkIdType(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    array->SetTypedTuple(vtkIdType(i), values[i].data());
  return array;
}

vtkSmartPointer<vtkDoubleArray> scalar_array(const char* name, const std::vector<double>& values) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfValues(vtkIdType(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
    array->SetValue(vtkIdType(i), values[i]);
  return array;
}

// Joint j is the quad of points 4j .. 4j + 3, so the connectivity is just 0, 1, 2, ...
vtkSmartPointer<vtkCellArray> quad_cells(std::size_t joints) {
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(vtkIdType(joints + 1));
  connectivity->SetNumberOfValues(vtkIdType(4 * joints));
  for (std::size_t j = 0; j <= joints; ++j)
    offsets->SetValue(vtkIdType(j), vtkIdType(4 * j));
  for (std::size_t p = 0; p < 4 * joints; ++p)
    connectivity->SetValue(vtkIdType(p), vtkIdType(p));
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets.Get(), connectivity.Get());
  return cells;
}

vtkSmartPointer<vtkUnstructuredGrid> joint_grid(const JointFrame& frame) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetData(vector_array("Points", frame.points));

  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  grid->SetPoints(points);
  grid->SetCells(VTK_QUAD, quad_cells(frame.state.size()));
  grid->GetCellData()->AddArray(int_array("state", frame.state));
  grid->GetCellData()->AddArray(scalar_array("damage", frame.damage));
  grid->GetCellData()->AddArray(opening_array(frame.opening));
  grid->GetCellData()->AddArray(int_array("mode", frame.mode));
  add_time(*grid, frame.time);
  return grid;
}

void check_index(int index) {
  if (index < 0) throw std::invalid_argument(fmt::format("frame index {}: expected >= 0", index));
}

void write_vtu(const fs::path& file, vtkUnstructuredGrid* grid) {
  write_atomically(file, [&](const fs::path& tmp) {
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetInputData(grid);
    writer->SetFileName(tmp.c_str());
    // Raw appended binary: no base64 inflation; zlib keeps the integer arrays small.
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetCompressorTypeToZLib();
    writer->SetHeaderTypeToUInt64(); // arrays over 4 GiB on big meshes
    if (writer->Write() != 1)
      throw std::runtime_error(fmt::format("{}: vtkXMLUnstructuredGridWriter failed (error {})",
                                           file.string(),
                                           static_cast<unsigned long>(writer->GetErrorCode())));
  });
}

} // namespace

void write_frame(const fs::path& dir, int index, const Frame& frame) {
  check_index(index);
  const fs::path file = dir / "frames" / fmt::format("triangles_{:04d}.vtu", index);
  check_frame(frame, file);
  write_vtu(file, frame_grid(frame));
}

void write_joint_frame(const fs::path& dir, int index, const JointFrame& frame) {
  check_index(index);
  const fs::path file = dir / "frames" / fmt::format("joints_{:04d}.vtu", index);
  check_joint_frame(frame, file);
  write_vtu(file, joint_grid(frame));
}

// ---------------------------------------------------------------------------------------------
// ParaView collection

namespace {

std::string xml_attribute(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      out += c;
    }
  }
  return out;
}

} // namespace

void write_pvd(const fs::path& dir, const std::vector<std::pair<double, std::string>>& frames) {
  std::vector<std::pair<double, std::vector<std::string>>> parts;
  parts.reserve(frames.size());
  for (const auto& [time, name] : frames)
    parts.emplace_back(time, std::vector<std::string>{name});
  write_pvd(dir, parts);
}

void write_pvd(const fs::path& dir,
               const std::vector<std::pair<double, std::vector<std::string>>>& frames) {
  const fs::path file = dir / "frames.pvd";
  fmt::memory_buffer buffer;
  auto text = std::back_inserter(buffer);
  fmt::format_to(text, "<?xml version=\"1.0\"?>\n"
                       "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                       "  <Collection>\n");
  for (const auto& [time, names] : frames) {
    if (names.empty())
      throw std::invalid_argument(
          fmt::format("{}: the frame at time {} lists no files", file.string(), time));
    if (!std::isfinite(time))
      throw std::invalid_argument(
          fmt::format("{}: frame '{}' has time {}", file.string(), names.front(), time));
    for (std::size_t part = 0; part < names.size(); ++part)
      fmt::format_to(text, "    <DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>\n",
                     time, part, xml_attribute(names[part]));
  }
  fmt::format_to(text, "  </Collection>\n</VTKFile>\n");
  write_text_file(file, {buffer.data(), buffer.size()});
}

// ---------------------------------------------------------------------------------------------
// summary.json

namespace {

void append_json_string(std::string& out, std::string_view text) {
  out += '"';
  for (const char c : text) {
    switch (c) {
    case '"':
      out += "\\\"";
      break;
    case '\\':
      out += "\\\\";
      break;
    case '\b':
      out += "\\b";
      break;
    case '\f':
      out += "\\f";
      break;
    case '\n':
      out += "\\n";
      break;
    case '\r':
      out += "\\r";
      break;
    case '\t':
      out += "\\t";
      break;
    default:
      if (static_cast<unsigned char>(c) < 0x20)
        out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
      else
        out += c;
    }
  }
  out += '"';
}

// Shortest round-trip text; JSON has no NaN or infinity, and a whole double keeps a ".0" so that
// readers (Python's json) still see a float where we meant one.
void append_json_number(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  out += text;
}

void append_json_object(std::string& out, const JsonObject& object, int depth);

void newline(std::string& out, int depth) {
  out += '\n';
  out.append(std::size_t(2 * depth), ' ');
}

void append_json_strings(std::string& out, const std::vector<std::string>& strings, int depth) {
  if (strings.empty()) {
    out += "[]";
    return;
  }
  out += '[';
  for (std::size_t i = 0; i < strings.size(); ++i) {
    if (i > 0) out += ',';
    newline(out, depth + 1);
    append_json_string(out, strings[i]);
  }
  newline(out, depth);
  out += ']';
}

void append_json_value(std::string& out, const JsonValue& value, int depth) {
  switch (value.kind) {
  case JsonValue::Kind::number:
    append_json_number(out, value.number);
    break;
  case JsonValue::Kind::integer:
    out += fmt::format("{}", value.integer);
    break;
  case JsonValue::Kind::string:
    append_json_string(out, value.text);
    break;
  case JsonValue::Kind::boolean:
    out += value.boolean ? "true" : "false";
    break;
  case JsonValue::Kind::strings:
    append_json_strings(out, value.strings, depth);
    break;
  case JsonValue::Kind::object:
    append_json_object(out, value.object, depth);
    break;
  }
}

void append_json_object(std::string& out, const JsonObject& object, int depth) {
  if (object.empty()) {
    out += "{}";
    return;
  }
  out += '{';
  for (std::size_t i = 0; i < object.size(); ++i) {
    if (i > 0) out += ',';
    newline(out, depth + 1);
    append_json_string(out, object[i].first);
    out += ": ";
    append_json_value(out, object[i].second, depth + 1);
  }
  newline(out, depth);
  out += '}';
}

} // namespace

std::string to_json(const JsonObject& object) {
  std::string out;
  append_json_object(out, object, 0);
  return out;
}

void write_summary(const fs::path& dir, const JsonObject& summary) {
  write_text_file(dir / "summary.json", to_json(summary) + "\n");
}

// ---------------------------------------------------------------------------------------------
// Final state (state.h5)

namespace {

// How each element type is stored in the file, held in memory, and which class a reader accepts
// (any integer or floating-point width: HDF5 converts, and the index checks catch overflow).
template <typename T> struct H5Type;
template <> struct H5Type<double> {
  static hid_t stored() { return H5T_IEEE_F64LE; }
  static hid_t native() { return H5T_NATIVE_DOUBLE; }
  static constexpr H5T_class_t type_class = H5T_FLOAT;
  static constexpr std::string_view name = "floating-point";
};
template <> struct H5Type<std::int32_t> {
  static hid_t stored() { return H5T_STD_I32LE; }
  static hid_t native() { return H5T_NATIVE_INT32; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
  static constexpr std::string_view name = "integer";
};

// What is inconsistent in `state` (sizes, node indices), or an empty string.
std::string final_state_problem(const FinalState& state) {
  const std::size_t nodes = state.x.size();
  if (state.v.size() != nodes)
    return fmt::format("/v has {} rows, expected one per node of /x ({})", state.v.size(), nodes);
  if (state.joint_flags.size() != state.joint_nodes.size())
    return fmt::format("/joint_flags has {} entries, expected one per row of /joint_nodes ({})",
                       state.joint_flags.size(), state.joint_nodes.size());
  const auto bad = [nodes](std::int32_t p) {
    return p < 0 || static_cast<std::size_t>(p) >= nodes;
  };
  // fmt prints 0..-1 for no nodes at all; say so instead.
  const auto range = [nodes] {
    return nodes == 0 ? std::string("no nodes") : fmt::format("expected 0..{}", nodes - 1);
  };
  for (std::size_t t = 0; t < state.triangles.size(); ++t)
    for (const std::int32_t p : state.triangles[t])
      if (bad(p)) return fmt::format("/triangles row {} uses node {}, {}", t, p, range());
  for (std::size_t j = 0; j < state.joint_nodes.size(); ++j)
    for (const std::int32_t p : state.joint_nodes[j])
      if (bad(p)) return fmt::format("/joint_nodes row {} uses node {}, {}", j, p, range());
  return {};
}

template <typename T, std::size_t N>
void write_rows(hid_t h5, const std::string& path, const std::vector<std::array<T, N>>& rows,
                const fs::path& file) {
  std::vector<T> flat;
  flat.reserve(N * rows.size());
  for (const auto& row : rows)
    flat.insert(flat.end(), row.begin(), row.end());
  const hsize_t dims[2] = {rows.size(), N};
  write_array(h5, H5P_DEFAULT, path, H5Type<T>::stored(), H5Type<T>::native(), 2, dims, flat.data(),
              file);
}

void write_double_attribute(hid_t location, const std::string& key, double value,
                            const fs::path& file) {
  const H5Handle space =
      checked_handle(H5Screate(H5S_SCALAR), H5Sclose, file, "H5Screate for attribute " + key);
  const H5Handle attribute = checked_handle(
      H5Acreate2(location, key.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose, file, "H5Acreate2 for attribute " + key);
  check_status(H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &value), file,
               "H5Awrite for attribute " + key);
}

void write_final_state_h5(const fs::path& tmp, const fs::path& file, const FinalState& state) {
  check_status(H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), file, "H5Eset_auto2");
  H5Handle h5 = checked_handle(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                               H5Fclose, file, "H5Fcreate");
  write_rows(h5.get(), "x", state.x, file);
  write_rows(h5.get(), "v", state.v, file);
  write_rows(h5.get(), "triangles", state.triangles, file);
  write_rows(h5.get(), "joint_nodes", state.joint_nodes, file);
  const hsize_t joints[1] = {state.joint_flags.size()};
  write_array(h5.get(), H5P_DEFAULT, "joint_flags", H5T_STD_I32LE, H5T_NATIVE_INT32, 1, joints,
              state.joint_flags.data(), file);
  write_double_attribute(h5.get(), "time", state.time, file);
  write_double_attribute(h5.get(), "oversize", state.oversize, file);
  check_status(h5.release(), file, "H5Fclose");
}

[[noreturn]] void malformed(const fs::path& file, std::string_view what) {
  throw std::runtime_error(fmt::format("{}: {}", file.string(), what));
}

// The values of dataset /name, row by row: rank 1 when columns == 0, else rows x columns.
template <typename T>
std::vector<T> read_array(hid_t h5, const std::string& name, std::size_t columns,
                          const fs::path& file) {
  const std::string path = "/" + name;
  const int rank = columns == 0 ? 1 : 2;
  const std::string shape = columns == 0 ? "n" : fmt::format("n x {}", columns);
  if (H5Lexists(h5, name.c_str(), H5P_DEFAULT) <= 0)
    malformed(file, fmt::format("missing dataset {} ({} {})", path, shape, H5Type<T>::name));
  const H5Handle dataset = checked_handle(H5Dopen2(h5, name.c_str(), H5P_DEFAULT), H5Dclose, file,
                                          "H5Dopen2 for " + path + " (is it a dataset?)");
  const H5Handle type =
      checked_handle(H5Dget_type(dataset.get()), H5Tclose, file, "H5Dget_type for " + path);
  if (H5Tget_class(type.get()) != H5Type<T>::type_class)
    malformed(file, fmt::format("{} is not {} data", path, H5Type<T>::name));
  const H5Handle space =
      checked_handle(H5Dget_space(dataset.get()), H5Sclose, file, "H5Dget_space for " + path);
  const int found = H5Sget_simple_extent_ndims(space.get());
  if (found != rank)
    malformed(file, fmt::format("{} has rank {}, expected {} ({})", path, found, rank, shape));
  hsize_t dims[2] = {0, 0};
  check_status(H5Sget_simple_extent_dims(space.get(), dims, nullptr), file,
               "H5Sget_simple_extent_dims for " + path);
  if (rank == 2 && dims[1] != columns)
    malformed(file,
              fmt::format("{} has shape {} x {}, expected {}", path, dims[0], dims[1], shape));
  std::vector<T> values(std::size_t(dims[0]) * std::max<std::size_t>(columns, 1));
  if (!values.empty())
    check_status(
        H5Dread(dataset.get(), H5Type<T>::native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
        file, "H5Dread for " + path);
  return values;
}

template <typename T, std::size_t N>
std::vector<std::array<T, N>> read_rows(hid_t h5, const std::string& name, const fs::path& file) {
  const std::vector<T> flat = read_array<T>(h5, name, N, file);
  std::vector<std::array<T, N>> rows(flat.size() / N);
  for (std::size_t r = 0; r < rows.size(); ++r)
    std::copy_n(flat.begin() + std::ptrdiff_t(N * r), N, rows[r].begin());
  return rows;
}

double read_double_attribute(hid_t location, const std::string& key, const fs::path& file) {
  if (H5Aexists(location, key.c_str()) <= 0)
    malformed(file, fmt::format("missing attribute '{}' on the root", key));
  const H5Handle attribute = checked_handle(H5Aopen(location, key.c_str(), H5P_DEFAULT), H5Aclose,
                                            file, "H5Aopen for attribute " + key);
  const H5Handle type = checked_handle(H5Aget_type(attribute.get()), H5Tclose, file,
                                       "H5Aget_type for attribute " + key);
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_FLOAT && type_class != H5T_INTEGER)
    malformed(file, fmt::format("attribute '{}' is not a number", key));
  const H5Handle space = checked_handle(H5Aget_space(attribute.get()), H5Sclose, file,
                                        "H5Aget_space for attribute " + key);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count != 1)
    malformed(file, fmt::format("attribute '{}' has {} values, expected 1", key, count));
  double value = 0.0;
  check_status(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), file,
               "H5Aread for attribute " + key);
  return value;
}

} // namespace

void write_final_state(const fs::path& dir, const FinalState& state) {
  const fs::path file = dir / "state.h5";
  if (const std::string problem = final_state_problem(state); !problem.empty())
    throw std::invalid_argument(fmt::format("{}: {}", file.string(), problem));
  write_atomically(file, [&](const fs::path& tmp) { write_final_state_h5(tmp, file, state); });
}

FinalState read_final_state(const fs::path& dir) {
  const fs::path file = dir / "state.h5";
  std::error_code error;
  if (!fs::is_regular_file(file, error))
    malformed(file, "no such file (is this the output folder of a finished run?)");
  check_status(H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr), file, "H5Eset_auto2");
  if (H5Fis_hdf5(file.c_str()) <= 0) malformed(file, "not an HDF5 file");
  const H5Handle h5 =
      checked_handle(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, file, "H5Fopen");
  FinalState state;
  state.x = read_rows<double, 2>(h5.get(), "x", file);
  state.v = read_rows<double, 2>(h5.get(), "v", file);
  state.triangles = read_rows<std::int32_t, 3>(h5.get(), "triangles", file);
  state.joint_nodes = read_rows<std::int32_t, 4>(h5.get(), "joint_nodes", file);
  state.joint_flags = read_array<std::int32_t>(h5.get(), "joint_flags", 0, file);
  state.time = read_double_attribute(h5.get(), "time", file);
  state.oversize = read_double_attribute(h5.get(), "oversize", file);
  if (const std::string problem = final_state_problem(state); !problem.empty())
    malformed(file, problem);
  return state;
}

} // namespace fdemcl
