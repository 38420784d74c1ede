/* The joint element of SPEC 3 as the step kernels use it: geometry of the two faces, tractions,
 * failure and softening, and the a face's forces into the joint's slots. Shared by
 * compute_joint_forces (joints.cl) and compute_forces_fused (forces.cl). */
#ifndef JOINT_ELEMENT_H
#define JOINT_ELEMENT_H

#include "fdem_shared.h"
#include "joint_physics.h"

typedef struct {
  REAL2 t, n; /* unit tangent and normal (towards triangle A) */
  REAL h;     /* current length */
  REAL2 d[3]; /* face separation x_a - x_b at end 0, midpoint, end 1 */
} JointGeometry;

/* The fraction of a broken joint's length over which its faces still face each other,
 * 1 - |s_mid| / h0 (0 once they have slid past each other by a whole length). */
FDEM_FN REAL facing_fraction(JointGeometry g, REAL h0) {
  return fmax(1 - fabs(dot(g.d[1], g.t)) / h0, (REAL)0);
}

FDEM_FN JointGeometry joint_geometry(int4 nodes, REAL2 ref, __global const REAL2* u) {
  const REAL2 ua0 = u[nodes.x], ua1 = u[nodes.y], ub0 = u[nodes.z], ub1 = u[nodes.w];
  JointGeometry g;
  /* reference part of x_a1 - x_a0 (= x_b1 - x_b0) precomputed: SPEC 1 */
  const REAL2 e = ref + (REAL)0.5 * ((ua1 - ua0) + (ub1 - ub0));
  g.h = length(e);
  g.t = e * (1 / g.h);
  g.n = (REAL2)(-g.t.y, g.t.x);
  g.d[0] = ua0 - ub0;
  g.d[2] = ua1 - ub1;
  g.d[1] = (REAL)0.5 * (g.d[0] + g.d[2]);
  return g;
}

/* Joint j's preload, (0, 0) where the scene has no initial stress (the array is then empty). */
FDEM_FN REAL2 joint_preload_of(int j, __global const REAL2* joint_preload) {
#if WITH_INITIAL_STRESS
  return joint_preload[j];
#else
  (void)j;
  (void)joint_preload;
  return (REAL2)(0, 0);
#endif
}

/* The opening and slip of a joint at point k (0: end 0, 1: midpoint, 2: end 1): the faces'
 * separation in the joint's frame, plus, in a rock under initial stress, the joint's preload,
 * the opening and slip at which it carries the initial stress's traction (host/joint_preload.hpp),
 * so that it holds the rock in equilibrium from the first step. */
FDEM_FN REAL2 joint_separation(JointGeometry g, int k, REAL2 preload) {
#if WITH_INITIAL_STRESS
  return (REAL2)(dot(g.d[k], g.n), dot(g.d[k], g.t)) + preload;
#else
  (void)preload;
  return (REAL2)(dot(g.d[k], g.n), dot(g.d[k], g.t));
#endif
}

/* The step of joint j: its tractions, failure and softening, and its a face's forces into its
 * slots. */
FDEM_FN void joint_forces(int j, const int slot_base, __global const int4* joint_nodes,
                          __global const REAL2* joint_ref, __global const REAL2* joint_preload,
                          __global const fdem_int* joint_param, __global const REAL* params,
                          __global fdem_int* joint_flags, __global REAL4* joint_state,
                          __global ACC* joint_work, __global const REAL2* u,
                          __global const REAL2* v, const REAL dt, __global REAL2* slot_force,
                          __global StatusBlock* status) {
  const int4 nodes = joint_nodes[j];
  const REAL2 ref = joint_ref[j];
  const JointGeometry g = joint_geometry(nodes, ref, u);
  const REAL2 preload = joint_preload_of(j, joint_preload);
  __global const REAL* pr = params + JOINT_PARAMS * joint_param[j];
  const REAL w = -g.h / 6;
  const REAL h0 = length(ref);
#if WITH_FRACTURE
  Traction q[3];
  int flags = joint_flags[j];
  /* the linear law's constants once for the three points (a cohesive joint's parameters are
   * others) */
  const ClosureLaw law =
      (flags & JOINT_COHESIVE)
          ? closure_law(0, 0, 0)
          : closure_law(pr[LINEAR_KN], pr[LINEAR_MAX_CLOSURE] + pr[LINEAR_MAX_CLOSURE_STRAIN] * h0,
                        pr[LINEAR_CLOSURE_MODULUS] / h0);
  REAL4 st = joint_state[j];
  REAL state[3] = {st.x, st.y, st.z};
  const int before = popcount(flags & JOINT_POINTS);
  int mode = MODE_NONE;
  /* unrolled, so q and state stay in registers: the joint kernel of the fractured bench at 1e5
   * triangles (float) took 1.43-1.66 ms per step against 1.68-2.38 ms as a loop */
#pragma unroll
  for (int k = 0; k < 3; ++k) {
    const REAL2 os = joint_separation(g, k, preload);
    const REAL o = os.x, s = os.y;
    int new_mode = MODE_NONE;
#if WITH_COHESIVE
    if (flags & JOINT_COHESIVE) {
      q[k] = cohesive_joint_point(o, s, length(ref), pr[COHESIVE_PENALTY], pr[COHESIVE_FT],
                                  pr[COHESIVE_COHESION], pr[COHESIVE_TAN_PHI], pr[COHESIVE_GI],
                                  pr[COHESIVE_GII], &state[k], &new_mode);
      if (state[k] >= 1) flags |= 1 << k;
    } else
#endif
    {
      int failed = (flags >> k) & 1;
      q[k] = linear_joint_point(o, s, law, pr[LINEAR_KS], pr[LINEAR_FT], pr[LINEAR_COHESION],
                                pr[LINEAR_TAN_PHI], pr[LINEAR_TAN_PHI_R], &failed, &state[k],
                                &new_mode);
      flags |= failed << k;
    }
    if (new_mode != MODE_NONE) mode = new_mode;
  }
  if (before < 2 && popcount(flags & JOINT_POINTS) >= 2) { /* broken now: 2 of 3 points (SPEC 3) */
    flags |= JOINT_BROKEN | (mode << JOINT_MODE_SHIFT);
    atomic_inc(&status->fractures_total);
    atomic_inc(mode == MODE_TENSILE ? &status->fractures_tensile : &status->fractures_shear);
    if (flags & JOINT_PRE_EXISTING) /* an old joint failed; otherwise a new crack in rock */
      atomic_inc(mode == MODE_TENSILE ? &status->fractures_joint_tensile
                                      : &status->fractures_joint_shear);
  }
#if WITH_CONTACT
  /* A broken joint acts over the part of its length where its faces still face each other: its
   * tractions scale by that fraction, so that as the faces slide past each other the load passes
   * smoothly to the contact of the triangles they slide onto. It is handed over to contact
   * (and stops) once that fraction is zero or its faces have separated (opening above h0/10 at
   * both ends, where its failed points carry nothing) (docs/physics.md 3.3). */
  REAL facing = 1;
  if ((flags & JOINT_BROKEN) && !(flags & JOINT_HANDED)) {
    const REAL o0 = dot(g.d[0], g.n), o1 = dot(g.d[2], g.n);
    facing = facing_fraction(g, h0);
    if ((o0 > h0 / 10 && o1 > h0 / 10) || facing <= 0) flags |= JOINT_HANDED;
  }
  if (flags & JOINT_HANDED) facing = 0;
  for (int k = 0; k < 3; ++k) {
    q[k].sigma *= facing;
    q[k].tau *= facing;
  }
#endif
  joint_flags[j] = flags;
  joint_state[j] = (REAL4)(state[0], state[1], state[2], 0);
  /* f_ak = -(h/6) (q_k + 2 q_mid), f_bk = -f_ak (SPEC 3) */
  const REAL2 qv0 = q[0].sigma * g.n + q[0].tau * g.t;
  const REAL2 qvm = q[1].sigma * g.n + q[1].tau * g.t;
  const REAL2 qv1 = q[2].sigma * g.n + q[2].tau * g.t;
  const REAL2 fa0 = w * (qv0 + 2 * qvm);
  const REAL2 fa1 = w * (qv1 + 2 * qvm);
#else
  const REAL2 os0 = joint_separation(g, 0, preload), os1 = joint_separation(g, 2, preload);
  const REAL o0 = os0.x, s0 = os0.y, o1 = os1.x, s1 = os1.y;
  const REAL vm = pr[LINEAR_MAX_CLOSURE] + pr[LINEAR_MAX_CLOSURE_STRAIN] * h0;
  REAL2 fa0, fa1;
  if (vm > 0) { /* the closure law is not linear in the separation: the three Simpson points */
    const ClosureLaw law = closure_law(pr[LINEAR_KN], vm, pr[LINEAR_CLOSURE_MODULUS] / h0);
    const REAL2 osm = joint_separation(g, 1, preload);
    const REAL om = osm.x, sm = osm.y;
    const REAL2 qv0 = closure_traction(law, o0) * g.n + pr[LINEAR_KS] * s0 * g.t;
    const REAL2 qvm = closure_traction(law, om) * g.n + pr[LINEAR_KS] * sm * g.t;
    const REAL2 qv1 = closure_traction(law, o1) * g.n + pr[LINEAR_KS] * s1 * g.t;
    fa0 = w * (qv0 + 2 * qvm);
    fa1 = w * (qv1 + 2 * qvm);
  } else {
    /* intact linear joints are plain springs, linear in the separation: q_mid = (q_0 + q_1) / 2,
     * so f_a0 = -(h/6) (2 q_0 + q_1) and f_a1 = -(h/6) (q_0 + 2 q_1) */
    const REAL2 qv0 = pr[LINEAR_KN] * o0 * g.n + pr[LINEAR_KS] * s0 * g.t;
    const REAL2 qv1 = pr[LINEAR_KN] * o1 * g.n + pr[LINEAR_KS] * s1 * g.t;
    fa0 = w * (2 * qv0 + qv1);
    fa1 = w * (qv0 + 2 * qv1);
  }
#endif
  __global REAL2* slot = slot_force + slot_base + 2 * j; /* f_a0, f_a1; f_b = -f_a */
#if WITH_FRACTURE
  /* work done on the joint, trapezoidal as for the boundary edges (nodes.cl). Joints that
   * cannot break are elastic: what they absorb is what they store (joint_sums). */
  const REAL2 rel0 = v[nodes.x] - v[nodes.z], rel1 = v[nodes.y] - v[nodes.w];
  joint_work[j] -= (ACC)((REAL)0.5 * dt * (dot(rel0, slot[0] + fa0) + dot(rel1, slot[1] + fa1)));
#endif
  slot[0] = fa0;
  slot[1] = fa1;
}

#endif
