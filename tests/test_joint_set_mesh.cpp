// Joint sets through gmsh (host/joint_set_mesh.cpp) into joint elements (topology) and their
// law (model): persistent sets cut a square into exactly the blocks their spacing gives, with
// the blocks' areas, because the mesh conforms to the joints and they end on the boundary.
#include "fragments.hpp"
#include "joint_set_mesh.hpp"
#include "mesh.hpp"
#include "model.hpp"
#include "scene.hpp"
#include "temp_folder.hpp"
#include "test_support.hpp"
#include "topology.hpp"

#include "../kernels/fdem_shared.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>

using namespace fdemcl;
using fdemcl::testing::persistent_joint_set;

namespace {

const std::string data_dir = FDEMCL_SOURCE_DIR "/tests/data/";

Scene square_scene(double size = 0.05) {
  Scene s;
  s.file = "joint_sets.toml";
  s.mesh.file = data_dir + "square.geo";
  s.mesh.size = size;
  Material m;
  m.region = "rock";
  m.density = 2650.0;
  m.young = 20.0e9;
  m.poisson = 0.25;
  s.materials.push_back(m);
  return s;
}

// The in-situ blocks: fragments with every joint broken.
std::vector<Fragment> blocks(const Topology& topo) {
  std::vector<std::array<int, 4>> nodes;
  for (const auto& j : topo.joints)
    nodes.push_back(j.nodes);
  const std::vector<std::array<double, 2>> v(topo.mesh.nodes.size(), {0.0, 0.0});
  return find_fragments(topo.mesh.nodes, v, topo.mesh.triangles, nodes,
                        std::vector<bool>(nodes.size(), false));
}

// Checks that the physical curve "hole" is a closed ring of edges on blast_small.geo's wall (radius
// 0.05 about the origin: every node on the circle, in two edges); returns its node count.
std::size_t expect_closed_ring_on_the_hole(const Mesh& mesh) {
  std::map<int, int> ends;
  for (const auto& e : mesh.curves.at("hole"))
    for (int n : e) {
      ++ends[n];
      EXPECT_NEAR(std::hypot(mesh.nodes[n][0], mesh.nodes[n][1]), 0.05, 1e-9);
    }
  for (const auto& [n, count] : ends)
    EXPECT_EQ(count, 2) << "node " << n;
  return ends.size();
}

// Triangles whose centroid lies within 0.5 m of the origin (blast_small.geo's hole): 152 with
// the .geo's size field grading the mesh from the wall, 44 where the field lost the wall.
int triangles_near_the_hole(const Mesh& mesh) {
  int near = 0;
  for (const auto& t : mesh.triangles) {
    double x = 0, y = 0;
    for (int n : t) {
      x += mesh.nodes[n][0] / 3;
      y += mesh.nodes[n][1] / 3;
    }
    near += std::hypot(x, y) < 0.5;
  }
  return near;
}

std::vector<double> sorted_areas(const std::vector<Fragment>& f) {
  std::vector<double> a;
  for (const auto& x : f)
    a.push_back(x.area);
  std::sort(a.rbegin(), a.rend());
  return a;
}

} // namespace

// Two orthogonal persistent sets at spacing s = 0.25 from the corner cut the unit square into
// (1/s)^2 = 16 blocks of s^2 each (the lines on the square's own edges are no joints).
TEST(JointSetMesh, OrthogonalPersistentSetsCutSixteenEqualBlocks) {
  Scene s = square_scene();
  s.joint_sets = {persistent_joint_set(0.0, 0.25, {0.0, 0.0}),
                  persistent_joint_set(90.0, 0.25, {0.0, 0.0})};
  const Mesh mesh = load_mesh(s);
  ASSERT_TRUE(mesh.curves.count(joint_set_curve(0)));
  ASSERT_TRUE(mesh.curves.count(joint_set_curve(1)));
  const Topology topo = split_mesh(s, mesh);
  const auto f = blocks(topo);
  ASSERT_EQ(f.size(), 16u);
  for (double a : sorted_areas(f))
    EXPECT_NEAR(a, 0.0625, 0.01 * 0.0625);
  // whole, the joints hold the square together
  std::vector<std::array<int, 4>> nodes;
  for (const auto& j : topo.joints)
    nodes.push_back(j.nodes);
  const std::vector<std::array<double, 2>> v(topo.mesh.nodes.size(), {0.0, 0.0});
  EXPECT_EQ(find_fragments(topo.mesh.nodes, v, topo.mesh.triangles, nodes,
                           std::vector<bool>(nodes.size(), true))
                .size(),
            1u);
  // the boundary curves still name the whole boundary, split where the joints end on it
  double bottom = 0.0;
  for (const auto& e : mesh.curves.at("bottom"))
    bottom += std::hypot(mesh.nodes[e[1]][0] - mesh.nodes[e[0]][0],
                         mesh.nodes[e[1]][1] - mesh.nodes[e[0]][1]);
  EXPECT_NEAR(bottom, 1.0, 1e-12);
}

// Lines at 0.1, 0.4, 0.7 both ways (spacing 0.3 from (0.1, 0.1)): 4 x 4 blocks whose sides are
// 0.1, 0.3, 0.3 and 0.3, so areas w_i w_j.
TEST(JointSetMesh, UnevenPersistentGridHasTheBlocksOfItsLines) {
  Scene s = square_scene();
  s.joint_sets = {persistent_joint_set(0.0, 0.3, {0.1, 0.1}),
                  persistent_joint_set(90.0, 0.3, {0.1, 0.1})};
  const Topology topo = split_mesh(s, load_mesh(s));
  const auto got = sorted_areas(blocks(topo));
  const double w[] = {0.1, 0.3, 0.3, 0.3};
  std::vector<double> expected;
  for (double a : w)
    for (double b : w)
      expected.push_back(a * b);
  std::sort(expected.rbegin(), expected.rend());
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_NEAR(got[i], expected[i], 0.01 * expected[i]) << "block " << i;
}

// An oblique persistent set: lines at 45 degrees through (0.5, 0.5) and 0.5 / sqrt 2 apart
// (through (0, 0.5) and (0.5, 0)... spacing s = sqrt(2)/4) cut the square into a central band
// and corner triangles: areas 1/8, 3/8, 3/8, 1/8.
TEST(JointSetMesh, ObliqueSetCutsBandsOfTheirArea) {
  Scene s = square_scene();
  s.joint_sets = {persistent_joint_set(45.0, std::sqrt(2.0) / 4.0, {0.5, 0.5})};
  const auto got = sorted_areas(blocks(split_mesh(s, load_mesh(s))));
  // lines x - y = 0 and x - y = +-0.5 (x - y = +-1 only touch the corners)
  const std::vector<double> expected = {0.375, 0.375, 0.125, 0.125};
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_NEAR(got[i], expected[i], 0.01 * expected[i]);
}

// Explicit joints, clipped to the square and split where they meet: y = 0.5 across; x = 0.5
// from below, overshooting the crossing by 0.03 (a dangling end shorter than min_length = 0.05,
// dropped); x = 0.2 from above, stopping 5e-4 short of y = 0.5 (within merge_tolerance = 1e-3,
// so it is joined to it). Blocks: 0.25 and 0.25 below, 0.1 and 0.4 above.
TEST(JointSetMesh, ExplicitSegmentsAreClippedSplitAndJoined) {
  Scene s = square_scene();
  JointSet j = persistent_joint_set(0.0, 1.0, {0.0, 0.0});
  j.generated = false;
  j.origin.reset();
  j.segments = {{{-1.0, 0.5}, {2.0, 0.5}}, {{0.5, -1.0}, {0.5, 0.53}}, {{0.2, 0.5005}, {0.2, 2.0}}};
  j.min_length = 0.05;
  j.merge_tolerance = 1.0e-3;
  s.joint_sets = {j};
  const Topology topo = split_mesh(s, load_mesh(s));
  const auto got = sorted_areas(blocks(topo));
  const std::vector<double> expected = {0.4, 0.25, 0.25, 0.1};
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_NEAR(got[i], expected[i], 0.01 * expected[i]);
  // the joint elements lie on those three lines only
  for (const auto& e : topo.joints) {
    const auto& a = topo.mesh.nodes[e.nodes[0]];
    const auto& b = topo.mesh.nodes[e.nodes[1]];
    const auto on = [&](int axis, double at, double lo, double hi) {
      return std::abs(a[axis] - at) < 1e-12 && std::abs(b[axis] - at) < 1e-12 &&
             std::min(a[1 - axis], b[1 - axis]) >= lo - 1e-12 &&
             std::max(a[1 - axis], b[1 - axis]) <= hi + 1e-12;
    };
    EXPECT_TRUE(on(1, 0.5, 0.0, 1.0) || on(0, 0.5, 0.0, 0.5) || on(0, 0.2, 0.5, 1.0))
        << a[0] << " " << a[1] << " - " << b[0] << " " << b[1];
  }
}

// The set's law reaches its joint elements: every joint element of the set has a linear model
// with the set's kn and ks and its failed state.
TEST(JointSetMesh, SetLawAndStateReachTheModel) {
  Scene s = square_scene(0.1);
  JointSet j = persistent_joint_set(0.0, 0.5, {0.0, 0.25});
  j.params.kn = 3.0e9;
  j.params.ks = 2.0e9;
  j.params.max_closure = 1.0e-4;
  j.failed = true;
  s.joint_sets = {j};
  const Model model = build_model(s);
  ASSERT_FALSE(model.joints.empty());
  for (const auto& e : model.joints) {
    const JointModel& m = model.joint_models[e.model];
    EXPECT_EQ(m.model, FractureModel::linear);
    EXPECT_EQ(m.values[LINEAR_KN], 3.0e9);
    EXPECT_EQ(m.values[LINEAR_KS], 2.0e9);
    EXPECT_EQ(m.values[LINEAR_MAX_CLOSURE], 1.0e-4);
    EXPECT_TRUE(e.failed);
  }
  // lines at y = 0.25 and 0.75: two joints of length 1
  double length = 0.0;
  for (const auto& e : model.joints)
    length += std::hypot(e.ref[0], e.ref[1]);
  EXPECT_NEAR(length, 2.0, 1e-9);
}

// The same scene meshes to the same mesh: a random set (every distribution drawn) through gmsh
// twice gives the same nodes and triangles, bit for bit.
TEST(JointSetMesh, SameSeedSameMesh) {
  Scene s = square_scene();
  JointSet j = persistent_joint_set(25.0, 0.15, {0.0, 0.0});
  j.origin.reset();
  j.angle_distribution = Scatter::fisher;
  j.angle_scatter = 10.0;
  j.spacing_distribution = Scatter::exponential;
  j.trace_length = 0.4;
  j.trace_distribution = Scatter::lognormal;
  j.trace_spread = 0.2;
  j.persistence = 0.6;
  j.seed = 5;
  j.min_length = 0.02;
  j.merge_tolerance = 0.005;
  s.joint_sets = {j};
  const Mesh a = load_mesh(s), b = load_mesh(s);
  ASSERT_GT(a.curves.at(joint_set_curve(0)).size(), 20u);
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.triangles, b.triangles);
  s.joint_sets[0].seed = 6;
  EXPECT_NE(load_mesh(s).nodes, a.nodes);
}

// Bad regions are input errors naming the set's key.
TEST(JointSetMesh, RegionThatIsNoSurfaceIsAnInputError) {
  Scene s = square_scene();
  JointSet j = persistent_joint_set(0.0, 0.25, {0.0, 0.0});
  j.region = "granite";
  s.joint_sets = {j};
  try {
    load_mesh(s);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("joint_sets.toml: joint_set.0.region: no physical "
                                         "surface \"granite\""),
              std::string::npos)
        << e.what();
  }
}

// OpenCASCADE geometry with a borehole: blast_small.geo's rock [-1.5, 1.5] x [-2, 1] around a
// hole of radius R0 = 0.05 at the origin. Persistent sets at spacing 1 through the origin cut
// it at x = -1, 0, 1 and y = -1, 0, the lines through the hole ending on its (curved) wall:
// 4 x 3 blocks of the columns' and rows' sizes, the four at the origin short of a quarter hole.
TEST(JointSetMesh, OpenCascadeRegionWithAHoleIsCutIntoItsBlocks) {
  Scene s = square_scene(0.3);
  s.mesh.file = data_dir + "blast_small.geo";
  s.mesh.size.reset();
  s.joint_sets = {persistent_joint_set(0.0, 1.0, {0.0, 0.0}),
                  persistent_joint_set(90.0, 1.0, {0.0, 0.0})};
  const Mesh mesh = load_mesh(s);
  const Topology topo = split_mesh(s, mesh);
  const auto got = sorted_areas(blocks(topo));
  // the meshed hole: the rock's area short of the full rectangle
  double rock = 0.0;
  for (const auto& t : mesh.triangles) {
    const auto &a = mesh.nodes[t[0]], &b = mesh.nodes[t[1]], &c = mesh.nodes[t[2]];
    rock += 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]));
  }
  const double quarter = (9.0 - rock) / 4.0; // a quarter of the meshed (polygonal) hole
  const double w[] = {0.5, 1.0, 1.0, 0.5}, h[] = {1.0, 1.0, 1.0};
  std::vector<double> expected;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j)
      expected.push_back(w[i] * h[j] - ((i == 1 || i == 2) && (j == 1 || j == 2) ? quarter : 0));
  std::sort(expected.rbegin(), expected.rend());
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i)
    EXPECT_NEAR(got[i], expected[i], 0.01 * expected[i]) << "block " << i;
  // the hole's wall is still the physical curve "hole", a closed ring on the circle
  EXPECT_GE(expect_closed_ring_on_the_hole(mesh), 8u); // split where the four joints end on it
  // and the .geo's size field still grades the mesh from the split wall: without the joints
  // 152 triangles lie within 0.5 m of the hole, 44 where the field lost the wall's curve
  EXPECT_GT(triangles_near_the_hole(mesh), 120);
}

// The same rock with sets that miss the hole (lines at x = +-0.5 and y = -0.5, 0.5): gmsh 4.8's
// fragment map names the untouched wall by its old tag, though OpenCASCADE gave it a new one;
// the wall is found by position, so it is still the physical curve "hole", a ring of as many
// edges as without the sets, and still grades the mesh (issue 13: cases/jointed_blast's borehole
// was lost so).
TEST(JointSetMesh, OpenCascadeWallNoJointReachesKeepsItsCurveAndGrading) {
  Scene s = square_scene(0.3);
  s.mesh.file = data_dir + "blast_small.geo";
  s.mesh.size.reset();
  s.joint_sets = {persistent_joint_set(0.0, 1.0, {0.0, 0.5}),
                  persistent_joint_set(90.0, 1.0, {0.5, 0.0})};
  const Mesh mesh = load_mesh(s);
  ASSERT_TRUE(mesh.curves.count("hole"));
  expect_closed_ring_on_the_hole(mesh);
  Scene plain = s;
  plain.joint_sets.clear();
  EXPECT_EQ(mesh.curves.at("hole").size(), load_mesh(plain).curves.at("hole").size());
  EXPECT_GT(triangles_near_the_hole(mesh), 120); // as in the test above
}

// A region of two surfaces sharing a line that is itself a [[joint]] (topo_joint_square.geo,
// x = 0.5): a persistent set along y = 0.5 ends on that line from both sides, so it is split
// and both surfaces rebuilt; the [[joint]] curve keeps all its length and the four quadrants
// are the blocks.
TEST(JointSetMesh, SetAcrossTwoSurfacesAndAJointCurve) {
  Scene s = square_scene();
  s.mesh.file = data_dir + "topo_joint_square.geo";
  Joint joint;
  joint.curve = "joint";
  joint.params.kn = 1.0e10;
  joint.params.ks = 5.0e9;
  s.joints = {joint};
  s.joint_sets = {persistent_joint_set(0.0, 0.5, {0.0, 0.5})};
  const Mesh mesh = load_mesh(s);
  double length = 0.0;
  for (const auto& e : mesh.curves.at("joint"))
    length += std::hypot(mesh.nodes[e[1]][0] - mesh.nodes[e[0]][0],
                         mesh.nodes[e[1]][1] - mesh.nodes[e[0]][1]);
  EXPECT_NEAR(length, 1.0, 1e-12);
  const Topology topo = split_mesh(s, mesh);
  const auto got = sorted_areas(blocks(topo));
  ASSERT_EQ(got.size(), 4u);
  for (double a : got)
    EXPECT_NEAR(a, 0.25, 0.0025);
  // joint elements of both sources: the [[joint]] (source 0) and the set (source 1)
  int of_joint = 0, of_set = 0;
  for (const auto& j : topo.joints)
    (j.source == 0 ? of_joint : of_set) += 1;
  EXPECT_GT(of_joint, 0);
  EXPECT_GT(of_set, 0);
}

// A set too dense to generate, and one with no joint in its region, are input errors naming
// the set's keys.
TEST(JointSetMesh, UnusableSetsAreInputErrors) {
  const auto error_of = [](const Scene& s) {
    try {
      load_mesh(s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  Scene s = square_scene();
  s.joint_sets = {persistent_joint_set(0.0, 1e-9, {0.0, 0.0})};
  EXPECT_NE(error_of(s).find("joint_set.0.spacing: more than 1000000 joints"), std::string::npos)
      << error_of(s);
  JointSet outside = persistent_joint_set(0.0, 1.0, {0.0, 0.0});
  outside.generated = false;
  outside.segments = {{{2.0, 2.0}, {3.0, 3.0}}};
  s.joint_sets = {outside};
  EXPECT_NE(error_of(s).find("joint_set.0.region: no joint of the set lies in \"rock\""),
            std::string::npos)
      << error_of(s);
}
