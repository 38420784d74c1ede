// Output files read back with the same libraries ParaView and h5py use, so a passing test means
// the files are readable, not just that the writer ran.
#include "frame_writer.hpp"
#include "output.hpp"
#include "temp_folder.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkType.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdemcl {
namespace {

namespace fs = std::filesystem;

using testing::entries;

using OutputTest = testing::TempFolderTest;

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> read_lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    lines.push_back(line);
  return lines;
}

std::vector<double> split_numbers(const std::string& line) {
  std::vector<double> values;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');)
    values.push_back(std::strtod(cell.c_str(), nullptr));
  return values;
}

// ---------------------------------------------------------------------------------------------
// write_atomically

TEST_F(OutputTest, AtomicWriteKeepsOldFileWhenWriterThrows) {
  const fs::path file = dir / "data.txt";
  std::ofstream(file) << "old";
  EXPECT_THROW(write_atomically(file,
                                [](const fs::path& tmp) {
                                  std::ofstream(tmp) << "new, half written";
                                  throw std::runtime_error("disk full");
                                }),
               std::runtime_error);
  EXPECT_EQ(read_text(file), "old");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"data.txt"}); // no temporary left behind
}

TEST_F(OutputTest, AtomicWriteCreatesFoldersAndReplaces) {
  const fs::path file = dir / "a" / "b" / "data.txt";
  fs::path used;
  for (const char* content : {"first", "second"})
    write_atomically(file, [&](const fs::path& tmp) {
      used = tmp;
      std::ofstream(tmp) << content;
    });
  EXPECT_EQ(read_text(file), "second");
  EXPECT_EQ(used.parent_path(), file.parent_path()); // same folder, so rename is atomic
  EXPECT_NE(used, file);
  EXPECT_EQ(entries(file.parent_path()), std::vector<std::string>{"data.txt"});
}

// ---------------------------------------------------------------------------------------------
// Histories

Histories sample_histories() {
  Histories h;
  h.time = {0.0, 0.1, 1.0 / 3.0};
  const std::size_t vx = h.add("monitor/A/vx");
  const std::size_t kinetic = h.add("energy/kinetic");
  EXPECT_EQ(vx, 0u);
  EXPECT_EQ(kinetic, 1u);
  h.series[vx].second = {1e-300, -2.5, std::numbers::pi};
  h.series[kinetic].second = {0.0, 1.0 / 7.0, 6.02214076e23};
  return h;
}

std::vector<double> read_h5_doubles(hid_t file, const char* path) {
  const hid_t dataset = H5Dopen2(file, path, H5P_DEFAULT);
  EXPECT_GE(dataset, 0) << path;
  if (dataset < 0) return {};
  const hid_t space = H5Dget_space(dataset);
  EXPECT_EQ(H5Sget_simple_extent_ndims(space), 1) << path;
  hsize_t size = 0;
  H5Sget_simple_extent_dims(space, &size, nullptr);
  std::vector<double> values(size);
  EXPECT_GE(H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Sclose(space);
  H5Dclose(dataset);
  return values;
}

std::string read_h5_string_attribute(hid_t file, const char* name) {
  const hid_t attribute = H5Aopen(file, name, H5P_DEFAULT);
  EXPECT_GE(attribute, 0) << name;
  if (attribute < 0) return {};
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8); // HDF5 will not convert between ASCII and UTF-8
  char* text = nullptr;
  EXPECT_GE(H5Aread(attribute, type, &text), 0);
  std::string value = text ? text : "";
  H5free_memory(text);
  H5Tclose(type);
  H5Aclose(attribute);
  return value;
}

TEST_F(OutputTest, HistoriesH5ReadsBackExactly) {
  const Histories h = sample_histories();
  write_histories(dir, h, {{"scene", "blast"}, {"dt", "1e-07"}});

  const hid_t file = H5Fopen((dir / "histories.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_EQ(read_h5_doubles(file, "/time"), h.time);
  EXPECT_EQ(read_h5_doubles(file, "/monitor/A/vx"), h.series[0].second);
  EXPECT_EQ(read_h5_doubles(file, "/energy/kinetic"), h.series[1].second);
  EXPECT_GT(H5Lexists(file, "/monitor/A", H5P_DEFAULT), 0); // intermediate groups exist
  EXPECT_EQ(read_h5_string_attribute(file, "scene"), "blast");
  EXPECT_EQ(read_h5_string_attribute(file, "dt"), "1e-07");
  H5Fclose(file);
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"histories.csv", "histories.h5"}));
}

TEST_F(OutputTest, HistoriesCsvHasHeaderAndExactValues) {
  const Histories h = sample_histories();
  write_histories(dir, h, {{"scene", "blast"}, {"device", "cpu"}});

  const std::vector<std::string> lines = read_lines(dir / "histories.csv");
  ASSERT_EQ(lines.size(), 2 + 1 + h.time.size());
  EXPECT_EQ(lines[0], "# scene: blast");
  EXPECT_EQ(lines[1], "# device: cpu");
  EXPECT_EQ(lines[2], "time,monitor_A_vx,energy_kinetic");
  for (std::size_t row = 0; row < h.time.size(); ++row) {
    const std::vector<double> values = split_numbers(lines[3 + row]);
    ASSERT_EQ(values.size(), 3u);
    EXPECT_EQ(values[0], h.time[row]);
    EXPECT_EQ(values[1], h.series[0].second[row]);
    EXPECT_EQ(values[2], h.series[1].second[row]);
  }
}

TEST_F(OutputTest, HistoriesEmptyIsValid) {
  Histories h;
  h.add("fracture/total");
  write_histories(dir, h, {});
  const hid_t file = H5Fopen((dir / "histories.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  EXPECT_TRUE(read_h5_doubles(file, "/fracture/total").empty());
  H5Fclose(file);
  EXPECT_EQ(read_lines(dir / "histories.csv"), std::vector<std::string>{"time,fracture_total"});
}

TEST_F(OutputTest, HistoriesRejectsBadSeries) {
  Histories h = sample_histories();
  h.series[1].second.pop_back();
  EXPECT_THROW(write_histories(dir, h, {}), std::invalid_argument);

  Histories bad_name = sample_histories();
  bad_name.series[0].first = "/monitor/A/vx";
  EXPECT_THROW(write_histories(dir, bad_name, {}), std::invalid_argument);
  EXPECT_TRUE(entries(dir).empty());
}

TEST_F(OutputTest, HistoriesHdf5FailureNamesFileAndLeavesNothing) {
  Histories h = sample_histories();
  h.series[h.add("time")].second = h.time; // clashes with /time
  try {
    write_histories(dir, h, {});
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("histories.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("H5Dcreate2"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(entries(dir).empty());
}

// ---------------------------------------------------------------------------------------------
// Frames

Frame sample_frame() {
  Frame f;
  f.time = 2.5e-3;
  // 0.1 + 1e-12 has no float neighbour close enough: it survives only if stored as double.
  f.points = {{0.0, 0.0}, {0.1 + 1e-12, 0.0}, {0.0, 1.0}, {1.0, 1.0}};
  f.displacement = {{0.0, 0.0}, {1e-12, 0.0}, {0.0, -1e-6}, {2e-6, 3e-6}};
  f.velocity = {{1.0, 2.0}, {3.0, 4.0}, {5.0, 6.0}, {7.0, 8.0}};
  f.triangles = {{0, 1, 2}, {1, 3, 2}};
  f.stress = {{-1.5e6, 2.25e5, 1.0 / 3.0}, {4.0, 5.0, -6.0}};
  f.material = {0, 1};
  return f;
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const fs::path& file) {
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  return reader->GetOutput();
}

TEST_F(OutputTest, FrameReadsBackWithVtk) {
  Frame f = sample_frame();
  f.fragment = {7, 8};
  write_frame(dir, 3, f);
  const fs::path file = dir / "frames" / "triangles_0003.vtu";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(entries(dir / "frames"), std::vector<std::string>{"triangles_0003.vtu"});

  const auto grid = read_vtu(file);
  ASSERT_EQ(grid->GetNumberOfPoints(), 4);
  ASSERT_EQ(grid->GetNumberOfCells(), 2);
  ASSERT_NE(static_cast<double>(static_cast<float>(f.points[1][0])), f.points[1][0]);
  double point[3];
  grid->GetPoint(1, point);
  EXPECT_EQ(point[0], f.points[1][0]);
  EXPECT_EQ(point[1], 0.0);
  EXPECT_EQ(point[2], 0.0);

  EXPECT_EQ(grid->GetCellType(1), VTK_TRIANGLE);
  vtkIdType count = 0;
  const vtkIdType* ids = nullptr;
  grid->GetCellPoints(1, count, ids);
  ASSERT_EQ(count, 3);
  EXPECT_EQ(ids[0], 1);
  EXPECT_EQ(ids[1], 3);
  EXPECT_EQ(ids[2], 2);

  vtkDataArray* stress = grid->GetCellData()->GetArray("stress");
  ASSERT_NE(stress, nullptr);
  ASSERT_EQ(stress->GetNumberOfComponents(), 3);
  for (vtkIdType t = 0; t < 2; ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(stress->GetComponent(t, k), f.stress[t][k]);

  vtkDataArray* displacement = grid->GetPointData()->GetArray("displacement");
  ASSERT_NE(displacement, nullptr);
  ASSERT_EQ(displacement->GetNumberOfComponents(), 3);
  EXPECT_EQ(displacement->GetComponent(2, 1), -1e-6);
  EXPECT_EQ(displacement->GetComponent(2, 2), 0.0);
  vtkDataArray* velocity = grid->GetPointData()->GetArray("velocity");
  ASSERT_NE(velocity, nullptr);
  EXPECT_EQ(velocity->GetComponent(3, 0), 7.0);

  vtkDataArray* material = grid->GetCellData()->GetArray("material");
  vtkDataArray* fragment = grid->GetCellData()->GetArray("fragment");
  ASSERT_NE(material, nullptr);
  ASSERT_NE(fragment, nullptr);
  EXPECT_EQ(material->GetComponent(1, 0), 1.0);
  EXPECT_EQ(fragment->GetComponent(0, 0), 7.0);
}

TEST_F(OutputTest, FrameWithoutFragmentsHasNoFragmentArray) {
  write_frame(dir, 12345, sample_frame());
  const auto grid = read_vtu(dir / "frames" / "triangles_12345.vtu");
  EXPECT_EQ(grid->GetNumberOfCells(), 2);
  EXPECT_EQ(grid->GetCellData()->GetArray("fragment"), nullptr);
  EXPECT_NE(grid->GetCellData()->GetArray("material"), nullptr);
}

TEST_F(OutputTest, FrameRejectsMismatchedSizes) {
  Frame f = sample_frame();
  f.velocity.pop_back();
  EXPECT_THROW(write_frame(dir, 0, f), std::invalid_argument);
  f = sample_frame();
  f.stress.pop_back();
  EXPECT_THROW(write_frame(dir, 0, f), std::invalid_argument);
  f = sample_frame();
  f.fragment = {1};
  EXPECT_THROW(write_frame(dir, 0, f), std::invalid_argument);
  f = sample_frame();
  f.triangles[0][2] = 4; // only 4 points
  EXPECT_THROW(write_frame(dir, 0, f), std::invalid_argument);
  EXPECT_THROW(write_frame(dir, -1, sample_frame()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "frames" / "triangles_0000.vtu"));
}

// ---------------------------------------------------------------------------------------------
// Joint frames

// Two joints: one closed (zero thickness, a and b sides on the same line), one opened.
JointFrame sample_joint_frame() {
  JointFrame f;
  f.time = 7.5e-4;
  f.points = {{0.0, 0.0}, {0.1 + 1e-12, 0.0}, {0.1 + 1e-12, 0.0}, {0.0, 0.0},
              {1.0, 0.0}, {1.0, 1.0},         {1.0 + 2e-6, 1.0},  {1.0 + 1e-6, 0.0}};
  f.state = {0, 2};
  f.damage = {0.25, 1.0};
  f.opening = {{0.0, 1.0 / 3.0}, {1.5e-6, -2e-7}};
  f.mode = {0, 1};
  f.origin = {0, 1};
  f.joint_set = {-1, 2};
  f.fracture = {0, 2};
  return f;
}

TEST_F(OutputTest, JointFrameReadsBackWithVtk) {
  const JointFrame f = sample_joint_frame();
  write_joint_frame(dir, 4, f);
  const fs::path file = dir / "frames" / "joints_0004.vtu";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(entries(dir / "frames"), std::vector<std::string>{"joints_0004.vtu"});

  const auto grid = read_vtu(file);
  ASSERT_EQ(grid->GetNumberOfPoints(), 8);
  ASSERT_EQ(grid->GetNumberOfCells(), 2);
  ASSERT_NE(static_cast<double>(static_cast<float>(f.points[1][0])), f.points[1][0]);
  for (vtkIdType p = 0; p < 8; ++p) {
    double point[3];
    grid->GetPoint(p, point);
    EXPECT_EQ(point[0], f.points[std::size_t(p)][0]) << p;
    EXPECT_EQ(point[1], f.points[std::size_t(p)][1]) << p;
    EXPECT_EQ(point[2], 0.0) << p;
  }
  for (vtkIdType j = 0; j < 2; ++j) {
    EXPECT_EQ(grid->GetCellType(j), VTK_QUAD);
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    grid->GetCellPoints(j, count, ids);
    ASSERT_EQ(count, 4);
    for (vtkIdType k = 0; k < 4; ++k)
      EXPECT_EQ(ids[k], 4 * j + k); // a0, a1, b1, b0
  }

  vtkDataArray* state = grid->GetCellData()->GetArray("state");
  vtkDataArray* damage = grid->GetCellData()->GetArray("damage");
  vtkDataArray* opening = grid->GetCellData()->GetArray("opening");
  vtkDataArray* mode = grid->GetCellData()->GetArray("mode");
  ASSERT_NE(state, nullptr);
  ASSERT_NE(damage, nullptr);
  ASSERT_NE(opening, nullptr);
  ASSERT_NE(mode, nullptr);
  EXPECT_EQ(state->GetDataType(), VTK_INT);
  EXPECT_EQ(mode->GetDataType(), VTK_INT);
  EXPECT_EQ(damage->GetDataType(), VTK_DOUBLE);
  EXPECT_EQ(opening->GetDataType(), VTK_DOUBLE);
  ASSERT_EQ(opening->GetNumberOfComponents(), 2);
  EXPECT_STREQ(opening->GetComponentName(0), "normal");
  EXPECT_STREQ(opening->GetComponentName(1), "slip");
  for (vtkIdType j = 0; j < 2; ++j) {
    const auto i = std::size_t(j);
    EXPECT_EQ(state->GetComponent(j, 0), f.state[i]);
    EXPECT_EQ(damage->GetComponent(j, 0), f.damage[i]);
    EXPECT_EQ(opening->GetComponent(j, 0), f.opening[i][0]);
    EXPECT_EQ(opening->GetComponent(j, 1), f.opening[i][1]);
    EXPECT_EQ(mode->GetComponent(j, 0), f.mode[i]);
  }
  // where each joint comes from and what its break is (issue 13 item 4)
  for (const auto& [name, values] :
       {std::pair{"origin", &f.origin}, std::pair{"joint_set", &f.joint_set},
        std::pair{"fracture", &f.fracture}}) {
    vtkDataArray* array = grid->GetCellData()->GetArray(name);
    ASSERT_NE(array, nullptr) << name;
    EXPECT_EQ(array->GetDataType(), VTK_INT) << name;
    for (vtkIdType j = 0; j < 2; ++j)
      EXPECT_EQ(array->GetComponent(j, 0), (*values)[std::size_t(j)]) << name << " " << j;
  }
  vtkDataArray* time = grid->GetFieldData()->GetArray("TimeValue");
  ASSERT_NE(time, nullptr);
  EXPECT_EQ(time->GetComponent(0, 0), f.time);
}

TEST_F(OutputTest, JointFrameWithoutJointsIsValid) {
  write_joint_frame(dir, 0, JointFrame{});
  const fs::path file = dir / "frames" / "joints_0000.vtu";
  ASSERT_TRUE(fs::exists(file));
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetErrorCode(), 0u);
  vtkUnstructuredGrid* grid = reader->GetOutput();
  EXPECT_EQ(grid->GetNumberOfPoints(), 0);
  EXPECT_EQ(grid->GetNumberOfCells(), 0);
  for (const char* name :
       {"state", "damage", "opening", "mode", "origin", "joint_set", "fracture"}) {
    vtkDataArray* array = grid->GetCellData()->GetArray(name);
    ASSERT_NE(array, nullptr) << name;
    EXPECT_EQ(array->GetNumberOfTuples(), 0) << name;
  }
}

TEST_F(OutputTest, JointFrameRejectsMismatchedSizes) {
  JointFrame f = sample_joint_frame();
  f.points.pop_back(); // 7 points for 2 joints
  EXPECT_THROW(write_joint_frame(dir, 0, f), std::invalid_argument);
  f = sample_joint_frame();
  f.damage.pop_back();
  EXPECT_THROW(write_joint_frame(dir, 0, f), std::invalid_argument);
  f = sample_joint_frame();
  f.opening.push_back({0.0, 0.0});
  EXPECT_THROW(write_joint_frame(dir, 0, f), std::invalid_argument);
  f = sample_joint_frame();
  f.mode = {};
  EXPECT_THROW(write_joint_frame(dir, 0, f), std::invalid_argument);
  f = sample_joint_frame();
  f.state.pop_back(); // 8 points now say 2 joints, the state 1
  EXPECT_THROW(write_joint_frame(dir, 0, f), std::invalid_argument);
  EXPECT_THROW(write_joint_frame(dir, -1, sample_joint_frame()), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "frames"));
}

// ---------------------------------------------------------------------------------------------
// frames.pvd

TEST_F(OutputTest, PvdListsFiles) {
  write_pvd(dir, {{0.0, "frames/triangles_0000.vtu"}, {1.5e-4, "frames/triangles_0001.vtu"}});
  const std::string text = read_text(dir / "frames.pvd");
  EXPECT_NE(text.find("<VTKFile type=\"Collection\""), std::string::npos);
  EXPECT_NE(text.find("<DataSet timestep=\"0\" group=\"\" part=\"0\" "
                      "file=\"frames/triangles_0000.vtu\"/>"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("<DataSet timestep=\"0.00015\" group=\"\" part=\"0\" "
                      "file=\"frames/triangles_0001.vtu\"/>"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("</Collection>\n</VTKFile>"), std::string::npos);
}

TEST_F(OutputTest, PvdListsSeveralPartsPerTime) {
  const std::vector<std::pair<double, std::vector<std::string>>> frames = {
      {0.0, {"frames/triangles_0000.vtu", "frames/joints_0000.vtu"}},
      {2.5e-4, {"frames/triangles_0001.vtu", "frames/joints_0001.vtu"}},
  };
  write_pvd(dir, frames);
  const std::vector<std::string> lines = read_lines(dir / "frames.pvd");
  const std::vector<std::string> expected = {
      "<?xml version=\"1.0\"?>",
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">",
      "  <Collection>",
      "    <DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"frames/triangles_0000.vtu\"/>",
      "    <DataSet timestep=\"0\" group=\"\" part=\"1\" file=\"frames/joints_0000.vtu\"/>",
      "    <DataSet timestep=\"0.00025\" group=\"\" part=\"0\" "
      "file=\"frames/triangles_0001.vtu\"/>",
      "    <DataSet timestep=\"0.00025\" group=\"\" part=\"1\" file=\"frames/joints_0001.vtu\"/>",
      "  </Collection>",
      "</VTKFile>",
  };
  EXPECT_EQ(lines, expected);

  // The single-file overload writes what one part per time does.
  write_pvd(dir, {{0.0, "frames/triangles_0000.vtu"}});
  const std::string single = read_text(dir / "frames.pvd");
  const std::vector<std::pair<double, std::vector<std::string>>> one = {
      {0.0, {"frames/triangles_0000.vtu"}}};
  write_pvd(dir, one);
  EXPECT_EQ(read_text(dir / "frames.pvd"), single);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"frames.pvd"});
}

TEST_F(OutputTest, PvdRejectsTimeWithoutFilesOrNonFiniteTime) {
  const std::vector<std::pair<double, std::vector<std::string>>> empty = {{0.0, {}}};
  EXPECT_THROW(write_pvd(dir, empty), std::invalid_argument);
  const std::vector<std::pair<double, std::vector<std::string>>> nan = {
      {std::numeric_limits<double>::quiet_NaN(), {"a.vtu", "b.vtu"}}};
  EXPECT_THROW(write_pvd(dir, nan), std::invalid_argument);
  EXPECT_TRUE(entries(dir).empty());
}

// ---------------------------------------------------------------------------------------------
// FrameWriter: frames written on a background thread

TEST_F(OutputTest, FrameWriterWritesEveryQueuedFrameAndThePvd) {
  {
    FrameWriter writer(dir, 1); // a queue of one: push waits for the writer
    for (int k = 0; k < 5; ++k) {
      Frame f = sample_frame();
      f.time = 1e-3 * k;
      writer.push(k, std::move(f),
                  k % 2 ? std::optional<JointFrame>(sample_joint_frame()) : std::nullopt);
    }
    writer.finish();
    const std::string pvd = read_text(dir / "frames.pvd"); // complete once finish returns
    for (int k = 0; k < 5; ++k)
      EXPECT_NE(pvd.find(fmt::format("file=\"frames/triangles_{:04d}.vtu\"", k)), std::string::npos)
          << pvd;
    EXPECT_NE(pvd.find("frames/joints_0003.vtu"), std::string::npos);
    EXPECT_EQ(pvd.find("frames/joints_0002.vtu"), std::string::npos);
  }
  EXPECT_EQ(entries(dir / "frames"),
            (std::vector<std::string>{"joints_0001.vtu", "joints_0003.vtu", "triangles_0000.vtu",
                                      "triangles_0001.vtu", "triangles_0002.vtu",
                                      "triangles_0003.vtu", "triangles_0004.vtu"}));
  EXPECT_EQ(read_vtu(dir / "frames" / "triangles_0004.vtu")->GetNumberOfCells(), 2);
}

TEST_F(OutputTest, FrameWriterReportsTheWritersError) {
  FrameWriter writer(dir);
  Frame bad = sample_frame();
  bad.stress.pop_back(); // write_frame refuses it on the writer's thread
  writer.push(0, std::move(bad), std::nullopt);
  EXPECT_THROW(writer.finish(), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "frames.pvd")); // nothing lists a frame that is not there
}

// ---------------------------------------------------------------------------------------------
// summary.json

TEST(Json, EscapesStrings) {
  const std::string json = json_text({{"text", "say \"hi\"\\path\nnext\ttab\x01"}});
  EXPECT_EQ(json, "{\n  \"text\": \"say \\\"hi\\\"\\\\path\\nnext\\ttab\\u0001\"\n}");
}

TEST(Json, BytesThatAreNotUtf8AreReplaced) {
  // A scene path need not be UTF-8; the summary of a finished run must still be written.
  const std::string json = json_text({{"scene", "rock\xff.toml"}});
  EXPECT_EQ(json, "{\n  \"scene\": \"rock\xEF\xBF\xBD.toml\"\n}");
}

TEST(Json, IntegersAndDoubles) {
  const std::string json =
      json_text({{"steps", std::int64_t{1234567890123}}, {"n", 3}, {"whole", 2.0}, {"dt", 0.1}});
  EXPECT_EQ(json, "{\n  \"steps\": 1234567890123,\n  \"n\": 3,\n  \"whole\": 2.0,\n"
                  "  \"dt\": 0.1\n}");
}

TEST(Json, NonFiniteIsNull) {
  const std::string json = json_text({{"nan", std::numeric_limits<double>::quiet_NaN()},
                                      {"inf", -std::numeric_limits<double>::infinity()}});
  EXPECT_EQ(json, "{\n  \"nan\": null,\n  \"inf\": null\n}");
}

TEST(Json, DoublesRoundTrip) {
  const double value = 1.0 / 3.0;
  const std::string json = json_text({{"x", value}, {"big", 1e300}});
  const std::string prefix = "{\n  \"x\": ";
  ASSERT_EQ(json.rfind(prefix, 0), 0u);
  EXPECT_EQ(std::strtod(json.c_str() + prefix.size(), nullptr), value);
  EXPECT_NE(json.find("\"big\": 1e+300"), std::string::npos) << json;
  for (const double x : {0.1, 1e-300, 4.9e-324, std::numbers::pi, 6.02214076e23, -0.0, 1e21})
    EXPECT_EQ(Json::parse(json_text({{"x", x}})).at("x").get<double>(), x) << x;
}

TEST(Json, NestedValuesKeepTheirOrder) {
  const Json object = {
      {"ok", true},
      {"warnings", std::vector<std::string>{"a", "b"}},
      {"none", std::vector<std::string>{}},
      {"fracture", {{"total", 5}, {"empty", Json::object()}}},
  };
  EXPECT_EQ(json_text(object), "{\n"
                               "  \"ok\": true,\n"
                               "  \"warnings\": [\n"
                               "    \"a\",\n"
                               "    \"b\"\n"
                               "  ],\n"
                               "  \"none\": [],\n"
                               "  \"fracture\": {\n"
                               "    \"total\": 5,\n"
                               "    \"empty\": {}\n"
                               "  }\n"
                               "}");
}

TEST_F(OutputTest, WriteSummaryWritesJsonFile) {
  const Json summary = {{"scene", "blast"}, {"steps", 10}};
  write_summary(dir, summary);
  EXPECT_EQ(read_text(dir / "summary.json"), json_text(summary) + "\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"summary.json"});
}

// ---------------------------------------------------------------------------------------------
// Final state

FinalState sample_state() {
  FinalState s;
  s.time = 1.0 / 3.0;
  s.oversize = 0.05 + 1e-17;
  // -0.0, a subnormal and values with no float neighbour close by only survive as exact doubles.
  s.x = {{0.0, -0.0}, {0.1 + 1e-12, 4.9e-324}, {0.0, 1.0}, {std::numbers::pi, 6.02214076e23}};
  s.v = {{1e-300, -2.5}, {3.0, 4.0}, {-5.0, 1.0 / 7.0}, {7.0, -8.0}};
  s.triangles = {{0, 1, 2}, {1, 3, 2}};
  s.joint_nodes = {{1, 2, 2, 1}, {0, 3, 3, 0}};
  // Broken + handed + mode 2 + cohesive, and every bit of an int32 set.
  s.joint_flags = {8 | 128 | (2 << 4) | 64, -1};
  return s;
}

template <typename T, std::size_t N>
bool same_bits(const std::vector<std::array<T, N>>& a, const std::vector<std::array<T, N>>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

void expect_same_state(const FinalState& read, const FinalState& written) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(read.time), std::bit_cast<std::uint64_t>(written.time));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(read.oversize),
            std::bit_cast<std::uint64_t>(written.oversize));
  EXPECT_TRUE(same_bits(read.x, written.x));
  EXPECT_TRUE(same_bits(read.v, written.v));
  EXPECT_EQ(read.triangles, written.triangles);
  EXPECT_EQ(read.joint_nodes, written.joint_nodes);
  EXPECT_EQ(read.joint_flags, written.joint_flags);
}

// Rank and dimensions of dataset `path`, as h5py would report its shape.
std::vector<hsize_t> h5_shape(const fs::path& file, const char* path) {
  const hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(h5, 0) << file;
  const hid_t dataset = H5Dopen2(h5, path, H5P_DEFAULT);
  EXPECT_GE(dataset, 0) << path;
  const hid_t space = H5Dget_space(dataset);
  std::vector<hsize_t> dims(std::size_t(std::max(H5Sget_simple_extent_ndims(space), 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(dataset);
  H5Fclose(h5);
  return dims;
}

// Replaces (or, with rank 0, just removes) dataset `path` of `file` by an int32 one of `dims`.
void replace_h5_dataset(const fs::path& file, const char* path, std::vector<hsize_t> dims,
                        const std::vector<std::int32_t>& values) {
  const hid_t h5 = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(h5, 0) << file;
  ASSERT_GE(H5Ldelete(h5, path, H5P_DEFAULT), 0) << path;
  if (!dims.empty()) {
    const hid_t space = H5Screate_simple(int(dims.size()), dims.data(), nullptr);
    const hid_t dataset =
        H5Dcreate2(h5, path, H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(dataset, 0) << path;
    EXPECT_GE(H5Dwrite(dataset, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
    H5Dclose(dataset);
    H5Sclose(space);
  }
  H5Fclose(h5);
}

// The message of the runtime_error read_final_state(dir) throws; fails the test if none.
std::string read_state_error(const fs::path& dir) {
  try {
    read_final_state(dir);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected std::runtime_error";
  return {};
}

TEST_F(OutputTest, FinalStateRoundTripsExactly) {
  const FinalState state = sample_state();
  write_final_state(dir, state);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"state.h5"}); // no temporary left
  const fs::path file = dir / "state.h5";
  EXPECT_EQ(h5_shape(file, "/x"), (std::vector<hsize_t>{4, 2}));
  EXPECT_EQ(h5_shape(file, "/v"), (std::vector<hsize_t>{4, 2}));
  EXPECT_EQ(h5_shape(file, "/triangles"), (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(h5_shape(file, "/joint_nodes"), (std::vector<hsize_t>{2, 4}));
  EXPECT_EQ(h5_shape(file, "/joint_flags"), (std::vector<hsize_t>{2}));
  expect_same_state(read_final_state(dir), state);
}

TEST_F(OutputTest, FinalStateWithoutJointsRoundTrips) {
  FinalState state = sample_state();
  state.joint_nodes.clear();
  state.joint_flags.clear();
  write_final_state(dir, state);
  const fs::path file = dir / "state.h5";
  EXPECT_EQ(h5_shape(file, "/joint_nodes"), (std::vector<hsize_t>{0, 4}));
  EXPECT_EQ(h5_shape(file, "/joint_flags"), (std::vector<hsize_t>{0}));
  expect_same_state(read_final_state(dir), state);
}

TEST_F(OutputTest, FinalStateEmptyMeshRoundTrips) {
  const FinalState state;
  write_final_state(dir, state);
  EXPECT_EQ(h5_shape(dir / "state.h5", "/x"), (std::vector<hsize_t>{0, 2}));
  expect_same_state(read_final_state(dir), state);
}

TEST_F(OutputTest, FinalStateWriteRejectsInconsistentState) {
  FinalState short_v = sample_state();
  short_v.v.pop_back();
  EXPECT_THROW(write_final_state(dir, short_v), std::invalid_argument);
  FinalState short_flags = sample_state();
  short_flags.joint_flags.pop_back();
  EXPECT_THROW(write_final_state(dir, short_flags), std::invalid_argument);
  FinalState bad_node = sample_state();
  bad_node.joint_nodes[1][2] = 4;
  try {
    write_final_state(dir, bad_node);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("state.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/joint_nodes row 1 uses node 4"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(entries(dir).empty());
}

TEST_F(OutputTest, FinalStateMissingFileNamesFile) {
  const std::string error = read_state_error(dir);
  EXPECT_NE(error.find((dir / "state.h5").string()), std::string::npos) << error;
  EXPECT_NE(error.find("no such file"), std::string::npos) << error;
}

TEST_F(OutputTest, FinalStateNotHdf5NamesFile) {
  std::ofstream(dir / "state.h5") << "x,y\n0,0\n";
  const std::string error = read_state_error(dir);
  EXPECT_NE(error.find((dir / "state.h5").string()), std::string::npos) << error;
  EXPECT_NE(error.find("not an HDF5 file"), std::string::npos) << error;
}

TEST_F(OutputTest, FinalStateMissingDatasetNamesFileAndDataset) {
  write_final_state(dir, sample_state());
  replace_h5_dataset(dir / "state.h5", "/x", {}, {});
  const std::string error = read_state_error(dir);
  EXPECT_NE(error.find((dir / "state.h5").string()), std::string::npos) << error;
  EXPECT_NE(error.find("missing dataset /x"), std::string::npos) << error;
}

TEST_F(OutputTest, FinalStateWrongRankOrShapeIsReported) {
  write_final_state(dir, sample_state());
  const fs::path file = dir / "state.h5";
  replace_h5_dataset(file, "/triangles", {6}, {0, 1, 2, 1, 3, 2});
  std::string error = read_state_error(dir);
  EXPECT_NE(error.find(file.string()), std::string::npos) << error;
  EXPECT_NE(error.find("/triangles has rank 1, expected 2 (n x 3)"), std::string::npos) << error;

  replace_h5_dataset(file, "/triangles", {3, 2}, {0, 1, 2, 1, 3, 2});
  error = read_state_error(dir);
  EXPECT_NE(error.find("/triangles has shape 3 x 2, expected n x 3"), std::string::npos) << error;

  write_final_state(dir, sample_state());
  replace_h5_dataset(file, "/x", {4, 2}, {0, 0, 1, 0, 0, 1, 1, 1}); // integers, not positions
  error = read_state_error(dir);
  EXPECT_NE(error.find("/x is not floating-point data"), std::string::npos) << error;
}

TEST_F(OutputTest, FinalStateInconsistentFileIsReported) {
  write_final_state(dir, sample_state());
  const fs::path file = dir / "state.h5";
  replace_h5_dataset(file, "/triangles", {2, 3}, {0, 1, 2, 1, 7, 2});
  std::string error = read_state_error(dir);
  EXPECT_NE(error.find(file.string()), std::string::npos) << error;
  EXPECT_NE(error.find("/triangles row 1 uses node 7, expected 0..3"), std::string::npos) << error;

  write_final_state(dir, sample_state());
  replace_h5_dataset(file, "/joint_flags", {3}, {0, 0, 0});
  error = read_state_error(dir);
  EXPECT_NE(error.find("/joint_flags has 3 entries"), std::string::npos) << error;
}

TEST_F(OutputTest, FinalStateMissingAttributeIsReported) {
  write_final_state(dir, sample_state());
  const hid_t h5 = H5Fopen((dir / "state.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  EXPECT_GE(H5Adelete(h5, "oversize"), 0);
  H5Fclose(h5);
  const std::string error = read_state_error(dir);
  EXPECT_NE(error.find("missing attribute 'oversize'"), std::string::npos) << error;
}

} // namespace
} // namespace fdemcl
