#include "fragments.hpp"

#include "atomic_file.hpp"
#include "union_find.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace fdemcl {

namespace fs = std::filesystem;

namespace {

void check_node(int node, std::size_t n_nodes, const char* what, std::size_t index) {
  if (node < 0 || static_cast<std::size_t>(node) >= n_nodes)
    throw std::invalid_argument(fmt::format("find_fragments: {} {} uses node {}, expected 0..{}",
                                            what, index, node, n_nodes - 1));
}

// Running sums for one fragment.
struct Accumulator {
  double area = 0.0;
  double ax = 0.0, ay = 0.0, avx = 0.0, avy = 0.0; // area-weighted
  double cx = 0.0, cy = 0.0, vx = 0.0, vy = 0.0;   // unweighted, for zero-area fragments
  int triangles = 0;
  int first_triangle = 0;
};

} // namespace

std::vector<Fragment> find_fragments(const std::vector<std::array<double, 2>>& x,
                                     const std::vector<std::array<double, 2>>& v,
                                     const std::vector<std::array<int, 3>>& triangles,
                                     const std::vector<std::array<int, 4>>& joint_nodes,
                                     const std::vector<bool>& joint_intact,
                                     std::vector<int>* fragment_of_triangle) {
  const std::size_t n_nodes = x.size();
  if (v.size() != n_nodes)
    throw std::invalid_argument(fmt::format(
        "find_fragments: {} velocities for {} nodes, expected one per node", v.size(), n_nodes));
  if (joint_intact.size() != joint_nodes.size())
    throw std::invalid_argument(
        fmt::format("find_fragments: {} joint states for {} joints, expected one per joint",
                    joint_intact.size(), joint_nodes.size()));
  if (n_nodes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument("find_fragments: too many nodes for int indices");

  // Components of nodes: a triangle ties its 3 nodes together, so triangles sharing a node end
  // up in one set; an intact joint ties a0 (on triangle A) to b0 (on triangle B).
  UnionFind sets(n_nodes);
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    for (int k = 0; k < 3; ++k)
      check_node(tri[k], n_nodes, "triangle", t);
    sets.unite(tri[0], tri[1]);
    sets.unite(tri[0], tri[2]);
  }
  for (std::size_t j = 0; j < joint_nodes.size(); ++j) {
    const auto& nodes = joint_nodes[j];
    for (int k = 0; k < 4; ++k)
      check_node(nodes[k], n_nodes, "joint", j);
    if (joint_intact[j]) sets.unite(nodes[0], nodes[2]);
  }

  // Number the components in order of their first triangle and sum each one.
  std::vector<int> component_of_root(n_nodes, -1);
  std::vector<int> component(triangles.size());
  std::vector<Accumulator> sums;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const int root = sets.find(tri[0]);
    int& c = component_of_root[root];
    if (c < 0) {
      c = static_cast<int>(sums.size());
      sums.emplace_back();
      sums.back().first_triangle = static_cast<int>(t);
    }
    component[t] = c;

    const auto& p0 = x[tri[0]];
    const auto& p1 = x[tri[1]];
    const auto& p2 = x[tri[2]];
    const double area =
        0.5 * std::abs((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1]));
    const double cx = (p0[0] + p1[0] + p2[0]) / 3.0;
    const double cy = (p0[1] + p1[1] + p2[1]) / 3.0;
    const double vx = (v[tri[0]][0] + v[tri[1]][0] + v[tri[2]][0]) / 3.0;
    const double vy = (v[tri[0]][1] + v[tri[1]][1] + v[tri[2]][1]) / 3.0;

    Accumulator& s = sums[c];
    s.area += area;
    s.ax += area * cx;
    s.ay += area * cy;
    s.avx += area * vx;
    s.avy += area * vy;
    s.cx += cx;
    s.cy += cy;
    s.vx += vx;
    s.vy += vy;
    ++s.triangles;
  }

  // Largest first; equal areas in order of their first triangle, so the ids are reproducible.
  std::vector<int> order(sums.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (sums[a].area != sums[b].area) return sums[a].area > sums[b].area;
    return sums[a].first_triangle < sums[b].first_triangle;
  });
  std::vector<int> id_of_component(sums.size());
  std::vector<Fragment> fragments(sums.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const Accumulator& s = sums[order[i]];
    id_of_component[order[i]] = static_cast<int>(i);
    Fragment& f = fragments[i];
    f.id = static_cast<int>(i);
    f.area = s.area;
    f.equivalent_diameter = 2.0 * std::sqrt(s.area / std::numbers::pi);
    f.triangles = s.triangles;
    if (s.area > 0.0) {
      f.centroid = {s.ax / s.area, s.ay / s.area};
      f.velocity = {s.avx / s.area, s.avy / s.area};
    } else { // only degenerate triangles: plain means instead of 0 / 0
      const double n = s.triangles;
      f.centroid = {s.cx / n, s.cy / n};
      f.velocity = {s.vx / n, s.vy / n};
    }
  }

  if (fragment_of_triangle) {
    fragment_of_triangle->resize(triangles.size());
    for (std::size_t t = 0; t < triangles.size(); ++t)
      (*fragment_of_triangle)[t] = id_of_component[component[t]];
  }
  return fragments;
}

namespace {

// The passing curve's points (size ascending, cumulative area fraction); empty without area.
std::vector<std::pair<double, double>> passing_curve(const std::vector<Fragment>& fragments) {
  std::vector<std::pair<double, double>> curve; // (size, area), then (size, fraction)
  curve.reserve(fragments.size());
  double total = 0.0;
  for (const Fragment& f : fragments) {
    curve.emplace_back(f.equivalent_diameter, f.area);
    total += f.area;
  }
  if (!(total > 0.0)) return {};
  std::sort(curve.begin(), curve.end());
  double cumulative = 0.0;
  for (auto& point : curve) {
    cumulative += point.second;
    point.second = cumulative / total;
  }
  curve.back().second = 1.0; // no rounding shortfall at the top
  return curve;
}

double passing_size(const std::vector<std::pair<double, double>>& curve, double p) {
  if (curve.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto above = std::lower_bound(curve.begin(), curve.end(), p,
                                      [](const auto& point, double q) { return point.second < q; });
  if (above == curve.begin()) return curve.front().first;
  if (above == curve.end()) return curve.back().first;
  const auto below = std::prev(above);
  // below->second < p <= above->second, so the fractions differ.
  const double w = (p - below->second) / (above->second - below->second);
  return below->first + w * (above->first - below->first);
}

} // namespace

double passing_size(const std::vector<Fragment>& fragments, double p) {
  if (!(p > 0.0 && p <= 1.0))
    throw std::invalid_argument(fmt::format("passing_size: fraction {}, expected 0 < p <= 1", p));
  return passing_size(passing_curve(fragments), p);
}

FragmentStats fragment_stats(const std::vector<Fragment>& fragments, double oversize) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  FragmentStats stats;
  stats.count = static_cast<int>(fragments.size());
  stats.oversize = oversize;
  const auto curve = passing_curve(fragments);
  stats.x50 = passing_size(curve, 0.5);
  stats.x80 = passing_size(curve, 0.8);
  stats.largest = fragments.empty() ? nan : 0.0;
  double total = 0.0, over = 0.0;
  for (const Fragment& f : fragments) {
    stats.largest = std::max(stats.largest, f.equivalent_diameter);
    total += f.area;
    if (f.equivalent_diameter > oversize) over += f.area;
  }
  stats.oversize_fraction = total > 0.0 ? over / total : 0.0;
  return stats;
}

Json fragment_summary(const FragmentStats& stats) {
  return {{"count", stats.count},       {"x50", stats.x50},
          {"x80", stats.x80},           {"largest", stats.largest},
          {"oversize", stats.oversize}, {"oversize_fraction", stats.oversize_fraction}};
}

void write_fragments_csv(const fs::path& file, const std::vector<Fragment>& fragments) {
  fmt::memory_buffer buffer;
  auto text = std::back_inserter(buffer);
  fmt::format_to(text, "id,area,equivalent_diameter,centroid_x,centroid_y,velocity_x,velocity_y,"
                       "triangles\n");
  // "{}" gives the shortest text that reads back to the same double.
  for (const Fragment& f : fragments)
    fmt::format_to(text, "{},{},{},{},{},{},{},{}\n", f.id, f.area, f.equivalent_diameter,
                   f.centroid[0], f.centroid[1], f.velocity[0], f.velocity[1], f.triangles);
  write_text_atomically(file, {buffer.data(), buffer.size()});
}

} // namespace fdemcl
