/* The triangle element of SPEC 2 as the step kernels use it: kinematics and stresses of one
 * triangle, and its corner forces. Shared by compute_triangle_forces (triangles.cl) and
 * update_discrete_triangles (discrete.cl); the slots' version also by compute_forces_fused
 * (forces.cl). */
#ifndef TRIANGLE_ELEMENT_H
#define TRIANGLE_ELEMENT_H

#include "fdem_shared.h"
#include "triangle_physics.h"

typedef struct {
  Mat2 f, finv, s, sigma_extra;
  REAL j;
} TriangleState;

/* Kinematics and stresses of triangle t. Damping (eta D) and initial stress are compiled in
 * only when the scene has them. */
FDEM_FN TriangleState triangle_state(int t, __global const int4* tri_nodes,
                                     __global const REAL4* tri_f0inv,
                                     __global const REAL2* tri_lame, __global const REAL* tri_eta,
                                     __global const REAL4* tri_sigma0, __global const REAL2* u,
                                     __global const REAL2* v) {
  const int4 n = tri_nodes[t];
  const REAL4 g = tri_f0inv[t];
  const Mat2 f0inv = mat2(g.x, g.y, g.z, g.w);
  const REAL2 u0 = u[n.x];
  const REAL2 du1 = u[n.y] - u0;
  const REAL2 du2 = u[n.z] - u0;
  const Mat2 h = displacement_gradient(du1.x, du1.y, du2.x, du2.y, f0inv);
  TriangleState st;
  st.f = mat2(1 + h.xx, h.xy, h.yx, 1 + h.yy);
  st.j = mat2_det(st.f);
  st.finv = mat2_inverse(st.f, st.j);
  const REAL2 lame = tri_lame[t];
  st.s = svk_stress(green_strain(h), lame.x, lame.y);
  st.sigma_extra = mat2(0, 0, 0, 0);
#if WITH_DAMPING
  const REAL2 v0 = v[n.x];
  const REAL2 dv1 = v[n.y] - v0;
  const REAL2 dv2 = v[n.z] - v0;
  const Mat2 d = rate_of_deformation(dv1.x, dv1.y, dv2.x, dv2.y, f0inv, st.finv);
  const REAL eta = tri_eta[t];
  st.sigma_extra = mat2(eta * d.xx, eta * d.xy, eta * d.yx, eta * d.yy);
#endif
#if WITH_INITIAL_STRESS
  const REAL4 s0 = tri_sigma0[t];
  st.sigma_extra.xx += s0.x;
  st.sigma_extra.yy += s0.y;
  st.sigma_extra.xy += s0.z;
  st.sigma_extra.yx += s0.z;
#endif
  return st;
}

/* Rate of deformation D of triangle t from v_{k-1/2} and F^-1 of u_k (SPEC 2). */
FDEM_FN Mat2 triangle_rate_of_deformation(int t, __global const int4* tri_nodes,
                                          __global const REAL4* tri_f0inv, __global const REAL2* v,
                                          const Mat2 finv) {
  const int4 n = tri_nodes[t];
  const REAL4 g = tri_f0inv[t];
  const REAL2 v0 = v[n.x];
  const REAL2 dv1 = v[n.y] - v0;
  const REAL2 dv2 = v[n.z] - v0;
  return rate_of_deformation(dv1.x, dv1.y, dv2.x, dv2.y, mat2(g.x, g.y, g.z, g.w), finv);
}

#if WITH_INITIAL_STRESS
/* Work of the initial stress over the step that ends at u_k, dt J A0 sigma0:D with D from
 * v_{k-1/2} (physics.md 2.4): the initial stress's share of P is J sigma0 F^-T, whose power
 * P:dF/dt is J sigma0:L = J sigma0:D, as for the damping stress. */
FDEM_FN ACC initial_stress_step_work(const REAL4 s0, const Mat2 d, const REAL j, const REAL area,
                                     const REAL dt) {
  return (ACC)(dt * j * area * (s0.x * d.xx + s0.y * d.yy + 2 * s0.z * d.xy));
}
#endif

/* Corner forces of triangle t from u_k (f: x, y of corners 0, 1, 2); flags an inverted
 * triangle, and adds the step's work (v_{k-1/2}) of the damping stress (dissipated) and of the
 * initial stress (the change of its stored energy). */
FDEM_FN void triangle_corner_forces(int t, __global const int4* tri_nodes,
                                    __global const REAL4* tri_f0inv, __global const REAL* tri_area,
                                    __global const REAL2* tri_lame, __global const REAL* tri_eta,
                                    __global const REAL4* tri_sigma0, __global const REAL2* u,
                                    __global const REAL2* v, const REAL dt,
                                    __global ACC* tri_damping_work,
                                    __global ACC* tri_initial_stress_work,
                                    __global StatusBlock* status, REAL f[6]) {
  const TriangleState st =
      triangle_state(t, tri_nodes, tri_f0inv, tri_lame, tri_eta, tri_sigma0, u, v);
  if (!(st.j > 0)) atomic_min(&status->inverted_triangle, t);
  const REAL4 g = tri_f0inv[t];
#if WITH_DAMPING || WITH_INITIAL_STRESS
  const Mat2 p = first_piola(st.f, st.s, st.j, st.finv, st.sigma_extra);
#else
  const Mat2 p = mat2_mul(st.f, st.s); /* no extra Cauchy stress: P = F S, and no F^-1 */
#endif
  corner_forces(p, mat2(g.x, g.y, g.z, g.w), tri_area[t], f);
#if WITH_DAMPING || WITH_INITIAL_STRESS
  const Mat2 d = triangle_rate_of_deformation(t, tri_nodes, tri_f0inv, v, st.finv);
#endif
#if WITH_DAMPING
  /* Dissipated power J A0 eta D:D, with the damping stress recovered from P's extra part. */
  const REAL dd = d.xx * d.xx + 2 * d.xy * d.xy + d.yy * d.yy;
  tri_damping_work[t] += (ACC)(dt * st.j * tri_area[t] * tri_eta[t] * dd);
#endif
#if WITH_INITIAL_STRESS
  tri_initial_stress_work[t] += initial_stress_step_work(tri_sigma0[t], d, st.j, tri_area[t], dt);
#endif
}

/* Corner forces of triangle t into its three slots (3t, 3t + 1, 3t + 2), for integrate_nodes to
 * gather. */
FDEM_FN void
triangle_forces_into_slots(int t, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
                           __global const REAL* tri_area, __global const REAL2* tri_lame,
                           __global const REAL* tri_eta, __global const REAL4* tri_sigma0,
                           __global const REAL2* u, __global const REAL2* v, const REAL dt,
                           __global REAL2* slot_force, __global ACC* tri_damping_work,
                           __global ACC* tri_initial_stress_work, __global StatusBlock* status) {
  REAL f[6];
  triangle_corner_forces(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0, u, v, dt,
                         tri_damping_work, tri_initial_stress_work, status, f);
  slot_force[3 * t] = (REAL2)(f[0], f[1]);
  slot_force[3 * t + 1] = (REAL2)(f[2], f[3]);
  slot_force[3 * t + 2] = (REAL2)(f[4], f[5]);
}

/* The history sample's sums of triangle t (TRIANGLE_SUMS): its elastic energy A0 W(E) at u_k,
 * the damping work so far, and the initial stress's stored energy A0 W0(sigma0) + its work so
 * far (physics.md 2.4). With step_work_pending the caller adds step k's initial-stress work
 * after the sample (the fused update, discrete.cl), so it is added here as that kernel will add
 * it, and a sample holds the same sum either way. */
FDEM_FN void triangle_sums(int t, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
                           __global const REAL* tri_area, __global const REAL2* tri_lame,
                           __global const REAL* tri_eta, __global const REAL4* tri_sigma0,
                           __global const ACC* tri_damping_work,
                           __global const ACC* tri_initial_stress_work, __global const REAL2* u,
                           __global const REAL2* v, const REAL dt, const int step_work_pending,
                           ACC sums[TRIANGLE_SUMS]) {
  const int4 n = tri_nodes[t];
  const REAL4 g = tri_f0inv[t];
  const REAL2 u0 = u[n.x];
  const REAL2 du1 = u[n.y] - u0;
  const REAL2 du2 = u[n.z] - u0;
  const Mat2 h = displacement_gradient(du1.x, du1.y, du2.x, du2.y, mat2(g.x, g.y, g.z, g.w));
  const REAL2 lame = tri_lame[t];
  sums[TRIANGLE_SUM_ELASTIC] = (ACC)tri_area[t] * (ACC)svk_energy(green_strain(h), lame.x, lame.y);
  sums[TRIANGLE_SUM_DAMPING] = 0;
  sums[TRIANGLE_SUM_INITIAL_STRESS] = 0;
#if WITH_DAMPING
  sums[TRIANGLE_SUM_DAMPING] = tri_damping_work[t];
#endif
#if WITH_INITIAL_STRESS
  const REAL4 s0 = tri_sigma0[t];
  ACC work = tri_initial_stress_work[t];
  if (step_work_pending) {
    const TriangleState st =
        triangle_state(t, tri_nodes, tri_f0inv, tri_lame, tri_eta, tri_sigma0, u, v);
    const Mat2 rate = triangle_rate_of_deformation(t, tri_nodes, tri_f0inv, v, st.finv);
    work += initial_stress_step_work(s0, rate, st.j, tri_area[t], dt);
  }
  sums[TRIANGLE_SUM_INITIAL_STRESS] =
      (ACC)tri_area[t] * (ACC)initial_stress_energy(s0.x, s0.y, s0.z, lame.x, lame.y) + work;
#endif
}

#endif
