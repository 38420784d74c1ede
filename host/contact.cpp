#include "contact.hpp"

#include "union_find.hpp"

#include "../kernels/fdem_shared.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace fdemcl {

bool contact_possible(const Model& model) {
  if (model.joints_can_break()) return true;
  // bodies: triangles connected through shared nodes and (unbreakable) joints
  UnionFind bodies(model.n_nodes());
  for (const auto& t : model.triangles) {
    bodies.unite(t[0], t[1]);
    bodies.unite(t[1], t[2]);
  }
  for (const auto& j : model.joints)
    bodies.unite(j.nodes[0], j.nodes[2]);
  const int first = model.triangles[0][0];
  return std::any_of(model.triangles.begin(), model.triangles.end(),
                     [&](const auto& t) { return !bodies.same(t[0], first); });
}

ContactParameters contact_parameters(const Scene& scene, const Model& model) {
  const ContactSettings settings = scene.contact.value_or(ContactSettings{});
  double young = 0;
  for (const auto& m : model.materials)
    young = std::max(young, m.young);
  const double mean_area =
      std::accumulate(model.area.begin(), model.area.end(), 0.0) / double(model.n_triangles());
  ContactParameters p;
  p.penalty = settings.penalty.value_or(10.0 * young);
  p.tangential_penalty = settings.tangential_penalty.value_or(0.1 * p.penalty);
  p.friction = settings.friction;
  p.buffer = settings.buffer.value_or(0.2 * std::sqrt(mean_area));
  return p;
}

BroadPhase::BroadPhase(const Model& model, double buffer) : model_(model), buffer_(buffer) {
  // free faces: on the outer boundary (no triangle across the side in the mesh, SPEC 4), or a
  // joint's face, free once the joint breaks
  outer_free_.assign(model.n_triangles(), false);
  for (std::size_t t = 0; t < model.n_triangles(); ++t) {
    bool jointed = false;
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * static_cast<int>(t) + k;
      if (model.adjacency.twin(h) == MeshAdjacency::none) outer_free_[t] = true;
      jointed = jointed || model.halfedge_joint[h] >= 0;
    }
    if (outer_free_[t] || jointed) candidates_.push_back(static_cast<int>(t));
  }
}

std::vector<std::array<int, 2>> near_pairs(const std::vector<std::array<int, 3>>& triangles,
                                           const std::vector<int>& subset,
                                           const std::vector<std::array<double, 2>>& x,
                                           double margin) {
  struct Box {
    double x0, y0, x1, y1;
  };
  std::vector<Box> boxes(subset.size());
  double largest = 0;
  for (std::size_t c = 0; c < subset.size(); ++c) {
    Box b{1e300, 1e300, -1e300, -1e300};
    for (int k : triangles[subset[c]]) {
      b.x0 = std::min(b.x0, x[k][0]);
      b.y0 = std::min(b.y0, x[k][1]);
      b.x1 = std::max(b.x1, x[k][0]);
      b.y1 = std::max(b.y1, x[k][1]);
    }
    b = {b.x0 - 0.5 * margin, b.y0 - 0.5 * margin, b.x1 + 0.5 * margin, b.y1 + 0.5 * margin};
    boxes[c] = b;
    largest = std::max({largest, b.x1 - b.x0, b.y1 - b.y0});
  }
  std::vector<std::array<int, 2>> out;
  if (subset.empty()) return out;
  // cells as large as the largest grown box: overlapping boxes lie in neighbouring cells
  const double cell = largest;
  std::unordered_map<long long, std::vector<int>> grid;
  auto cell_of = [&](double v) { return static_cast<long long>(std::floor(v / cell)); };
  auto cell_key = [](long long i, long long j) { return (i << 32) ^ (j & 0xffffffffLL); };
  for (std::size_t c = 0; c < boxes.size(); ++c)
    grid[cell_key(cell_of(boxes[c].x0), cell_of(boxes[c].y0))].push_back(static_cast<int>(c));
  for (std::size_t c = 0; c < boxes.size(); ++c) {
    const long long ci = cell_of(boxes[c].x0), cj = cell_of(boxes[c].y0);
    for (long long di = -1; di <= 1; ++di)
      for (long long dj = -1; dj <= 1; ++dj) {
        const auto it = grid.find(cell_key(ci + di, cj + dj));
        if (it == grid.end()) continue;
        for (int d : it->second) {
          if (d <= static_cast<int>(c)) continue;
          const Box &p = boxes[c], &q = boxes[d];
          if (p.x1 < q.x0 || q.x1 < p.x0 || p.y1 < q.y0 || q.y1 < p.y0) continue;
          out.push_back({static_cast<int>(c), d});
        }
      }
  }
  return out;
}

ContactPairs BroadPhase::find(const std::vector<std::array<double, 2>>& x,
                              const std::vector<int>& joint_flags) const {
  const auto& tris = model_.triangles;
  // the triangles with a free face now: on the outer boundary, or on a broken joint
  std::vector<int> active;
  for (int t : candidates_) {
    bool free = outer_free_[t];
    for (int k = 0; k < 3; ++k) {
      const int j = model_.halfedge_joint[3 * t + k];
      free = free || (j >= 0 && (joint_flags[j] & JOINT_BROKEN));
    }
    if (free) active.push_back(t);
  }
  ContactPairs out;
  for (const auto& [c, d] : near_pairs(tris, active, x, buffer_)) {
    const int ta = active[c], tb = active[d];
    const auto& na = tris[ta];
    const auto& nb = tris[tb];
    // Triangles that meet at a mesh vertex were neighbours in the rock: they touch through
    // their joints (or share the node), not by contact. Their corners overlap by however much
    // soft joints close, which is no contact either. Only a pair joined by a joint becomes a
    // contact pair, once that joint has broken and let go.
    bool neighbours = false;
    for (int u : na)
      for (int w : nb)
        neighbours |= model_.node_origin[u] == model_.node_origin[w];
    // the joint across a side of ta that faces tb, if any
    int joint = -1;
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * ta + k;
      if (model_.halfedge_joint[h] >= 0 && MeshAdjacency::triangle(model_.adjacency.twin(h)) == tb)
        joint = model_.halfedge_joint[h];
    }
    if (neighbours && joint < 0) continue;
    out.pairs.push_back({std::min(ta, tb), std::max(ta, tb)});
    out.joint.push_back(joint);
  }
  // a fixed order, so runs are reproducible whatever the hash map did
  std::vector<std::size_t> order(out.pairs.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](auto a, auto b) { return out.pairs[a] < out.pairs[b]; });
  ContactPairs sorted;
  for (auto i : order) {
    sorted.pairs.push_back(out.pairs[i]);
    sorted.joint.push_back(out.joint[i]);
  }
  return sorted;
}

} // namespace fdemcl
