// Node splitting and joint insertion (SPEC 1). Everything works on the half-edges of the input
// mesh's adjacency (mesh_adjacency.hpp), which the result keeps. Corners that share an uncut
// edge are joined (union-find); each resulting class is one node copy. Deterministic rules:
// - a joint edge's triangle A is the one to the left of the curve's edge as the mesh gives it
//   (so A is on one consistent side along a curve); a fracture-region edge's triangle A is the
//   one of smaller index;
// - an edge on two [[joint]] curves belongs to the first of them; a joint curve beats a fracture
//   region; an edge between two fracture regions takes the region of triangle A;
// - [[joint_set]] curves (joint_set_curve) come after the [[joint]] curves, in scene order;
// - joint elements: the [[joint]] curves in scene order, each in its edge order, then the joint
//   sets', then the fracture-region edges in order of (triangle A, its local edge);
// - node copies: in order of (input node, smallest triangle index of the fan);
// - a curve edge maps to one edge per triangle beside it, in triangle order, in its own
//   direction; curve edges that are no triangle's edge (and nodes in no triangle) are dropped.
#include "topology.hpp"

#include "joint_set_mesh.hpp"
#include "union_find.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace fdemcl {

namespace {

constexpr int not_cut = INT_MIN;

std::string list_curves(const Mesh& mesh) {
  std::string s;
  for (const auto& [name, edges] : mesh.curves)
    s += (s.empty() ? "" : ", ") + ("\"" + name + "\"");
  return s.empty() ? "none" : s;
}

class Splitter {
public:
  Splitter(const Scene& scene, const Mesh& mesh, MeshAdjacency rock)
      : scene_(scene), mesh_(mesh), rock_(std::move(rock)),
        n_tri_(static_cast<int>(mesh.triangles.size())),
        source_(3 * mesh.triangles.size(), not_cut) {}

  Topology run() {
    cut_joint_curves();
    cut_fracture_regions();
    return build();
  }

private:
  int twin(int h) const { return rock_.twin(h); }
  int from(int h) const { return rock_.from(h); }

  void cut(int h_a, int source) {
    source_[h_a] = source_[twin(h_a)] = source;
    cuts_.push_back(h_a);
  }

  // The [[joint]] curves, then the [[joint_set]] curves (sources after the joints').
  void cut_joint_curves() {
    const std::size_t n_joints = scene_.joints.size();
    for (std::size_t i = 0; i < n_joints + scene_.joint_sets.size(); ++i) {
      const bool of_set = i >= n_joints;
      const auto name = of_set ? joint_set_curve(i - n_joints) : scene_.joints[i].curve;
      const std::string key = of_set ? fmt::format("joint_set.{}.region", i - n_joints)
                                     : fmt::format("joint.{}.curve", i);
      const auto it = mesh_.curves.find(name);
      if (it == mesh_.curves.end())
        input_error(scene_.file, key,
                    fmt::format("no physical curve \"{}\" in {} (curves: {})", name,
                                scene_.mesh.file.filename().string(), list_curves(mesh_)));
      int interior = 0;
      for (const auto& e : it->second) {
        int h = rock_.edge(e[0], e[1]);
        if (h < 0 || twin(h) < 0) continue; // not a triangle edge, or on the outer boundary
        ++interior;
        if (source_[h] != not_cut) continue; // an earlier joint, or a repeated edge
        if (from(h) != e[0]) h = twin(h);    // A: left of the curve's edge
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
      const int g = twin(h);
      if (g < h || source_[h] != not_cut) continue; // boundary, seen from the other side, or cut
      const int ma = material[h / 3], mb = material[g / 3];
      if (ma >= 0 || mb >= 0) cut(h, -1 - (ma >= 0 ? ma : mb));
    }
  }

  Topology build() {
    // corners that share an uncut edge share a node
    UnionFind corners(3 * static_cast<std::size_t>(n_tri_));
    for (int h = 0; h < 3 * n_tri_; ++h) {
      const int g = twin(h);
      if (g < h || source_[h] != not_cut) continue;
      corners.unite(h, MeshAdjacency::next(g)); // node from(h) == to(g)
      corners.unite(MeshAdjacency::next(h), g); // node to(h) == from(g)
    }
    Topology topo;
    std::vector<int> copy_of_class(3 * n_tri_, -1);
    std::vector<int> copy(3 * n_tri_);
    for (int v = 0; v < static_cast<int>(mesh_.nodes.size()); ++v)
      for (int c : rock_.corners(v)) { // in triangle order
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
      const int c0 = h, c1 = MeshAdjacency::next(h);
      return from(c0) == p ? std::array<int, 2>{copy[c0], copy[c1]}
                           : std::array<int, 2>{copy[c1], copy[c0]};
    };
    for (const auto& [name, edges] : mesh_.curves) {
      auto& mapped = out.curves[name];
      mapped.reserve(edges.size());
      for (const auto& e : edges) {
        const int h = rock_.edge(e[0], e[1]);
        if (h < 0) continue;
        mapped.push_back(copies(h, e[0]));
        if (twin(h) >= 0) mapped.push_back(copies(twin(h), e[0]));
      }
    }

    topo.joints.reserve(cuts_.size());
    for (int h : cuts_) {
      const int g = twin(h);
      JointElement j;
      j.triangle_a = MeshAdjacency::triangle(h);
      j.triangle_b = MeshAdjacency::triangle(g);
      j.faces = {h, g};
      const auto a = copies(h, from(h)); // p -> q in A
      const auto b = copies(g, from(h));
      j.nodes = {a[0], a[1], b[0], b[1]};
      j.source = source_[h];
      topo.joints.push_back(j);
    }
    // the input mesh's twins, kept for the later stages (same triangles and corners)
    topo.adjacency = rock_.renumbered(out.triangles, out.nodes.size());
    return topo;
  }

  const Scene& scene_;
  const Mesh& mesh_;
  MeshAdjacency rock_; // of the input mesh
  int n_tri_;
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
  MeshAdjacency rock;
  try {
    rock = MeshAdjacency(mesh.triangles, mesh.nodes.size());
  } catch (const std::invalid_argument& e) {
    input_error(scene.file, "mesh.file", e.what());
  }
  if (scene.joints.empty() && scene.joint_sets.empty() && !has_fracture_region(scene, mesh)) {
    Topology topo;
    topo.mesh = mesh;
    topo.adjacency = std::move(rock);
    topo.node_origin.resize(mesh.nodes.size());
    std::iota(topo.node_origin.begin(), topo.node_origin.end(), 0);
    return topo;
  }
  return Splitter(scene, mesh, std::move(rock)).run();
}

} // namespace fdemcl
