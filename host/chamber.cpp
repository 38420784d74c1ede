// Chamber geometry (SPEC 7): reach (a breadth-first search over broken joints sharing mesh
// vertices), faces, and the exact and approximate chamber areas.
#include "chamber.hpp"

#include "kernels/fdem_shared.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fdemcl {

namespace {

using Point = std::array<double, 2>;

Point minus(const Point& a, const Point& b) {
  return {a[0] - b[0], a[1] - b[1]};
}
double cross(const Point& a, const Point& b) {
  return a[0] * b[1] - a[1] * b[0];
}
double dot(const Point& a, const Point& b) {
  return a[0] * b[0] + a[1] * b[1];
}

// Signed area of the intersection of the disc of radius r about the origin with the triangle
// (origin, p, q): positive when p -> q runs counter-clockwise about the origin. Closed form: the
// segment p -> q is split where it crosses the circle; a piece inside the disc adds its straight
// triangle (cross / 2), a piece outside adds the circular sector r^2 theta / 2 it subtends.
double disc_wedge_area(const Point& p, const Point& q, double r) {
  const Point d = minus(q, p);
  const double a = dot(d, d);
  if (a == 0) return 0;
  const double b = dot(p, d), c = dot(p, p) - r * r;
  double t[4] = {0, 0, 0, 1};
  int n = 1;
  const double disc = b * b - a * c;
  if (disc > 0) {
    const double s = std::sqrt(disc);
    // the two roots, computed without cancellation
    const double q0 = b >= 0 ? -(b + s) : -(b - s);
    double r1 = q0 / a, r2 = q0 != 0 ? c / q0 : r1;
    if (r1 > r2) std::swap(r1, r2);
    if (r1 > 0 && r1 < 1) t[n++] = r1;
    if (r2 > 0 && r2 < 1) t[n++] = r2;
  }
  t[n] = 1;
  double area = 0;
  for (int i = 0; i < n; ++i) {
    const Point s0{p[0] + t[i] * d[0], p[1] + t[i] * d[1]};
    const Point s1{p[0] + t[i + 1] * d[0], p[1] + t[i + 1] * d[1]};
    const double tm = 0.5 * (t[i] + t[i + 1]);
    const Point m{p[0] + tm * d[0], p[1] + tm * d[1]};
    if (dot(m, m) <= r * r)
      area += 0.5 * cross(s0, s1);
    else
      area += 0.5 * r * r * std::atan2(cross(s0, s1), dot(s0, s1));
  }
  return area;
}

// Distance from the origin to the segment p -> q.
double segment_distance(const Point& p, const Point& q) {
  const Point d = minus(q, p);
  const double a = dot(d, d);
  const double t = a > 0 ? std::clamp(-dot(p, d) / a, 0.0, 1.0) : 0.0;
  return std::hypot(p[0] + t * d[0], p[1] + t * d[1]);
}

// Distance from the origin to the triangle (p0, p1, p2), counter-clockwise: 0 inside.
double triangle_distance(const Point& p0, const Point& p1, const Point& p2) {
  const Point o{0, 0};
  if (cross(minus(p1, p0), minus(o, p0)) >= 0 && cross(minus(p2, p1), minus(o, p1)) >= 0 &&
      cross(minus(p0, p2), minus(o, p2)) >= 0)
    return 0;
  return std::min({segment_distance(p0, p1), segment_distance(p1, p2), segment_distance(p2, p0)});
}

// Offsets and entries of a grouping of `n` items into `groups` by key(item) (counting sort).
template <class Key>
void group(int groups, int n, Key key, std::vector<int>& offset, std::vector<int>& entries) {
  offset.assign(groups + 1, 0);
  for (int i = 0; i < n; ++i)
    for (int g : key(i))
      if (g >= 0) ++offset[g + 1];
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  entries.assign(offset.back(), 0);
  std::vector<int> fill(offset.begin(), offset.end() - 1);
  for (int i = 0; i < n; ++i)
    for (int g : key(i))
      if (g >= 0) entries[fill[g]++] = i;
}

} // namespace

ChamberGeometry::ChamberGeometry(const Model& model) : model_(&model) {
  const int n_nodes = static_cast<int>(model.X.size());
  const int n_tri = static_cast<int>(model.triangles.size());
  const int n_joints = static_cast<int>(model.joints.size());
  auto origin = [&](int c) { return model.node_origin.empty() ? c : model.node_origin[c]; };
  int n_vertices = 0;
  for (int c = 0; c < n_nodes; ++c)
    n_vertices = std::max(n_vertices, origin(c) + 1);

  // mesh vertex -> joints touching it (a0/b0 and a1/b1 are the same vertex)
  group(
      n_vertices, n_joints,
      [&](int j) {
        const auto& n = model.joints[j].nodes;
        const int v0 = origin(n[0]), v1 = origin(n[1]);
        return std::array<int, 2>{v0, v1 != v0 ? v1 : -1};
      },
      vertex_joint_offset_, vertex_joints_);

  // mesh vertex -> triangle corners, sorted counter-clockwise by the direction of the
  // triangle's reference centroid (the triangles about a vertex do not overlap, so this is
  // their order about it)
  group(
      n_vertices, 3 * n_tri,
      [&](int c) { return std::array<int, 1>{origin(model.triangles[c / 3][c % 3])}; },
      ring_offset_, ring_);
  ring_position_.assign(3 * n_tri, -1);
  std::vector<double> angle(3 * n_tri, 0);
  for (int t = 0; t < n_tri; ++t) {
    const auto& tri = model.triangles[t];
    const Point g{(model.X[tri[0]][0] + model.X[tri[1]][0] + model.X[tri[2]][0]) / 3,
                  (model.X[tri[0]][1] + model.X[tri[1]][1] + model.X[tri[2]][1]) / 3};
    for (int k = 0; k < 3; ++k) {
      const Point d = minus(g, model.X[tri[k]]);
      angle[3 * t + k] = std::atan2(d[1], d[0]);
    }
  }
  for (int v = 0; v < n_vertices; ++v) {
    const auto b = ring_.begin() + ring_offset_[v], e = ring_.begin() + ring_offset_[v + 1];
    std::sort(b, e, [&](int c0, int c1) { return angle[c0] < angle[c1]; });
    for (int i = ring_offset_[v]; i < ring_offset_[v + 1]; ++i)
      ring_position_[ring_[i]] = i;
  }

  // the holes' wall vertices and reference areas (gas on the right of a -> b: b -> a runs
  // counter-clockwise about the hole)
  for (const auto& hole : model.holes) {
    std::vector<int> vertices;
    double area = 0;
    const Point o = hole.edges.empty() ? Point{0, 0} : model.X[hole.edges[0][0]];
    for (const auto& e : hole.edges) {
      vertices.push_back(origin(e[0]));
      vertices.push_back(origin(e[1]));
      area += 0.5 * cross(minus(model.X[e[1]], o), minus(model.X[e[0]], o));
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    hole_vertices_.push_back(std::move(vertices));
    hole_area_.push_back(area);
  }
}

std::vector<int> ChamberGeometry::reach(int hole, const std::vector<int>& joint_flags,
                                        const std::vector<std::array<double, 2>>& x,
                                        std::array<double, 2> center, double radius) const {
  const Model& m = *model_;
  const auto& walls = hole_vertices_.at(hole);
  if (joint_flags.size() != m.joints.size() || x.size() != m.X.size())
    throw std::invalid_argument("ChamberGeometry::reach: joint_flags or x of the wrong size");
  auto origin = [&](int c) { return m.node_origin.empty() ? c : m.node_origin[c]; };
  auto eligible = [&](int j) {
    if (!(joint_flags[j] & JOINT_BROKEN)) return false;
    Point mid{0, 0};
    for (int n : m.joints[j].nodes)
      for (int d = 0; d < 2; ++d)
        mid[d] += 0.25 * x[n][d];
    return std::hypot(mid[0] - center[0], mid[1] - center[1]) <= radius;
  };
  // 0 unseen, 1 in the chamber, 2 seen and not eligible
  std::vector<char> state(m.joints.size(), 0);
  std::vector<int> found, queue;
  auto visit_vertex = [&](int v) {
    for (int i = vertex_joint_offset_[v]; i < vertex_joint_offset_[v + 1]; ++i) {
      const int j = vertex_joints_[i];
      if (state[j]) continue;
      state[j] = eligible(j) ? 1 : 2;
      if (state[j] == 1) queue.push_back(j);
    }
  };
  for (int v : walls)
    visit_vertex(v);
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const auto& n = m.joints[queue[q]].nodes;
    visit_vertex(origin(n[0]));
    if (origin(n[1]) != origin(n[0])) visit_vertex(origin(n[1]));
  }
  found = queue;
  std::sort(found.begin(), found.end());
  return found;
}

std::vector<GasFace> ChamberGeometry::faces(const std::vector<int>& holes,
                                            const std::vector<int>& chamber_joints) const {
  const Model& m = *model_;
  std::vector<int> h = holes, js = chamber_joints;
  std::sort(h.begin(), h.end());
  h.erase(std::unique(h.begin(), h.end()), h.end());
  std::sort(js.begin(), js.end());
  js.erase(std::unique(js.begin(), js.end()), js.end());
  std::vector<GasFace> out;
  for (int i : h)
    for (const auto& e : m.holes.at(i).edges)
      out.push_back({e[1], e[0], e[2], -1});
  for (int j : js) {
    const auto& joint = m.joints.at(j);
    const auto& n = joint.nodes;
    // triangle A runs a0 -> a1 counter-clockwise, triangle B runs b1 -> b0
    out.push_back({n[1], n[0], MeshAdjacency::triangle(joint.faces[0]), j});
    out.push_back({n[2], n[3], MeshAdjacency::triangle(joint.faces[1]), j});
  }
  return out;
}

std::vector<std::array<int, 2>>
ChamberGeometry::loop_segments(const std::vector<GasFace>& faces,
                               const std::vector<int>& chamber_joints) const {
  const Model& m = *model_;
  std::vector<std::array<int, 2>> segments;
  if (faces.empty()) return segments;
  std::vector<int> js = chamber_joints;
  std::sort(js.begin(), js.end());
  auto corner = [&](int t, int node) {
    const auto& tri = m.triangles.at(t);
    for (int k = 0; k < 3; ++k)
      if (tri[k] == node) return 3 * t + k;
    throw std::invalid_argument("ChamberGeometry::loop_segments: face node " +
                                std::to_string(node) + " is not in its triangle " +
                                std::to_string(t));
  };

  // departure corners: each face leaves its triangle's corner at `from`
  std::vector<int> departures;
  departures.reserve(faces.size());
  for (const auto& f : faces) {
    if (f.joint >= 0 && !std::binary_search(js.begin(), js.end(), f.joint))
      throw std::invalid_argument("ChamberGeometry::loop_segments: a face of joint " +
                                  std::to_string(f.joint) + ", which is not in chamber_joints");
    departures.push_back(corner(f.triangle, f.from));
  }
  std::sort(departures.begin(), departures.end());

  for (const auto& f : faces) {
    segments.push_back({f.from, f.to});
    // the closing segment at `to`: turn counter-clockwise through the bonded fan to the corner
    // the loop leaves from
    const int start = corner(f.triangle, f.to);
    const int v = m.node_origin.empty() ? f.to : m.node_origin[f.to];
    const int b = ring_offset_[v], n = ring_offset_[v + 1] - b;
    int pos = ring_position_[start] - b;
    for (int step = 0; step < n; ++step) {
      const int c = ring_[b + pos];
      if (std::binary_search(departures.begin(), departures.end(), c)) {
        const int next = m.triangles[c / 3][c % 3];
        if (next != f.to) segments.push_back({f.to, next});
        break;
      }
      pos = (pos + 1) % n;
    }
  }
  return segments;
}

double ChamberGeometry::exact_area(const std::vector<GasFace>& faces,
                                   const std::vector<int>& chamber_joints,
                                   const std::vector<std::array<double, 2>>& x) const {
  if (faces.empty()) return 0;
  if (x.size() != model_->X.size())
    throw std::invalid_argument("ChamberGeometry::exact_area: x of the wrong size");
  return loop_area(loop_segments(faces, chamber_joints), x);
}

double loop_area(const std::vector<std::array<int, 2>>& segments,
                 const std::vector<std::array<double, 2>>& x) {
  if (segments.empty()) return 0;
  // positions relative to a point on the chamber, for accuracy
  const Point o = x[segments[0][0]];
  double area = 0;
  for (const auto& [p, q] : segments)
    area += 0.5 * cross(minus(x[p], o), minus(x[q], o));
  return area;
}

double ChamberGeometry::disc_area(std::array<double, 2> center, double radius) const {
  const Model& m = *model_;
  if (!(radius > 0)) return 0;
  const double r2 = radius * radius;
  double area = 0;
  for (const auto& tri : m.triangles) {
    const Point p0 = minus(m.X[tri[0]], center), p1 = minus(m.X[tri[1]], center),
                p2 = minus(m.X[tri[2]], center);
    const double lo_x = std::min({p0[0], p1[0], p2[0]}), hi_x = std::max({p0[0], p1[0], p2[0]});
    const double lo_y = std::min({p0[1], p1[1], p2[1]}), hi_y = std::max({p0[1], p1[1], p2[1]});
    if (lo_x >= radius || hi_x <= -radius || lo_y >= radius || hi_y <= -radius) continue;
    if (dot(p0, p0) <= r2 && dot(p1, p1) <= r2 && dot(p2, p2) <= r2)
      area += 0.5 * cross(minus(p1, p0), minus(p2, p0)); // inside the (convex) disc
    else
      area += disc_wedge_area(p0, p1, radius) + disc_wedge_area(p1, p2, radius) +
              disc_wedge_area(p2, p0, radius);
  }
  for (const auto& hole : m.holes)
    for (const auto& e : hole.edges)
      area += disc_wedge_area(minus(m.X[e[1]], center), minus(m.X[e[0]], center), radius);
  return area;
}

double ChamberGeometry::approx_area(int hole, std::array<double, 2> center, double radius,
                                    const std::vector<std::array<double, 2>>& x) const {
  const Model& m = *model_;
  const double floor = 1e-6 * hole_area_.at(hole);
  if (x.size() != m.X.size())
    throw std::invalid_argument("ChamberGeometry::approx_area: x of the wrong size");
  const double r2 = radius * radius;
  double inside = 0, cut = 0;
  for (const auto& tri : m.triangles) {
    const Point p0 = minus(x[tri[0]], center), p1 = minus(x[tri[1]], center),
                p2 = minus(x[tri[2]], center);
    const double a = 0.5 * cross(minus(p1, p0), minus(p2, p0));
    const double far = std::max({dot(p0, p0), dot(p1, p1), dot(p2, p2)});
    if (far <= r2)
      inside += a;
    else if (triangle_distance(p0, p1, p2) < radius)
      cut += a;
  }
  return std::max(disc_area(center, radius) - inside - 0.5 * cut, floor);
}

} // namespace fdemcl
