/* The node update of SPEC 5 as the step kernels use it: the gather of slot forces and the
 * leapfrog step. Shared by integrate_nodes (nodes.cl) and update_discrete_triangles
 * (discrete.cl). */
#ifndef NODE_UPDATE_H
#define NODE_UPDATE_H

#include "fdem_shared.h"
#include "history.h"

/* Adds the slot forces slot_index[begin..end) to f, in that fixed order. s < 0: minus slot ~s
 * (a joint's b face); a select, not a branch, since the signs follow no pattern (and
 * f + (-1) g is f - g exactly). */
FDEM_FN REAL2 add_slot_forces(REAL2 f, int begin, int end, __global const fdem_int* slot_index,
                              __global const REAL2* slot_force) {
  for (int k = begin; k < end; ++k) {
    const int s = slot_index[k];
    f += (s < 0 ? (REAL)-1 : (REAL)1) * slot_force[s < 0 ? ~s : s];
  }
  return f;
}

/* Adds node i's contact forces (contact pairs change at each broad-phase rebuild, so they have
 * their own node -> slots). */
FDEM_FN REAL2 add_contact_forces(REAL2 f, int i, __global const fdem_int* contact_offset,
                                 __global const fdem_int* contact_index,
                                 __global const REAL2* contact_force) {
#if WITH_CONTACT
  const int end = contact_offset[i + 1];
  for (int k = contact_offset[i]; k < end; ++k)
    f += contact_force[contact_index[k]];
#endif
  return f;
}

/* The leapfrog step of node i under its total force f: v += (f/m + g) dt, constraints,
 * u += v dt. */
FDEM_FN void advance_node(int i, REAL2 f, __global const REAL* inv_mass,
                          __global const fdem_int* node_fix, const REAL2 gravity, const REAL dt,
                          const REAL t_next, __global const fdem_int* node_velocity_hist,
                          __global const fdem_int* hist_int, __global const REAL* hist_real,
                          __global const REAL* hist_table, __global REAL2* u, __global REAL2* v,
                          __global ACC* reaction_work) {
  const REAL2 v_old = v[i];
  const REAL2 v_free = v_old + (f * inv_mass[i] + gravity) * dt;
  REAL2 vi = v_free;
  const int fix = node_fix[i];
  if (fix & FIX_X) vi.x = 0;
  if (fix & FIX_Y) vi.y = 0;
  bool constrained = fix != 0;
#if WITH_PRESCRIBED_VELOCITY
  /* velocity histories at the mid-step time t + dt/2 that this velocity belongs to */
  const int hx = node_velocity_hist[2 * i], hy = node_velocity_hist[2 * i + 1];
  if (hx >= 0) vi.x = eval_history(hist_int, hist_real, hist_table, hx, t_next);
  if (hy >= 0) vi.y = eval_history(hist_int, hist_real, hist_table, hy, t_next);
  constrained = constrained || hx >= 0 || hy >= 0;
#endif
  if (constrained) {
    /* work of the support's reaction m (v - v_free) / dt over the step, for the energy balance */
    const REAL2 reaction = (vi - v_free) / (inv_mass[i] * dt);
    reaction_work[i] += (ACC)(dot(reaction, (REAL)0.5 * (v_old + vi)) * dt);
  }
  v[i] = vi;
  u[i] += vi * dt;
}

#endif
