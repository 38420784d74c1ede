// Mesh adjacency (SPEC 1): for every triangle side, the side of the triangle across its edge,
// and for every node, its triangle corners. Half-edge h = 3 t + k runs from corner k to corner
// k + 1 of triangle t (counter-clockwise); corner 3 t + k is node k of triangle t. The twin of a
// half-edge is the same edge seen from the other side (so it runs the other way), or none on a
// boundary. Built once by topology from the input mesh and kept, renumbered to the node copies,
// for the later stages (model, contact, chambers): across a joint the twin is the joint's other
// face, which after splitting shares no node with it.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace fdemcl {

class MeshAdjacency {
public:
  static constexpr int none = -1;

  MeshAdjacency() = default;

  // Twins from shared node pairs. Throws std::invalid_argument, naming the triangles and the
  // edge, when two triangles lie on the same side of an edge or more than two share it (such a
  // mesh has overlapping surfaces).
  MeshAdjacency(const std::vector<std::array<int, 3>>& triangles, std::size_t n_nodes);

  // The same twins for `triangles` with the same triangles and corners but other node numbers
  // (the node copies of a split, SPEC 1): the twins stay those of the unsplit mesh.
  MeshAdjacency renumbered(const std::vector<std::array<int, 3>>& triangles,
                           std::size_t n_nodes) const;

  static int triangle(int h) { return h / 3; }
  static int next(int h) { return h % 3 == 2 ? h - 2 : h + 1; }

  std::size_t n_halfedges() const { return twin_.size(); }
  int twin(int h) const { return twin_[h]; } // none on a boundary
  int from(int h) const { return node_[h]; } // the node h starts at (its corner's)
  int to(int h) const { return node_[next(h)]; }

  // The corners of `node` in increasing order (so in triangle order).
  std::span<const int> corners(int node) const {
    return {corners_.data() + offset_[node], corners_.data() + offset_[node + 1]};
  }

  // The half-edge running p -> q, or none.
  int halfedge(int p, int q) const;
  // A half-edge of the edge {p, q}, either way: the one in the triangle of smaller index; none
  // when no triangle has that edge.
  int edge(int p, int q) const;

private:
  void index_corners(std::size_t n_nodes);

  std::vector<int> node_;             // per corner, its node
  std::vector<int> twin_;             // per half-edge
  std::vector<int> offset_, corners_; // node -> corners (compressed rows)
};

} // namespace fdemcl
