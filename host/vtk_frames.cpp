// Frames for ParaView (DESIGN.md "Outputs"): frames/triangles_NNNN.vtu and frames/joints_NNNN.vtu
// through VTK's XML writer, and frames.pvd, the collection that gives each frame its time.
#include "vtk_frames.hpp"

#include "atomic_file.hpp"

#include <fmt/format.h>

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
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string_view>

namespace fdemcl {

namespace fs = std::filesystem;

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

// A cell array of N named components (stress sxx, syy, sxy; opening normal, slip).
template <std::size_t N>
vtkSmartPointer<vtkDoubleArray> component_array(const char* name,
                                                const std::array<const char*, N>& components,
                                                const std::vector<std::array<double, N>>& values) {
  auto array = vtkSmartPointer<vtkDoubleArray>::New();
  array->SetName(name);
  array->SetNumberOfComponents(N);
  for (std::size_t k = 0; k < N; ++k)
    array->SetComponentName(k, components[k]);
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
  grid->GetCellData()->AddArray(component_array<3>("stress", {"sxx", "syy", "sxy"}, frame.stress));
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
  check_size(frame.origin.size(), joints, "origin", "joint", file);
  check_size(frame.joint_set.size(), joints, "joint_set", "joint", file);
  check_size(frame.fracture.size(), joints, "fracture", "joint", file);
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
  grid->GetCellData()->AddArray(component_array<2>("opening", {"normal", "slip"}, frame.opening));
  grid->GetCellData()->AddArray(int_array("mode", frame.mode));
  grid->GetCellData()->AddArray(int_array("origin", frame.origin));
  grid->GetCellData()->AddArray(int_array("joint_set", frame.joint_set));
  grid->GetCellData()->AddArray(int_array("fracture", frame.fracture));
  add_time(*grid, frame.time);
  return grid;
}

void check_index(int index) {
  if (index < 0) throw std::invalid_argument(fmt::format("frame index {}: expected >= 0", index));
}

// VTK's writers keep errno as their error code for a failed system call (vtkErrorCode, below its
// FirstVTKErrorCode = 20000), their own codes above.
std::string writer_error(unsigned long code) {
  if (code > 0 && code < 20000) return std::strerror(static_cast<int>(code));
  return fmt::format("VTK error code {}", code);
}

// Reads back the head and tail of a written .vtu: the writer can report success for a file a
// full disk cut short, which then lacks its closing tag.
void check_vtu(const fs::path& tmp, const fs::path& file) {
  std::ifstream in(tmp, std::ios::binary);
  std::string head(256, '\0');
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(std::size_t(in.gcount()));
  in.clear();
  const std::string closing = "</VTKFile>";
  std::string tail(64, '\0');
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(std::max<std::streamoff>(0, size - std::streamoff(tail.size())));
  in.read(tail.data(), std::streamsize(tail.size()));
  tail.resize(std::size_t(in.gcount()));
  if (head.find("<VTKFile type=\"UnstructuredGrid\"") == std::string::npos ||
      tail.find(closing) == std::string::npos)
    throw std::runtime_error(fmt::format("{}: the written file reads back incomplete ({} bytes, "
                                         "no VTKFile header or closing tag): is the disk full?",
                                         file.string(), size));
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
    // the failure is reported here, with the file's name, rather than by VTK's own output
    vtkObject::GlobalWarningDisplayOff();
    if (writer->Write() != 1 || writer->GetErrorCode() != 0)
      throw std::runtime_error(fmt::format("{}: vtkXMLUnstructuredGridWriter failed: {}",
                                           file.string(), writer_error(writer->GetErrorCode())));
    check_vtu(tmp, file);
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
  write_text_atomically(file, {buffer.data(), buffer.size()});
}

} // namespace fdemcl
