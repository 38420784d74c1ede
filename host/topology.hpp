// Node splitting and joint insertion (SPEC 1): along joint curves and inside fracture regions
// nodes are split so that the triangles on either side of a joint edge have their own copies,
// and a 4-node joint element joins the two faces. Tips, junctions and crossings follow from one
// rule: around each node, triangles that share an uncut edge keep sharing that node.
#pragma once

#include "mesh.hpp"
#include "mesh_adjacency.hpp"
#include "scene.hpp"

#include <array>
#include <vector>

namespace fdemcl {

struct JointElement {
  // a0, a1 on the face of triangle A, b0, b1 on the face of triangle B; a0/b0 and a1/b1 start
  // at the same place; A lies to the left of a0 -> a1 (SPEC 1). At a joint's tip a0 == b0 (or
  // a1 == b1): the node is not split there.
  std::array<int, 4> nodes{};
  int triangle_a = 0, triangle_b = 0;
  // Its faces as half-edges of Topology::adjacency: face A (a0 -> a1 in triangle A) and face B
  // (b1 -> b0 in triangle B), each other's twins.
  std::array<int, 2> faces{};
  // Where its model comes from: >= 0 the scene's [[joint]] of that index, or past the joints
  // the [[joint_set]] of index (source - joints.size()); < 0 the fracture region of
  // [[material]] index (-1 - source).
  int source = 0;
};

struct Topology {
  Mesh mesh; // split: triangles renumbered to the node copies, curves too
  std::vector<JointElement> joints;
  std::vector<int> node_origin; // for each node copy, its node in the input mesh
  // Of `mesh`, with the twins of the input mesh: across a joint the twin is its other face.
  MeshAdjacency adjacency;
};

// Splits `mesh` for the scene's joints and fracture regions. A scene with neither returns the
// mesh unchanged (node_origin the identity, no joints). Throws InputError naming mesh.file for
// a mesh with overlapping surfaces (MeshAdjacency), and joint.N.curve for a curve that is not
// in the mesh or has no interior edge.
Topology split_mesh(const Scene& scene, const Mesh& mesh);

} // namespace fdemcl
