/* Exact overlap of two triangles (the overlap diagnostic of SPEC 4): the area of their
 * intersection, by clipping one triangle with the three inner half-planes of the other
 * (Sutherland-Hodgman; two convex polygons meet in a convex polygon of at most six corners) and
 * the shoelace formula. Plain C99 / OpenCL C 1.2: the kernel includes it and the host tests
 * compile it with REAL defined. */
#ifndef OVERLAP_PHYSICS_H
#define OVERLAP_PHYSICS_H

#include "contact_physics.h"

/* Twice the signed area of triangle (a, b, c): positive counter-clockwise. */
FDEM_FN REAL doubled_area(Vec2 a, Vec2 b, Vec2 c) {
  return contact_cross(contact_sub(b, a), contact_sub(c, a));
}

/* Clips triangle a with the three inner half-planes of the counter-clockwise triangle
 * (b0, b1, b2) (Sutherland-Hodgman; two convex polygons meet in a convex polygon of at most six
 * corners) into poly; returns its corner count (0 when they do not meet). */
FDEM_FN int clip_to_triangle(const Vec2 a[3], Vec2 b0, Vec2 b1, Vec2 b2, Vec2 poly[9]) {
  Vec2 next[9];
  const Vec2 b[3] = {b0, b1, b2};
  int n = 3;
  for (int k = 0; k < 3; ++k)
    poly[k] = a[k];
  for (int e = 0; e < 3 && n > 0; ++e) {
    const Vec2 p = b[e], q = b[e == 2 ? 0 : e + 1];
    const Vec2 d = contact_sub(q, p);
    int m = 0;
    for (int k = 0; k < n; ++k) {
      const Vec2 s = poly[k], t = poly[k + 1 == n ? 0 : k + 1];
      const REAL ds = contact_cross(d, contact_sub(s, p)), dt = contact_cross(d, contact_sub(t, p));
      if (ds >= 0) next[m++] = s; /* inside: left of the edge */
      if ((ds >= 0) != (dt >= 0)) /* the side s -> t crosses the edge's line */
        next[m++] = contact_add(s, contact_scale(contact_sub(t, s), ds / (ds - dt)));
    }
    n = m;
    for (int k = 0; k < n; ++k)
      poly[k] = next[k];
  }
  return n;
}

/* Whether the corners of p all lie strictly outside one side of the counter-clockwise
 * triangle q (right of its directed line): then the side's line separates the two. */
FDEM_FN bool outside_a_side(const Vec2 p[3], const Vec2 q[3]) {
  for (int e = 0; e < 3; ++e) {
    const Vec2 o = q[e], d = contact_sub(q[e == 2 ? 0 : e + 1], o);
    if (contact_cross(d, contact_sub(p[0], o)) < 0 && contact_cross(d, contact_sub(p[1], o)) < 0 &&
        contact_cross(d, contact_sub(p[2], o)) < 0)
      return true;
  }
  return false;
}

/* Area of the intersection of counter-clockwise triangles a and b; 0 when either is inverted
 * or degenerate (an inverted triangle stops the run by itself). A triangle whose corners all lie
 * strictly beyond the line of one of the other's sides cannot meet it (both are convex), so
 * such pairs skip the clipping: most of the diagnostic's pairs are near but apart so. */
FDEM_FN REAL triangle_overlap_area(const Vec2 a[3], const Vec2 b[3]) {
  if (!(doubled_area(a[0], a[1], a[2]) > 0) || !(doubled_area(b[0], b[1], b[2]) > 0)) return 0;
  if (outside_a_side(a, b) || outside_a_side(b, a)) return 0;
  Vec2 poly[9];
  const int n = clip_to_triangle(a, b[0], b[1], b[2], poly);
  REAL twice = 0;
  for (int k = 0; k < n; ++k)
    twice += contact_cross(poly[k], poly[k + 1 == n ? 0 : k + 1]);
  return twice > 0 ? (REAL)0.5 * twice : 0;
}

/* The potential energy over the penalty of contactor c in target t (SPEC 4): the integral of
 * the target's potential phi = 3 min(l0, l1, l2) over their intersection. Its gradient with
 * respect to the contactor's corners is exactly the force of triangle_contact on them over pc
 * (the edge forces are the boundary form of that integral), which is what lets the contact
 * scale its force by a function of this energy and stay conservative (docs/physics.md 4). phi
 * is l_i-linear on the sub-triangle (t_i+1, t_i+2, centroid) where l_i is the smallest, so the
 * contactor is clipped to each sub-triangle and the linear 3 l_i integrated on the pieces. 0 for
 * a degenerate or clockwise target, as triangle_contact. */
FDEM_FN REAL triangle_contact_potential(const Vec2 c[3], const Vec2 t[3]) {
  const REAL area2 = contact_target_area2(t[0], t[1], t[2]);
  if (!(area2 > 0)) return 0;
  const Vec2 g = contact_scale(contact_add(contact_add(t[0], t[1]), t[2]), (REAL)1 / 3);
  REAL total = 0;
  for (int i = 0; i < 3; ++i) {
    const Vec2 p = t[i == 2 ? 0 : i + 1], q = t[i == 0 ? 2 : i - 1]; /* edge i: l_i = 0 */
    Vec2 poly[9];
    const int n = clip_to_triangle(c, p, q, g, poly);
    /* 3 l_i(x) = 3 cross(q - p, x - p) / area2; a fan from poly[0], each piece's integral its
     * area times the mean of 3 l_i at its corners */
    const Vec2 d = contact_sub(q, p);
    for (int k = 1; k + 1 < n; ++k) {
      const REAL piece = (REAL)0.5 * doubled_area(poly[0], poly[k], poly[k + 1]);
      const REAL l = contact_cross(d, contact_sub(poly[0], p)) +
                     contact_cross(d, contact_sub(poly[k], p)) +
                     contact_cross(d, contact_sub(poly[k + 1], p));
      total += piece * l / area2;
    }
  }
  return fmax(total, (REAL)0);
}

#endif
