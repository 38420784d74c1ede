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

/* Area of the intersection of counter-clockwise triangles a and b; 0 when either is inverted
 * or degenerate (an inverted triangle stops the run by itself). */
FDEM_FN REAL triangle_overlap_area(const Vec2 a[3], const Vec2 b[3]) {
  if (!(doubled_area(a[0], a[1], a[2]) > 0) || !(doubled_area(b[0], b[1], b[2]) > 0)) return 0;
  Vec2 poly[9], next[9];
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
      if ((ds >= 0) != (dt >= 0))  /* the side s -> t crosses the edge's line */
        next[m++] = contact_add(s, contact_scale(contact_sub(t, s), ds / (ds - dt)));
    }
    n = m;
    for (int k = 0; k < n; ++k)
      poly[k] = next[k];
  }
  REAL twice = 0;
  for (int k = 0; k < n; ++k)
    twice += contact_cross(poly[k], poly[k + 1 == n ? 0 : k + 1]);
  return twice > 0 ? (REAL)0.5 * twice : 0;
}

#endif
