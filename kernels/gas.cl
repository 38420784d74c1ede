/* Detonation gas pressure on chamber faces (SPEC 7). The candidate faces are fixed: every
 * borehole-wall edge and both faces of every joint, each stored a -> b with the rock on its
 * left; the host's chamber refresh says which chamber (if any) loads each one and uploads the
 * chambers' pressures. Two slots per face, so the gather needs no atomics. */
#include "fdem_shared.h"

__kernel void apply_gas_pressure(const int n_faces, const int slot_base,
                                 __global const int2* face_nodes, __global const REAL2* face_ref,
                                 __global const fdem_int* face_chamber,
                                 __global const REAL* chamber_pressure, __global const REAL2* u,
                                 __global const REAL2* v, const REAL dt, const int first_step,
                                 __global ACC* face_work, __global REAL2* slot_force) {
  const int f = get_global_id(0);
  if (f >= n_faces) return;
  const int2 n = face_nodes[f];
  __global REAL2* slot = slot_force + slot_base + 2 * f;
  const int c = face_chamber[f];
  REAL2 force = (REAL2)(0, 0);
  if (c >= 0) {
    /* -p n L on each half, n L = (dy, -dx) of the current a -> b (outward from the rock) */
    const REAL2 d = face_ref[f] + (u[n.y] - u[n.x]);
    force = (REAL)-0.5 * chamber_pressure[c] * (REAL2)(d.y, -d.x);
  }
  /* work of the gas on the rock, trapezoidal with last step's forces (as in nodes.cl) */
  if (!first_step)
    face_work[f] += (ACC)((REAL)0.5 * dt * (dot(v[n.x], slot[0] + force) + dot(v[n.y], slot[1] + force)));
  slot[0] = force;
  slot[1] = force;
}
