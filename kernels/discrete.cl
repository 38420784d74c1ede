/* The step of a fully discrete mesh (SPEC 2, 5): every node is a corner of exactly one
 * triangle, as with a joint on every edge. Each triangle then owns its three nodes, so it can
 * advance them itself with its corner forces: one kernel and no triangle slots in place of
 * compute_triangle_forces + integrate_nodes, which would write the corner forces out and
 * gather them back. Runs after the other force kernels (joints, contact, gas, boundary loads)
 * of the step, as integrate_nodes does. Not with damping: the step's dissipated work must be in
 * the history sample of the step, taken before the node update (plan_features). The initial
 * stress's work of the step, which this kernel adds after that sample, the sampled kernel adds
 * to the sample itself (triangle_sums' step_work_pending).
 *
 * corner_offset / corner_index: per corner 3t + c, the other slots of its node (joints,
 * boundary edges, gas faces) in the node's fixed order. The triangle's own slot comes first in
 * that order, so the sums, and the results, are bitwise those of the two separate kernels. */
#include "group_sums.h"
#include "node_update.h"
#include "triangle_element.h"

/* The update of triangle t and its three nodes. */
FDEM_FN void update_discrete_triangle(
    int t, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
    __global const REAL* tri_area, __global const REAL2* tri_lame, __global const REAL* tri_eta,
    __global const REAL4* tri_sigma0, __global ACC* tri_damping_work,
    __global ACC* tri_initial_stress_work, __global StatusBlock* status,
    __global const fdem_int* corner_offset, __global const fdem_int* corner_index,
    __global const REAL2* slot_force, __global const REAL* inv_mass,
    __global const fdem_int* node_fix, const REAL2 gravity, const REAL dt, const REAL t_next,
    __global const fdem_int* node_velocity_hist, __global const fdem_int* hist_int,
    __global const REAL* hist_real, __global const REAL* hist_table, __global REAL2* u,
    __global REAL2* v, __global const fdem_int* contact_offset,
    __global const fdem_int* contact_index, __global const REAL2* contact_force,
    __global ACC* reaction_work) {
  /* every force from u_k before any of the triangle's nodes moves */
  REAL f[6];
  triangle_corner_forces(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0, u, v, dt,
                         tri_damping_work, tri_initial_stress_work, status, f);
  const int4 n = tri_nodes[t];
  const int node[3] = {n.x, n.y, n.z};
  for (int c = 0; c < 3; ++c) {
    const int i = node[c];
    const int corner = 3 * t + c;
    /* from zero, as integrate_nodes sums (0 + -0 is +0): bitwise the same */
    REAL2 fi = (REAL2)(0, 0) + (REAL2)(f[2 * c], f[2 * c + 1]);
    fi = add_slot_forces(fi, corner_offset[corner], corner_offset[corner + 1], corner_index,
                         slot_force);
    fi = add_contact_forces(fi, i, contact_offset, contact_index, contact_force);
    advance_node(i, fi, inv_mass, node_fix, gravity, dt, t_next, node_velocity_hist, hist_int,
                 hist_real, hist_table, u, v, reaction_work);
  }
}

__kernel void update_discrete_triangles(
    const int n_triangles, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
    __global const REAL* tri_area, __global const REAL2* tri_lame, __global const REAL* tri_eta,
    __global const REAL4* tri_sigma0, __global ACC* tri_damping_work,
    __global ACC* tri_initial_stress_work, __global StatusBlock* status,
    __global const fdem_int* corner_offset, __global const fdem_int* corner_index,
    __global const REAL2* slot_force, __global const REAL* inv_mass,
    __global const fdem_int* node_fix, const REAL2 gravity, const REAL dt, const REAL t_next,
    __global const fdem_int* node_velocity_hist, __global const fdem_int* hist_int,
    __global const REAL* hist_real, __global const REAL* hist_table, __global REAL2* u,
    __global REAL2* v, __global const fdem_int* contact_offset,
    __global const fdem_int* contact_index, __global const REAL2* contact_force,
    __global ACC* reaction_work) {
  const int t = get_global_id(0);
  if (t >= n_triangles) return;
  update_discrete_triangle(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0,
                           tri_damping_work, tri_initial_stress_work, status, corner_offset,
                           corner_index, slot_force, inv_mass, node_fix, gravity, dt, t_next,
                           node_velocity_hist, hist_int, hist_real, hist_table, u, v,
                           contact_offset, contact_index, contact_force, reaction_work);
}

/* update_discrete_triangles at a history sample: first the triangles' sums of the sample
 * (triangle_sums of u_k, with the step's initial-stress work this kernel adds) per work group
 * into row `row` of `partial`, and v_{k-1/2} of each node into v_prev for the kinetic energy
 * (reduce_nodes, after this kernel). A kernel of its own, so that the steps between samples
 * run without the reduction. */
__kernel void update_discrete_triangles_sampled(
    const int n_triangles, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
    __global const REAL* tri_area, __global const REAL2* tri_lame, __global const REAL* tri_eta,
    __global const REAL4* tri_sigma0, __global ACC* tri_damping_work,
    __global ACC* tri_initial_stress_work, __global StatusBlock* status,
    __global const fdem_int* corner_offset, __global const fdem_int* corner_index,
    __global const REAL2* slot_force, __global const REAL* inv_mass,
    __global const fdem_int* node_fix, const REAL2 gravity, const REAL dt, const REAL t_next,
    __global const fdem_int* node_velocity_hist, __global const fdem_int* hist_int,
    __global const REAL* hist_real, __global const REAL* hist_table, __global REAL2* u,
    __global REAL2* v, __global const fdem_int* contact_offset,
    __global const fdem_int* contact_index, __global const REAL2* contact_force,
    __global ACC* reaction_work, __global REAL2* v_prev, __local ACC* scratch, const int row,
    __global ACC* partial) {
  const int t = get_global_id(0);
  ACC sums[TRIANGLE_SUMS] = {0, 0, 0};
  if (t < n_triangles) {
    triangle_sums(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0,
                  tri_damping_work, tri_initial_stress_work, u, v, dt, 1, sums);
    const int4 n = tri_nodes[t];
    v_prev[n.x] = v[n.x];
    v_prev[n.y] = v[n.y];
    v_prev[n.z] = v[n.z];
    update_discrete_triangle(t, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0,
                             tri_damping_work, tri_initial_stress_work, status, corner_offset,
                             corner_index, slot_force, inv_mass, node_fix, gravity, dt, t_next,
                             node_velocity_hist, hist_int, hist_real, hist_table, u, v,
                             contact_offset, contact_index, contact_force, reaction_work);
  }
  group_sums(sums, TRIANGLE_SUMS, -1, scratch, row, partial);
}
