// Frames for ParaView (DESIGN.md "Outputs"): the mesh and the joints at a time, as .vtu files,
// and the .pvd collection that lists them. Each file is written atomically.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace fdemcl {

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
  std::vector<std::int32_t> origin;           // 0 intact rock, 1 pre-existing joint
  std::vector<std::int32_t> joint_set;        // its [[joint_set]], -1 none
  // 0 not broken, 1 a new crack through rock, 2 a pre-existing joint that failed in the run,
  // 3 a joint that started failed
  std::vector<std::int32_t> fracture;
};

// Writes dir/frames/joints_NNNN.vtu (VTK_QUAD cells, double points, z = 0; cell data "state",
// "damage", "opening" (2 components: normal, slip), "mode", "origin", "joint_set", "fracture"),
// atomically like write_frame.
void write_joint_frame(const std::filesystem::path& dir, int index, const JointFrame& frame);

// Writes dir/frames.pvd listing the given (time, file relative to dir) pairs.
void write_pvd(const std::filesystem::path& dir,
               const std::vector<std::pair<double, std::string>>& frames);

// Writes dir/frames.pvd where each time lists one or more files (relative to dir), e.g. the
// triangles and the joints of one frame: DataSets with that timestep and part = 0, 1, ...
// Callers passing braced lists should name the type: {0.0, {"a"}} also converts to a string.
void write_pvd(const std::filesystem::path& dir,
               const std::vector<std::pair<double, std::vector<std::string>>>& frames);

} // namespace fdemcl
