// Results on disk (DESIGN.md "Outputs"): histories (HDF5 + CSV), frames (VTK .vtu + .pvd) and
// summary.json, and the final state (state.h5) that post-processing reads back. Every file is
// written to a temporary name in the same folder and renamed, so a crash never leaves a torn file.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace fdemcl {

// Writes `file` by calling `write(tmp)` on a temporary path beside it, then renames tmp to file.
// On an exception the temporary is removed and `file` keeps its previous content.
void write_atomically(const std::filesystem::path& file,
                      const std::function<void(const std::filesystem::path& tmp)>& write);

// Time series sampled at common times. Series names are HDF5 paths without the leading slash
// ("energy/kinetic", "monitor/A/vx", "borehole/0/pressure"); the CSV column is the name with '/'
// replaced by '_' ("monitor_A_vx").
struct Histories {
  std::vector<double> time;
  std::vector<std::pair<std::string, std::vector<double>>> series;

  // Adds a series and returns its index; its values are appended by the solver.
  std::size_t add(const std::string& name);
};

// Attributes stored on the HDF5 root (and as "# key: value" lines atop the CSV).
using Attributes = std::vector<std::pair<std::string, std::string>>;

// histories.h5 (datasets /time and one per series, in groups by path) and histories.csv.
void write_histories(const std::filesystem::path& dir, const Histories& histories,
                     const Attributes& attributes);

// One frame of the mesh for ParaView. Points are current positions (reference + displacement).
struct Frame {
  double time = 0.0;
  std::vector<std::array<double, 2>> points;
  std::vector<std::array<double, 2>> displacement, velocity; // per point
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<std::array<double, 3>> stress; // per triangle: sxx, syy, sxy (Cauchy, Pa)
  std::vector<std::int32_t> material;        // per triangle
  std::vector<std::int32_t> fragment;        // per triangle; may be empty
};

// Writes dir/frames/triangles_NNNN.vtu (NNNN = index, 4 digits or more).
void write_frame(const std::filesystem::path& dir, int index, const Frame& frame);

// One frame of the joint elements: each joint a quadrilateral a0, a1, b1, b0 at current
// positions (zero thickness until it opens), with per-joint cell data.
struct JointFrame {
  double time = 0.0;
  std::vector<std::array<double, 2>> points;  // 4 per joint: a0, a1, b1, b0 (current)
  std::vector<std::int32_t> state;            // 0 intact, 1 damaged/failed points, 2 broken
  std::vector<double> damage;                 // largest of the 3 points (0..1)
  std::vector<std::array<double, 2>> opening; // mean normal opening, mean slip (m)
  std::vector<std::int32_t> mode;             // 0 none, 1 tensile, 2 shear, 3 started failed
};

// Writes dir/frames/joints_NNNN.vtu (VTK_QUAD cells, double points, z = 0; cell data "state",
// "damage", "opening" (2 components: normal, slip), "mode"), atomically like write_frame.
void write_joint_frame(const std::filesystem::path& dir, int index, const JointFrame& frame);

// Writes dir/frames.pvd listing the given (time, file relative to dir) pairs.
void write_pvd(const std::filesystem::path& dir,
               const std::vector<std::pair<double, std::string>>& frames);

// Writes dir/frames.pvd where each time lists one or more files (relative to dir), e.g. the
// triangles and the joints of one frame: DataSets with that timestep and part = 0, 1, ...
// Callers passing braced lists should name the type: {0.0, {"a"}} also converts to a string.
void write_pvd(const std::filesystem::path& dir,
               const std::vector<std::pair<double, std::vector<std::string>>>& frames);

// A JSON value for summary.json: number, integer, string, bool, list of strings, or object.
struct JsonValue;
using JsonObject = std::vector<std::pair<std::string, JsonValue>>;
struct JsonValue {
  enum class Kind { number, integer, string, boolean, strings, object };
  Kind kind = Kind::number;
  double number = 0.0;
  std::int64_t integer = 0;
  std::string text;
  bool boolean = false;
  std::vector<std::string> strings;
  std::vector<std::pair<std::string, JsonValue>> object;

  JsonValue(double v) : kind(Kind::number), number(v) {}
  JsonValue(int v) : kind(Kind::integer), integer(v) {}
  JsonValue(std::int64_t v) : kind(Kind::integer), integer(v) {}
  JsonValue(const char* v) : kind(Kind::string), text(v) {}
  JsonValue(std::string v) : kind(Kind::string), text(std::move(v)) {}
  JsonValue(bool v) : kind(Kind::boolean), boolean(v) {}
  JsonValue(std::vector<std::string> v) : kind(Kind::strings), strings(std::move(v)) {}
  JsonValue(JsonObject v) : kind(Kind::object), object(std::move(v)) {}
};

// JSON text of an object (keys in the given order, strings escaped, non-finite numbers null).
std::string to_json(const JsonObject& object);

// Writes dir/summary.json.
void write_summary(const std::filesystem::path& dir, const JsonObject& summary);

// The state a run ends in, for post-processing (fdemcl fragments DIR): current node positions
// and velocities, the triangles, and the joints (nodes a0, a1, b0, b1 and their flags bits, see
// kernels/fdem_shared.h JOINT_*), plus the scalar attributes given.
struct FinalState {
  double time = 0.0;
  std::vector<std::array<double, 2>> x, v;
  std::vector<std::array<std::int32_t, 3>> triangles;
  std::vector<std::array<std::int32_t, 4>> joint_nodes;
  std::vector<std::int32_t> joint_flags;
  double oversize = 0.0; // the scene's oversize size for fragment statistics (m)
};

// Writes dir/state.h5 atomically: datasets /x (n x 2 double), /v (n x 2), /triangles (t x 3 int32),
// /joint_nodes (j x 4 int32), /joint_flags (j int32), attributes time and oversize (double)
// on the root. Empty joint arrays are written as zero-length datasets. Throws
// std::invalid_argument (and writes nothing) when v, joint_flags or a node index do not fit x.
void write_final_state(const std::filesystem::path& dir, const FinalState& state);

// Reads dir/state.h5; throws std::runtime_error naming the file and what is missing or malformed
// (wrong rank or shape, missing dataset or attribute, non-numeric data, sizes that disagree, node
// indices out of range) — callers turn it into exit code 2.
FinalState read_final_state(const std::filesystem::path& dir);

} // namespace fdemcl
