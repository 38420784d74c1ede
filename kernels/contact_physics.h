/* Contact force geometry of SPEC 4: Munjiza's distributed potential contact between two
 * triangles. The target's potential is phi = 3 min(l0, l1, l2) (area coordinates: 1 at its
 * centroid, 0 on its edges, negative outside). Each contactor edge is clipped to the part inside
 * the target, phi (piecewise linear along it) is integrated exactly, and the force
 * F = -p_c n integral(phi dl) is shared by the edge's nodes by the first moment, with the reaction
 * -F on the target's nodes by the area coordinates of the point of application, so that the total
 * force and the total moment of one edge against one target are zero. Plain C99 / OpenCL C 1.2
 * with no vector types: the kernels include it and the host tests compile it with REAL defined. */
#ifndef CONTACT_PHYSICS_H
#define CONTACT_PHYSICS_H

#include "fdem_shared.h"

typedef struct {
  REAL x, y;
} Vec2;

/* Result of one contactor edge against one target triangle (SPEC 4). */
typedef struct {
  REAL magnitude;   /* p_c * integral of phi dl over the clipped edge (N/m); 0 if no overlap */
  Vec2 normal;      /* unit outward normal of the contactor edge (right of p0 -> p1) */
  Vec2 f_edge[2];   /* forces on the edge's two nodes: -magnitude n shared by first moment */
  Vec2 f_target[3]; /* reaction on the target's nodes by the area coordinates of the point of
                       application */
  Vec2 point;       /* point of application: the phi-weighted centroid of the clipped edge */
} EdgeContact;

/* A target whose doubled area is at most this fraction of its longest edge squared (collinear or
 * nearly so, or clockwise) has no potential: the contact with it is zero. */
#define CONTACT_DEGENERATE 1e-12f

FDEM_FN Vec2 contact_vec2(REAL x, REAL y) {
  Vec2 v;
  v.x = x;
  v.y = y;
  return v;
}

FDEM_FN Vec2 contact_add(Vec2 a, Vec2 b) {
  return contact_vec2(a.x + b.x, a.y + b.y);
}
FDEM_FN Vec2 contact_sub(Vec2 a, Vec2 b) {
  return contact_vec2(a.x - b.x, a.y - b.y);
}
FDEM_FN Vec2 contact_scale(Vec2 a, REAL k) {
  return contact_vec2(k * a.x, k * a.y);
}
FDEM_FN REAL contact_dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
FDEM_FN REAL contact_cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}

/* The no-contact result: zero forces, the point at p0 and the normal given. */
FDEM_FN EdgeContact contact_none(Vec2 p0, Vec2 normal) {
  EdgeContact r;
  const Vec2 zero = contact_vec2(0, 0);
  r.magnitude = 0;
  r.normal = normal;
  r.f_edge[0] = zero;
  r.f_edge[1] = zero;
  r.f_target[0] = zero;
  r.f_target[1] = zero;
  r.f_target[2] = zero;
  r.point = p0;
  return r;
}

/* Twice the area of the counter-clockwise target (t0, t1, t2), or 0 when it has no potential:
 * its doubled area at most CONTACT_DEGENERATE of its longest edge squared. */
FDEM_FN REAL contact_target_area2(Vec2 t0, Vec2 t1, Vec2 t2) {
  const Vec2 e01 = contact_sub(t1, t0), e12 = contact_sub(t2, t1), e20 = contact_sub(t0, t2);
  const REAL area2 = contact_cross(e01, contact_sub(t2, t0));
  const REAL lmax2 =
      fmax(contact_dot(e01, e01), fmax(contact_dot(e12, e12), contact_dot(e20, e20)));
  return area2 > CONTACT_DEGENERATE * lmax2 ? area2 : 0;
}

/* phi = 3 min(l0, l1, l2) at s along an edge whose area coordinates are a[i] at s = 0 and c[i]
 * at s = 1, floored at 0 (it is >= 0 inside the target but for rounding). */
FDEM_FN REAL contact_phi(const REAL a[3], const REAL c[3], REAL s) {
  const REAL l0 = a[0] * (1 - s) + c[0] * s;
  const REAL l1 = a[1] * (1 - s) + c[1] * s;
  const REAL l2 = a[2] * (1 - s) + c[2] * s;
  return 3 * fmax(fmin(l0, fmin(l1, l2)), (REAL)0);
}

/* Twice the signed area of triangle (p, ta, tb): the area coordinate of p against the side
 * ta -> tb of a target, times the target's doubled area (so of the same sign). */
FDEM_FN REAL doubled_coordinate(Vec2 p, Vec2 ta, Vec2 tb) {
  return contact_cross(contact_sub(ta, p), contact_sub(tb, p));
}

/* Area coordinates of p in the counter-clockwise target (t0, t1, t2) of doubled area 1 / inv2a. */
FDEM_FN void target_coordinates(Vec2 p, Vec2 t0, Vec2 t1, Vec2 t2, REAL inv2a, REAL l[3]) {
  l[0] = doubled_coordinate(p, t1, t2) * inv2a;
  l[1] = doubled_coordinate(p, t2, t0) * inv2a;
  l[2] = doubled_coordinate(p, t0, t1) * inv2a;
}

/* The unit outward normal of a contactor edge p0 -> p1 (the right normal), 0 for a zero-length
 * edge. */
FDEM_FN Vec2 contact_edge_normal(Vec2 p0, Vec2 p1) {
  const Vec2 d = contact_sub(p1, p0);
  const REAL len2 = contact_dot(d, d);
  if (!(len2 > 0)) return contact_vec2(0, 0);
  const REAL len = sqrt(len2);
  return contact_vec2(d.y / len, -d.x / len);
}

/* One contactor edge p0 -> p1 (in the counter-clockwise order of its triangle, so its outward
 * normal is the right normal of p0 -> p1) against a target of positive area in which its ends
 * have the area coordinates a and c (target_coordinates), with penalty pc (SPEC 4). The kernel
 * computes each corner's coordinates once for its two edges. A zero-length edge, no overlap or
 * an edge lying on the target's boundary (phi = 0 there) give magnitude 0 and zero forces. */
FDEM_FN EdgeContact edge_contact_at(Vec2 p0, Vec2 p1, const REAL a[3], const REAL c[3], REAL pc) {
  const Vec2 d = contact_sub(p1, p0);
  const REAL len2 = contact_dot(d, d);
  if (!(len2 > 0)) return contact_none(p0, contact_vec2(0, 0));
  /* the normal of an edge that pushes nothing is only its result's (the kernel never reads
   * it): computed there, not before the tests that most edges fail */

  /* clip to the inside, all l_i >= 0: an interval [s_lo, s_hi] of [0, 1]. An edge with
   * l_i <= 0 at both ends has phi = 0 along all of it (a product of a non-positive and a
   * non-negative factor, and the sum of two such, round to non-positive): no force, and no need
   * to integrate. That takes the edges lying on a target's side (l_i exactly 0, as blocks that
   * touch along a line have) out early with the result the integration would give. */
  REAL s_lo = 0, s_hi = 1;
  for (int i = 0; i < 3; ++i) {
    if (a[i] <= 0 && c[i] <= 0) return contact_none(p0, contact_edge_normal(p0, p1));
    if (a[i] < 0)
      s_lo = fmax(s_lo, a[i] / (a[i] - c[i])); /* enters: c[i] >= 0 > a[i] */
    else if (c[i] < 0)
      s_hi = fmin(s_hi, a[i] / (a[i] - c[i])); /* leaves: a[i] >= 0 > c[i] */
  }
  if (!(s_hi > s_lo)) return contact_none(p0, contact_edge_normal(p0, p1));

  /* knots: the ends and every s inside where two l_i are equal (the breakpoints of the minimum
   * are among them; a knot where the minimum does not turn only splits a linear piece) */
  REAL knot[5];
  int m = 0;
  knot[m++] = s_lo;
  for (int i = 0; i < 3; ++i) {
    const int j = i == 2 ? 0 : i + 1;
    const REAL g0 = a[i] - a[j], g1 = c[i] - c[j];
    if ((g0 < 0 && g1 > 0) || (g0 > 0 && g1 < 0)) {
      const REAL s = g0 / (g0 - g1);
      if (s > s_lo && s < s_hi) {
        int k = m++;
        while (k > 1 && knot[k - 1] > s) { /* insertion sort after s_lo */
          knot[k] = knot[k - 1];
          --k;
        }
        knot[k] = s;
      }
    }
  }
  knot[m++] = s_hi;

  /* exact integrals over the linear pieces, in s (dl = len ds): trapezoid for phi, Simpson for
   * phi (1 - s) and phi s (quadratic on each piece) */
  REAL i_phi = 0, i_first0 = 0, i_first1 = 0;
  REAL pb = contact_phi(a, c, knot[0]); /* each knot's phi serves the pieces on both sides */
  for (int k = 0; k + 1 < m; ++k) {
    const REAL sa = knot[k], sb = knot[k + 1], h = sb - sa, sm = (sa + sb) / 2;
    const REAL pa = pb;
    pb = contact_phi(a, c, sb);
    const REAL pm = contact_phi(a, c, sm);
    i_phi += h * (pa + pb) / 2;
    i_first0 += h * (pa * (1 - sa) + 4 * pm * (1 - sm) + pb * (1 - sb)) / 6;
    i_first1 += h * (pa * sa + 4 * pm * sm + pb * sb) / 6;
  }
  if (!(i_phi > 0)) return contact_none(p0, contact_edge_normal(p0, p1));

  const REAL len = sqrt(len2);
  const Vec2 n = contact_vec2(d.y / len, -d.x / len);
  EdgeContact r;
  r.magnitude = pc * len * i_phi;
  r.normal = n;
  r.f_edge[0] = contact_scale(n, -pc * len * i_first0);
  r.f_edge[1] = contact_scale(n, -pc * len * i_first1);

  /* point of application and its area coordinates (linear along the edge, so the reaction by
   * them equals the distributed reaction integral(phi l_i dl) exactly) */
  const REAL sp = fmin(fmax(i_first1 / i_phi, s_lo), s_hi);
  r.point = contact_add(p0, contact_scale(d, sp));
  REAL w[3], wsum = 0;
  for (int i = 0; i < 3; ++i) {
    w[i] = fmax(a[i] * (1 - sp) + c[i] * sp, (REAL)0);
    wsum += w[i];
  }
  if (!(wsum > 0)) { /* not reached but for rounding: share equally */
    w[0] = w[1] = w[2] = 1;
    wsum = 3;
  }
  const Vec2 f = contact_add(r.f_edge[0], r.f_edge[1]);
  for (int i = 0; i < 3; ++i)
    r.f_target[i] = contact_scale(f, -w[i] / wsum);
  return r;
}

/* One contactor edge p0 -> p1 against the counter-clockwise target t0, t1, t2 (edge_contact_at);
 * a degenerate or clockwise target gives magnitude 0 and zero forces. */
FDEM_FN EdgeContact edge_contact(Vec2 p0, Vec2 p1, Vec2 t0, Vec2 t1, Vec2 t2, REAL pc) {
  const REAL area2 = contact_target_area2(t0, t1, t2);
  if (!(area2 > 0)) return contact_none(p0, contact_edge_normal(p0, p1));
  const REAL inv2a = 1 / area2;
  REAL a[3], c[3];
  target_coordinates(p0, t0, t1, t2, inv2a, a);
  target_coordinates(p1, t0, t1, t2, inv2a, c);
  return edge_contact_at(p0, p1, a, c, pc);
}

/* All three edges of a contactor triangle (c0, c1, c2, CCW) against a target: sums into the 6
 * node forces (f[0..2] contactor nodes, f[3..5] target nodes). Returns the total magnitude.
 * f is a private array on the device. */
FDEM_FN REAL triangle_contact(Vec2 c0, Vec2 c1, Vec2 c2, Vec2 t0, Vec2 t1, Vec2 t2, REAL pc,
                              Vec2 f[6]) {
  Vec2 c[3];
  c[0] = c0;
  c[1] = c1;
  c[2] = c2;
  for (int k = 0; k < 6; ++k)
    f[k] = contact_vec2(0, 0);
  REAL total = 0;
  for (int k = 0; k < 3; ++k) {
    const int k1 = k == 2 ? 0 : k + 1;
    const EdgeContact r = edge_contact(c[k], c[k1], t0, t1, t2, pc);
    if (r.magnitude == 0) continue;
    total += r.magnitude;
    f[k] = contact_add(f[k], r.f_edge[0]);
    f[k1] = contact_add(f[k1], r.f_edge[1]);
    for (int i = 0; i < 3; ++i)
      f[3 + i] = contact_add(f[3 + i], r.f_target[i]);
  }
  return total;
}

#endif
