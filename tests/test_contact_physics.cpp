// Contact force geometry (SPEC 4): Munjiza's distributed potential contact of
// kernels/contact_physics.h on the host, against independent host computations (brute-force
// midpoint integration of max(0, 3 min l_i) along the whole edge, with area coordinates from
// signed distances to the target's edge lines, and hand-derived closed forms); and the header
// built as OpenCL C 1.2 on the CPU device in float and double, run once, against the host.
#include "device.hpp"

#define REAL double
#include "kernels/overlap_physics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

using namespace fdemcl;

namespace {

constexpr double pc = 2e11; // penalty p_c = 10 E for E = 20 GPa

Vec2 v2(double x, double y) {
  return contact_vec2(x, y);
}
double norm(Vec2 a) {
  return std::hypot(a.x, a.y);
}
Vec2 centroid(Vec2 a, Vec2 b, Vec2 c) {
  return v2((a.x + b.x + c.x) / 3, (a.y + b.y + c.y) / 3);
}
double area2(Vec2 a, Vec2 b, Vec2 c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Area coordinates by signed distances: l_i = distance of p from the line of the edge opposite
// t_i over the distance of t_i from it (independent of the header's cross products).
std::array<double, 3> area_coords(Vec2 p, Vec2 t0, Vec2 t1, Vec2 t2) {
  const Vec2 t[3] = {t0, t1, t2};
  std::array<double, 3> l{};
  for (int i = 0; i < 3; ++i) {
    const Vec2 a = t[(i + 1) % 3], b = t[(i + 2) % 3];
    const double mx = -(b.y - a.y), my = b.x - a.x; // a normal of the edge a-b
    l[i] = ((p.x - a.x) * mx + (p.y - a.y) * my) / ((t[i].x - a.x) * mx + (t[i].y - a.y) * my);
  }
  return l;
}

double phi_at(Vec2 p, Vec2 t0, Vec2 t1, Vec2 t2) {
  const auto l = area_coords(p, t0, t1, t2);
  return 3 * std::min({l[0], l[1], l[2]});
}

// Brute force over the whole edge, s in [0, 1], n midpoint samples of max(0, phi): no clipping
// logic (phi < 0 outside the target), no knowledge of the breakpoints. In s units (dl = len ds).
struct Brute {
  double i_phi = 0, i_first0 = 0, i_first1 = 0; // integrals of phi, phi (1 - s), phi s
};
Brute brute(Vec2 p0, Vec2 p1, Vec2 t0, Vec2 t1, Vec2 t2, int n) {
  long double a = 0, b = 0, c = 0;
  for (int k = 0; k < n; ++k) {
    const double s = (k + 0.5) / n;
    const double ph =
        std::max(0.0, phi_at(v2(p0.x + s * (p1.x - p0.x), p0.y + s * (p1.y - p0.y)), t0, t1, t2));
    a += ph;
    b += ph * (1 - s);
    c += ph * s;
  }
  return {double(a / n), double(b / n), double(c / n)};
}

double edge_length(Vec2 p0, Vec2 p1) {
  return std::hypot(p1.x - p0.x, p1.y - p0.y);
}

bool finite(const EdgeContact& r) {
  bool ok = std::isfinite(r.magnitude) && std::isfinite(r.normal.x) && std::isfinite(r.normal.y) &&
            std::isfinite(r.point.x) && std::isfinite(r.point.y);
  for (const Vec2& f : r.f_edge)
    ok = ok && std::isfinite(f.x) && std::isfinite(f.y);
  for (const Vec2& f : r.f_target)
    ok = ok && std::isfinite(f.x) && std::isfinite(f.y);
  return ok;
}

bool all_zero(const EdgeContact& r) {
  bool z = r.magnitude == 0;
  for (const Vec2& f : r.f_edge)
    z = z && f.x == 0 && f.y == 0;
  for (const Vec2& f : r.f_target)
    z = z && f.x == 0 && f.y == 0;
  return z;
}

Vec2 sum_edge(const EdgeContact& r) {
  return contact_add(r.f_edge[0], r.f_edge[1]);
}
Vec2 sum_all(const EdgeContact& r) {
  return contact_add(sum_edge(r),
                     contact_add(r.f_target[0], contact_add(r.f_target[1], r.f_target[2])));
}
// Moment about the origin of the 5 forces of one edge contact.
double moment(const EdgeContact& r, Vec2 p0, Vec2 p1, Vec2 t0, Vec2 t1, Vec2 t2) {
  const Vec2 x[5] = {p0, p1, t0, t1, t2};
  const Vec2 f[5] = {r.f_edge[0], r.f_edge[1], r.f_target[0], r.f_target[1], r.f_target[2]};
  double m = 0;
  for (int i = 0; i < 5; ++i)
    m += contact_cross(x[i], f[i]);
  return m;
}

// Expects the edge contact to agree with the brute-force integrals within rel (relative to the
// magnitude): magnitude, both node forces along -n, and the point of application.
void expect_brute(const EdgeContact& r, Vec2 p0, Vec2 p1, Vec2 t0, Vec2 t1, Vec2 t2, int n,
                  double rel) {
  const Brute b = brute(p0, p1, t0, t1, t2, n);
  const double len = edge_length(p0, p1);
  const double mag = pc * len * b.i_phi;
  ASSERT_GT(mag, 0);
  EXPECT_NEAR(r.magnitude, mag, rel * mag);
  const Vec2 nn = v2((p1.y - p0.y) / len, -(p1.x - p0.x) / len);
  for (int k = 0; k < 2; ++k) {
    const double w = -pc * len * (k == 0 ? b.i_first0 : b.i_first1);
    EXPECT_NEAR(r.f_edge[k].x, w * nn.x, rel * mag) << "f_edge[" << k << "].x";
    EXPECT_NEAR(r.f_edge[k].y, w * nn.y, rel * mag) << "f_edge[" << k << "].y";
  }
  const double sp = b.i_first1 / b.i_phi;
  EXPECT_NEAR(r.point.x, p0.x + sp * (p1.x - p0.x), rel * len);
  EXPECT_NEAR(r.point.y, p0.y + sp * (p1.y - p0.y), rel * len);
}

// A contact's total force, and its moment about the origin, vanish (momentum conserved).
void expect_balanced(const EdgeContact& r, Vec2 p0, Vec2 p1, Vec2 t0, Vec2 t1, Vec2 t2,
                     double rel) {
  const Vec2 s = sum_all(r);
  EXPECT_LE(norm(s), rel * r.magnitude) << "total force";
  const double arm = std::max({norm(p0), norm(p1), norm(t0), norm(t1), norm(t2)});
  EXPECT_LE(std::fabs(moment(r, p0, p1, t0, t1, t2)), 10 * rel * r.magnitude * arm)
      << "total moment";
}

// ---------------------------------------------------------------------------------------------

// Fact: disjoint triangles do not touch (zero); a contactor edge lying on a target edge, or on
// a part of it, feels phi = 0 there and gives zero; so does an edge ending on the boundary from
// outside.
TEST(ContactPhysics, NoOverlapGivesZero) {
  const Vec2 t0 = v2(0, 0), t1 = v2(4, 0), t2 = v2(1, 3);
  // disjoint triangle (5, 0), (7, 1), (6, 2)
  const Vec2 c[3] = {v2(5, 0), v2(7, 1), v2(6, 2)};
  Vec2 f[6];
  EXPECT_EQ(triangle_contact(c[0], c[1], c[2], t0, t1, t2, pc, f), 0);
  for (const Vec2& g : f)
    EXPECT_TRUE(g.x == 0 && g.y == 0);
  EXPECT_TRUE(all_zero(edge_contact(c[0], c[1], t0, t1, t2, pc)));
  // contactor below, sharing the base y = 0: its top edge (4, 0) -> (0, 0) lies on the target
  EXPECT_TRUE(all_zero(edge_contact(v2(4, 0), v2(0, 0), t0, t1, t2, pc)));
  EXPECT_TRUE(all_zero(edge_contact(v2(3, 0), v2(1, 0), t0, t1, t2, pc)));  // part of it
  EXPECT_TRUE(all_zero(edge_contact(v2(6, 0), v2(-2, 0), t0, t1, t2, pc))); // longer
  EXPECT_EQ(triangle_contact(v2(2, -2), v2(4, 0), v2(0, 0), t0, t1, t2, pc, f), 0);
  // along the slanted edge t1 -> t2 (rounding in l_i at most: zero to ~1e-16 of p_c L)
  const EdgeContact r = edge_contact(v2(1, 3), v2(4, 0), t0, t1, t2, pc);
  EXPECT_TRUE(finite(r));
  EXPECT_LE(r.magnitude, 1e-14 * pc * edge_length(t1, t2));
  // from outside up to the boundary
  EXPECT_TRUE(all_zero(edge_contact(v2(2, -1), v2(2, 0), t0, t1, t2, pc)));
  // the line of the edge misses the target
  EXPECT_TRUE(all_zero(edge_contact(v2(-3, 1), v2(-1, 4), t0, t1, t2, pc)));
}

// Fact: an edge crossing the target (0,0), (3,0), (0,3) along y = 1, through the centroid
// parallel to the base, sees the tent phi = min(x, 2 - x) on x in [0, 2]: integral phi dl = 1
// exactly (brute force to 1e-12); F = -p_c n, along -n; f_edge sums to F; the 5 forces sum to
// zero (1e-15) and so does their moment.
TEST(ContactPhysics, EdgeThroughCentroidParallelToAnEdge) {
  const Vec2 t0 = v2(0, 0), t1 = v2(3, 0), t2 = v2(0, 3);
  const Vec2 p0 = v2(-1, 1), p1 = v2(4, 1); // kinks at x = 0, 1, 2: s = 0.2, 0.4, 0.6
  const EdgeContact r = edge_contact(p0, p1, t0, t1, t2, pc);
  EXPECT_NEAR(r.magnitude, pc * 1.0, 1e-14 * pc); // closed form
  // brute force: the kinks fall on sample-cell boundaries, so the midpoint rule is exact
  const Brute b = brute(p0, p1, t0, t1, t2, 100000);
  EXPECT_NEAR(r.magnitude, pc * 5 * b.i_phi, 1e-12 * r.magnitude);
  EXPECT_DOUBLE_EQ(r.normal.x, 0);
  EXPECT_DOUBLE_EQ(r.normal.y, -1); // right of +x
  const Vec2 f = sum_edge(r);
  EXPECT_LE(std::fabs(contact_cross(f, r.normal)), 1e-15 * r.magnitude) << "along n";
  EXPECT_NEAR(contact_dot(f, r.normal), -r.magnitude, 1e-15 * r.magnitude) << "along -n";
  EXPECT_NEAR(f.x, -r.magnitude * r.normal.x, 1e-15 * r.magnitude);
  EXPECT_NEAR(f.y, -r.magnitude * r.normal.y, 1e-15 * r.magnitude);
  // symmetric tent: the point of application is the centroid (1, 1), shared equally
  EXPECT_NEAR(r.point.x, 1, 1e-15);
  EXPECT_NEAR(r.point.y, 1, 1e-15);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(r.f_target[i].y, r.magnitude * r.normal.y / 3, 1e-15 * r.magnitude);
  expect_balanced(r, p0, p1, t0, t1, t2, 1e-15);
}

// Fact: the contact is a penalty spring. A contactor's edge lying flat inside the target
// (0,0), (4,0), (2,4) at depth d above its base (x in [1.5, 2.5], where the base's l is the
// minimum) carries p_c * 3 (d / 4) * 1 = 0.75 p_c d: exactly linear in d (ratio 2 at d and 2d);
// for the whole contactor triangle, whose side edges add O(d^2), the ratio is 2 to 1e-6 at small
// d, and the force pushes the contactor out (-y). A vertex penetrating by d instead grows as d^2
// (ratio 4): its contact length grows with d too.
TEST(ContactPhysics, PenetrationDepthActsAsPenaltySpring) {
  const Vec2 t0 = v2(0, 0), t1 = v2(4, 0), t2 = v2(2, 4);
  const auto flat = [&](double d) { return edge_contact(v2(2.5, d), v2(1.5, d), t0, t1, t2, pc); };
  for (double d : {1e-6, 1e-3, 0.1}) {
    const EdgeContact r1 = flat(d), r2 = flat(2 * d);
    EXPECT_NEAR(r1.magnitude, 0.75 * pc * d, 1e-12 * r1.magnitude) << "d = " << d;
    EXPECT_NEAR(r2.magnitude / r1.magnitude, 2, 1e-12) << "d = " << d;
    EXPECT_NEAR(r1.normal.y, 1, 1e-15);
    EXPECT_NEAR(sum_edge(r1).y, -r1.magnitude, 1e-15 * r1.magnitude);
  }
  Vec2 f[6];
  const auto whole = [&](double d) {
    return triangle_contact(v2(2, d - 3), v2(2.5, d), v2(1.5, d), t0, t1, t2, pc, f);
  };
  for (double d : {1e-8, 1e-7}) {
    const double m1 = whole(d), m2 = whole(2 * d);
    EXPECT_NEAR(m2 / m1, 2, 1e-6) << "d = " << d;
    EXPECT_NEAR(m1, 0.75 * pc * d, 1e-6 * m1) << "d = " << d;
    const double fy = f[0].y + f[1].y + f[2].y; // of the 2d call
    EXPECT_LT(fy, 0) << "pushes the contactor out";
    EXPECT_NEAR(fy, -0.75 * pc * 2 * d, 1e-6 * m2);
  }
  // vertex (2, d) of (1, d-2), (3, d-2), (2, d): both sides inside, closed form 3 sqrt5 / 8 d^2
  const auto vertex = [&](double d) {
    return triangle_contact(v2(1, d - 2), v2(3, d - 2), v2(2, d), t0, t1, t2, pc, f);
  };
  for (double d : {1e-3, 0.1}) {
    const double m1 = vertex(d), m2 = vertex(2 * d);
    EXPECT_NEAR(m1, pc * 3 * std::sqrt(5.0) / 8 * d * d, 1e-12 * m1) << "d = " << d;
    EXPECT_NEAR(m2 / m1, 4, 1e-12) << "d = " << d;
  }
}

// Fact: an edge entering the target (0,0), (4,0), (1,3) through its base and ending inside,
// with the minimum of the l_i switching along it (breakpoints), agrees with brute force to 1e-10
// (magnitude, node forces, point); reversed, it has the opposite normal, the same magnitude and
// swapped node shares; the forces balance.
TEST(ContactPhysics, PartialClippingWithBreakpoints) {
  const Vec2 t0 = v2(0, 0), t1 = v2(4, 0), t2 = v2(1, 3);
  const Vec2 p0 = v2(2.6, -0.8), p1 = v2(1.3, 1.9);
  // the setting: p0 outside (below the base), p1 inside, argmin of l changes inside
  const auto l0 = area_coords(p0, t0, t1, t2), l1 = area_coords(p1, t0, t1, t2);
  ASSERT_LT(std::min({l0[0], l0[1], l0[2]}), 0);
  ASSERT_GT(std::min({l1[0], l1[1], l1[2]}), 0);
  std::vector<int> argmins;
  for (int k = 0; k <= 1000; ++k) {
    const double s = k / 1000.0;
    const auto l = area_coords(v2(p0.x + s * (p1.x - p0.x), p0.y + s * (p1.y - p0.y)), t0, t1, t2);
    if (std::min({l[0], l[1], l[2]}) < 0) continue;
    const int am = int(std::min_element(l.begin(), l.end()) - l.begin());
    if (argmins.empty() || argmins.back() != am) argmins.push_back(am);
  }
  ASSERT_GE(argmins.size(), 3u) << "at least two breakpoints inside";

  const EdgeContact r = edge_contact(p0, p1, t0, t1, t2, pc);
  expect_brute(r, p0, p1, t0, t1, t2, 1000000, 1e-10);
  expect_balanced(r, p0, p1, t0, t1, t2, 1e-15);

  const EdgeContact q = edge_contact(p1, p0, t0, t1, t2, pc);
  EXPECT_NEAR(q.magnitude, r.magnitude, 1e-14 * r.magnitude);
  EXPECT_DOUBLE_EQ(q.normal.x, -r.normal.x);
  EXPECT_DOUBLE_EQ(q.normal.y, -r.normal.y);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(q.f_edge[1 - k].x, -r.f_edge[k].x, 1e-14 * r.magnitude);
    EXPECT_NEAR(q.f_edge[1 - k].y, -r.f_edge[k].y, 1e-14 * r.magnitude);
  }
  expect_brute(q, p1, p0, t0, t1, t2, 1000000, 1e-10);
}

// Fact: the node shares are the first moments: f_edge[0] = -p_c n integral(phi (1 - s) dl) and
// f_edge[1] = -p_c n integral(phi s dl), against brute force to 1e-10, for an edge crossing a
// scalene target off-centre and for one lying wholly inside; and for 200 random overlapping
// configurations to within the midpoint rule's own error bound (2e5 samples: each kink of slope
// jump J costs at most J h^2 / 8, so at most 3.5 B h^2 in all, B = max |dl_i / ds|).
TEST(ContactPhysics, FirstMomentsShareTheForce) {
  const Vec2 t0 = v2(-0.3, 0.2), t1 = v2(2.9, -0.4), t2 = v2(0.8, 2.7);
  expect_brute(edge_contact(v2(-1.0, 1.7), v2(3.1, 0.3), t0, t1, t2, pc), v2(-1.0, 1.7),
               v2(3.1, 0.3), t0, t1, t2, 1000000, 1e-10);
  expect_brute(edge_contact(v2(0.2, 0.4), v2(1.6, 1.1), t0, t1, t2, pc), v2(0.2, 0.4), v2(1.6, 1.1),
               t0, t1, t2, 1000000, 1e-10);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  constexpr int samples = 200000;
  int tested = 0;
  double worst = 0; // largest error seen over its bound
  while (tested < 200) {
    Vec2 t[3] = {v2(u(rng), u(rng)), v2(u(rng), u(rng)), v2(u(rng), u(rng))};
    if (area2(t[0], t[1], t[2]) < 0) std::swap(t[1], t[2]);
    if (area2(t[0], t[1], t[2]) < 0.3) continue; // no slivers
    const Vec2 p0 = v2(1.5 * u(rng), 1.5 * u(rng)), p1 = v2(1.5 * u(rng), 1.5 * u(rng));
    const EdgeContact r = edge_contact(p0, p1, t[0], t[1], t[2], pc);
    if (r.magnitude == 0) continue;
    const auto la = area_coords(p0, t[0], t[1], t[2]), lb = area_coords(p1, t[0], t[1], t[2]);
    double slope = 0;
    for (int i = 0; i < 3; ++i)
      slope = std::max(slope, std::fabs(lb[i] - la[i]));
    const double h = 1.0 / samples, len = edge_length(p0, p1);
    const double bound = 3.5 * slope * h * h * pc * len + 1e-12 * r.magnitude;
    const Brute b = brute(p0, p1, t[0], t[1], t[2], samples);
    const double nx = r.normal.x, ny = r.normal.y;
    const double err = std::max({std::fabs(r.magnitude - pc * len * b.i_phi),
                                 std::hypot(r.f_edge[0].x + pc * len * b.i_first0 * nx,
                                            r.f_edge[0].y + pc * len * b.i_first0 * ny),
                                 std::hypot(r.f_edge[1].x + pc * len * b.i_first1 * nx,
                                            r.f_edge[1].y + pc * len * b.i_first1 * ny)});
    EXPECT_LE(err, bound) << "configuration " << tested;
    worst = std::max(worst, err / bound);
    expect_balanced(r, p0, p1, t[0], t[1], t[2], 1e-14);
    ++tested;
  }
  std::printf("random configurations: largest error / midpoint bound = %.3g\n", worst);
}

// Fact: evaluating a pair both ways, A on B plus B on A, the 6 node forces sum to zero (and so
// does their moment), and the net force on A points away from B along the line of centroids
// (positive dot product with cA - cB), for several overlaps of two triangles.
TEST(ContactPhysics, BothWaysPushesApart) {
  const Vec2 a[3] = {v2(0, 0), v2(2, 0), v2(1, 1.6)};
  const double shifts[][2] = {{1.2, 0.5}, {0.3, 0.9}, {-0.8, 0.2}, {0.1, -0.3}, {0.9, 0.7}};
  for (const auto& sh : shifts) {
    for (double angle : {0.0, 0.4, 2.0}) {
      Vec2 b[3];
      const double c = std::cos(angle), s = std::sin(angle);
      const Vec2 ca = centroid(a[0], a[1], a[2]);
      for (int i = 0; i < 3; ++i) { // rotated about A's centroid, then shifted
        const double x = a[i].x - ca.x, y = a[i].y - ca.y;
        b[i] = v2(ca.x + c * x - s * y + sh[0], ca.y + s * x + c * y + sh[1]);
      }
      Vec2 fab[6], fba[6];
      const double m = triangle_contact(a[0], a[1], a[2], b[0], b[1], b[2], pc, fab) +
                       triangle_contact(b[0], b[1], b[2], a[0], a[1], a[2], pc, fba);
      ASSERT_GT(m, 0) << "overlap, shift " << sh[0] << " " << sh[1] << " angle " << angle;
      Vec2 fa = v2(0, 0), fb = v2(0, 0);
      double torque = 0;
      for (int i = 0; i < 3; ++i) {
        const Vec2 ga = contact_add(fab[i], fba[3 + i]), gb = contact_add(fab[3 + i], fba[i]);
        fa = contact_add(fa, ga);
        fb = contact_add(fb, gb);
        torque += contact_cross(a[i], ga) + contact_cross(b[i], gb);
      }
      EXPECT_LE(norm(contact_add(fa, fb)), 1e-15 * m);
      EXPECT_LE(std::fabs(torque), 1e-14 * m * 3);
      const Vec2 ab = contact_sub(centroid(a[0], a[1], a[2]), centroid(b[0], b[1], b[2]));
      EXPECT_GT(contact_dot(fa, ab), 0) << "shift " << sh[0] << " " << sh[1] << " angle " << angle;
    }
  }
}

// Fact: the contact is objective: rotating both triangles by 0.7 rad and translating them by
// (31.3, -17.9) rotates every force (and the normal) by the same rotation and moves the point
// of application with the triangles, to 1e-12; the magnitudes do not change.
TEST(ContactPhysics, TranslationAndRotationInvariance) {
  const Vec2 a[3] = {v2(0, 0), v2(2, 0), v2(1, 1.6)};
  const Vec2 b[3] = {v2(1.2, 0.5), v2(3.1, 0.9), v2(1.4, 2.2)};
  const double c = std::cos(0.7), s = std::sin(0.7), tx = 31.3, ty = -17.9;
  const auto rot = [&](Vec2 p) { return v2(c * p.x - s * p.y, s * p.x + c * p.y); };
  const auto move = [&](Vec2 p) { return contact_add(rot(p), v2(tx, ty)); };
  Vec2 a2[3], b2[3];
  for (int i = 0; i < 3; ++i) {
    a2[i] = move(a[i]);
    b2[i] = move(b[i]);
  }
  const auto expect_vec = [](Vec2 got, Vec2 want, double scale, const char* what) {
    EXPECT_NEAR(got.x, want.x, 1e-12 * scale) << what;
    EXPECT_NEAR(got.y, want.y, 1e-12 * scale) << what;
  };
  for (int k = 0; k < 3; ++k) {
    const int k1 = (k + 1) % 3;
    const EdgeContact r = edge_contact(a[k], a[k1], b[0], b[1], b[2], pc);
    const EdgeContact q = edge_contact(a2[k], a2[k1], b2[0], b2[1], b2[2], pc);
    const double sc = std::max(r.magnitude, 1e-3 * pc);
    EXPECT_NEAR(q.magnitude, r.magnitude, 1e-12 * sc);
    expect_vec(q.normal, rot(r.normal), 1, "normal");
    for (int i = 0; i < 2; ++i)
      expect_vec(q.f_edge[i], rot(r.f_edge[i]), sc, "f_edge");
    for (int i = 0; i < 3; ++i)
      expect_vec(q.f_target[i], rot(r.f_target[i]), sc, "f_target");
    if (r.magnitude > 0) expect_vec(q.point, move(r.point), 1, "point");
  }
  Vec2 f[6], g[6];
  const double m = triangle_contact(a[0], a[1], a[2], b[0], b[1], b[2], pc, f);
  const double m2 = triangle_contact(a2[0], a2[1], a2[2], b2[0], b2[1], b2[2], pc, g);
  ASSERT_GT(m, 0);
  EXPECT_NEAR(m2, m, 1e-12 * m);
  for (int i = 0; i < 6; ++i)
    expect_vec(g[i], rot(f[i]), m, "triangle_contact");
}

// Pairs of triangles that overlap in every way (a corner in, an edge across, one nearly inside
// the other, rotated), for the potential's tests.
std::vector<std::array<Vec2, 6>> overlapping_pairs() {
  std::vector<std::array<Vec2, 6>> out;
  const Vec2 a[3] = {v2(0, 0), v2(2, 0), v2(1, 1.6)};
  const double shifts[][2] = {{1.2, 0.5}, {0.3, 0.9}, {-0.8, 0.2}, {0.1, -0.3}, {0.15, 0.1}};
  for (const auto& sh : shifts)
    for (double angle : {0.0, 0.4, 2.0}) {
      std::array<Vec2, 6> pr{};
      const double c = std::cos(angle), s = std::sin(angle);
      const Vec2 ca = centroid(a[0], a[1], a[2]);
      for (int i = 0; i < 3; ++i) {
        pr[i] = a[i];
        const double x = 0.8 * (a[i].x - ca.x), y = 0.8 * (a[i].y - ca.y);
        pr[3 + i] = v2(ca.x + c * x - s * y + sh[0], ca.y + s * x + c * y + sh[1]);
      }
      out.push_back(pr);
    }
  return out;
}

// Fact: the contact potential over pc is the integral of max(0, phi) of the target over the
// contactor, i.e. of phi over their intersection: against an 800 x 800 midpoint sum over the
// contactor's bounding box (phi from signed distances, no clipping), to 1e-4 of the largest.
TEST(ContactPhysics, PotentialIsTheTargetsPhiIntegratedOverTheOverlap) {
  for (const auto& pr : overlapping_pairs()) {
    const Vec2* c = pr.data();
    const Vec2* t = pr.data() + 3;
    const double x0 = std::min({c[0].x, c[1].x, c[2].x}), x1 = std::max({c[0].x, c[1].x, c[2].x});
    const double y0 = std::min({c[0].y, c[1].y, c[2].y}), y1 = std::max({c[0].y, c[1].y, c[2].y});
    const int n = 800;
    const double hx = (x1 - x0) / n, hy = (y1 - y0) / n;
    long double sum = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const Vec2 p = v2(x0 + (i + 0.5) * hx, y0 + (j + 0.5) * hy);
        const auto l = area_coords(p, c[0], c[1], c[2]);
        if (std::min({l[0], l[1], l[2]}) < 0) continue; // outside the contactor
        sum += std::max(0.0, phi_at(p, t[0], t[1], t[2]));
      }
    const double want = double(sum) * hx * hy;
    EXPECT_NEAR(triangle_contact_potential(c, t), want, 1e-4 * (0.5 * area2(c[0], c[1], c[2])));
  }
}

// Fact: against a fixed target, the contact forces on the contactor's corners are minus the
// gradient of pc times that potential (the edge integrals are the boundary form of the area
// integral), so scaling them by a function of the potential keeps them conservative: central
// differences (step 1e-6) of pc e against triangle_contact's corner forces, to 1e-6 of the
// largest force.
TEST(ContactPhysics, ContactorForcesAreMinusThePotentialsGradient) {
  for (const auto& pr : overlapping_pairs()) {
    Vec2 c[3] = {pr[0], pr[1], pr[2]};
    const Vec2* t = pr.data() + 3;
    Vec2 f[6];
    triangle_contact(c[0], c[1], c[2], t[0], t[1], t[2], pc, f);
    const double scale = std::max({norm(f[0]), norm(f[1]), norm(f[2])});
    ASSERT_GT(scale, 0);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k)
      for (int axis = 0; axis < 2; ++axis) {
        double* q = axis == 0 ? &c[k].x : &c[k].y;
        const double q0 = *q;
        *q = q0 + h;
        const double up = triangle_contact_potential(c, t);
        *q = q0 - h;
        const double down = triangle_contact_potential(c, t);
        *q = q0;
        const double gradient = pc * (up - down) / (2 * h);
        EXPECT_NEAR(axis == 0 ? f[k].x : f[k].y, -gradient, 1e-6 * scale)
            << "corner " << k << " axis " << axis;
      }
  }
}

// Fact: degenerate inputs never give NaN and give zero forces: a zero-length edge (inside or
// outside), a collinear, a clockwise, a point-like and a near-sliver (area2 = 1e-13 L^2) target;
// identical triangles (edges on the target's boundary) give finite, negligible forces; edges
// through a target vertex or starting on one are finite and balanced.
TEST(ContactPhysics, DegenerateInputsGiveNoNaN) {
  const Vec2 t0 = v2(0, 0), t1 = v2(4, 0), t2 = v2(1, 3);
  const EdgeContact zero_in = edge_contact(v2(1, 1), v2(1, 1), t0, t1, t2, pc);
  EXPECT_TRUE(finite(zero_in));
  EXPECT_TRUE(all_zero(zero_in));
  EXPECT_TRUE(all_zero(edge_contact(v2(9, 9), v2(9, 9), t0, t1, t2, pc)));
  const Vec2 e0 = v2(-1, 0.5), e1 = v2(3, 1.5); // crosses every target below
  for (const auto& t : std::vector<std::array<Vec2, 3>>{
           {v2(0, 0), v2(1, 1), v2(2, 2)},         // collinear
           {v2(0, 0), v2(1, 3), v2(4, 0)},         // clockwise
           {v2(1, 1), v2(1, 1), v2(1, 1)},         // a point
           {v2(0, 0), v2(2, 0), v2(1, 0)},         // collinear, on the x axis
           {v2(0, 1), v2(2, 1), v2(1, 1 + 2e-13)}, // sliver: area2 = 4e-13, L^2 = 4
       }) {
    const EdgeContact r = edge_contact(e0, e1, t[0], t[1], t[2], pc);
    EXPECT_TRUE(finite(r));
    EXPECT_TRUE(all_zero(r));
  }
  // identical triangles: every edge lies on the target's boundary
  Vec2 f[6];
  const double m = triangle_contact(t0, t1, t2, t0, t1, t2, pc, f);
  EXPECT_TRUE(std::isfinite(m));
  EXPECT_LE(m, 1e-14 * pc);
  for (const Vec2& g : f)
    EXPECT_TRUE(std::isfinite(g.x) && std::isfinite(g.y));
  // through a target vertex into the interior, and starting at a vertex
  for (const auto& e : std::vector<std::array<Vec2, 2>>{{v2(1, 4), v2(1.5, 0.5)},
                                                        {v2(4, 0), v2(1, 1)},
                                                        {v2(-1, 0), v2(5, 0)},
                                                        {v2(0, 0), v2(4, 0)}}) {
    const EdgeContact r = edge_contact(e[0], e[1], t0, t1, t2, pc);
    EXPECT_TRUE(finite(r));
    if (r.magnitude > 0) expect_balanced(r, e[0], e[1], t0, t1, t2, 1e-14);
  }
  // a degenerate (collinear) contactor: finite
  const double md = triangle_contact(v2(0, 1), v2(1, 1), v2(2, 1), t0, t1, t2, pc, f);
  EXPECT_TRUE(std::isfinite(md));
  for (const Vec2& g : f)
    EXPECT_TRUE(std::isfinite(g.x) && std::isfinite(g.y));
}

// ---------------------------------------------------------------------------------------------
// The header as OpenCL C 1.2 on the CPU device

const char* probe_kernel = R"(
__kernel void contact_probe(__global const REAL* in, __global REAL* out) {
  if (get_global_id(0) != 0) return;
  Vec2 p[8];
  for (int i = 0; i < 8; ++i) p[i] = contact_vec2(in[2 * i], in[2 * i + 1]);
  const EdgeContact e = edge_contact(p[0], p[1], p[2], p[3], p[4], in[16]);
  out[0] = e.magnitude;
  out[1] = e.normal.x;
  out[2] = e.normal.y;
  for (int i = 0; i < 2; ++i) {
    out[3 + 2 * i] = e.f_edge[i].x;
    out[4 + 2 * i] = e.f_edge[i].y;
  }
  for (int i = 0; i < 3; ++i) {
    out[7 + 2 * i] = e.f_target[i].x;
    out[8 + 2 * i] = e.f_target[i].y;
  }
  out[13] = e.point.x;
  out[14] = e.point.y;
  Vec2 f[6];
  out[15] = triangle_contact(p[5], p[6], p[7], p[2], p[3], p[4], in[16], f);
  for (int i = 0; i < 6; ++i) {
    out[16 + 2 * i] = f[i].x;
    out[17 + 2 * i] = f[i].y;
  }
}
)";

// Builds the header with the probe kernel in REAL = Real, runs it once for one edge and one
// triangle against a target, and compares with the host (double) within tol.
template <class Real> void check_opencl(double tol) {
  const DeviceInfo info = select_device("cpu", "test");
  const bool dbl = std::is_same_v<Real, double>;
  if (dbl && !info.fp64) GTEST_SKIP() << "no fp64 on the CPU device";
  Device device(info);
  const std::string source =
      std::string(dbl ? "#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n" : "") +
      kernel_source("contact_physics.h") + probe_kernel;
  const char* text = source.c_str();
  cl_int code = CL_SUCCESS;
  cl_program program = clCreateProgramWithSource(device.context(), 1, &text, nullptr, &code);
  ASSERT_EQ(code, CL_SUCCESS);
  const std::string options = std::string("-cl-std=CL1.2 -DREAL=") + (dbl ? "double" : "float");
  code = clBuildProgram(program, 1, &info.id, options.c_str(), nullptr, nullptr);
  std::size_t log_size = 0;
  clGetProgramBuildInfo(program, info.id, CL_PROGRAM_BUILD_LOG, 0, nullptr, &log_size);
  std::string log(log_size, '\0');
  clGetProgramBuildInfo(program, info.id, CL_PROGRAM_BUILD_LOG, log_size, log.data(), nullptr);
  ASSERT_EQ(code, CL_SUCCESS) << options << "\n" << log;
  EXPECT_EQ(log.find("warning"), std::string::npos) << options << "\n" << log;
  {
    const Vec2 p0 = v2(2.6, -0.8), p1 = v2(1.3, 1.9), t0 = v2(0, 0), t1 = v2(4, 0), t2 = v2(1, 3),
               c0 = v2(1.5, -1), c1 = v2(3.5, 1.2), c2 = v2(0.5, 1.5);
    const std::vector<double> in{p0.x, p0.y, p1.x, p1.y, t0.x, t0.y, t1.x, t1.y, t2.x,
                                 t2.y, c0.x, c0.y, c1.x, c1.y, c2.x, c2.y, pc};
    std::vector<double> want(28);
    const EdgeContact e = edge_contact(p0, p1, t0, t1, t2, pc);
    want[0] = e.magnitude;
    want[1] = e.normal.x;
    want[2] = e.normal.y;
    for (int i = 0; i < 2; ++i) {
      want[3 + 2 * i] = e.f_edge[i].x;
      want[4 + 2 * i] = e.f_edge[i].y;
    }
    for (int i = 0; i < 3; ++i) {
      want[7 + 2 * i] = e.f_target[i].x;
      want[8 + 2 * i] = e.f_target[i].y;
    }
    want[13] = e.point.x;
    want[14] = e.point.y;
    Vec2 f[6];
    want[15] = triangle_contact(c0, c1, c2, t0, t1, t2, pc, f);
    for (int i = 0; i < 6; ++i) {
      want[16 + 2 * i] = f[i].x;
      want[17 + 2 * i] = f[i].y;
    }
    ASSERT_GT(e.magnitude, 0);
    ASSERT_GT(want[15], 0);

    std::vector<Real> in_r(in.begin(), in.end()), out_r(28, Real(-1));
    Buffer bin = device.buffer(in_r), bout = device.buffer(out_r);
    Kernel k(program, "contact_probe");
    k.args(bin, bout);
    device.launch(k, 1);
    device.read(bout, out_r);
    // scales: forces by the magnitudes, the normal by 1, the point by the size (4)
    for (int i = 0; i < 28; ++i) {
      const double scale = i == 1 || i == 2     ? 1
                           : i == 13 || i == 14 ? 4
                           : i < 15             ? want[0]
                                                : want[15];
      EXPECT_NEAR(double(out_r[i]), want[i], tol * scale) << "out[" << i << "]";
    }
  }
  clReleaseProgram(program);
}

// Fact: the header is valid OpenCL C 1.2 (built without warnings) with REAL = double, and the
// device agrees with the host to 1e-12.
TEST(ContactPhysics, BuildsAndRunsAsOpenCLDouble) {
  check_opencl<double>(1e-12);
}

// Fact: the same with REAL = float, agreeing with the double host to 1e-4.
TEST(ContactPhysics, BuildsAndRunsAsOpenCLFloat) {
  check_opencl<float>(1e-4);
}

} // namespace
