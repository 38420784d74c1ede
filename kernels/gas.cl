/* Detonation gas pressure on chamber faces (SPEC 7). The candidate faces are fixed: every
 * borehole-wall edge and both faces of every joint, each stored a -> b with the rock on its
 * left; the host's chamber refresh says which chamber (if any) loads each one and uploads the
 * chambers' pressures. Two slots per face, so the gather needs no atomics. */
#include "cavity.h"
#include "fdem_shared.h"

__kernel void apply_gas_pressure(const int n_faces, const int slot_base,
                                 __global const int2* face_nodes, __global const REAL2* face_ref,
                                 __global const fdem_int* face_chamber,
                                 __global const REAL* chamber_pressure,
                                 __global const REAL* chamber_real, __global const REAL2* X,
                                 __global const REAL2* u, __global const REAL2* v, const REAL dt,
                                 const int first_step, __global ACC* face_work,
                                 __global REAL2* slot_force) {
  const int f = get_global_id(0);
  if (f >= n_faces) return;
  const int2 n = face_nodes[f];
  __global REAL2* slot = slot_force + slot_base + 2 * f;
  const int c = face_chamber[f];
  /* most candidate faces carry no gas: nothing to do once their slots are zero */
  if (c < 0 && slot[0].x == 0 && slot[0].y == 0) return;
  REAL2 force = (REAL2)(0, 0);
  if (c >= 0) {
    /* -p n L on each half, n L = (dy, -dx) of the current a -> b (outward from the rock) */
    const REAL2 d = face_ref[f] + (u[n.y] - u[n.x]);
    const REAL2 outward = (REAL2)(d.y, -d.x);
    /* the gas in the hole alone (a reach > 0) loads a wall face only while it bounds the
     * cavity: a wall triangle torn loose keeps its wall face, and with the gas on that face
     * alone, and on none of its cracks, it would be driven like a piston (docs/physics.md 7.3) */
    __global const REAL* cr = chamber_real + CHAMBER_REALS * c;
    if (!(cr[CHAMBER_REACH] > 0) ||
        bounds_cavity_at((REAL2)(cr[CHAMBER_CENTER_X], cr[CHAMBER_CENTER_Y]) -
                             (REAL)0.5 * ((X[n.x] + u[n.x]) + (X[n.y] + u[n.y])),
                         cr[CHAMBER_REACH], outward))
      force = (REAL)-0.5 * chamber_pressure[c] * outward;
  }
  /* work of the gas on the rock, trapezoidal with last step's forces (as in nodes.cl) */
  if (!first_step)
    face_work[f] +=
        (ACC)((REAL)0.5 * dt * (dot(v[n.x], slot[0] + force) + dot(v[n.y], slot[1] + force)));
  slot[0] = force;
  slot[1] = force;
}

/* Each chamber's area and pressure at every step between refreshes (SPEC 7): one work-group per
 * chamber sums the cross products of its loop's segments (positions relative to the loop's
 * first node, for float), then P = (amount / V)^gamma, decaying once vented. Chambers without
 * segments (the approx method) keep the area of the refresh. chamber_real per chamber:
 * CHAMBER_AMOUNT ... CHAMBER_REACH. */
__kernel void update_chambers(__global const fdem_int* segment_offset,
                              __global const int2* segments, __global const REAL2* X,
                              __global const REAL2* u, __global const REAL* chamber_real,
                              const REAL t, __local REAL* scratch, __global REAL* chamber_pressure,
                              __global REAL* chamber_area) {
  const int c = get_group_id(0);
  const int l = get_local_id(0), nl = get_local_size(0);
  const int begin = segment_offset[c], end = segment_offset[c + 1];
  REAL sum = 0;
  if (end > begin) {
    const int o = segments[begin].x;
    const REAL2 xo = X[o], uo = u[o];
    for (int k = begin + l; k < end; k += nl) {
      const int2 s = segments[k];
      const REAL2 p = (X[s.x] - xo) + (u[s.x] - uo);
      const REAL2 q = (X[s.y] - xo) + (u[s.y] - uo);
      sum += (REAL)0.5 * (p.x * q.y - p.y * q.x);
    }
  }
  scratch[l] = sum;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int k = nl / 2; k > 0; k >>= 1) {
    if (l < k) scratch[l] += scratch[l + k];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (l == 0) {
    __global const REAL* r = chamber_real + CHAMBER_REALS * c;
    const REAL area = end > begin ? scratch[0] : r[CHAMBER_AREA];
    REAL p = pow(r[CHAMBER_AMOUNT] / fmax(area, r[CHAMBER_FLOOR]), r[CHAMBER_GAMMA]);
    if (r[CHAMBER_VENT_START] >= 0 && r[CHAMBER_VENT_TIME] > 0)
      p *= exp(-(t - r[CHAMBER_VENT_START]) / r[CHAMBER_VENT_TIME]);
    chamber_pressure[c] = p;
    chamber_area[c] = area;
  }
}
