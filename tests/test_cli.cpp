// The fdemcl command as a user meets it: the real binary run on small scenes written into a fresh
// folder, checking the exit code (0 success, 2 bad input; DESIGN.md "Command line") and that
// every bad-input message names the scene file, the dotted key and what was expected
// (DESIGN.md "Scene file").
#include "json.hpp"
#include "temp_folder.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fdemcl::testing::read_file;
using fdemcl::testing::write_file;

// A 20 m x 1 m bar of 40 triangles, 10 steps to 1 ms (test_support.hpp small_bar_scene).
const std::string valid_scene = fdemcl::testing::small_bar_scene("cli");

constexpr int nodes = 42, triangles = 40;

struct Result {
  int code = -1;      // exit code; -1 when the process did not exit normally
  std::string output; // stdout and stderr together
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

using fdemcl::testing::edit;
using fdemcl::testing::entries;

class CliTest : public fdemcl::testing::TempFolderTest {
protected:
  void SetUp() override {
    TempFolderTest::SetUp();
    fs::copy_file(fs::path(FDEMCL_SOURCE_DIR) / "cases/bar_wave/bar.geo", dir / "bar.geo");
    if (!std::getenv("POCL_CACHE_DIR")) {
      const auto cache = fs::temp_directory_path() / "fdemcl_test_cli_pocl_cache";
      fs::create_directories(cache);
      ::setenv("POCL_CACHE_DIR", cache.c_str(), 1);
    }
  }

  // Writes `text` as scene.toml in the test's folder and returns its absolute path.
  fs::path scene(const std::string& text, const std::string& name = "scene.toml") {
    const fs::path file = dir / name;
    write_file(file, text);
    return file;
  }

  // Runs fdemcl with `args` from the test's folder (so any default output lands there).
  Result fdemcl(const std::vector<std::string>& args) {
    std::string command = "cd " + quote(dir.string()) + " && " + quote(FDEMCL_BINARY);
    for (const auto& a : args) {
      command += ' ';
      command += quote(a);
    }
    command += " 2>&1";
    Result r;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) {
      ADD_FAILURE() << "popen failed: " << command;
      return r;
    }
    std::array<char, 4096> buffer;
    std::size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
      r.output.append(buffer.data(), n);
    const int status = ::pclose(pipe);
    if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
    return r;
  }

  // A bad-input run: exit code 2 and a message holding the scene file, the key and `expected`.
  void expect_bad_input(const Result& r, const fs::path& file, const std::string& key,
                        const std::string& expected) {
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(file.string()), std::string::npos)
        << "the message does not name the scene file " << file << ":\n"
        << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos)
        << "the message does not name the key " << key << ":\n"
        << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos)
        << "the message does not say \"" << expected << "\":\n"
        << r.output;
  }
};

TEST_F(CliTest, UnknownKey) {
  const auto file = scene(edit(valid_scene, "name = \"cli\"\n", "name = \"cli\"\nnmae = \"x\"\n"));
  expect_bad_input(fdemcl({"run", file.string()}), file, "run.nmae", "unknown key");
}

TEST_F(CliTest, WrongType) {
  const auto file = scene(edit(valid_scene, "end_time = 1e-3", "end_time = \"long\""));
  expect_bad_input(fdemcl({"run", file.string()}), file, "run.end_time", "expected a number");
}

TEST_F(CliTest, MissingRequiredKey) {
  const auto file = scene(edit(valid_scene, "end_time = 1e-3\n", ""));
  expect_bad_input(fdemcl({"run", file.string()}), file, "run.end_time", "missing");
}

TEST_F(CliTest, RegionNotInMesh) {
  const auto file = scene(edit(valid_scene, "region = \"rock\"", "region = \"granite\""));
  const Result r = fdemcl({"run", file.string()});
  expect_bad_input(r, file, "material.0.region", "physical surface");
  EXPECT_NE(r.output.find("granite"), std::string::npos) << r.output;
}

TEST_F(CliTest, CurveNotInMesh) {
  const auto file = scene(edit(valid_scene, "curve = \"left\"", "curve = \"nowhere\""));
  const Result r = fdemcl({"run", file.string()});
  expect_bad_input(r, file, "boundary.0.curve", "physical curve");
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;
}

TEST_F(CliTest, NegativeDensity) {
  const auto file = scene(edit(valid_scene, "density = 2650.0", "density = -2650.0"));
  expect_bad_input(fdemcl({"run", file.string()}), file, "material.0.density", "> 0");
}

TEST_F(CliTest, PoissonRatioOutOfRange) {
  for (const std::string nu : {"0.5", "0.7"}) {
    SCOPED_TRACE("poisson = " + nu);
    const auto file = scene(edit(valid_scene, "poisson = 0.25", "poisson = " + nu));
    expect_bad_input(fdemcl({"run", file.string()}), file, "material.0.poisson", "(-1, 0.5)");
  }
}

// dt = 2e-4 s is above the stable step (1.26e-4 s); forced, it runs the 0.5 ms pulse in 2.5 steps
// (a warning).
TEST_F(CliTest, DtAboveStableStep) {
  const auto file = scene(edit(valid_scene, "end_time = 1e-3\n", "end_time = 1e-3\ndt = 2e-4\n"));
  expect_bad_input(fdemcl({"run", file.string(), "--out", (dir / "out").string()}), file, "run.dt",
                   "stable step");
  const Result forced =
      fdemcl({"run", file.string(), "--force-dt", "--quiet", "--out", (dir / "out").string()});
  EXPECT_EQ(forced.code, 0) << forced.output;
}

TEST_F(CliTest, MissingGeometryFile) {
  const auto file = scene(edit(valid_scene, "file = \"bar.geo\"", "file = \"missing.geo\""));
  const Result r = fdemcl({"run", file.string()});
  expect_bad_input(r, file, "mesh.file", "not found");
  EXPECT_NE(r.output.find("missing.geo"), std::string::npos) << r.output;
}

TEST_F(CliTest, UnreadableMesh) {
  write_file(dir / "garbage.msh", "this is not a mesh\n1 2 3\n");
  write_file(dir / "broken.geo", "Point(1) = {0, 0, 0;\nLine(1) = {1, 2\n");
  for (const std::string mesh : {"garbage.msh", "broken.geo"}) {
    SCOPED_TRACE(mesh);
    const auto file = scene(edit(valid_scene, "file = \"bar.geo\"", "file = \"" + mesh + "\""));
    const Result r = fdemcl({"run", file.string()});
    expect_bad_input(r, file, "mesh.file", "cannot read");
    EXPECT_NE(r.output.find(mesh), std::string::npos) << r.output;
  }
}

TEST_F(CliTest, UnknownDeviceOnCommandLine) {
  const auto file = scene(valid_scene);
  const Result r = fdemcl({"run", file.string(), "--device", "nosuchdevice"});
  expect_bad_input(r, file, "run.device", "nosuchdevice");
  EXPECT_NE(r.output.find("devices seen"), std::string::npos) << r.output;
}

TEST_F(CliTest, UnknownDeviceInScene) {
  const auto file =
      scene(edit(valid_scene, "end_time = 1e-3\n", "end_time = 1e-3\ndevice = \"nosuchdevice\"\n"));
  const Result r = fdemcl({"run", file.string()});
  expect_bad_input(r, file, "run.device", "nosuchdevice");
  EXPECT_NE(r.output.find("devices seen"), std::string::npos) << r.output;
}

TEST_F(CliTest, MonitorOutsideMesh) {
  const auto file = scene(edit(valid_scene, "point = [10.0, 0.5]", "point = [50.0, 0.5]"));
  expect_bad_input(fdemcl({"run", file.string()}), file, "monitor.0.point", "outside the mesh");
}

TEST_F(CliTest, BadSetOverride) {
  const auto file = scene(valid_scene);
  const Result no_value = fdemcl({"run", file.string(), "--set", "novalue"});
  EXPECT_EQ(no_value.code, 2) << no_value.output;
  EXPECT_NE(no_value.output.find("novalue"), std::string::npos) << no_value.output;
  EXPECT_NE(no_value.output.find("KEY=VALUE"), std::string::npos) << no_value.output;

  // An override is validated like the same value written in the file.
  expect_bad_input(fdemcl({"run", file.string(), "--set", "run.end_time=long"}), file,
                   "run.end_time", "expected a number");
  expect_bad_input(fdemcl({"run", file.string(), "--set", "run.nmae=x"}), file, "run.nmae",
                   "unknown key");
}

TEST_F(CliTest, BadCommandLine) {
  const auto file = scene(valid_scene);
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"run", file.string(), "--bogus"},
                                             {"run"},
                                             {},
                                             {"nosuchcommand"},
                                             {"run", file.string(), "--precision", "quad"}}) {
    std::string line;
    for (const auto& a : args)
      line += " " + a;
    SCOPED_TRACE("fdemcl" + line);
    const Result r = fdemcl(args);
    EXPECT_EQ(r.code, 2) << r.output;
  }
}

TEST_F(CliTest, MissingSceneFile) {
  const fs::path file = dir / "no_such_scene.toml";
  const Result r = fdemcl({"run", file.string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(file.string()), std::string::npos) << r.output;
}

// A failed run must not touch what is already in the output folder, nor leave temporary files
// or a default results/ folder behind: bad input is found before anything is written.
TEST_F(CliTest, BadInputLosesNothingAlreadyWritten) {
  const fs::path out = dir / "out";
  fs::create_directories(out);
  const std::string known = "{\"scene\": \"an earlier run\", \"steps\": 12345}\n";
  write_file(out / "summary.json", known);
  struct Case {
    std::string what, from, to;
  };
  for (const Case& c :
       {Case{"unknown key", "name = \"cli\"\n", "name = \"cli\"\nnmae = \"x\"\n"},
        Case{"dt above the stable step", "end_time = 1e-3\n", "end_time = 1e-3\ndt = 1.0\n"},
        Case{"monitor outside the mesh", "point = [10.0, 0.5]", "point = [50.0, 0.5]"},
        Case{"unknown device", "end_time = 1e-3\n",
             "end_time = 1e-3\ndevice = \"nosuchdevice\"\n"}}) {
    SCOPED_TRACE(c.what);
    const auto file = scene(edit(valid_scene, c.from, c.to));
    const Result r = fdemcl({"run", file.string(), "--out", out.string()});
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_EQ(read_file(out / "summary.json"), known);
    EXPECT_EQ(entries(out), std::vector<std::string>{"summary.json"});
    for (const auto& name : entries(out))
      EXPECT_NE(name.front(), '.') << name;
    EXPECT_FALSE(fs::exists(dir / "results")) << "a bad run created results/";
  }
}

TEST_F(CliTest, ValidSceneRuns) {
  const auto file = scene(valid_scene);
  const fs::path out = dir / "out";
  const Result r = fdemcl({"run", file.string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* name : {"summary.json", "histories.h5", "histories.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(out / name)) << name;
    if (fs::is_regular_file(out / name)) {
      EXPECT_GT(fs::file_size(out / name), 0u) << name;
    }
  }
  for (const auto& name : entries(out)) // the folder's lock stays: it is no temporary
    if (name != ".fdemcl.lock") {
      EXPECT_NE(name.front(), '.') << "temporary file " << name;
    }
  const std::string summary = read_file(out / "summary.json");
  EXPECT_NE(summary.find("\"triangles\": " + std::to_string(triangles)), std::string::npos)
      << summary;
  EXPECT_NE(read_file(out / "histories.csv").find("monitor_A_vx"), std::string::npos);
}

// A uniform initial stress at a free face (issue 14, the fuzz test's reproducer): the 1 m square
// held at its base with sxx = -1 MPa, released at its left and right faces, turns the strain
// energy stored by the prestress into motion. That energy is the initial energy of the balance
// (physics.md 2.4, 5.3), so the run completes (it stopped with "the energy ran away", exit 1) and
// its balance closes within 1 % of the energy put in (summary.json warns above 5 %).
TEST_F(CliTest, UniformInitialStressAtAFreeFaceRuns) {
  const auto file = scene(R"([run]
name = "prestress"
end_time = 1.0e-3

[mesh]
file = ")" FDEMCL_SOURCE_DIR R"(/tests/data/square.geo"
size = 0.25

[[material]]
region = "rock"
density = 2700.0
young = 50.0e9
poisson = 0.25

[[boundary]]
curve = "bottom"
type = "fixed"

[initial_stress]
type = "uniform"
sxx = -1.0e6

[output]
history_interval = 1.0e-5
frame_interval = 0.0
)");
  const fs::path out = dir / "out";
  const Result r = fdemcl({"run", file.string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = fdemcl::Json::parse(read_file(out / "summary.json"));
  const double relative = summary.at("energy_balance_error_relative").get<double>();
  std::printf("energy balance error %.4g J/m, %.3g of the energy put in\n",
              summary.at("energy_balance_error").get<double>(), relative);
  EXPECT_EQ(summary.at("status").get<std::string>(), "completed");
  EXPECT_LT(std::abs(relative), 0.01);
  EXPECT_TRUE(summary.at("warnings").empty()) << summary.at("warnings").dump();
}

TEST_F(CliTest, InfoDescribesTheScene) {
  const auto file = scene(valid_scene);
  const Result r = fdemcl({"info", file.string()});
  ASSERT_EQ(r.code, 0) << r.output;
  for (const std::string& text :
       {std::to_string(nodes) + " nodes", std::to_string(triangles) + " triangles",
        std::string("stable dt"), std::string("set by"), std::string("compute_triangle_forces"),
        std::string("integrate_nodes"),
        // the bar's unit cells split by a diagonal: right isosceles triangles 1 / sqrt 2 high, half
        // their hypotenuse
        std::string("thinnest triangle: 0.7071 m high, 0.50 of its longest side")})
    EXPECT_NE(r.output.find(text), std::string::npos) << "no \"" << text << "\":\n" << r.output;
}

TEST_F(CliTest, InfoRejectsBadScene) {
  const auto file = scene(edit(valid_scene, "poisson = 0.25", "poisson = 0.7"));
  expect_bad_input(fdemcl({"info", file.string()}), file, "material.0.poisson", "(-1, 0.5)");
}

// A modulus so large that no step is stable: refused before the run (it used to run with
// dt = 0, advance no time and exit 0), by run and by info.
TEST_F(CliTest, InfiniteStiffnessHasNoStableStep) {
  const auto file = scene(edit(valid_scene, "young = 20.008e9", "young = 1e308"));
  for (const char* command : {"run", "info"})
    expect_bad_input(fdemcl({command, file.string()}), file, "run.dt", "not finite");
}

// end_time / dt beyond any run's reach (it used to overflow the step count, do one step and
// report "completed").
TEST_F(CliTest, StepCountBeyondReach) {
  const auto file = scene(edit(valid_scene, "end_time = 1e-3", "end_time = 1e15"));
  expect_bad_input(fdemcl({"run", file.string()}), file, "run.end_time", "steps, more than");
}

// A subnormal dt is refused naming run.dt even when end_time makes few steps of it (1e-318 s
// at 1e-320 s is 100 steps, each losing digits).
TEST_F(CliTest, SubnormalDtIsRefused) {
  const auto file =
      scene(edit(valid_scene, "end_time = 1e-3\n", "end_time = 1e-318\ndt = 1e-320\n"));
  expect_bad_input(fdemcl({"run", file.string()}), file, "run.dt",
                   "below the smallest normal number");
}

// --out naming a file, not a folder: bad input (exit 2), and the file is left as it was.
TEST_F(CliTest, OutputFolderThatIsAFile) {
  const auto file = scene(valid_scene);
  write_file(dir / "taken", "keep me");
  const Result r = fdemcl({"run", file.string(), "--out", (dir / "taken").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  EXPECT_EQ(read_file(dir / "taken"), "keep me");
}

// Two conditions of one type on one curve would both act: refused, naming the second.
TEST_F(CliTest, DuplicateBoundaryOnOneCurve) {
  const auto file = scene(valid_scene + R"(
[[boundary]]
curve = "right"
type = "viscous"
)");
  expect_bad_input(fdemcl({"run", file.string()}), file, "boundary.2.curve",
                   "already has a condition of this type (boundary.1.curve)");
}

// A work-group size that is not a number: a message naming the variable, exit 2.
TEST_F(CliTest, BadWorkGroupVariable) {
  const auto file = scene(valid_scene);
  ::setenv("FDEMCL_WORK_GROUP", "abc", 1);
  const Result r = fdemcl({"run", file.string()});
  ::unsetenv("FDEMCL_WORK_GROUP");
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("FDEMCL_WORK_GROUP: expected a work-group size"), std::string::npos)
      << r.output;
}

// The other variables are checked before the run starts, as bad input naming the variable: a
// kernel folder that is not there used to fail at the kernel build (exit 1), a build-log switch
// other than 1 was ignored.
TEST_F(CliTest, BadKernelVariables) {
  const auto file = scene(valid_scene);
  struct Case {
    const char *name, *value, *expect;
  };
  for (const Case& c : {Case{"FDEMCL_KERNEL_DIR", "/no/such/folder",
                             "FDEMCL_KERNEL_DIR: expected a folder of kernel sources"},
                        Case{"FDEMCL_BUILD_LOG", "yes", "FDEMCL_BUILD_LOG: expected 1"}}) {
    ::setenv(c.name, c.value, 1);
    const Result r = fdemcl({"run", file.string(), "--out", (dir / "out").string()});
    ::unsetenv(c.name);
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.name << ": the run wrote its folder";
  }
}

// gmsh's errors while it meshes are thrown where no caller can catch them (they used to abort
// the process, exit 134): reported as bad input naming mesh.file and gmsh's reason.
TEST_F(CliTest, GmshMeshingErrorIsBadInput) {
  write_file(dir / "negative.geo", R"(Point(1) = {0, 0, 0, -1};
Point(2) = {1, 0, 0, -1};
Point(3) = {0, 1, 0, -1};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 1};
Curve Loop(1) = {1, 2, 3};
Plane Surface(1) = {1};
Physical Surface("rock") = {1};
)");
  const auto file = scene(
      edit(edit(valid_scene, "file = \"bar.geo\"", "file = \"negative.geo\""), "size = 1.0\n", ""));
  expect_bad_input(fdemcl({"info", file.string()}), file, "mesh.file", "gmsh cannot mesh");
}

// A mesh far beyond memory is refused before meshing (it used to mesh for minutes, then abort
// on std::bad_alloc), as is a geometry of infinite extent.
TEST_F(CliTest, MeshBeyondMemoryIsRefused) {
  const auto tiny = scene(edit(valid_scene, "size = 1.0", "size = 1e-4"), "tiny.toml");
  expect_bad_input(fdemcl({"info", tiny.string()}), tiny, "mesh.size",
                   "more than mesh.max_triangles = ");
  expect_bad_input(fdemcl({"info", tiny.string()}), tiny, "mesh.size",
                   "(the default: this machine's");
  const auto wide = scene(edit(valid_scene, "W = 1.0", "W = 1e308"), "wide.toml");
  expect_bad_input(fdemcl({"info", wide.string()}), wide, "mesh.parameters", "not a finite");
}

// A status interval so long that the device's buffer of its samples overflowed (exit 1, "a
// buffer of 17592185126912 MiB") is bad input, as info already said nothing of it.
TEST_F(CliTest, StatusIntervalBeyondTheBufferIsRefused) {
  const auto file = scene(
      edit(valid_scene, "end_time = 1e-3\n", "end_time = 1e-3\nstatus_interval = 2147483647\n"));
  expect_bad_input(fdemcl({"run", file.string(), "--out", (dir / "out").string()}), file,
                   "run.status_interval", "expected an integer in [1, 1000000]");
}

// mesh.max_triangles bounds the mesh: the 20 m2 bar at size 1 m is estimated at 46 triangles
// from its area before meshing, and has 40; a limit below the estimate is refused before gmsh
// meshes, naming mesh.size, and without mesh.size (no estimate) the count after meshing is
// refused, naming the limit; 50 runs.
TEST_F(CliTest, MeshAboveMaxTrianglesIsRefused) {
  const auto estimated = scene(
      edit(valid_scene, "size = 1.0\n", "size = 1.0\nmax_triangles = 30\n"), "estimated.toml");
  expect_bad_input(fdemcl({"info", estimated.string()}), estimated, "mesh.size",
                   "up to about 46 triangles, more than mesh.max_triangles = 30");
  const auto counted =
      scene(edit(valid_scene, "size = 1.0\n", "max_triangles = 10\n"), "counted.toml");
  expect_bad_input(fdemcl({"info", counted.string()}), counted, "mesh.max_triangles",
                   "more than mesh.max_triangles = 10");
  const auto fits =
      scene(edit(valid_scene, "size = 1.0\n", "size = 1.0\nmax_triangles = 50\n"), "fits.toml");
  const Result r = fdemcl({"info", fits.string()});
  EXPECT_EQ(r.code, 0) << r.output;
}

// A load pulse shorter than the time step would be missed (a soft rock's dt of 0.2 s against a
// 0.5 ms half sine): refused, naming the load, even with --force-dt.
TEST_F(CliTest, LoadPulseShorterThanTheStep) {
  const auto file = scene(edit(valid_scene, "young = 20.008e9", "young = 1e3"));
  expect_bad_input(fdemcl({"run", file.string()}), file, "boundary.0.wave",
                   "less than the time step");
  expect_bad_input(fdemcl({"run", file.string(), "--force-dt"}), file, "boundary.0.wave",
                   "less than the time step");
}

// A pulse of fewer than 4 steps is distorted by the step (issue 14): the 0.25 ms half sine in
// 2.5 steps of 1.0e-4 s is refused naming the load, `info` warns, and with --force-dt the run
// goes on and summary.json's warnings say so.
TEST_F(CliTest, LoadPulseOfFewStepsNeedsForceDt) {
  const auto file = scene(edit(valid_scene, "frequency = 1000.0", "frequency = 2000.0"));
  expect_bad_input(fdemcl({"run", file.string()}), file, "boundary.0.wave", "fewer than 4");
  const Result info = fdemcl({"info", file.string()});
  EXPECT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("WARNING: boundary.0.wave: the half sine lasts"), std::string::npos)
      << info.output;
  const fs::path out = dir / "out";
  const Result forced =
      fdemcl({"run", file.string(), "--force-dt", "--quiet", "--out", out.string()});
  ASSERT_EQ(forced.code, 0) << forced.output;
  const std::string summary = read_file(out / "summary.json");
  EXPECT_NE(summary.find("boundary.0.wave: the half sine lasts"), std::string::npos) << summary;
}

// Two runs into one folder at once would mix their outputs: the second is refused while the
// first holds the folder (here the test holds its lock), and runs once it is released.
TEST_F(CliTest, OutputFolderInUseByAnotherRun) {
  const auto file = scene(valid_scene);
  fs::create_directories(dir / "out");
  const int held = ::open((dir / "out" / ".fdemcl.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(held, 0);
  ASSERT_EQ(::flock(held, LOCK_EX | LOCK_NB), 0);
  const Result r = fdemcl({"run", file.string(), "--quiet", "--out", (dir / "out").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("in use by another run"), std::string::npos) << r.output;
  ::close(held);
  EXPECT_EQ(fdemcl({"run", file.string(), "--quiet", "--out", (dir / "out").string()}).code, 0);
}

// A rerun into a folder starts from a clean one: the frames of a previous run that wrote them
// do not stay beside the outputs of one that writes none.
TEST_F(CliTest, RerunLeavesOnlyItsOwnOutputs) {
  const auto out = (dir / "out").string();
  const auto framed =
      scene(edit(valid_scene, "frame_interval = 0.0", "frame_interval = 5e-4"), "framed.toml");
  ASSERT_EQ(fdemcl({"run", framed.string(), "--quiet", "--out", out}).code, 0);
  ASSERT_TRUE(fs::exists(dir / "out" / "frames.pvd"));
  ASSERT_FALSE(fs::is_empty(dir / "out" / "frames"));
  ASSERT_EQ(fdemcl({"run", scene(valid_scene).string(), "--quiet", "--out", out}).code, 0);
  EXPECT_FALSE(fs::exists(dir / "out" / "frames.pvd"));
  EXPECT_TRUE(!fs::exists(dir / "out" / "frames") || fs::is_empty(dir / "out" / "frames"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
}

// Issue 14's reproducers of aborts, wrong successes and bare messages, on the cases they were
// found with: each now ends with exit 2 and a message that names the scene, what is wrong and
// what to change, and leaves the earlier results in the output folder byte for byte. (The
// output-folder reproducers are in test_output_folder.cpp, the restart ones in
// test_checkpoint.cpp.)
TEST_F(CliTest, Issue14ReproducersEndWithAMessageAndLeaveEarlierResults) {
  const fs::path out = dir / "out";
  ASSERT_EQ(fdemcl({"run", scene(valid_scene).string(), "--out", out.string(), "--quiet"}).code, 0);
  const auto before = fdemcl::testing::folder_contents(out);
  const fs::path cases = fs::path(FDEMCL_SOURCE_DIR) / "cases";
  const std::string throw_blast = (cases / "throw_blast/scene.toml").string();
  const std::string bar_wave = (cases / "bar_wave/scene.toml").string();
  write_file(dir / "taken", "keep me");
  // in a scene file: as a --set it would pass the system's limit on one argument (128 KiB)
  const std::string long_name = scene(edit(valid_scene, "file = \"bar.geo\"",
                                           "file = \"" + std::string(200000, 'a') + ".geo\""),
                                      "long_name.toml")
                                    .string();
  struct Case {
    std::string what;
    std::vector<std::string> args; // after "run"
    std::string expect;            // in the message, beside the scene's name
    const char* environment = nullptr;
  };
  const std::vector<Case> all{
      {"gmsh error (was: abort, exit 134)",
       {throw_blast, "--set", "mesh.parameters.size_hole=-1"},
       "mesh.file: gmsh cannot mesh"},
      {"gmsh error at a subnormal size (was: abort)",
       {throw_blast, "--set", "mesh.parameters.size_hole=1e-320"},
       "mesh.file: gmsh cannot mesh"},
      {"infinite geometry (was: std::bad_alloc, abort)",
       {bar_wave, "--set", "mesh.parameters.W=1e308"},
       "mesh.parameters"},
      {"a parameter no .geo can name (gmsh would fail to parse its assignment)",
       {bar_wave, "--set", "mesh.parameters.W-2=1"},
       "mesh.parameters.W-2: expected a .geo variable name"},
      {"mesh beyond memory (was: std::bad_alloc, abort)",
       {bar_wave, "--set", "mesh.size=1e-6"},
       "mesh.size: 1e-06 m would mesh"},
      {"mesh for minutes (was: no word)", {bar_wave, "--set", "mesh.size=1e-4"}, "mesh.size:"},
      {"step count overflow (was: one step, \"completed\")",
       {bar_wave, "--set", "run.end_time=1e15"},
       "run.end_time: end_time / dt"},
      {"dt = 0 (was: NaN energy balance, exit 0)",
       {bar_wave, "--set", "material.0.young=1e308"},
       "run.dt"},
      {"pulse shorter than dt (was: skipped silently)",
       {bar_wave, "--set", "material.0.young=1e3"},
       "boundary.0.wave: the half sine lasts"},
      {"FDEMCL_WORK_GROUP=abc (was: \"error: stoul\", exit 1)",
       {bar_wave},
       "FDEMCL_WORK_GROUP: expected a work-group size",
       "abc"},
      {"200,000-character mesh.file (was: exit 1 without the key)", {long_name}, "mesh.file"},
      {"duplicate boundaries (was: stacked silently)",
       {bar_wave, "--set", "boundary.1.curve=\"left\""},
       "already has a condition of this type"},
  };
  for (const Case& c : all) {
    SCOPED_TRACE(c.what);
    std::vector<std::string> args{"run"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    args.insert(args.end(), {"--out", out.string(), "--quiet"});
    if (c.environment) ::setenv("FDEMCL_WORK_GROUP", c.environment, 1);
    const Result r = fdemcl(args);
    if (c.environment) ::unsetenv("FDEMCL_WORK_GROUP");
    EXPECT_EQ(r.code, 2) << r.output.substr(0, 2000);
    if (!c.environment) {
      EXPECT_NE(r.output.find(c.args[0]), std::string::npos) << r.output.substr(0, 2000);
    }
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output.substr(0, 2000);
    EXPECT_EQ(fdemcl::testing::folder_contents(out), before);
    EXPECT_FALSE(fs::exists(dir / "out.partial")) << "a refused run left a working folder";
  }
  // --out naming a regular file (was: exit 1)
  const Result file_out = fdemcl({"run", bar_wave, "--out", (dir / "taken").string()});
  EXPECT_EQ(file_out.code, 2) << file_out.output;
  EXPECT_EQ(read_file(dir / "taken"), "keep me");
}

// A borehole's center and radius must describe its meshed hole (they set the gas's volume, the
// explosive's pressure and where the front starts): throw_blast's hole is R0 = 0.05 m about the
// origin, and a radius of 0.2 m or a center 3 m away is refused naming the key.
TEST_F(CliTest, BoreholeThatIsNotTheMeshedHoleIsRefused) {
  const std::string throw_blast = fs::path(FDEMCL_SOURCE_DIR) / "cases/throw_blast/scene.toml";
  const Result radius = fdemcl({"info", throw_blast, "--set", "borehole.0.radius=0.2"});
  expect_bad_input(radius, throw_blast, "borehole.0.radius", "to 0.05 m from the center");
  const Result center = fdemcl({"info", throw_blast, "--set", "borehole.0.center=[3.0, 0.0]"});
  expect_bad_input(center, throw_blast, "borehole.0.center", "not on a circle about it");
}

} // namespace
