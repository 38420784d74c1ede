/* The hole's cavity (docs/physics.md 7.2, 7.3): the blast pulse without gas, and the gas in the
 * hole alone, act on a wall face only while it bounds the cavity. Shared by the boundary edges'
 * pulse (boundary_edge.h) and the gas faces (gas.cl). */
#ifndef CAVITY_H
#define CAVITY_H

#include "fdem_shared.h"

/* Whether a wall face bounds the cavity, from its current midpoint: the midpoint lies within
 * `reach` of the hole's centre (to_center: from the midpoint to the centre) and the face's
 * outward normal (times length, pointing out of the rock) faces the centre. A wall triangle torn
 * loose and driven off, or turned round, then has no cavity on its outer side. */
FDEM_FN bool bounds_cavity_at(REAL2 to_center, REAL reach, REAL2 outward) {
  return dot(to_center, to_center) <= reach * reach && dot(outward, to_center) > 0;
}

#endif
