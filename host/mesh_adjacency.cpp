#include "mesh_adjacency.hpp"

#include <fmt/format.h>

#include <numeric>
#include <stdexcept>

namespace fdemcl {

MeshAdjacency::MeshAdjacency(const std::vector<std::array<int, 3>>& triangles,
                             std::size_t n_nodes) {
  node_.reserve(3 * triangles.size());
  for (const auto& t : triangles)
    node_.insert(node_.end(), t.begin(), t.end());
  index_corners(n_nodes);
  twin_.assign(node_.size(), none);
  // Each half-edge a -> b looks for b -> a among the corners of a: the triangles around a node
  // are few, so this is linear in the mesh size.
  const int n_halfedges = static_cast<int>(node_.size());
  for (int h = 0; h < n_halfedges; ++h) {
    if (twin_[h] != none) continue;
    const int a = from(h), b = to(h), t = triangle(h);
    int found = 0;
    for (int c : corners(a)) {
      const int s = triangle(c);
      if (s == t) continue;
      const int after = next(c), before = next(after);
      if (node_[before] == b) { // b -> a in s: the other side
        twin_[h] = before;
        twin_[before] = h;
        ++found;
      } else if (node_[after] == b) {
        throw std::invalid_argument(fmt::format("triangles {} and {} lie on the same side of their "
                                                "shared edge {}-{} (overlapping surfaces?)",
                                                t, s, a, b));
      }
    }
    if (found > 1)
      throw std::invalid_argument(fmt::format(
          "edge {}-{} has {} triangles beside it (at most 2 allowed)", a, b, found + 1));
  }
}

MeshAdjacency MeshAdjacency::renumbered(const std::vector<std::array<int, 3>>& triangles,
                                        std::size_t n_nodes) const {
  if (3 * triangles.size() != twin_.size())
    throw std::invalid_argument(fmt::format("MeshAdjacency::renumbered: {} triangles, expected {}",
                                            triangles.size(), twin_.size() / 3));
  MeshAdjacency out;
  out.node_.reserve(node_.size());
  for (const auto& t : triangles)
    out.node_.insert(out.node_.end(), t.begin(), t.end());
  out.twin_ = twin_;
  out.index_corners(n_nodes);
  return out;
}

void MeshAdjacency::index_corners(std::size_t n_nodes) {
  offset_.assign(n_nodes + 1, 0);
  for (int n : node_)
    ++offset_[n + 1];
  std::partial_sum(offset_.begin(), offset_.end(), offset_.begin());
  corners_.resize(node_.size());
  std::vector<int> fill(offset_.begin(), offset_.end() - 1);
  for (std::size_t c = 0; c < node_.size(); ++c)
    corners_[fill[node_[c]]++] = static_cast<int>(c);
}

int MeshAdjacency::halfedge(int p, int q) const {
  for (int c : corners(p))
    if (to(c) == q) return c;
  return none;
}

int MeshAdjacency::edge(int p, int q) const {
  for (int c : corners(p)) {
    if (to(c) == q) return c;
    const int before = next(next(c));
    if (node_[before] == q) return before; // q -> p
  }
  return none;
}

} // namespace fdemcl
