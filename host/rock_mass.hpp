// The rock mass before the blast (issue 13 item 3): statistics of each [[joint_set]] as it was
// meshed (joints, P21, mean orientation, spacing measured on scanlines) and the in-situ blocks,
// the fragments the pre-existing joints enclose (SPEC 8's fragment code with every [[joint]]
// and [[joint_set]] joint taken as broken and the rock between them whole), so the blasted
// passing curve can be drawn beside the in-situ one.
#pragma once

#include "fragments.hpp"
#include "json.hpp"
#include "model.hpp"
#include "scene.hpp"

#include <vector>

namespace fdemcl {

// One [[joint_set]] as the model has it: its joint elements (Joint4::joint_set), over its
// region's area.
struct JointSetStats {
  int set = 0;
  int joints = 0;           // traces: connected chains of the set's joint elements
  int elements = 0;         // joint elements
  double length = 0.0;      // total length of its joints (m)
  double area = 0.0;        // area of its region (m^2)
  double p21 = 0.0;         // length / area (m/m^2)
  double orientation = 0.0; // length-weighted axial mean direction, degrees from +x in (-90, 90]
  // Mean spacing: along scanlines normal to `orientation`, the mean distance between
  // consecutive joints of the set that cross the same scanline (NaN when no scanline crosses two)
  double spacing = 0.0;
  int spacing_samples = 0; // distances measured
  int scanlines = 0;       // scanlines laid across the set's extent
};

// The scanlines per set: evenly across the extent of the set's region along its orientation.
constexpr int joint_set_scanlines = 16;

// Statistics of each [[joint_set]] of the scene, in scene order. Reference positions.
std::vector<JointSetStats> joint_set_stats(const Scene& scene, const Model& model);

// The in-situ blocks: fragments of the reference configuration with every pre-existing joint
// (Joint4::pre_existing) broken and every other joint (the intact rock of fracture regions)
// whole; velocities zero. Largest first, as find_fragments.
std::vector<Fragment> insitu_blocks(const Model& model);

// summary.json's "joint_sets": one table per set (set, joints, elements, length, area, p21,
// orientation, spacing (null when not measured), spacing_samples, scanlines).
Json joint_set_summary(const std::vector<JointSetStats>& stats);

} // namespace fdemcl
