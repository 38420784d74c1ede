// Node splitting and joint insertion (SPEC 1). Everything works on half-edges: half-edge
// h = 3 t + k runs from corner k to corner k + 1 of triangle t (counter-clockwise), and its twin
// is the same edge seen from the triangle on the other side. A corner 3 t + j is node j of
// triangle t. Corners that share an uncut edge are joined (union-find); each resulting class is
// one node copy. Deterministic rules:
// - a joint edge's triangle A is the one to the left of the curve's edge as the mesh gives it
//   (so A is on one consistent side along a curve); a fracture-region edge's triangle A is the
//   one of smaller index;
// - an edge on two [[joint]] curves belongs to the first of them; a joint curve beats a fracture
//   region; an edge between two fracture regions takes the region of triangle A;
// - joint elements: the [[joint]] curves in scene order, each in its edge order, then the
//   fracture-region edges in order of (triangle A, its local edge);
// - node copies: in order of (input node, smallest triangle index of the fan);
// - a curve edge maps to one edge per triangle beside it, in triangle order, in its own
//   direction; curve edges that are no triangle's edge (and nodes in no triangle) are dropped.
#include "topology.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <numeric>
#include <span>
#include <string>

namespace fdemcl {

namespace {

constexpr int not_cut = INT_MIN;

int next(int k) {
  return k == 2 ? 0 : k + 1;
}

// Triangles around each node, in increasing order (compressed rows).
struct NodeTriangles {
  std::vector<int> offset, triangles;

  explicit NodeTriangles(const Mesh& mesh) : offset(mesh.nodes.size() + 1, 0) {
    for (const auto& t : mesh.triangles)
      for (int n : t)
        ++offset[n + 1];
    std::partial_sum(offset.begin(), offset.end(), offset.begin());
    triangles.resize(offset.back());
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int n : mesh.triangles[t])
        triangles[fill[n]++] = static_cast<int>(t);
  }
  std::span<const int> of(int node) const {
    return {triangles.data() + offset[node], triangles.data() + offset[node + 1]};
  }
};

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

std::string list_curves(const Mesh& mesh) {
  std::string s;
  for (const auto& [name, edges] : mesh.curves)
    s += (s.empty() ? "" : ", ") + ("\"" + name + "\"");
  return s.empty() ? "none" : s;
}

class Splitter {
public:
  Splitter(const Scene& scene, const Mesh& mesh)
      : scene_(scene), mesh_(mesh), around_(mesh), n_tri_(static_cast<int>(mesh.triangles.size())),
        twin_(3 * mesh.triangles.size(), -1), source_(3 * mesh.triangles.size(), not_cut) {
    find_twins();
  }

  Topology run() {
    cut_joint_curves();
    cut_fracture_regions();
    return build();
  }

private:
  int node_at(int corner) const { return mesh_.triangles[corner / 3][corner % 3]; }
  int head(int h) const { return node_at(h); }                         // where half-edge h starts
  int tail(int h) const { return node_at(3 * (h / 3) + next(h % 3)); } // where it ends

  void find_twins() {
    for (int t = 0; t < n_tri_; ++t)
      for (int k = 0; k < 3; ++k) {
        const int h = 3 * t + k;
        if (twin_[h] >= 0) continue;
        const int a = head(h), b = tail(h);
        int found = 0;
        for (int s : around_.of(a)) {
          if (s == t) continue;
          const auto& m = mesh_.triangles[s];
          for (int j = 0; j < 3; ++j) {
            if (m[j] != b) continue;
            if (m[next(j)] == a) { // b -> a in s: the other side
              twin_[h] = 3 * s + j;
              twin_[3 * s + j] = h;
              ++found;
            } else if (m[next(next(j))] == a) {
              input_error(scene_.file, "mesh.file",
                          fmt::format("triangles {} and {} lie on the same side of their shared "
                                      "edge {}-{} (overlapping surfaces?)",
                                      t, s, a, b));
            }
          }
        }
        if (found > 1)
          input_error(scene_.file, "mesh.file",
                      fmt::format("edge {}-{} has {} triangles beside it (at most 2 allowed)", a, b,
                                  found + 1));
      }
  }

  // A half-edge of the mesh edge {p, q} in its triangle of smallest index, or -1.
  int find_halfedge(int p, int q) const {
    for (int t : around_.of(p)) {
      const auto& m = mesh_.triangles[t];
      for (int j = 0; j < 3; ++j)
        if (m[j] == p) {
          if (m[next(j)] == q) return 3 * t + j;
          if (m[next(next(j))] == q) return 3 * t + next(next(j));
        }
    }
    return -1;
  }

  void cut(int h_a, int source) {
    source_[h_a] = source_[twin_[h_a]] = source;
    cuts_.push_back(h_a);
  }

  void cut_joint_curves() {
    for (std::size_t i = 0; i < scene_.joints.size(); ++i) {
      const auto& name = scene_.joints[i].curve;
      const std::string key = fmt::format("joint.{}.curve", i);
      const auto it = mesh_.curves.find(name);
      if (it == mesh_.curves.end())
        input_error(scene_.file, key,
                    fmt::format("no physical curve \"{}\" in {} (curves: {})", name,
                                scene_.mesh.file.filename().string(), list_curves(mesh_)));
      int interior = 0;
      for (const auto& e : it->second) {
        int h = find_halfedge(e[0], e[1]);
        if (h < 0 || twin_[h] < 0) continue; // not a triangle edge, or on the outer boundary
        ++interior;
        if (source_[h] != not_cut) continue; // an earlier joint, or a repeated edge
        if (head(h) != e[0]) h = twin_[h];   // A: left of the curve's edge
        cut(h, static_cast<int>(i));
      }
      if (interior == 0)
        input_error(scene_.file, key,
                    fmt::format("physical curve \"{}\" of {} has no interior edge (a joint "
                                "must run through the rock, not only along its outer boundary; "
                                "curves: {})",
                                name, scene_.mesh.file.filename().string(), list_curves(mesh_)));
    }
  }

  // Material index of the fracture region of every triangle, -1 for continuum.
  std::vector<int> fracture_material() const {
    std::vector<int> of_region(mesh_.regions.size(), -1);
    for (std::size_t i = 0; i < scene_.materials.size(); ++i) {
      const auto& m = scene_.materials[i];
      const int r = mesh_.region_index(m.region);
      if (m.fracture != FractureModel::none && r >= 0 && of_region[r] < 0)
        of_region[r] = static_cast<int>(i);
    }
    std::vector<int> of_triangle(n_tri_, -1);
    for (int t = 0; t < n_tri_; ++t) {
      const int r = mesh_.triangle_region[t];
      if (r >= 0 && r < static_cast<int>(of_region.size())) of_triangle[t] = of_region[r];
    }
    return of_triangle;
  }

  void cut_fracture_regions() {
    const auto material = fracture_material();
    for (int h = 0; h < 3 * n_tri_; ++h) {
      const int g = twin_[h];
      if (g < h || source_[h] != not_cut) continue; // boundary, seen from the other side, or cut
      const int ma = material[h / 3], mb = material[g / 3];
      if (ma >= 0 || mb >= 0) cut(h, -1 - (ma >= 0 ? ma : mb));
    }
  }

  Topology build() {
    // corners that share an uncut edge share a node
    UnionFind corners(3 * n_tri_);
    for (int h = 0; h < 3 * n_tri_; ++h) {
      const int g = twin_[h];
      if (g < h || source_[h] != not_cut) continue;
      const int t = 3 * (h / 3), s = 3 * (g / 3);
      corners.join(h, s + next(g % 3)); // node head(h) == tail(g)
      corners.join(t + next(h % 3), g); // node tail(h) == head(g)
    }
    Topology topo;
    std::vector<int> copy_of_class(3 * n_tri_, -1);
    std::vector<int> copy(3 * n_tri_);
    for (int v = 0; v < static_cast<int>(mesh_.nodes.size()); ++v)
      for (int t : around_.of(v)) {
        const auto& m = mesh_.triangles[t];
        const int c = 3 * t + static_cast<int>(std::find(m.begin(), m.end(), v) - m.begin());
        int& id = copy_of_class[corners.find(c)];
        if (id < 0) {
          id = static_cast<int>(topo.node_origin.size());
          topo.node_origin.push_back(v);
        }
        copy[c] = id;
      }

    Mesh& out = topo.mesh;
    out.nodes.reserve(topo.node_origin.size());
    for (int v : topo.node_origin)
      out.nodes.push_back(mesh_.nodes[v]);
    out.triangles.resize(n_tri_);
    for (int t = 0; t < n_tri_; ++t)
      out.triangles[t] = {copy[3 * t], copy[3 * t + 1], copy[3 * t + 2]};
    out.triangle_region = mesh_.triangle_region;
    out.regions = mesh_.regions;

    // the copies of p and q in the triangle of half-edge h (which joins p and q)
    const auto copies = [&](int h, int p) {
      const int c0 = h, c1 = 3 * (h / 3) + next(h % 3);
      return node_at(c0) == p ? std::array<int, 2>{copy[c0], copy[c1]}
                              : std::array<int, 2>{copy[c1], copy[c0]};
    };
    for (const auto& [name, edges] : mesh_.curves) {
      auto& mapped = out.curves[name];
      mapped.reserve(edges.size());
      for (const auto& e : edges) {
        const int h = find_halfedge(e[0], e[1]);
        if (h < 0) continue;
        mapped.push_back(copies(h, e[0]));
        if (twin_[h] >= 0) mapped.push_back(copies(twin_[h], e[0]));
      }
    }

    topo.joints.reserve(cuts_.size());
    for (int h : cuts_) {
      const int g = twin_[h];
      JointElement j;
      j.triangle_a = h / 3;
      j.triangle_b = g / 3;
      const auto a = copies(h, head(h)); // p -> q in A
      const auto b = copies(g, head(h));
      j.nodes = {a[0], a[1], b[0], b[1]};
      j.source = source_[h];
      topo.joints.push_back(j);
    }
    return topo;
  }

  const Scene& scene_;
  const Mesh& mesh_;
  NodeTriangles around_;
  int n_tri_;
  std::vector<int> twin_;   // per half-edge, the other side's half-edge; -1 on the boundary
  std::vector<int> source_; // per half-edge, the cut's source (JointElement::source) or not_cut
  std::vector<int> cuts_;   // per joint element, its half-edge in triangle A
};

bool has_fracture_region(const Scene& scene, const Mesh& mesh) {
  return std::any_of(scene.materials.begin(), scene.materials.end(), [&](const Material& m) {
    return m.fracture != FractureModel::none && mesh.region_index(m.region) >= 0;
  });
}

} // namespace

Topology split_mesh(const Scene& scene, const Mesh& mesh) {
  if (scene.joints.empty() && !has_fracture_region(scene, mesh)) {
    Topology topo;
    topo.mesh = mesh;
    topo.node_origin.resize(mesh.nodes.size());
    std::iota(topo.node_origin.begin(), topo.node_origin.end(), 0);
    return topo;
  }
  return Splitter(scene, mesh).run();
}

} // namespace fdemcl
