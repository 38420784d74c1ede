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
  const auto& tris = model.triangles;
  const int nt = static_cast<int>(model.n_triangles());
  outer_free_.assign(nt, false);
  for (int t = 0; t < nt; ++t) {
    bool jointed = false;
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * t + k;
      if (model.adjacency.twin(h) == MeshAdjacency::none) outer_free_[t] = true;
      jointed = jointed || model.halfedge_joint[h] >= 0;
    }
    if (outer_free_[t] || jointed) candidates_.push_back(t);
  }

  // fans: the triangles with a corner at each vertex of the unsplit mesh (counting sort by
  // origin, so each fan lists its triangles in increasing order)
  int n_origins = 0;
  for (int o : model.node_origin)
    n_origins = std::max(n_origins, o + 1);
  fan_offset_.assign(n_origins + 1, 0);
  for (const auto& tri : tris)
    for (int n : tri)
      ++fan_offset_[model.node_origin[n] + 1];
  std::partial_sum(fan_offset_.begin(), fan_offset_.end(), fan_offset_.begin());
  fan_triangle_.resize(fan_offset_.back());
  std::vector<int> fill(fan_offset_.begin(), fan_offset_.end() - 1);
  for (int t = 0; t < nt; ++t)
    for (int n : tris[t])
      fan_triangle_[fill[model.node_origin[n]]++] = t;

  // links within each fan: triangles with the same copy of the vertex's node (a continuum
  // there), and the joints across the sides that meet at the vertex (such a side's twin is in
  // the same fan)
  link_offset_.assign(n_origins + 1, 0);
  for (int v = 0; v < n_origins; ++v) {
    const int first = fan_offset_[v], size = fan_offset_[v + 1] - first;
    const auto fan = fan_triangle_.begin() + first;
    const auto position = [&](int t) {
      return static_cast<int>(std::find(fan, fan + size, t) - fan);
    };
    const auto corner = [&](int t) { // t's corner at v
      int k = 0;
      while (model.node_origin[tris[t][k]] != v)
        ++k;
      return k;
    };
    for (int a = 0; a < size; ++a) {
      const int ta = fan_triangle_[first + a], ka = corner(ta);
      for (int b = a + 1; b < size; ++b)
        if (tris[fan_triangle_[first + b]][corner(fan_triangle_[first + b])] == tris[ta][ka])
          fan_link_.push_back({-1, a, b});
      // the sides from and to the vertex: half-edges 3 ta + ka and the one before it
      for (int h : {3 * ta + ka, 3 * ta + (ka + 2) % 3}) {
        const int j = model.halfedge_joint[h], twin = model.adjacency.twin(h);
        if (j >= 0 && twin != MeshAdjacency::none && h < twin)
          fan_link_.push_back({j, a, position(MeshAdjacency::triangle(twin))});
      }
    }
    link_offset_[v + 1] = static_cast<int>(fan_link_.size());
  }
}

std::vector<std::array<int, 2>> near_pairs(const std::vector<std::array<int, 3>>& triangles,
                                           const std::vector<int>& subset,
                                           const std::vector<std::array<double, 2>>& x,
                                           double margin, const std::vector<bool>& seed) {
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
  const auto searched = [&](int c) { return seed.empty() || seed[c]; };
  // cells as large as the largest grown box: overlapping boxes lie in neighbouring cells
  const double cell = largest;
  std::unordered_map<long long, std::vector<int>> grid;
  auto cell_of = [&](double v) { return static_cast<long long>(std::floor(v / cell)); };
  auto cell_key = [](long long i, long long j) { return (i << 32) ^ (j & 0xffffffffLL); };
  for (std::size_t c = 0; c < boxes.size(); ++c)
    grid[cell_key(cell_of(boxes[c].x0), cell_of(boxes[c].y0))].push_back(static_cast<int>(c));
  for (int c = 0; c < static_cast<int>(boxes.size()); ++c) {
    if (!searched(c)) continue;
    const long long ci = cell_of(boxes[c].x0), cj = cell_of(boxes[c].y0);
    for (long long di = -1; di <= 1; ++di)
      for (long long dj = -1; dj <= 1; ++dj) {
        const auto it = grid.find(cell_key(ci + di, cj + dj));
        if (it == grid.end()) continue;
        for (int d : it->second) {
          // a pair of two searched positions is found from both: keep it from its first
          if (d == c || (searched(d) && d < c)) continue;
          const Box &p = boxes[c], &q = boxes[d];
          if (p.x1 < q.x0 || q.x1 < p.x0 || p.y1 < q.y0 || q.y1 < p.y0) continue;
          out.push_back({std::min(c, d), std::max(c, d)});
        }
      }
  }
  return out;
}

bool BroadPhase::apart_at(int origin, int ta, int tb, const std::vector<int>& joint_flags,
                          std::vector<int>& label) const {
  const int first = fan_offset_[origin], size = fan_offset_[origin + 1] - first;
  if (label[first] < 0) {
    UnionFind fan(size);
    for (int l = link_offset_[origin]; l < link_offset_[origin + 1]; ++l) {
      const FanLink& link = fan_link_[l];
      if (link.joint < 0 || !(joint_flags[link.joint] & JOINT_BROKEN)) fan.unite(link.a, link.b);
    }
    for (int i = 0; i < size; ++i)
      label[first + i] = fan.find(i);
  }
  const auto members = fan_triangle_.begin() + first;
  const auto component = [&](int t) {
    return label[first + (std::find(members, members + size, t) - members)];
  };
  return component(ta) != component(tb);
}

ContactPairs BroadPhase::find(const std::vector<std::array<double, 2>>& x,
                              const std::vector<int>& joint_flags) const {
  const auto& tris = model_.triangles;
  // the triangles with a free face now (on the outer boundary, or on a broken joint) seed the
  // search: every pair has one, and the cost follows them, not the whole rock mass
  std::vector<bool> free_now(candidates_.size());
  for (std::size_t c = 0; c < candidates_.size(); ++c) {
    const int t = candidates_[c];
    bool f = outer_free_[t];
    for (int k = 0; k < 3; ++k) {
      const int j = model_.halfedge_joint[3 * t + k];
      f = f || (j >= 0 && (joint_flags[j] & JOINT_BROKEN));
    }
    free_now[c] = f;
  }
  std::vector<int> label(fan_triangle_.size(), -1);
  ContactPairs out;
  for (const auto& [c, d] : near_pairs(tris, candidates_, x, buffer_, free_now)) {
    const int ta = candidates_[c], tb = candidates_[d];
    const auto& na = tris[ta];
    const auto& nb = tris[tb];
    bool share_node = false;
    for (int u : na)
      for (int w : nb)
        share_node |= u == w;
    if (share_node) continue;
    // the joint across a side of ta that faces tb, if any: while it holds, the two are one
    // piece of rock; once broken, they are a pair that the kernel keeps out of contact until
    // the joint is handed over (SPEC 3.3)
    int joint = -1;
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * ta + k;
      if (model_.halfedge_joint[h] >= 0 && MeshAdjacency::triangle(model_.adjacency.twin(h)) == tb)
        joint = model_.halfedge_joint[h];
    }
    if (joint >= 0 && !(joint_flags[joint] & JOINT_BROKEN)) continue;
    // Vertex neighbours touch through the rock around their shared vertex as long as it holds
    // together; their corners overlap by however much soft joints close, which is no contact.
    // Once it has come apart between them (at every vertex they share), they can meet.
    bool apart = true;
    if (joint < 0)
      for (int u : na)
        for (int w : nb)
          if (model_.node_origin[u] == model_.node_origin[w])
            apart = apart && apart_at(model_.node_origin[u], ta, tb, joint_flags, label);
    if (!apart) continue;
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
