/* The overlap diagnostic (SPEC 4): at a history sample, the exact intersection area of every
 * pair of nearby triangles that share no node (broken rock against rock, faces across joints),
 * summed, and the largest fraction of a triangle's current area that another covers. */
#include "group_sums.h"
#include "overlap_physics.h"

__kernel void measure_overlaps(const int n_pairs, __global const int2* pairs,
                               __global const int4* tri_nodes, __global const REAL2* X,
                               __global const REAL2* u, __local ACC* scratch, const int row,
                               __global ACC* partial) {
  const int p = get_global_id(0);
  const bool active = p < n_pairs;
  /* The gathers first, for the whole work group (as in compute_contact_forces: on a CPU the
   * group's gathers then overlap their cache misses), then the geometry. */
  Vec2 a[3], b[3];
  if (active) {
    const int2 pr = pairs[p];
    const int4 na = tri_nodes[pr.x], nb = tri_nodes[pr.y];
    const int node[6] = {na.x, na.y, na.z, nb.x, nb.y, nb.z};
    /* positions relative to the pair's first node: differences keep float usable (SPEC 1) */
    const REAL2 x0 = X[node[0]], u0 = u[node[0]];
    for (int k = 0; k < 3; ++k) {
      const REAL2 xa = (X[node[k]] - x0) + (u[node[k]] - u0);
      const REAL2 xb = (X[node[3 + k]] - x0) + (u[node[3 + k]] - u0);
      a[k] = contact_vec2(xa.x, xa.y);
      b[k] = contact_vec2(xb.x, xb.y);
    }
  }
  barrier(CLK_LOCAL_MEM_FENCE);
  ACC values[2] = {0, 0}; /* overlap area, largest covered fraction */
  if (active) {
    const REAL area = triangle_overlap_area(a, b);
    if (area > 0) {
      const REAL smaller =
          (REAL)0.5 * fmin(doubled_area(a[0], a[1], a[2]), doubled_area(b[0], b[1], b[2]));
      values[0] = area;
      values[1] = area / smaller;
    }
  }
  group_sums(values, 2, 1, scratch, row, partial);
}
