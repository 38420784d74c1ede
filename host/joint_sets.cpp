// Joint sets: sampling, lay-out, clipping and the planar network (joint_sets.hpp).
#include "joint_sets.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace fdemcl {

namespace {

using Point = std::array<double, 2>;

Point operator-(const Point& a, const Point& b) {
  return {a[0] - b[0], a[1] - b[1]};
}
Point operator+(const Point& a, const Point& b) {
  return {a[0] + b[0], a[1] + b[1]};
}
Point operator*(double k, const Point& a) {
  return {k * a[0], k * a[1]};
}
double dot(const Point& a, const Point& b) {
  return a[0] * b[0] + a[1] * b[1];
}
double cross(const Point& a, const Point& b) {
  return a[0] * b[1] - a[1] * b[0];
}
double length(const Segment& s) {
  return std::hypot(s.b[0] - s.a[0], s.b[1] - s.a[1]);
}

} // namespace

// -------------------------------------------------------------------------------------------
// Sampling.

double JointRng::uniform() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double JointRng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double r = std::sqrt(-2.0 * std::log(1.0 - uniform())); // 1 - U in (0, 1]: no log(0)
  const double phi = 2.0 * std::numbers::pi * uniform();
  spare_ = r * std::sin(phi);
  has_spare_ = true;
  return r * std::cos(phi);
}

double JointRng::exponential(double mean) {
  return -mean * std::log(1.0 - uniform());
}

double JointRng::lognormal(double mean, double sd) {
  // the mean and standard deviation of exp(mu + sigma Z) are the given ones
  const double sigma2 = std::log1p((sd / mean) * (sd / mean));
  return std::exp(std::log(mean) - 0.5 * sigma2 + std::sqrt(sigma2) * normal());
}

// Best and Fisher's rejection sampler (Appl. Statist. 28, 1979): a wrapped Cauchy envelope,
// about 1.5 draws per angle at any kappa.
double JointRng::von_mises(double kappa) {
  const double tau = 1.0 + std::sqrt(1.0 + 4.0 * kappa * kappa);
  const double rho = (tau - std::sqrt(2.0 * tau)) / (2.0 * kappa);
  const double r = (1.0 + rho * rho) / (2.0 * rho);
  for (;;) {
    const double z = std::cos(std::numbers::pi * uniform());
    const double f = (1.0 + r * z) / (r + z);
    const double c = kappa * (r - f);
    const double u2 = 1.0 - uniform(); // (0, 1]
    const double u3 = uniform();
    if (c * (2.0 - c) - u2 > 0.0 || std::log(c / u2) + 1.0 - c >= 0.0)
      return (u3 < 0.5 ? -1.0 : 1.0) * std::acos(std::clamp(f, -1.0, 1.0));
  }
}

double JointRng::draw(Scatter d, double mean, double spread) {
  switch (d) {
  case Scatter::exponential:
    return exponential(mean);
  case Scatter::lognormal:
    return lognormal(mean, spread);
  default:
    return mean;
  }
}

// -------------------------------------------------------------------------------------------
// Lay-out and clipping.

std::array<double, 4> bounding_box(const std::vector<Segment>& boundary) {
  std::array<double, 4> box{1e300, 1e300, -1e300, -1e300};
  for (const auto& s : boundary)
    for (const auto& p : {s.a, s.b})
      box = {std::min(box[0], p[0]), std::min(box[1], p[1]), std::max(box[2], p[0]),
             std::max(box[3], p[1])};
  return box;
}

std::vector<Segment> lay_out_joint_set(const JointSet& set, const std::array<double, 4>& box,
                                       std::size_t max_traces) {
  JointRng rng(set.seed);
  const double theta = set.angle * std::numbers::pi / 180.0;
  const Point t{std::cos(theta), std::sin(theta)}, n{-t[1], t[0]};
  const Point c{(box[0] + box[2]) / 2, (box[1] + box[3]) / 2};
  const double diag = std::hypot(box[2] - box[0], box[3] - box[1]);
  double dmin = 1e300, dmax = -1e300, smin = 1e300, smax = -1e300; // along n and t, from c
  for (double x : {box[0], box[2]})
    for (double y : {box[1], box[3]}) {
      const Point q = Point{x, y} - c;
      dmin = std::min(dmin, dot(q, n));
      dmax = std::max(dmax, dot(q, n));
      smin = std::min(smin, dot(q, t));
      smax = std::max(smax, dot(q, t));
    }
  const auto too_many = [&] {
    throw std::invalid_argument(fmt::format(
        "more than {} joints in the region's box (spacing or trace length too small)", max_traces));
  };
  const auto spacing = [&] {
    return rng.draw(set.spacing_distribution, set.spacing, set.spacing_spread);
  };
  // Line positions along n, relative to the box's centre. Every pass keeps a line or steps
  // towards the box, and both are counted: a spacing too small to move d (1e-320) would keep
  // lines without end, a tiny one (1e-9 in a box of metres) billions before the traces are.
  std::vector<double> lines;
  if (set.origin) {
    const double d0 = dot(*set.origin - c, n);
    std::size_t outside = 0; // passes before the line reaches the box
    const auto keep = [&](double d, bool inside) {
      if (inside)
        lines.push_back(d);
      else
        ++outside;
      if (lines.size() > max_traces || outside > max_traces) too_many();
    };
    for (double d = d0; d <= dmax; d += spacing())
      keep(d, d >= dmin);
    for (double d = d0 - spacing(); d >= dmin; d -= spacing())
      keep(d, d <= dmax);
  } else {
    for (double d = dmin + rng.uniform() * spacing(); d <= dmax; d += spacing()) {
      lines.push_back(d);
      if (lines.size() > max_traces) too_many();
    }
  }
  // A trace's direction: the mean's, turned by its own scatter.
  const auto direction = [&] {
    double delta = 0.0;
    if (set.angle_distribution == Scatter::normal)
      delta = set.angle_scatter * std::numbers::pi / 180.0 * rng.normal();
    else if (set.angle_distribution == Scatter::fisher) {
      const double sigma = set.angle_scatter * std::numbers::pi / 180.0;
      delta = rng.von_mises(1.0 / (sigma * sigma));
    }
    return Point{std::cos(theta + delta), std::sin(theta + delta)};
  };
  std::vector<Segment> traces;
  for (double d : lines) {
    const Point p = c + d * n;
    if (!set.trace_length) { // one trace across the whole box, whatever its angle
      const Point e = direction();
      traces.push_back({p - diag * e, p + diag * e});
    } else {
      const double mean = *set.trace_length;
      const double bridge = mean * (1.0 - set.persistence) / set.persistence;
      const auto trace = [&] { return rng.draw(set.trace_distribution, mean, set.trace_spread); };
      // start a uniform fraction of one joint and bridge before the box, so the box edge is
      // no special place along the line
      double s = smin - rng.uniform() * (trace() + rng.exponential(bridge));
      while (s < smax) {
        const double l = trace();
        const Point e = direction();
        const Point m = p + (s + l / 2) * t;
        if (s + l > smin) traces.push_back({m - (l / 2) * e, m + (l / 2) * e});
        s += l + rng.exponential(bridge);
        if (traces.size() > max_traces) too_many();
      }
    }
    if (traces.size() > max_traces) too_many();
  }
  return traces;
}

double distance_to(const Point& p, const Segment& s) {
  const Point d = s.b - s.a;
  const double dd = dot(d, d);
  const double u = dd > 0 ? std::clamp(dot(p - s.a, d) / dd, 0.0, 1.0) : 0.0;
  const Point q = s.a + u * d;
  return std::hypot(p[0] - q[0], p[1] - q[1]);
}

bool inside_region(const Point& p, const std::vector<Segment>& boundary) {
  bool inside = false;
  for (const auto& e : boundary) // a ray along +x: edges straddling p's height, right of p
    if ((e.a[1] > p[1]) != (e.b[1] > p[1]) &&
        p[0] < e.a[0] + (p[1] - e.a[1]) / (e.b[1] - e.a[1]) * (e.b[0] - e.a[0]))
      inside = !inside;
  return inside;
}

namespace {

double distance_to_boundary(const Point& p, const std::vector<Segment>& boundary) {
  double d = 1e300;
  for (const auto& e : boundary)
    d = std::min(d, distance_to(p, e));
  return d;
}

} // namespace

std::vector<Segment> clip_to_region(const Segment& s, const std::vector<Segment>& boundary,
                                    double eps) {
  // Crossings of the boundary along the infinite line a + u (b - a). An edge crosses when its
  // ends lie on different sides, a point on the line counting as the negative side: each
  // boundary vertex on the line is then counted once or not at all, consistently for its two
  // edges, and the line starts outside at u = -inf, so inside and outside alternate.
  const Point dir = s.b - s.a;
  const double dd = dot(dir, dir);
  std::vector<double> u;
  for (const auto& e : boundary) {
    const double sp = cross(dir, e.a - s.a), sq = cross(dir, e.b - s.a);
    if ((sp > 0) == (sq > 0)) continue;
    const Point x = e.a + (sp / (sp - sq)) * (e.b - e.a);
    u.push_back(dot(x - s.a, dir) / dd);
  }
  std::sort(u.begin(), u.end());
  std::vector<Segment> parts;
  for (std::size_t k = 0; k + 1 < u.size(); k += 2) {
    const double lo = std::max(u[k], 0.0), hi = std::min(u[k + 1], 1.0);
    if (!(hi > lo)) continue;
    const Segment piece{lo == 0.0 ? s.a : s.a + lo * dir, hi == 1.0 ? s.b : s.a + hi * dir};
    if (length(piece) < eps) continue;
    if (distance_to_boundary(0.5 * (piece.a + piece.b), boundary) <= eps) continue;
    parts.push_back(piece);
  }
  return parts;
}

// -------------------------------------------------------------------------------------------
// The network.

namespace {

// A joint of the network while it is built: its segment, source, tolerances and split points.
struct NetworkItem {
  Segment s;
  int source;
  double tol;                      // merge tolerance (at least eps)
  double min_angle;                // degrees: shallower crossings are joined
  std::vector<double> u{0.0, 1.0}; // where it is split
};

// Whether segments p and q cross or touch.
bool segments_meet(const Segment& p, const Segment& q) {
  const auto side = [](const Point& a, const Point& b, const Point& c) {
    const double s = cross(b - a, c - a);
    return (s > 0.0) - (s < 0.0);
  };
  const auto within = [](const Point& a, const Point& b, const Point& c) { // c on line a-b
    return std::min(a[0], b[0]) <= c[0] && c[0] <= std::max(a[0], b[0]) &&
           std::min(a[1], b[1]) <= c[1] && c[1] <= std::max(a[1], b[1]);
  };
  const int s1 = side(p.a, p.b, q.a), s2 = side(p.a, p.b, q.b);
  const int s3 = side(q.a, q.b, p.a), s4 = side(q.a, q.b, p.b);
  if (s1 != s2 && s3 != s4) return true;
  return (s1 == 0 && within(p.a, p.b, q.a)) || (s2 == 0 && within(p.a, p.b, q.b)) ||
         (s3 == 0 && within(q.a, q.b, p.a)) || (s4 == 0 && within(q.a, q.b, p.b));
}

// Two joints crossing at a small angle a leave two thin wedges, whose triangles are only
// h sin(a) high at the first mesh node h from the crossing: the smallest elements of the mesh,
// which set the stable time step; so does a joint that ends on another at a small angle (its
// end merged into it), with one wedge. Where joints meet at less than the larger
// min_crossing_angle of their sets, one (B) follows the other (A) where the two lie within twice
// the merge tolerance of each other and meets it at each end of that band with a connector at
// right angles to A, 2 tol long: so far from A that the band's ends are not merged into it, and
// the wedges end in blunt corners. A side of the band past B's end drops that part of B (it
// lies along A). A is the longer of the two, or the other where the band does not fit inside
// the longer (it ends there). A junction stays as drawn where another joint meets the stretch of
// B that would go and not A: it would be cut off. One junction per joint per pass; returns
// whether any was joined.
bool join_one_shallow_crossing_each(std::vector<NetworkItem>& items) {
  std::vector<bool> touched(items.size(), false), replaced(items.size(), false);
  std::vector<NetworkItem> added;
  // B's replacement and the stretch of B it removes, when B meets A at a shallow angle and the
  // band fits inside A; else nothing
  const auto joined = [](const NetworkItem& A, const NetworkItem& B, double min_sine) {
    std::vector<NetworkItem> pieces;
    const Point da = A.s.b - A.s.a, db = B.s.b - B.s.a;
    const double la = length(A.s), lb = length(B.s), den = cross(da, db);
    const double sine = std::abs(den) / (la * lb);
    using Joined = std::optional<std::pair<std::vector<NetworkItem>, Segment>>;
    if (den == 0.0 || sine >= min_sine) return Joined{};
    const double ua = cross(B.s.a - A.s.a, db) / den, ub = cross(B.s.a - A.s.a, da) / den;
    // B reaches A: it crosses it, or an end comes within the merge tolerance of it
    const double reach = std::max(A.tol, B.tol) / (lb * sine);
    if (!(ua > 0.0 && ua < 1.0 && ub > -reach && ub < 1.0 + reach)) return Joined{};
    // the band: B lies within w of A for |s| <= w / sine along B, which projects onto
    // s cos(a) along A
    const double w = 2.0 * std::max(A.tol, B.tol), half = w / sine;
    const double along = std::copysign(half * std::sqrt(1.0 - sine * sine), dot(da, db));
    const auto add = [&](const Point& p, const Point& q) {
      pieces.push_back({{p, q}, B.source, B.tol, B.min_angle});
    };
    for (const double side : {-1.0, 1.0}) {
      const double tb = ub + side * half / lb, ta = ua + side * along / la;
      if (tb <= 0.0 || tb >= 1.0) continue; // B ends inside the band on this side
      if (ta <= 0.0 || ta >= 1.0) return Joined{};
      const Point on_b = B.s.a + tb * db;
      add(side < 0 ? B.s.a : B.s.b, on_b);
      add(on_b, A.s.a + ta * da);
    }
    // the stretch of B that goes: a joint that meets it there and not A would be cut off
    const Segment removed{B.s.a + std::max(ub - half / lb, 0.0) * db,
                          B.s.a + std::min(ub + half / lb, 1.0) * db};
    return std::optional{std::pair{pieces, removed}};
  };
  for (std::size_t i = 0; i < items.size(); ++i)
    for (std::size_t j = i + 1; j < items.size() && !touched[i]; ++j) {
      const double min_angle = std::max(items[i].min_angle, items[j].min_angle);
      if (touched[j] || !(min_angle > 0.0)) continue;
      const double min_sine = std::sin(min_angle * std::numbers::pi / 180.0);
      const std::size_t longer = length(items[i].s) >= length(items[j].s) ? i : j;
      for (const std::size_t ia : {longer, i + j - longer}) {
        const std::size_t ib = i + j - ia;
        const auto join = joined(items[ia], items[ib], min_sine);
        if (!join) continue;
        const auto& [pieces, removed] = *join;
        bool cuts_off = false;
        for (std::size_t k = 0; k < items.size() && !cuts_off; ++k)
          cuts_off = k != ia && k != ib && segments_meet(items[k].s, removed) &&
                     !segments_meet(items[k].s, items[ia].s);
        if (!cuts_off) {
          added.insert(added.end(), pieces.begin(), pieces.end());
          touched[i] = touched[j] = replaced[ib] = true;
          break;
        }
      }
    }
  if (std::none_of(replaced.begin(), replaced.end(), [](bool r) { return r; })) return false;
  std::vector<NetworkItem> kept;
  for (std::size_t i = 0; i < items.size(); ++i)
    if (!replaced[i]) kept.push_back(std::move(items[i]));
  kept.insert(kept.end(), added.begin(), added.end());
  items = std::move(kept);
  return true;
}

} // namespace

JointNetwork build_network(const std::vector<JointSource>& sources,
                           const std::vector<Segment>& boundary, double eps) {
  std::vector<NetworkItem> items;
  double cell = eps;
  for (std::size_t k = 0; k < sources.size(); ++k) {
    const double tol = std::max(eps, sources[k].merge_tolerance);
    cell = std::max(cell, tol);
    for (const auto& s : sources[k].traces)
      if (length(s) >= std::max(eps, sources[k].min_length))
        items.push_back({s, static_cast<int>(k), tol, sources[k].min_crossing_angle});
  }
  // each pass joins what the last left (a joint with several shallow junctions); the bound
  // only guards against a network whose connectors keep making new ones
  for (int pass = 0; pass < 64 && join_one_shallow_crossing_each(items); ++pass) {
  }

  // Split points of every pair that comes within tolerance: crossings, and each end's nearest
  // point on the other (T-junctions, near misses, overlaps). Pairs from a sweep along x.
  std::vector<int> order(items.size());
  for (std::size_t i = 0; i < items.size(); ++i)
    order[i] = static_cast<int>(i);
  const auto lo_x = [&](int i) { return std::min(items[i].s.a[0], items[i].s.b[0]); };
  const auto hi_x = [&](int i) { return std::max(items[i].s.a[0], items[i].s.b[0]); };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return lo_x(a) < lo_x(b); });
  const auto near_end = [](NetworkItem& on, const Point& p, double tol) {
    const Point d = on.s.b - on.s.a;
    const double u = std::clamp(dot(p - on.s.a, d) / dot(d, d), 0.0, 1.0);
    const Point q = on.s.a + u * d;
    if (std::hypot(p[0] - q[0], p[1] - q[1]) <= tol) on.u.push_back(u);
  };
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    NetworkItem& A = items[order[oi]];
    for (std::size_t oj = oi + 1; oj < order.size(); ++oj) {
      NetworkItem& B = items[order[oj]];
      const double tol = std::max(A.tol, B.tol);
      if (lo_x(order[oj]) > hi_x(order[oi]) + tol) break;
      if (std::min(A.s.a[1], A.s.b[1]) > std::max(B.s.a[1], B.s.b[1]) + tol ||
          std::min(B.s.a[1], B.s.b[1]) > std::max(A.s.a[1], A.s.b[1]) + tol)
        continue;
      const Point da = A.s.b - A.s.a, db = B.s.b - B.s.a;
      const double den = cross(da, db);
      if (den != 0.0) {
        const double ua = cross(B.s.a - A.s.a, db) / den, ub = cross(B.s.a - A.s.a, da) / den;
        if (ua > 0.0 && ua < 1.0 && ub > 0.0 && ub < 1.0) {
          A.u.push_back(ua);
          B.u.push_back(ub);
        }
      }
      for (const Point& p : {B.s.a, B.s.b})
        near_end(A, p, tol);
      for (const Point& p : {A.s.a, A.s.b})
        near_end(B, p, tol);
    }
  }

  // Vertices: points within their set's tolerance of an earlier vertex are that vertex. Points
  // on the region's boundary come first, so a merge never pulls a joint's end off it.
  JointNetwork net;
  std::vector<std::vector<int>> vertex_of(items.size());
  std::vector<bool> anchored; // per vertex: on the boundary
  std::map<std::pair<long long, long long>, std::vector<int>> grid;
  const auto cell_of = [&](const Point& p) {
    return std::pair{static_cast<long long>(std::floor(p[0] / cell)),
                     static_cast<long long>(std::floor(p[1] / cell))};
  };
  const auto vertex_at = [&](const Point& p, double tol, bool on_boundary) {
    const auto [cx, cy] = cell_of(p);
    for (long long x = cx - 1; x <= cx + 1; ++x)
      for (long long y = cy - 1; y <= cy + 1; ++y) {
        const auto it = grid.find({x, y});
        if (it == grid.end()) continue;
        for (int v : it->second)
          if (std::hypot(net.vertices[v][0] - p[0], net.vertices[v][1] - p[1]) <= tol) return v;
      }
    const int v = static_cast<int>(net.vertices.size());
    net.vertices.push_back(p);
    anchored.push_back(on_boundary);
    grid[cell_of(p)].push_back(v);
    return v;
  };
  for (auto& item : items) {
    std::sort(item.u.begin(), item.u.end());
    item.u.erase(std::unique(item.u.begin(), item.u.end()), item.u.end());
  }
  const auto point = [&](const NetworkItem& item, double u) {
    return u == 0.0 ? item.s.a : u == 1.0 ? item.s.b : item.s.a + u * (item.s.b - item.s.a);
  };
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < items.size(); ++i) {
      vertex_of[i].resize(items[i].u.size(), -1);
      for (std::size_t k = 0; k < items[i].u.size(); ++k) {
        const Point p = point(items[i], items[i].u[k]);
        const bool on_boundary = distance_to_boundary(p, boundary) <= eps;
        if (on_boundary == (pass == 0)) vertex_of[i][k] = vertex_at(p, items[i].tol, on_boundary);
      }
    }

  // Pieces between consecutive distinct vertices; a piece two items share is the first's.
  std::map<std::pair<int, int>, int> piece_of;
  for (std::size_t i = 0; i < items.size(); ++i)
    for (std::size_t k = 0; k + 1 < vertex_of[i].size(); ++k) {
      const int a = vertex_of[i][k], b = vertex_of[i][k + 1];
      if (a == b) continue;
      if (piece_of.emplace(std::pair{std::min(a, b), std::max(a, b)}, net.pieces.size()).second) {
        net.pieces.push_back({a, b});
        net.piece_source.push_back(items[i].source);
      }
    }

  // Dangling ends shorter than min_length go, until none is left.
  std::vector<int> degree(net.vertices.size(), 0);
  for (const auto& p : net.pieces)
    for (int v : p)
      ++degree[v];
  std::vector<bool> keep(net.pieces.size(), true);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t i = 0; i < net.pieces.size(); ++i) {
      if (!keep[i]) continue;
      const auto [a, b] = net.pieces[i];
      const bool dangling = (degree[a] == 1 && !anchored[a]) || (degree[b] == 1 && !anchored[b]);
      const Segment s{net.vertices[a], net.vertices[b]};
      if (dangling && length(s) < sources[net.piece_source[i]].min_length) {
        keep[i] = false;
        --degree[a];
        --degree[b];
        changed = true;
      }
    }
  }
  // Renumber what is left.
  JointNetwork out;
  std::vector<int> renumber(net.vertices.size(), -1);
  for (std::size_t i = 0; i < net.pieces.size(); ++i) {
    if (!keep[i]) continue;
    std::array<int, 2> p{};
    for (int k = 0; k < 2; ++k) {
      int& r = renumber[net.pieces[i][k]];
      if (r < 0) {
        r = static_cast<int>(out.vertices.size());
        out.vertices.push_back(net.vertices[net.pieces[i][k]]);
      }
      p[k] = r;
    }
    out.pieces.push_back(p);
    out.piece_source.push_back(net.piece_source[i]);
  }
  return out;
}

} // namespace fdemcl
