// The rock mass before the blast (issue 13 item 3, host/rock_mass.cpp): persistent joint sets
// at a fixed spacing s in the unit square have exactly the statistics their geometry gives (the
// mesh conforms to the joints): (1/s - 1) joints each across the square, P21 = their length over
// the area, the set's angle as mean orientation and s as the spacing measured on scanlines
// normal to it; and two orthogonal sets enclose (1/s)^2 in-situ blocks of s^2, whether the rock
// between them is a continuum or a cohesive fracture region (its intact joints hold the blocks
// together), while joints that end in the rock enclose none.
#include "model.hpp"
#include "rock_mass.hpp"
#include "scene.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace fdemcl;
using fdemcl::testing::persistent_joint_set;

namespace {

Scene square_scene(FractureModel fracture = FractureModel::none) {
  Scene s;
  s.file = "rock_mass.toml";
  s.mesh.file = FDEMCL_SOURCE_DIR "/tests/data/square.geo";
  s.mesh.size = 0.05;
  Material m;
  m.region = "rock";
  m.density = 2650.0;
  m.young = 20.0e9;
  m.poisson = 0.25;
  m.fracture = fracture;
  if (fracture == FractureModel::cohesive) {
    m.joint.model = FractureModel::cohesive;
    m.joint.tensile_strength = 5e6;
    m.joint.cohesion = 1e7;
    m.joint.GI = 50;
    m.joint.GII = 250;
  }
  s.materials.push_back(m);
  return s;
}

} // namespace

// Lines y = 0.25, 0.5, 0.75 and x = 0.25, 0.5, 0.75: three joints of length 1 per set, P21 = 3
// m/m^2, spacing 0.25 on every scanline (two spacings each), orientations 0 and 90 degrees.
TEST(RockMass, PersistentSetsHaveTheirJointsP21OrientationAndSpacing) {
  Scene s = square_scene();
  s.joint_sets = {persistent_joint_set(0.0, 0.25, {0.0, 0.0}),
                  persistent_joint_set(90.0, 0.25, {0.0, 0.0})};
  const Model model = build_model(s);
  const auto stats = joint_set_stats(s, model);
  ASSERT_EQ(stats.size(), 2u);
  for (const JointSetStats& st : stats) {
    std::printf("set %d: %d joints, %d elements, length %.6f, area %.6f, P21 %.6f, orientation "
                "%.6f, spacing %.6f (%d on %d scanlines)\n",
                st.set, st.joints, st.elements, st.length, st.area, st.p21, st.orientation,
                st.spacing, st.spacing_samples, st.scanlines);
    EXPECT_EQ(st.joints, 3) << st.set;
    EXPECT_NEAR(st.length, 3.0, 1e-9) << st.set;
    EXPECT_NEAR(st.area, 1.0, 1e-9) << st.set;
    EXPECT_NEAR(st.p21, 3.0, 1e-9) << st.set;
    EXPECT_NEAR(st.spacing, 0.25, 1e-9) << st.set;
    EXPECT_EQ(st.spacing_samples, 2 * joint_set_scanlines) << st.set;
  }
  EXPECT_NEAR(stats[0].orientation, 0.0, 1e-9);
  EXPECT_NEAR(stats[1].orientation, 90.0, 1e-9);
}

// An oblique set: lines at 30 degrees, 0.2 apart along their normal; the spacing measured along
// the normal is 0.2 whatever the clipping, and the mean orientation is the set's angle.
TEST(RockMass, ObliqueSetSpacingIsMeasuredAlongItsNormal) {
  Scene s = square_scene();
  s.joint_sets = {persistent_joint_set(30.0, 0.2, {0.5, 0.5})};
  const Model model = build_model(s);
  const JointSetStats st = joint_set_stats(s, model).at(0);
  EXPECT_NEAR(st.orientation, 30.0, 1e-9);
  EXPECT_NEAR(st.spacing, 0.2, 1e-9);
  EXPECT_GT(st.spacing_samples, joint_set_scanlines);
  EXPECT_NEAR(st.p21, st.length / 1.0, 1e-9);
}

// (1/s)^2 = 16 blocks of s^2 = 0.0625 m^2 each, equivalent diameter 2 sqrt(s^2 / pi); the same
// in a cohesive fracture region, whose rock edges are intact and hold each block together.
TEST(RockMass, OrthogonalSetsEncloseTheirInSituBlocks) {
  for (const FractureModel fracture : {FractureModel::none, FractureModel::cohesive}) {
    Scene s = square_scene(fracture);
    s.joint_sets = {persistent_joint_set(0.0, 0.25, {0.0, 0.0}),
                    persistent_joint_set(90.0, 0.25, {0.0, 0.0})};
    const Model model = build_model(s);
    const auto blocks = insitu_blocks(model);
    ASSERT_EQ(blocks.size(), 16u) << int(fracture);
    for (const Fragment& b : blocks)
      EXPECT_NEAR(b.area, 0.0625, 1e-9) << int(fracture);
    const FragmentStats st = fragment_stats(blocks, 1.0);
    EXPECT_NEAR(st.x50, 2 * std::sqrt(0.0625 / std::numbers::pi), 1e-9);
    EXPECT_NEAR(st.largest, 2 * std::sqrt(0.0625 / std::numbers::pi), 1e-9);
  }
}

// Traces of 0.2 m at 50 % persistence end in the rock: the rock bridges hold the square in one
// block, and the set still has its joints and P21.
TEST(RockMass, NonPersistentJointsEncloseNoBlock) {
  Scene s = square_scene();
  JointSet j = persistent_joint_set(0.0, 0.25, {0.0, 0.0});
  j.trace_length = 0.2;
  j.persistence = 0.5;
  j.seed = 3;
  s.joint_sets = {j};
  const Model model = build_model(s);
  EXPECT_EQ(insitu_blocks(model).size(), 1u);
  const JointSetStats st = joint_set_stats(s, model).at(0);
  EXPECT_GT(st.joints, 3);
  EXPECT_GT(st.p21, 0.0);
  EXPECT_LT(st.p21, 3.0);
}
