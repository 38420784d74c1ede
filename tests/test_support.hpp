// What the tests share: a scene written to a fresh temporary folder, a quiet run into a folder,
// histories.csv (DESIGN.md "Outputs") read back into named columns, and a structured mesh.
#pragma once

#include "mesh.hpp"
#include "scene.hpp"
#include "solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdemcl::testing {

inline std::map<std::string, std::vector<double>>
read_histories_csv(const std::filesystem::path& f) {
  std::ifstream in(f);
  if (!in) throw std::runtime_error("cannot read " + f.string());
  std::string line;
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    std::string cell;
    if (names.empty()) {
      while (std::getline(s, cell, ','))
        names.push_back(cell);
      continue;
    }
    for (std::size_t i = 0; std::getline(s, cell, ','); ++i)
      columns[names.at(i)].push_back(std::strtod(cell.c_str(), nullptr)); // strtod: denormals too
  }
  return columns;
}

// A folder fdemcl_<test>_<name> of the temporary directory, <test> the running test's suite and
// name: ctest runs tests at once, each in its own process, and a run's output folder takes one
// run at a time, so two tests must never share one.
inline std::filesystem::path test_folder(const std::string& name) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string id = test ? std::string(test->test_suite_name()) + "." + test->name() : "none";
  std::replace(id.begin(), id.end(), '/', '_');
  return std::filesystem::temp_directory_path() / ("fdemcl_" + id + "_" + name);
}

// The whole of `file` (empty when it cannot be read).
inline std::string read_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Every file under `dir`, by its path relative to `dir`, with its bytes: what a test compares to
// show that a folder was left untouched.
inline std::map<std::string, std::string> folder_contents(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      files[std::filesystem::relative(e.path(), dir).string()] = read_file(e.path());
  return files;
}

// `text` with the first `from` replaced by `to`; `from` must occur (else the test would check
// nothing).
inline std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "the scene has no \"" << from << "\" to replace";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Writes `text` to `file`, failing the test when it cannot.
inline void write_file(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << "cannot write " << file;
}

// Writes `toml` as scene.toml in a fresh test_folder(name).
inline std::filesystem::path write_scene(const std::string& name, const std::string& toml) {
  const auto dir = test_folder(name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "scene.toml") << toml;
  return dir / "scene.toml";
}

// Runs `scene` without progress output, its results into `out`.
inline RunResult run_quietly(const Scene& scene, const std::filesystem::path& out,
                             bool separate_kernels = false) {
  RunOptions options;
  options.out_dir = out;
  options.quiet = true;
  options.separate_kernels = separate_kernels; // as `run --separate-kernels`
  return run_scene(scene, options);
}

// The CLI tests' bar: 20 m x 1 m of size-1 structured triangles (bar.geo, copied beside the
// scene: 42 nodes, 40 triangles), a 1 kHz P-wave half sine in through a viscous end, 10 steps
// to 1 ms.
inline std::string small_bar_scene(const std::string& name) {
  return "[run]\nname = \"" + name + "\"\n" + R"(end_time = 1e-3

[mesh]
file = "bar.geo"
size = 1.0
parameters = { L = 20.0, W = 1.0 }

[[material]]
region = "rock"
density = 2650.0
young = 20.008e9
poisson = 0.25

[[boundary]]
curve = "left"
type = "viscous"
wave = { kind = "P", shape = "half_sine", frequency = 1000.0, amplitude = 1.0 }

[[boundary]]
curve = "right"
type = "viscous"

[[monitor]]
name = "A"
point = [10.0, 0.5]

[output]
history_interval = 1.0e-5
frame_interval = 0.0
)";
}

// A persistent [[joint_set]] over the region "rock": joints at `angle` degrees, `spacing` apart,
// one through `origin`, with the linear law kn = 1e10 Pa/m, ks = 5e9 Pa/m.
inline JointSet persistent_joint_set(double angle, double spacing, std::array<double, 2> origin) {
  JointSet j;
  j.region = "rock";
  j.angle = angle;
  j.spacing = spacing;
  j.origin = origin;
  j.params.kn = 1.0e10;
  j.params.ks = 5.0e9;
  return j;
}

// The small blast scenes' rock on the mesh `geo` (a .geo of tests/data with parameters size_hole,
// R0 and burden): the throw_blast granite with a linear joint on every interior edge, a soft
// contact and viscous boundaries on "left", "right" and "bottom" (the free face "top" is free).
// The [mesh], [[material]], [contact] and [[boundary]] tables.
inline std::string small_blast_rock(const std::string& geo) {
  return "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/tests/data/" + geo + R"("
size = 0.15
parameters = { size_hole = 0.08, R0 = 0.05, burden = 1.0 }
[[material]]
region = "rock"
density = 2700.0
young = 50.0e9
poisson = 0.25
fracture = "linear"
kn = 6.0e9
ks = 6.0e9
tensile_strength = 5.0e6
cohesion = 15.0e6
friction_angle = 35.0
residual_friction_angle = 30.0
[contact]
penalty = 1.0e8
friction = 0.5
[[boundary]]
curve = "left"
type = "viscous"
[[boundary]]
curve = "right"
type = "viscous"
[[boundary]]
curve = "bottom"
type = "viscous"
)";
}

// A structured mesh of nx x ny squares of side h, each cut into two counter-clockwise
// triangles; region_of(column) gives each column's region. Curves "bottom", "right", "top",
// "left" and "row<j>" (the horizontal grid line j).
inline Mesh grid_mesh(int nx, int ny, double h, std::vector<std::string> regions,
                      const std::function<int(int)>& region_of) {
  Mesh m;
  const auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      m.nodes.push_back({i * h, j * h});
  m.triangles.reserve(2 * nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      m.triangle_region.insert(m.triangle_region.end(), 2, region_of(i));
    }
  m.regions = std::move(regions);
  for (int i = 0; i < nx; ++i) {
    m.curves["bottom"].push_back({id(i, 0), id(i + 1, 0)});
    m.curves["top"].push_back({id(i + 1, ny), id(i, ny)});
  }
  for (int j = 0; j < ny; ++j) {
    m.curves["right"].push_back({id(nx, j), id(nx, j + 1)});
    m.curves["left"].push_back({id(0, j + 1), id(0, j)});
  }
  for (int j = 1; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      m.curves["row" + std::to_string(j)].push_back({id(i, j), id(i + 1, j)});
  return m;
}

} // namespace fdemcl::testing
