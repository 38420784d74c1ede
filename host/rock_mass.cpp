#include "rock_mass.hpp"

#include "union_find.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace fdemcl {

namespace {

// The set's joint elements as reference segments (a0 -> a1).
struct SetSegments {
  std::vector<int> joints; // indices into model.joints
  std::vector<std::array<std::array<double, 2>, 2>> segments;
};

SetSegments segments_of_set(const Model& model, int set) {
  SetSegments s;
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint4& joint = model.joints[j];
    if (joint.joint_set != set) continue;
    s.joints.push_back(static_cast<int>(j));
    s.segments.push_back({model.X[joint.nodes[0]], model.X[joint.nodes[1]]});
  }
  return s;
}

// Chains of the set's elements joined at mesh vertices (node_origin of a0, a1): where another
// set crosses, the set's elements on either side share the vertex and stay one joint.
int count_traces(const Model& model, const std::vector<int>& joints) {
  if (joints.empty()) return 0;
  const std::size_t n = *std::max_element(model.node_origin.begin(), model.node_origin.end()) + 1;
  UnionFind vertices(n);
  std::vector<char> used(n, 0);
  for (int j : joints) {
    const int a = model.node_origin[model.joints[j].nodes[0]];
    const int b = model.node_origin[model.joints[j].nodes[1]];
    vertices.unite(a, b);
    used[a] = used[b] = 1;
  }
  std::vector<char> root(n, 0);
  int traces = 0;
  for (std::size_t v = 0; v < n; ++v)
    if (used[v] && !root[vertices.find(static_cast<int>(v))]) {
      root[vertices.find(static_cast<int>(v))] = 1;
      ++traces;
    }
  return traces;
}

// Area of the triangles of the set's region (the material whose region it names).
double region_area(const Scene& scene, const Model& model, const std::string& region) {
  double area = 0.0;
  for (std::size_t t = 0; t < model.n_triangles(); ++t)
    if (scene.materials[model.material[t]].region == region) area += model.area[t];
  return area;
}

// Scanlines along the normal n of direction d, at offsets across the region's extent along d;
// on each the distances between consecutive crossings of the set's segments.
void measure_spacing(const Scene& scene, const Model& model, const std::string& region,
                     const SetSegments& set, double theta, JointSetStats& out) {
  const std::array<double, 2> d{std::cos(theta), std::sin(theta)}, n{-d[1], d[0]};
  const auto along = [&](const std::array<double, 2>& p) { return p[0] * d[0] + p[1] * d[1]; };
  const auto across = [&](const std::array<double, 2>& p) { return p[0] * n[0] + p[1] * n[1]; };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t t = 0; t < model.n_triangles(); ++t) {
    if (scene.materials[model.material[t]].region != region) continue;
    for (int k : model.triangles[t]) {
      lo = std::min(lo, along(model.X[k]));
      hi = std::max(hi, along(model.X[k]));
    }
  }
  out.scanlines = joint_set_scanlines;
  double sum = 0.0;
  const double eps = 1e-9 * std::max(hi - lo, 1e-300);
  for (int i = 0; i < joint_set_scanlines; ++i) {
    const double c = lo + (i + 0.5) / joint_set_scanlines * (hi - lo);
    std::vector<double> hits;
    for (const auto& s : set.segments) {
      const double s0 = along(s[0]) - c, s1 = along(s[1]) - c;
      // half-open, so a chain's shared node on the scanline is crossed once
      if (!((s0 <= 0 && s1 > 0) || (s1 <= 0 && s0 > 0))) continue;
      const double w = s0 / (s0 - s1);
      hits.push_back((1 - w) * across(s[0]) + w * across(s[1]));
    }
    std::sort(hits.begin(), hits.end());
    for (std::size_t k = 1; k < hits.size(); ++k) {
      const double gap = hits[k] - hits[k - 1];
      if (gap <= eps) continue; // one joint met twice (where two of its elements meet)
      sum += gap;
      ++out.spacing_samples;
    }
  }
  out.spacing = out.spacing_samples > 0 ? sum / out.spacing_samples
                                        : std::numeric_limits<double>::quiet_NaN();
}

} // namespace

std::vector<JointSetStats> joint_set_stats(const Scene& scene, const Model& model) {
  std::vector<JointSetStats> stats;
  for (std::size_t k = 0; k < scene.joint_sets.size(); ++k) {
    JointSetStats st;
    st.set = static_cast<int>(k);
    const SetSegments set = segments_of_set(model, st.set);
    st.elements = static_cast<int>(set.joints.size());
    st.joints = count_traces(model, set.joints);
    // axial mean: directions theta and theta + pi are one, so average (cos 2 theta, sin 2 theta)
    double c2 = 0.0, s2 = 0.0;
    for (const auto& s : set.segments) {
      const double dx = s[1][0] - s[0][0], dy = s[1][1] - s[0][1];
      const double length = std::hypot(dx, dy);
      st.length += length;
      if (length > 0) {
        c2 += (dx * dx - dy * dy) / length; // L cos 2 theta
        s2 += 2 * dx * dy / length;         // L sin 2 theta
      }
    }
    double theta = 0.5 * std::atan2(s2, c2); // (-pi/2, pi/2]
    if (theta <= -0.5 * std::numbers::pi) theta += std::numbers::pi;
    st.orientation = theta * 180.0 / std::numbers::pi;
    st.area = region_area(scene, model, scene.joint_sets[k].region);
    st.p21 = st.area > 0 ? st.length / st.area : 0.0;
    measure_spacing(scene, model, scene.joint_sets[k].region, set, theta, st);
    stats.push_back(st);
  }
  return stats;
}

std::vector<Fragment> insitu_blocks(const Model& model) {
  std::vector<std::array<int, 4>> nodes;
  std::vector<bool> intact;
  for (const Joint4& j : model.joints) {
    nodes.push_back(j.nodes);
    intact.push_back(!j.pre_existing);
  }
  const std::vector<std::array<double, 2>> v(model.n_nodes(), {0.0, 0.0});
  return find_fragments(model.X, v, model.triangles, nodes, intact);
}

Json joint_set_summary(const std::vector<JointSetStats>& stats) {
  Json sets = Json::array();
  for (const JointSetStats& s : stats)
    sets.push_back({{"set", s.set},
                    {"joints", s.joints},
                    {"elements", s.elements},
                    {"length", s.length},
                    {"area", s.area},
                    {"p21", s.p21},
                    {"orientation", s.orientation},
                    {"spacing", s.spacing},
                    {"spacing_samples", s.spacing_samples},
                    {"scanlines", s.scanlines}});
  return sets;
}

} // namespace fdemcl
