/* Triangle kernels (SPEC 2). Each triangle writes its three corner forces into its own slots;
 * integrate_nodes gathers them (no atomics, bitwise reproducible). */
#include "group_sums.h"
#include "triangle_element.h"

__kernel void compute_triangle_forces(
    const int n_triangles, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
    __global const REAL* tri_area, __global const REAL2* tri_lame, __global const REAL* tri_eta,
    __global const REAL4* tri_sigma0, __global const REAL2* u, __global const REAL2* v,
    const REAL dt, __global REAL2* slot_force, __global ACC* tri_damping_work,
    __global ACC* tri_initial_stress_work, __global StatusBlock* status) {
  const int t = get_global_id(0);
  if (t >= n_triangles) return;
  triangle_forces_into_slots(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0, u, v,
                             dt, slot_force, tri_damping_work, tri_initial_stress_work, status);
}

/* compute_triangle_forces at a history sample: also the triangles' sums of the sample
 * (triangle_sums, after the step's damping and initial-stress work are added), per work group
 * into row `row` of `partial`. A kernel of its own, so that the steps between samples run
 * without the reduction. */
__kernel void compute_triangle_forces_sampled(
    const int n_triangles, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
    __global const REAL* tri_area, __global const REAL2* tri_lame, __global const REAL* tri_eta,
    __global const REAL4* tri_sigma0, __global const REAL2* u, __global const REAL2* v,
    const REAL dt, __global REAL2* slot_force, __global ACC* tri_damping_work,
    __global ACC* tri_initial_stress_work, __global StatusBlock* status, __local ACC* scratch,
    const int row, __global ACC* partial) {
  const int t = get_global_id(0);
  ACC sums[TRIANGLE_SUMS] = {0, 0, 0};
  if (t < n_triangles) {
    triangle_forces_into_slots(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0, u,
                               v, dt, slot_force, tri_damping_work, tri_initial_stress_work,
                               status);
    triangle_sums(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0,
                  tri_damping_work, tri_initial_stress_work, u, v, dt, 0, sums);
  }
  group_sums(sums, TRIANGLE_SUMS, -1, scratch, row, partial);
}

/* Cauchy stress (sxx, syy, sxy) and J of every triangle, for frames. */
__kernel void compute_triangle_stress(const int n_triangles, __global const int4* tri_nodes,
                                      __global const REAL4* tri_f0inv,
                                      __global const REAL2* tri_lame, __global const REAL* tri_eta,
                                      __global const REAL4* tri_sigma0, __global const REAL2* u,
                                      __global const REAL2* v, __global REAL4* stress) {
  const int t = get_global_id(0);
  if (t >= n_triangles) return;
  const TriangleState st =
      triangle_state(t, tri_nodes, tri_f0inv, tri_lame, tri_eta, tri_sigma0, u, v);
  const Mat2 sigma = cauchy_stress(st.f, st.s, st.j, st.sigma_extra);
  stress[t] = (REAL4)(sigma.xx, sigma.yy, sigma.xy, st.j);
}

/* Values at the monitors (ux, uy, vx, vy, sxx, syy, sxy), interpolated by the area coordinates
 * of each monitor's point in the triangle that contains it, into row `sample` of `out`; and the
 * status block (the fracture counts of the sample) into row `sample` of `status_ring`, so that a
 * sample of monitors is one command, not a kernel and a copy. */
__kernel void sample_monitors(const int n_monitors, __global const int* monitor_triangle,
                              __global const REAL4* monitor_weights, __global const int4* tri_nodes,
                              __global const REAL4* tri_f0inv, __global const REAL2* tri_lame,
                              __global const REAL* tri_eta, __global const REAL4* tri_sigma0,
                              __global const REAL2* u, __global const REAL2* v, const int sample,
                              __global REAL* out, __global const StatusBlock* status,
                              __global StatusBlock* status_ring) {
  const int m = get_global_id(0);
  if (m == 0) status_ring[sample] = *status;
  if (m >= n_monitors) return;
  const int t = monitor_triangle[m];
  const int4 n = tri_nodes[t];
  const REAL4 w = monitor_weights[m];
  const REAL2 um = w.x * u[n.x] + w.y * u[n.y] + w.z * u[n.z];
  const REAL2 vm = w.x * v[n.x] + w.y * v[n.y] + w.z * v[n.z];
  const TriangleState st =
      triangle_state(t, tri_nodes, tri_f0inv, tri_lame, tri_eta, tri_sigma0, u, v);
  const Mat2 sigma = cauchy_stress(st.f, st.s, st.j, st.sigma_extra);
  __global REAL* o = out + (sample * n_monitors + m) * MONITOR_VALUES;
  o[0] = um.x; /* the order of MONITOR_VALUES */
  o[1] = um.y;
  o[MONITOR_VX] = vm.x;
  o[MONITOR_VY] = vm.y;
  o[4] = sigma.xx;
  o[5] = sigma.yy;
  o[6] = sigma.xy;
}
