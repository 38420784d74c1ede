// The contact candidates of the broad phase (SPEC 4, issue 12): on a block of 1 m squares cut
// into triangles with a joint on every interior edge, joints broken by hand and triangles moved
// by hand, which pairs are candidates. Rock that has come apart must meet what it is pushed
// into; rock still held together by its joints or nodes must not be in contact with itself.
#include "contact.hpp"
#include "model.hpp"
#include "test_support.hpp"
#include "topology.hpp"

#include "../kernels/fdem_shared.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace fdemcl;

namespace {

constexpr double buffer = 0.1; // m, a tenth of the squares' side

Scene rock_scene() {
  Scene scene;
  scene.file = "broad_phase.toml";
  Material m;
  m.region = "rock";
  m.density = 2650.0;
  m.young = 20.0e9;
  m.poisson = 0.25;
  scene.materials.push_back(m);
  return scene;
}

Mesh squares(int nx, int ny) {
  return fdemcl::testing::grid_mesh(nx, ny, 1.0, {"rock"}, [](int) { return 0; });
}

// nx x ny squares of 1 m, every interior edge a linear joint (a fracture region).
Model jointed_block(int nx, int ny) {
  Scene scene = rock_scene();
  Material& m = scene.materials[0];
  m.fracture = FractureModel::linear;
  m.joint.model = FractureModel::linear;
  m.joint.kn = 6.0e9;
  m.joint.ks = 3.0e9;
  return build_model(scene, split_mesh(scene, squares(nx, ny)));
}

// The triangle of square (i, j): its lower one (below the diagonal (i, j)-(i+1, j+1)) or its
// upper one, found by its centroid.
int triangle(const Model& model, int i, int j, bool upper) {
  const double cx = i + (upper ? 1.0 : 2.0) / 3, cy = j + (upper ? 2.0 : 1.0) / 3;
  for (std::size_t t = 0; t < model.n_triangles(); ++t) {
    double x = 0, y = 0;
    for (int n : model.triangles[t]) {
      x += model.X[n][0] / 3;
      y += model.X[n][1] / 3;
    }
    if (std::hypot(x - cx, y - cy) < 1e-9) return static_cast<int>(t);
  }
  ADD_FAILURE() << "no triangle in square (" << i << ", " << j << ")";
  return -1;
}
int lower(const Model& model, int i, int j) {
  return triangle(model, i, j, false);
}
int upper(const Model& model, int i, int j) {
  return triangle(model, i, j, true);
}

// The joint across the side that triangles a and b share.
int joint_between(const Model& model, int a, int b) {
  for (int k = 0; k < 3; ++k) {
    const int h = 3 * a + k, twin = model.adjacency.twin(h);
    if (twin != MeshAdjacency::none && MeshAdjacency::triangle(twin) == b)
      return model.halfedge_joint[h];
  }
  ADD_FAILURE() << "triangles " << a << " and " << b << " share no side";
  return -1;
}

// The joint of candidate pair (a, b), or -2 when they are no candidate pair. Checks what every
// list must be: sorted without repeats, no pair sharing a node.
int pair_joint(const Model& model, const ContactPairs& pairs, int a, int b) {
  EXPECT_TRUE(std::is_sorted(pairs.pairs.begin(), pairs.pairs.end()));
  EXPECT_EQ(std::adjacent_find(pairs.pairs.begin(), pairs.pairs.end()), pairs.pairs.end());
  for (const auto& [p, q] : pairs.pairs)
    for (int u : model.triangles[p])
      for (int w : model.triangles[q])
        EXPECT_NE(u, w) << "pair " << p << ", " << q << " shares node " << u;
  const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
  const auto it = std::lower_bound(pairs.pairs.begin(), pairs.pairs.end(), key);
  if (it == pairs.pairs.end() || *it != key) return -2;
  return pairs.joint[it - pairs.pairs.begin()];
}

constexpr int no_pair = -2;

} // namespace

// A loose triangle (all its joints broken) pushed onto an intact triangle two squares away
// (no free face of its own) must meet it: they are a pair, with no joint between them. Where
// it was, apart from that triangle, they are not.
TEST(BroadPhase, LooseTriangleMeetsTheIntactRockItIsPushedInto) {
  const Model model = jointed_block(5, 3);
  const BroadPhase broad(model, buffer);
  const int loose = upper(model, 1, 1), rock = upper(model, 3, 1);
  std::vector<int> flags(model.joints.size(), 0);
  for (int other : {lower(model, 1, 1), lower(model, 0, 1), lower(model, 1, 2)})
    flags[joint_between(model, loose, other)] |= JOINT_BROKEN;
  std::vector<std::array<double, 2>> x = model.X;
  EXPECT_EQ(pair_joint(model, broad.find(x, flags), loose, rock), no_pair);
  for (int n : model.triangles[loose])
    x[n][0] += 2.0; // the loose triangle's nodes are its own: only it moves
  EXPECT_EQ(pair_joint(model, broad.find(x, flags), loose, rock), -1);
}

// Triangles that meet at a vertex of the unsplit mesh only: on the bottom boundary, lower(1,0)
// and lower(2,0) meet at (2, 0) with upper(2,0) between them. While the joints around that
// vertex hold, the three are one piece of rock there (no pair); once the joints on the one way
// from the first to the second have broken, they can meet (a pair, no joint between them).
TEST(BroadPhase, VertexNeighboursOnTheBoundaryArePairedOnceTheRockBetweenBreaks) {
  const Model model = jointed_block(4, 2);
  const BroadPhase broad(model, buffer);
  const int a = lower(model, 1, 0), between = upper(model, 2, 0), b = lower(model, 2, 0);
  std::vector<int> flags(model.joints.size(), 0);
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), no_pair);
  flags[joint_between(model, a, between)] |= JOINT_BROKEN;
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), -1);
  flags[joint_between(model, between, b)] |= JOINT_BROKEN;
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), -1);
}

// Inside the block the six triangles around vertex (2, 1) form a ring: lower(2,1) and lower(1,1)
// meet there with upper(2,1) on one side and three triangles on the other. Breaking the joints
// on one side leaves them held through the other (no pair); a break on the other side as well
// separates them (a pair).
TEST(BroadPhase, VertexNeighboursInsideArePairedOnlyWhenSeparatedAllAround) {
  const Model model = jointed_block(4, 2);
  const BroadPhase broad(model, buffer);
  const int a = lower(model, 2, 1), b = lower(model, 1, 1);
  std::vector<int> flags(model.joints.size(), 0);
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), no_pair);
  const int near_side = upper(model, 2, 1);
  flags[joint_between(model, a, near_side)] |= JOINT_BROKEN;
  flags[joint_between(model, near_side, b)] |= JOINT_BROKEN;
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), no_pair);
  flags[joint_between(model, upper(model, 2, 0), lower(model, 1, 0))] |= JOINT_BROKEN;
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), -1);
}

// Triangles across a side: an intact joint holds them together, even when one of them has a
// free face elsewhere (no pair); a broken one makes them a pair that carries the joint, so the
// kernel keeps them out of contact until the joint is handed over.
TEST(BroadPhase, EdgeNeighboursArePairedWithTheirJointOnceItBreaks) {
  const Model model = jointed_block(4, 2);
  const BroadPhase broad(model, buffer);
  const int a = lower(model, 2, 1), b = upper(model, 2, 1);
  const int joint = joint_between(model, a, b);
  std::vector<int> flags(model.joints.size(), 0);
  flags[joint_between(model, a, upper(model, 2, 0))] |= JOINT_BROKEN; // a is free now
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), no_pair);
  flags[joint] |= JOINT_BROKEN;
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), joint);
}

// A continuous block of 4 x 2 squares with a joint along y = 1 from the left side to its tip at
// (2, 1), where the node is not split. Around (1, 1) the three triangles below the joint share
// one copy of the node and the three above another: lower(0,0) and upper(1,1) meet only there,
// held through the shared nodes and either of the two joint elements, and are a pair once both
// have broken. Across the joint's last element, upper(1,0) and lower(1,1) share the tip node:
// one continuum there, no pair even when that element has broken.
TEST(BroadPhase, SharedNodesHoldTheRockTogetherAroundAJointTip) {
  Scene scene = rock_scene();
  Joint crack;
  crack.curve = "crack";
  crack.params.kn = 1.0e10;
  crack.params.ks = 5.0e9;
  scene.joints.push_back(crack);
  Mesh mesh = squares(4, 2);
  const int n5 = 5; // nodes (i, j) are numbered j (nx + 1) + i: (0, 1), (1, 1), (2, 1)
  mesh.curves["crack"] = {{n5, n5 + 1}, {n5 + 1, n5 + 2}};
  const Model model = build_model(scene, split_mesh(scene, mesh));
  ASSERT_EQ(model.joints.size(), 2u);
  const BroadPhase broad(model, buffer);
  const int a = lower(model, 0, 0), b = upper(model, 1, 1);
  const int first = joint_between(model, upper(model, 0, 0), lower(model, 0, 1));
  const int tip = joint_between(model, upper(model, 1, 0), lower(model, 1, 1));
  std::vector<int> flags(model.joints.size(), 0);
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), no_pair);
  flags[tip] |= JOINT_BROKEN;
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), no_pair);
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), upper(model, 1, 0), lower(model, 1, 1)),
            no_pair);
  flags[first] |= JOINT_BROKEN;
  EXPECT_EQ(pair_joint(model, broad.find(model.X, flags), a, b), -1);
}
