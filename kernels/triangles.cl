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
  REAL f[6];
  triangle_corner_forces(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0, u, v, dt,
                         tri_damping_work, tri_initial_stress_work, status, f);
  slot_force[3 * t] = (REAL2)(f[0], f[1]);
  slot_force[3 * t + 1] = (REAL2)(f[2], f[3]);
  slot_force[3 * t + 2] = (REAL2)(f[4], f[5]);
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
 * of each monitor's point in the triangle that contains it, into row `sample` of `out`. */
__kernel void sample_monitors(const int n_monitors, __global const int* monitor_triangle,
                              __global const REAL4* monitor_weights, __global const int4* tri_nodes,
                              __global const REAL4* tri_f0inv, __global const REAL2* tri_lame,
                              __global const REAL* tri_eta, __global const REAL4* tri_sigma0,
                              __global const REAL2* u, __global const REAL2* v, const int sample,
                              __global REAL* out) {
  const int m = get_global_id(0);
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

/* Per work-group sums for row `row` of `partial` (TRIANGLE_SUMS values per group): elastic
 * energy A0 W(E), the damping work accumulated so far, and the initial stress's stored energy
 * A0 W0(sigma0) + its work so far (physics.md 2.4). With step_work_pending (the fused update,
 * discrete.cl, adds step k's work after this sample) the initial stress's work of step k is
 * added here as that kernel will add it, so a sample holds the same sum either way. Any
 * power-of-two work-group size. */
__kernel void reduce_triangles(const int n_triangles, __global const int4* tri_nodes,
                               __global const REAL4* tri_f0inv, __global const REAL* tri_area,
                               __global const REAL2* tri_lame, __global const REAL* tri_eta,
                               __global const REAL4* tri_sigma0,
                               __global const ACC* tri_damping_work,
                               __global const ACC* tri_initial_stress_work, __global const REAL2* u,
                               __global const REAL2* v, const REAL dt, const int step_work_pending,
                               __local ACC* scratch, const int row, __global ACC* partial) {
  const int t = get_global_id(0);
  ACC e = 0, d = 0, w = 0;
  if (t < n_triangles) {
    const int4 n = tri_nodes[t];
    const REAL4 g = tri_f0inv[t];
    const REAL2 u0 = u[n.x];
    const REAL2 du1 = u[n.y] - u0;
    const REAL2 du2 = u[n.z] - u0;
    const Mat2 h = displacement_gradient(du1.x, du1.y, du2.x, du2.y, mat2(g.x, g.y, g.z, g.w));
    const REAL2 lame = tri_lame[t];
    e = (ACC)tri_area[t] * (ACC)svk_energy(green_strain(h), lame.x, lame.y);
#if WITH_DAMPING
    d = tri_damping_work[t];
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
    w = (ACC)tri_area[t] * (ACC)initial_stress_energy(s0.x, s0.y, s0.z, lame.x, lame.y) + work;
#endif
  }
  const ACC sums[TRIANGLE_SUMS] = {e, d, w};
  group_sums(sums, TRIANGLE_SUMS, -1, scratch, row, partial);
}
