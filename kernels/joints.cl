/* Joint elements (SPEC 3): 4-node zero-thickness elements between triangle faces, three
 * Simpson points (end 0, midpoint, end 1). Each joint writes the forces on its a face into its
 * own two slots (no atomics); the b nodes gather the same slots negated (integrate_nodes).
 * With WITH_FRACTURE the points fail or soften and elements break. */
#include "group_sums.h"
#include "joint_element.h"

/* The history sample's sums of joint j (JOINT_SUMS, see fdem_shared.h), from its state after
 * the step's update: stored energy by Simpson over the three points, the work done on it, and
 * its length if it broke during the run. */
FDEM_FN void joint_sums(int j, __global const int4* joint_nodes, __global const REAL2* joint_ref,
                        __global const REAL2* joint_preload, __global const fdem_int* joint_param,
                        __global const REAL* params, __global const fdem_int* joint_flags,
                        __global const REAL4* joint_state, __global const ACC* joint_work,
                        __global const REAL2* u, ACC sums[JOINT_SUMS]) {
  const REAL2 ref = joint_ref[j];
  const JointGeometry g = joint_geometry(joint_nodes[j], ref, u);
  const REAL2 preload = joint_preload_of(j, joint_preload);
  __global const REAL* pr = params + JOINT_PARAMS * joint_param[j];
#if WITH_FRACTURE
  const int flags = joint_flags[j];
  const REAL4 st = joint_state[j];
  const REAL state[3] = {st.x, st.y, st.z};
#else
  int flags = 0; /* not const, or the conditions on it below are constants (-Werror) */
  const REAL state[3] = {0, 0, 0};
#endif
  REAL e[3] = {0, 0, 0}; /* a joint handed over to contact stores nothing */
  for (int k = 0; k < 3 && !(flags & JOINT_HANDED); ++k) {
    const REAL2 os = joint_separation(g, k, preload);
    const REAL o = os.x, s = os.y;
    if (flags & JOINT_COHESIVE)
      e[k] = cohesive_point_energy(o, s, length(ref), pr[COHESIVE_PENALTY], pr[COHESIVE_FT],
                                   pr[COHESIVE_COHESION], pr[COHESIVE_TAN_PHI], state[k]);
    else
      e[k] =
          linear_point_energy(o, s, pr[LINEAR_KN], pr[LINEAR_KS],
                              pr[LINEAR_MAX_CLOSURE] + pr[LINEAR_MAX_CLOSURE_STRAIN] * length(ref),
                              pr[LINEAR_CLOSURE_MODULUS] / length(ref), (flags >> k) & 1, state[k]);
  }
  const int cohesive = (flags & JOINT_COHESIVE) ? 1 : 0;
  /* a broken joint stores only what acts: the part of its length still facing */
  const REAL facing = (flags & JOINT_BROKEN) && WITH_CONTACT ? facing_fraction(g, length(ref)) : 1;
  sums[JOINT_SUM_STORED_LINEAR + cohesive] = (ACC)(facing * g.h * (e[0] + 4 * e[1] + e[2]) / 6);
#if WITH_FRACTURE
  sums[JOINT_SUM_ABSORBED_LINEAR + cohesive] = joint_work[j];
#else
  sums[JOINT_SUM_ABSORBED_LINEAR + cohesive] = sums[JOINT_SUM_STORED_LINEAR + cohesive];
#endif
  const int mode = (flags >> JOINT_MODE_SHIFT) & JOINT_MODE_MASK;
  if ((flags & JOINT_BROKEN) && mode != MODE_INITIAL) {
    sums[JOINT_SUM_BROKEN_LENGTH] = (ACC)length(ref);
    sums[(flags & JOINT_PRE_EXISTING) ? JOINT_SUM_BROKEN_LENGTH_JOINT
                                      : JOINT_SUM_BROKEN_LENGTH_ROCK] = (ACC)length(ref);
  }
}

__kernel void compute_joint_forces(const int n_joints, const int joint_slot_base,
                                   __global const int4* joint_nodes,
                                   __global const REAL2* joint_ref,
                                   __global const REAL2* joint_preload,
                                   __global const fdem_int* joint_param,
                                   __global const REAL* params, __global fdem_int* joint_flags,
                                   __global REAL4* joint_state, __global ACC* joint_work,
                                   __global const REAL2* u, __global const REAL2* v, const REAL dt,
                                   __global REAL2* slot_force, __global StatusBlock* status) {
  const int j = get_global_id(0);
  if (j >= n_joints) return;
  joint_forces(j, joint_slot_base, joint_nodes, joint_ref, joint_preload, joint_param, params,
               joint_flags, joint_state, joint_work, u, v, dt, slot_force, status);
}

/* compute_joint_forces at a history sample: also the joints' sums of the sample (joint_sums)
 * per work group into row `row` of `partial`. A kernel of its own, so that the steps between
 * samples run without the reduction. Any power-of-two work-group size. */
__kernel void compute_joint_forces_sampled(
    const int n_joints, const int joint_slot_base, __global const int4* joint_nodes,
    __global const REAL2* joint_ref, __global const REAL2* joint_preload,
    __global const fdem_int* joint_param, __global const REAL* params,
    __global fdem_int* joint_flags, __global REAL4* joint_state, __global ACC* joint_work,
    __global const REAL2* u, __global const REAL2* v, const REAL dt, __global REAL2* slot_force,
    __global StatusBlock* status, __local ACC* scratch, const int row, __global ACC* partial) {
  const int j = get_global_id(0);
  ACC sums[JOINT_SUMS] = {0, 0, 0, 0, 0, 0, 0};
  if (j < n_joints) {
    joint_forces(j, joint_slot_base, joint_nodes, joint_ref, joint_preload, joint_param, params,
                 joint_flags, joint_state, joint_work, u, v, dt, slot_force, status);
    joint_sums(j, joint_nodes, joint_ref, joint_preload, joint_param, params, joint_flags,
               joint_state, joint_work, u, sums);
  }
  group_sums(sums, JOINT_SUMS, -1, scratch, row, partial);
}
