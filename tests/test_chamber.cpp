// Chamber geometry (SPEC 7): reach over broken joints, the gas faces and their orientation, the
// exact area (hole, opened crack from a joint curve and in a fracture region, a crack open to the
// free surface, a block surrounded by gas, merged chambers of two holes) against independently
// computed polygons, and the approximate area (Eq. 2) against its definition.
#include "chamber.hpp"
#include "kernels/fdem_shared.h"
#include "model.hpp"
#include "scene.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <set>
#include <tuple>

using namespace fdemcl;

namespace {

using P = std::array<double, 2>;
using Positions = std::vector<P>;
constexpr double pi = std::numbers::pi;
constexpr double r0 = 0.1; // circumradius of the tests' polygonal holes

using Holes = std::vector<std::pair<std::string, P>>; // [[borehole]] curve, centre

// The scene on tests/data/<geo>: rock (a fracture region when `fracture`), the joint curves
// `joints`, and the boreholes `holes`; built to a model.
Model build(const std::string& name, const std::string& geo, double size, bool fracture,
            const std::vector<std::string>& joints = {}, const Holes& holes = {{"hole", {0, 0}}}) {
  std::string body = "[run]\nname = \"chamber\"\nend_time = 1.0e-3\n"
                     "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/tests/data/" +
                     geo + "\"\nsize = " + std::to_string(size) +
                     "\n[[material]]\nregion = \"rock\"\ndensity = 2650.0\nyoung = 20.0e9\n"
                     "poisson = 0.25\n";
  if (fracture) body += "fracture = \"linear\"\nkn = 6.0e9\nks = 3.0e9\n";
  for (const auto& j : joints)
    body += "[[joint]]\ncurve = \"" + j + "\"\nkn = 1.0e10\nks = 5.0e9\n";
  for (const auto& [curve, c] : holes)
    body += "[[borehole]]\ncurve = \"" + curve + "\"\ncenter = [" + std::to_string(c[0]) + ", " +
            std::to_string(c[1]) + "]\nradius = 0.1\npeak_pressure = 1.0e8\n";
  const auto dir = fdemcl::testing::test_folder("chamber_" + name);
  std::filesystem::create_directories(dir);
  const auto file = dir / "scene.toml";
  std::ofstream(file) << body;
  return build_model(load_scene(file));
}

double cross(const P& o, const P& a, const P& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

double shoelace(const std::vector<P>& poly) {
  double a = 0;
  for (std::size_t i = 0; i < poly.size(); ++i)
    a += 0.5 * cross(poly[0], poly[i], poly[(i + 1) % poly.size()]);
  return a;
}

int origin(const Model& m, int c) {
  return m.node_origin.empty() ? c : m.node_origin[c];
}

// Reference position of each mesh vertex.
std::map<int, P> vertex_positions(const Model& m) {
  std::map<int, P> pos;
  for (std::size_t c = 0; c < m.X.size(); ++c)
    pos[origin(m, static_cast<int>(c))] = m.X[c];
  return pos;
}

int vertex_at(const Model& m, double x, double y) {
  for (std::size_t c = 0; c < m.X.size(); ++c)
    if (std::hypot(m.X[c][0] - x, m.X[c][1] - y) < 1e-9) return origin(m, static_cast<int>(c));
  return -1;
}

// The mesh vertices of hole `h`'s wall counter-clockwise about the hole (gas on the left),
// starting at `start`.
std::vector<int> wall_chain(const Model& m, int h, int start) {
  std::map<int, int> next;
  for (const auto& e : m.holes[h].edges)
    next[origin(m, e[1])] = origin(m, e[0]);
  std::vector<int> chain{start};
  while (next.at(chain.back()) != start)
    chain.push_back(next.at(chain.back()));
  EXPECT_EQ(chain.size(), m.holes[h].edges.size());
  return chain;
}

double hole_polygon_area(const Model& m, int h) {
  const auto pos = vertex_positions(m);
  std::vector<P> poly;
  for (int v : wall_chain(m, h, origin(m, m.holes[h].edges[0][0])))
    poly.push_back(pos.at(v));
  return shoelace(poly);
}

P centroid(const Model& m, const Positions& x, int t) {
  P g{};
  for (int n : m.triangles[t])
    for (int d = 0; d < 2; ++d)
      g[d] += x[n][d] / 3;
  return g;
}

double area(const Model& m, const Positions& x, int t) {
  const auto& n = m.triangles[t];
  return 0.5 * cross(x[n[0]], x[n[1]], x[n[2]]);
}

// Node copies all of whose triangles satisfy `pred` (on the reference centroid).
template <class Pred> std::vector<char> copies_where(const Model& m, Pred pred) {
  std::vector<char> all(m.X.size(), 1), used(m.X.size(), 0);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const bool in = pred(centroid(m, m.X, static_cast<int>(t)));
    for (int n : m.triangles[t]) {
      used[n] = 1;
      if (!in) all[n] = 0;
    }
  }
  for (std::size_t c = 0; c < all.size(); ++c)
    all[c] = all[c] && used[c];
  return all;
}
std::vector<char> upper_copies(const Model& m) {
  return copies_where(m, [](const P& g) { return g[1] > 0; });
}

bool on_line(const P& p, double x0, double x1) {
  return std::abs(p[1]) < 1e-9 && p[0] > x0 - 1e-9 && p[0] < x1 + 1e-9;
}

// Joint flags breaking the joints whose two mesh vertices lie on y = 0 between x0 and x1.
std::vector<int> break_line(const Model& m, double x0, double x1, std::vector<int> flags = {}) {
  if (flags.empty()) flags.assign(m.joints.size(), 0);
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const auto& n = m.joints[j].nodes;
    if (on_line(m.X[n[0]], x0, x1) && on_line(m.X[n[1]], x0, x1)) flags[j] |= JOINT_BROKEN;
  }
  return flags;
}

std::vector<int> broken(const std::vector<int>& flags) {
  std::vector<int> js;
  for (std::size_t j = 0; j < flags.size(); ++j)
    if (flags[j] & JOINT_BROKEN) js.push_back(static_cast<int>(j));
  return js;
}

P joint_midpoint(const Model& m, const Positions& x, int j) {
  P mid{};
  for (int n : m.joints[j].nodes)
    for (int d = 0; d < 2; ++d)
      mid[d] += x[n][d] / 4;
  return mid;
}

// SPEC 7 orientation: every face is an edge of its triangle run against the triangle's
// counter-clockwise order, so the triangle's centroid lies on the right of from -> to and the
// gas on the left.
void expect_oriented(const Model& m, const std::vector<GasFace>& faces) {
  for (const auto& f : faces) {
    const auto& n = m.triangles[f.triangle];
    bool runs_back = false;
    for (int k = 0; k < 3; ++k)
      runs_back = runs_back || (n[k] == f.to && n[(k + 1) % 3] == f.from);
    EXPECT_TRUE(runs_back) << "face " << f.from << " -> " << f.to;
    EXPECT_LT(cross(m.X[f.from], m.X[f.to], centroid(m, m.X, f.triangle)), 0)
        << "face " << f.from << " -> " << f.to << " of triangle " << f.triangle;
  }
}

void expect_relative(double value, double expected, double tol, const char* what) {
  EXPECT_NEAR(value, expected, tol * std::abs(expected)) << what;
  std::printf("%-44s %.15g (expected %.15g, relative error %.2e)\n", what, value, expected,
              std::abs(value - expected) / std::abs(expected));
}

// The wedge opening of a crack along y = 0 from the hole's vertex (r0, 0) to its tip at x = tip:
// every copy on the upper face moves up by delta0 (tip - x) / (tip - r0). Returns the positions
// and the expected cavity area: the shoelace of the polygon tip, (r0, delta0), the hole's other
// wall vertices counter-clockwise, (r0, 0).
std::pair<Positions, double> open_wedge(const Model& m, double tip, double delta0) {
  Positions x = m.X;
  const auto upper = upper_copies(m);
  for (std::size_t c = 0; c < x.size(); ++c)
    if (upper[c] && on_line(m.X[c], r0, tip)) x[c][1] += delta0 * (tip - m.X[c][0]) / (tip - r0);
  const auto pos = vertex_positions(m);
  const auto chain = wall_chain(m, 0, vertex_at(m, r0, 0));
  std::vector<P> poly{{tip, 0}, {r0, delta0}};
  for (std::size_t i = 1; i < chain.size(); ++i)
    poly.push_back(pos.at(chain[i]));
  poly.push_back({r0, 0});
  return {x, shoelace(poly)};
}

// Random displacements of the copies the closing segments do not use: the corners, at a mesh
// vertex the chamber touches, of triangles with neither of their edges there a chamber edge
// (`chamber_edges` as pairs of mesh vertices). Each copy there belongs to one triangle (a
// fracture region).
void perturb_fan_interiors(const Model& m, const std::set<std::pair<int, int>>& chamber_edges,
                           Positions& x, double amount) {
  std::set<int> touched;
  for (const auto& [a, b] : chamber_edges) {
    touched.insert(a);
    touched.insert(b);
  }
  auto is_chamber = [&](int a, int b) {
    return chamber_edges.count({std::min(a, b), std::max(a, b)}) > 0;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-amount, amount);
  int moved = 0;
  for (const auto& n : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const int v = origin(m, n[k]);
      if (!touched.count(v)) continue;
      if (is_chamber(v, origin(m, n[(k + 1) % 3])) || is_chamber(v, origin(m, n[(k + 2) % 3])))
        continue;
      x[n[k]][0] += u(rng);
      x[n[k]][1] += u(rng);
      ++moved;
    }
  EXPECT_GT(moved, 20);
}

std::set<std::pair<int, int>> chamber_edges(const Model& m, const std::vector<int>& holes,
                                            const std::vector<int>& joints) {
  std::set<std::pair<int, int>> e;
  auto add = [&](int a, int b) {
    a = origin(m, a);
    b = origin(m, b);
    e.insert({std::min(a, b), std::max(a, b)});
  };
  for (int h : holes)
    for (const auto& w : m.holes[h].edges)
      add(w[0], w[1]);
  for (int j : joints)
    add(m.joints[j].nodes[0], m.joints[j].nodes[1]);
  return e;
}

void report_approx(const ChamberGeometry& g, const char* what, double radius, const Positions& x,
                   double exact) {
  const double approx = g.approx_area(0, {0, 0}, radius, x);
  std::printf("approx %-28s R = %.3f: approx %.6e, exact %.6e, approx - exact %+.3e (%+.1f%%)\n",
              what, radius, approx, exact, approx - exact, 100 * (approx - exact) / exact);
  EXPECT_TRUE(std::isfinite(approx));
  EXPECT_GT(approx, 0);
}

} // namespace

// 1. The undeformed hole's exact area is its wall polygon's; a uniform expansion scales it by
// (1 + e)^2; a rigid translation leaves it. In a continuum and in a fracture region (every
// closing segment then joins distinct copies).
TEST(Chamber, ExactAreaOfTheHoleIsItsPolygonAreaAndScalesWithExpansion) {
  for (const bool fracture : {false, true}) {
    SCOPED_TRACE(fracture ? "fracture region" : "continuum");
    const Model m = build(fracture ? "hole_fracture" : "hole", "chamber_crack.geo", 0.1, fracture);
    const ChamberGeometry g(m);
    ASSERT_EQ(m.holes.size(), 1u);
    const double a0 = hole_polygon_area(m, 0);
    // a 16-gon of circumradius r0
    EXPECT_NEAR(a0, 8 * r0 * r0 * std::sin(2 * pi / 16), 1e-15);
    const auto faces = g.faces({0}, {});
    EXPECT_EQ(faces.size(), m.holes[0].edges.size());
    expect_oriented(m, faces);
    expect_relative(g.exact_area(faces, {}, m.X), a0, 1e-12, "hole, undeformed");
    EXPECT_NEAR(g.hole_area(0), a0, 1e-12 * a0);

    const double s = 1 + 1e-3;
    Positions x = m.X;
    for (auto& p : x)
      p = {s * p[0], s * p[1]};
    expect_relative(g.exact_area(faces, {}, x), s * s * a0, 1e-9, "hole, expanded by 1e-3");
    for (auto& p : x)
      p = {p[0] + 1.0e3, p[1] - 2.0e3};
    expect_relative(g.exact_area(faces, {}, x), s * s * a0, 1e-9, "hole, expanded, translated");
  }
}

// 2. A radial joint curve from the hole's wall, broken and opened as a wedge: reach finds
// exactly its joints (fewer with a front short of its tip, none past an intact joint), and the
// exact area is that of the hole plus the wedge.
TEST(Chamber, OpenedJointCurveCrack) {
  const Model m = build("crack", "chamber_crack.geo", 0.1, false, {"crack"});
  const ChamberGeometry g(m);
  ASSERT_GT(m.joints.size(), 4u);
  std::vector<int> all(m.joints.size());
  std::iota(all.begin(), all.end(), 0);
  const std::vector<int> flags(m.joints.size(), JOINT_BROKEN);

  EXPECT_EQ(g.reach(0, flags, m.X, {0, 0}, 0.6), all);
  const auto short_of_tip = g.reach(0, flags, m.X, {0, 0}, 0.3);
  EXPECT_FALSE(short_of_tip.empty());
  EXPECT_LT(short_of_tip.size(), all.size());
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const P mid = joint_midpoint(m, m.X, static_cast<int>(j));
    const bool in = std::binary_search(short_of_tip.begin(), short_of_tip.end(), int(j));
    EXPECT_EQ(in, std::hypot(mid[0], mid[1]) <= 0.3) << "joint " << j;
  }
  EXPECT_TRUE(g.reach(0, std::vector<int>(m.joints.size(), 0), m.X, {0, 0}, 0.6).empty());
  // an intact joint at x ~ 0.3 stops the search there
  std::vector<int> cut = flags;
  int intact = -1;
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const P mid = joint_midpoint(m, m.X, static_cast<int>(j));
    if (intact < 0 || std::abs(mid[0] - 0.3) < std::abs(joint_midpoint(m, m.X, intact)[0] - 0.3))
      intact = static_cast<int>(j);
  }
  cut[intact] = 0;
  const auto before = g.reach(0, cut, m.X, {0, 0}, 0.6);
  for (int j : before)
    EXPECT_LT(joint_midpoint(m, m.X, j)[0], joint_midpoint(m, m.X, intact)[0]);
  EXPECT_FALSE(before.empty());

  const auto faces = g.faces({0}, all);
  EXPECT_EQ(faces.size(), m.holes[0].edges.size() + 2 * m.joints.size());
  expect_oriented(m, faces);
  expect_relative(g.exact_area(faces, all, m.X), hole_polygon_area(m, 0), 1e-12,
                  "joint crack, closed");
  const auto [x, expected] = open_wedge(m, 0.5, 0.01);
  EXPECT_GT(expected, hole_polygon_area(m, 0) + 0.9 * 0.5 * 0.4 * 0.01);
  expect_relative(g.exact_area(faces, all, x), expected, 1e-9, "joint crack, wedge 0.01");
  // the reach uses the current midpoints: the opened crack is still all within 0.6
  EXPECT_EQ(g.reach(0, flags, x, {0, 0}, 0.6), all);
  report_approx(g, "joint crack, wedge", 0.6, x, expected);
  report_approx(g, "joint crack, wedge", 0.3, x, expected);
}

// 2b. The same crack broken out of a fracture region (a joint on every interior edge): the
// closing segments join distinct copies, and moving the copies inside the fans, which the
// closing segments skip, leaves the area as it is.
TEST(Chamber, OpenedCrackInAFractureRegion) {
  const Model m = build("crack_fracture", "chamber_crack.geo", 0.1, true);
  const ChamberGeometry g(m);
  auto flags = break_line(m, r0, 0.5);
  const auto crack = broken(flags);
  ASSERT_GT(crack.size(), 4u);
  // a broken joint away from the crack, and one touching its tip but beyond the front
  int far = -1, beyond = -1;
  const int tip = vertex_at(m, 0.5, 0);
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    const auto& n = m.joints[j].nodes;
    const P mid = joint_midpoint(m, m.X, static_cast<int>(j));
    if (far < 0 && mid[0] < -0.6 && mid[1] > 0.6) far = static_cast<int>(j);
    if (beyond < 0 && (origin(m, n[0]) == tip || origin(m, n[1]) == tip) && mid[0] > 0.5 &&
        !(flags[j] & JOINT_BROKEN))
      beyond = static_cast<int>(j);
  }
  ASSERT_GE(far, 0);
  ASSERT_GE(beyond, 0);
  flags[far] |= JOINT_BROKEN;
  flags[beyond] |= JOINT_BROKEN;
  const double front =
      std::hypot(joint_midpoint(m, m.X, beyond)[0], joint_midpoint(m, m.X, beyond)[1]) - 1e-6;
  EXPECT_EQ(g.reach(0, flags, m.X, {0, 0}, front), crack);
  auto with_beyond = crack;
  with_beyond.push_back(beyond);
  std::sort(with_beyond.begin(), with_beyond.end());
  EXPECT_EQ(g.reach(0, flags, m.X, {0, 0}, front + 2e-6), with_beyond);
  const auto short_of_tip = g.reach(0, flags, m.X, {0, 0}, 0.3);
  EXPECT_FALSE(short_of_tip.empty());
  EXPECT_LT(short_of_tip.size(), crack.size());

  const auto faces = g.faces({0}, crack);
  expect_oriented(m, faces);
  expect_relative(g.exact_area(faces, crack, m.X), hole_polygon_area(m, 0), 1e-12,
                  "fracture crack, closed");
  auto [x, expected] = open_wedge(m, 0.5, 0.01);
  expect_relative(g.exact_area(faces, crack, x), expected, 1e-9, "fracture crack, wedge 0.01");
  perturb_fan_interiors(m, chamber_edges(m, {0}, crack), x, 1e-3);
  expect_relative(g.exact_area(faces, crack, x), expected, 1e-9,
                  "fracture crack, wedge, fans perturbed");
  report_approx(g, "fracture crack, wedge", 0.6, x, expected);
}

// 2c. A crack from the hole to the free surface (x = 1), opened by a uniform 0.01: the loop is
// closed across the crack's mouth at the boundary.
TEST(Chamber, CrackOpenToTheFreeSurfaceIsClosedAcrossItsMouth) {
  const Model m = build("vented", "chamber_crack.geo", 0.1, true);
  const ChamberGeometry g(m);
  const auto flags = break_line(m, r0, 1.0);
  const auto crack = g.reach(0, flags, m.X, {0, 0}, 2.0);
  EXPECT_EQ(crack, broken(flags));
  const double delta = 0.01;
  Positions x = m.X;
  const auto upper = upper_copies(m);
  for (std::size_t c = 0; c < x.size(); ++c)
    if (upper[c] && on_line(m.X[c], r0, 1.0)) x[c][1] += delta;
  const auto pos = vertex_positions(m);
  const auto chain = wall_chain(m, 0, vertex_at(m, r0, 0));
  std::vector<P> poly{{1, 0}, {1, delta}, {r0, delta}};
  for (std::size_t i = 1; i < chain.size(); ++i)
    poly.push_back(pos.at(chain[i]));
  poly.push_back({r0, 0});
  const auto faces = g.faces({0}, crack);
  expect_oriented(m, faces);
  expect_relative(g.exact_area(faces, crack, x), shoelace(poly), 1e-9, "vented crack, 0.01");
}

// 3. A block outlined by joints and joined to the hole by a radial joint, all broken, the block
// shrunk by 1% and moved: the gas surrounds it, and the exact area is the hole's plus the
// outline square's minus the block's.
TEST(Chamber, BlockSurroundedByGasIsExcluded) {
  const Model m = build("block", "chamber_block.geo", 0.1, false, {"crack", "outline"});
  const ChamberGeometry g(m);
  std::vector<int> all(m.joints.size());
  std::iota(all.begin(), all.end(), 0);
  const std::vector<int> flags(m.joints.size(), JOINT_BROKEN);
  EXPECT_EQ(g.reach(0, flags, m.X, {0, 0}, 2.0), all);
  const auto near = g.reach(0, flags, m.X, {0, 0}, 0.35);
  EXPECT_LT(near.size(), all.size());
  EXPECT_GT(near.size(), 0u);
  // with the crack intact, the outline is not reached
  std::vector<int> intact_crack = flags;
  for (std::size_t j = 0; j < m.joints.size(); ++j)
    if (std::abs(joint_midpoint(m, m.X, static_cast<int>(j))[1]) < 1e-9 &&
        joint_midpoint(m, m.X, static_cast<int>(j))[0] < 0.3 - 1e-9)
      intact_crack[j] = 0;
  EXPECT_TRUE(g.reach(0, intact_crack, m.X, {0, 0}, 2.0).empty());

  const auto faces = g.faces({0}, all);
  expect_oriented(m, faces);
  const double hole = hole_polygon_area(m, 0), square = 0.2 * 0.2;
  expect_relative(g.exact_area(faces, all, m.X), hole, 1e-12, "block, closed");

  const double s = 0.01;
  const auto block =
      copies_where(m, [](const P& c) { return c[0] > 0.3 && c[0] < 0.5 && std::abs(c[1]) < 0.1; });
  Positions x = m.X;
  int moved = 0;
  for (std::size_t c = 0; c < x.size(); ++c)
    if (block[c]) {
      x[c] = {0.4 + (1 - s) * (x[c][0] - 0.4) + 1e-4, (1 - s) * x[c][1] + 5e-5};
      ++moved;
    }
  ASSERT_GT(moved, 10);
  const double expected = hole + square - (1 - s) * (1 - s) * square;
  expect_relative(g.exact_area(faces, all, x), expected, 1e-9, "block shrunk 1% and moved");
  report_approx(g, "block shrunk", 0.6, x, expected);
}

// 4. The approximate area against its definition: the disc within the model, closed forms; a
// front at the hole's radius (no triangle inside, those on the wall cut, so counted half); a
// front beyond the model (the hole's area); the floor.
TEST(Chamber, ApproxAreaFollowsItsDefinition) {
  const Model m = build("approx", "chamber_crack.geo", 0.1, false);
  const ChamberGeometry g(m);
  const double hole = hole_polygon_area(m, 0);
  expect_relative(g.disc_area({0, 0}, 0.5), pi * 0.25, 1e-12, "disc about the hole, R 0.5");
  expect_relative(g.disc_area({0, 0}, 0.05), pi * 0.0025, 1e-12, "disc inside the hole");
  expect_relative(g.disc_area({1, 1}, 0.3), pi * 0.09 / 4, 1e-12, "disc at a corner");
  const double r = 0.3, d = 0.1; // centre 0.1 from the right side
  expect_relative(g.disc_area({0.9, 0}, r),
                  pi * r * r - (r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d)), 1e-12,
                  "disc cut by the right side");
  expect_relative(g.disc_area({0, 0}, 3), 4, 1e-12, "disc covering the model");

  // a front just inside the wall's vertices: the triangles on the wall's 16 edges are cut (the
  // circle crosses each of them between the edge and its third vertex), none is inside
  ASSERT_EQ(m.holes[0].edges.size(), 16u);
  const double front = r0 * (1 - 1e-9);
  std::set<int> on_wall;
  for (const auto& e : m.holes[0].edges)
    on_wall.insert(e[2]);
  double half = 0;
  for (int t : on_wall)
    half += 0.5 * area(m, m.X, t);
  expect_relative(g.approx_area(0, {0, 0}, front, m.X), pi * front * front - half, 1e-12,
                  "approx at the hole's radius");
  double rock = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    rock += area(m, m.X, static_cast<int>(t));
  EXPECT_NEAR(g.approx_area(0, {0, 0}, 3, m.X), 4 - rock, 1e-12);
  expect_relative(g.approx_area(0, {0, 0}, 3, m.X), hole, 1e-10, "approx beyond the model");
  // everything doubled: the triangles' current areas exceed the disc, so the floor
  Positions x = m.X;
  for (auto& p : x)
    p = {2 * p[0], 2 * p[1]};
  EXPECT_DOUBLE_EQ(g.approx_area(0, {0, 0}, 3, x), 1e-6 * hole);

  const auto faces = g.faces({0}, {});
  for (const double radius : {r0, 0.2, 0.3, 0.6})
    report_approx(g, "undeformed hole", radius, m.X, g.exact_area(faces, {}, m.X));
}

// 5. Orientation of the faces in every scene of these tests (the others check it too).
TEST(Chamber, FacesHaveTheGasOnTheirLeft) {
  const Model crack = build("orient_crack", "chamber_crack.geo", 0.1, false, {"crack"});
  const Model block = build("orient_block", "chamber_block.geo", 0.1, false, {"crack", "outline"});
  for (const Model* m : {&crack, &block}) {
    const ChamberGeometry g(*m);
    std::vector<int> all(m->joints.size());
    std::iota(all.begin(), all.end(), 0);
    const auto faces = g.faces({0}, all);
    EXPECT_EQ(faces.size(), m->holes[0].edges.size() + 2 * all.size());
    expect_oriented(*m, faces);
    // each joint's two faces run opposite ways
    for (const auto& f : faces)
      if (f.joint >= 0) {
        const auto& n = m->joints[f.joint].nodes;
        EXPECT_TRUE((f.from == n[1] && f.to == n[0]) || (f.from == n[2] && f.to == n[3]));
      }
  }
}

// 6. Two holes whose chambers share the bridge between them: one set of faces without
// duplicates, and the merged chamber's exact area with the bridge opened.
TEST(Chamber, MergedChambersShareTheirJointsOnce) {
  const Model m = build("merged", "chamber_two_holes.geo", 0.1, false, {"bridge"},
                        {{"hole1", {-0.3, 0}}, {"hole2", {0.3, 0}}});
  const ChamberGeometry g(m);
  ASSERT_EQ(m.holes.size(), 2u);
  std::vector<int> all(m.joints.size());
  std::iota(all.begin(), all.end(), 0);
  const std::vector<int> flags(m.joints.size(), JOINT_BROKEN);
  const auto c1 = g.reach(0, flags, m.X, {-0.3, 0}, 1.0);
  const auto c2 = g.reach(1, flags, m.X, {0.3, 0}, 1.0);
  EXPECT_EQ(c1, all);
  EXPECT_EQ(c2, all);
  std::vector<int> both = c1;
  both.insert(both.end(), c2.begin(), c2.end());
  const auto faces = g.faces({0, 1, 1}, both);
  EXPECT_EQ(faces.size(), m.holes[0].edges.size() + m.holes[1].edges.size() + 2 * all.size());
  std::set<std::tuple<int, int, int>> seen;
  for (const auto& f : faces)
    EXPECT_TRUE(seen.insert({f.from, f.to, f.triangle}).second)
        << "duplicate face " << f.from << " -> " << f.to;
  expect_oriented(m, faces);
  const double a1 = hole_polygon_area(m, 0), a2 = hole_polygon_area(m, 1);
  expect_relative(g.exact_area(faces, both, m.X), a1 + a2, 1e-12, "merged, closed");

  // open the bridge by a uniform 0.01
  const double delta = 0.01;
  Positions x = m.X;
  const auto upper = upper_copies(m);
  for (std::size_t c = 0; c < x.size(); ++c)
    if (upper[c] && on_line(m.X[c], -0.2, 0.2)) x[c][1] += delta;
  const auto pos = vertex_positions(m);
  const int p = vertex_at(m, -0.2, 0), q = vertex_at(m, 0.2, 0);
  const auto chain1 = wall_chain(m, 0, p), chain2 = wall_chain(m, 1, q);
  std::vector<P> poly{pos.at(p)};
  for (int v : chain2)
    poly.push_back(pos.at(v));
  poly.push_back({pos.at(q)[0], pos.at(q)[1] + delta});
  poly.push_back({pos.at(p)[0], pos.at(p)[1] + delta});
  for (std::size_t i = 1; i < chain1.size(); ++i)
    poly.push_back(pos.at(chain1[i]));
  const double expected = shoelace(poly);
  EXPECT_NEAR(expected, a1 + a2 + 0.4 * delta, 0.2 * 0.4 * delta);
  expect_relative(g.exact_area(faces, both, x), expected, 1e-9, "merged, bridge opened 0.01");

  // hole1's chamber alone reaches hole2's wall without it: closed across the bridge's mouth there
  const auto faces1 = g.faces({0}, c1);
  std::vector<P> poly1{pos.at(p),
                       pos.at(q),
                       {pos.at(q)[0], pos.at(q)[1] + delta},
                       {pos.at(p)[0], pos.at(p)[1] + delta}};
  for (std::size_t i = 1; i < chain1.size(); ++i)
    poly1.push_back(pos.at(chain1[i]));
  expect_relative(g.exact_area(faces1, c1, x), shoelace(poly1), 1e-9,
                  "hole1 alone, bridge opened 0.01");
}

// The cost of one refresh on a fracture region of ~10^4 triangles.
TEST(Chamber, RefreshIsCheapOnTenThousandTriangles) {
  const Model m = build("timing", "chamber_crack.geo", 0.03, true);
  std::printf("%zu triangles, %zu joints\n", m.n_triangles(), m.joints.size());
  ASSERT_GT(m.n_triangles(), 5000u);
  auto t0 = std::chrono::steady_clock::now();
  const ChamberGeometry g(m);
  auto t1 = std::chrono::steady_clock::now();
  const auto flags = break_line(m, r0, 0.5);
  auto [x, expected] = open_wedge(m, 0.5, 0.01);
  const int n = 20;
  double exact = 0, approx = 0;
  std::size_t found = 0;
  const auto t2 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    const auto js = g.reach(0, flags, x, {0, 0}, 0.6);
    found = js.size();
    const auto faces = g.faces({0}, js);
    exact = g.exact_area(faces, js, x);
    approx = g.approx_area(0, {0, 0}, 0.6, x);
  }
  const auto t3 = std::chrono::steady_clock::now();
  const double build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double refresh_ms = std::chrono::duration<double, std::milli>(t3 - t2).count() / n;
  std::printf("constructor %.2f ms; reach + faces + exact + approx %.3f ms per refresh "
              "(%zu chamber joints)\n",
              build_ms, refresh_ms, found);
  EXPECT_EQ(found, broken(flags).size());
  EXPECT_NEAR(exact, expected, 1e-9 * expected);
  EXPECT_GT(approx, 0);
  EXPECT_LT(refresh_ms, 50.0);
}
