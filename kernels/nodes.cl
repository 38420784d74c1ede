/* Node kernels (SPEC 5, 6): boundary edge loads, the gather of all element slot forces and the
 * leapfrog update, and the reductions behind the status block. */
#include "boundary_edge.h"
#include "group_sums.h"
#include "history.h"
#include "node_update.h"

/* Loads of boundary edges (boundary_edge.h), one work item per edge. */
__kernel void
apply_boundary_loads(const int n_edges, const int edge_slot_base, __global const fdem_int* edge_int,
                     __global const REAL* edge_real, __global const fdem_int* hist_int,
                     __global const REAL* hist_real, __global const REAL* hist_table,
                     __global const REAL2* u, __global const REAL2* v, const REAL t, const REAL dt,
                     __global ACC* edge_energy, __global REAL2* slot_force) {
  const int e = get_global_id(0);
  if (e >= n_edges) return;
  boundary_edge_loads(e, edge_slot_base, edge_int, edge_real, hist_int, hist_real, hist_table, u, v,
                      t, dt, edge_energy, slot_force);
}

/* Gathers each node's slot forces (CSR node -> slots, fixed order), adds gravity and advances
 * the leapfrog (SPEC 5). */
FDEM_FN void integrate_node(int i, __global const fdem_int* slot_offset,
                            __global const fdem_int* slot_index, __global const REAL2* slot_force,
                            __global const REAL* inv_mass, __global const fdem_int* node_fix,
                            const REAL2 gravity, const REAL dt, const REAL t_next,
                            __global const fdem_int* node_velocity_hist,
                            __global const fdem_int* hist_int, __global const REAL* hist_real,
                            __global const REAL* hist_table, __global REAL2* u, __global REAL2* v,
                            __global const fdem_int* contact_offset,
                            __global const fdem_int* contact_index,
                            __global const REAL2* contact_force, __global ACC* reaction_work) {
  REAL2 f =
      add_slot_forces((REAL2)(0, 0), slot_offset[i], slot_offset[i + 1], slot_index, slot_force);
  f = add_contact_forces(f, i, contact_offset, contact_index, contact_force);
  advance_node(i, f, inv_mass, node_fix, gravity, dt, t_next, node_velocity_hist, hist_int,
               hist_real, hist_table, u, v, reaction_work);
}

__kernel void integrate_nodes(const int n_nodes, __global const fdem_int* slot_offset,
                              __global const fdem_int* slot_index, __global const REAL2* slot_force,
                              __global const REAL* inv_mass, __global const fdem_int* node_fix,
                              const REAL2 gravity, const REAL dt, const REAL t_next,
                              __global const fdem_int* node_velocity_hist,
                              __global const fdem_int* hist_int, __global const REAL* hist_real,
                              __global const REAL* hist_table, __global REAL2* u, __global REAL2* v,
                              __global const fdem_int* contact_offset,
                              __global const fdem_int* contact_index,
                              __global const REAL2* contact_force, __global ACC* reaction_work) {
  const int i = get_global_id(0);
  if (i >= n_nodes) return;
  integrate_node(i, slot_offset, slot_index, slot_force, inv_mass, node_fix, gravity, dt, t_next,
                 node_velocity_hist, hist_int, hist_real, hist_table, u, v, contact_offset,
                 contact_index, contact_force, reaction_work);
}

/* The sums of node i after the update of step k (NODE_SUMS): leapfrog's kinetic energy
 * m v_{k-1/2} . v_{k+1/2} / 2 (v_old is v_{k-1/2}), the work of gravity m g . u_k
 * (u_k = u - v dt), the speed squared (the group keeps the largest), momentum, the supports'
 * work; a non-finite node is flagged in the status block instead. */
FDEM_FN void node_sums(int i, __global const REAL* inv_mass, __global const REAL2* u,
                       __global const REAL2* v, const REAL2 v_old,
                       __global const ACC* reaction_work, const REAL dt, const REAL2 gravity,
                       __global StatusBlock* status, ACC q[NODE_SUMS]) {
  const REAL2 vi = v[i];
  const REAL s2 = dot(vi, vi);
  if (!isfinite(s2) || !isfinite(dot(u[i], u[i]))) {
    atomic_min(&status->nonfinite_node, i);
    return;
  }
  const ACC m = (ACC)1 / (ACC)inv_mass[i];
  q[NODE_SUM_KINETIC] = (ACC)0.5 * m * (ACC)dot(v_old, vi);
  q[NODE_SUM_GRAVITY_WORK] = m * (ACC)dot(gravity, u[i] - vi * dt);
  q[NODE_SUM_SPEED2] = s2;
  q[NODE_SUM_MOMENTUM_X] = m * (ACC)vi.x;
  q[NODE_SUM_MOMENTUM_Y] = m * (ACC)vi.y;
  q[NODE_SUM_MOMENTUM_ABS] = m * (ACC)sqrt(s2);
  q[NODE_SUM_REACTION_WORK] = reaction_work[i];
}

/* integrate_nodes at a history sample: also the nodes' sums of the sample (node_sums, with
 * v_{k-1/2} as it was before the update) per work group into row `row` of `partial`. A kernel
 * of its own, so that the steps between samples run without the reduction. */
__kernel void integrate_nodes_sampled(
    const int n_nodes, __global const fdem_int* slot_offset, __global const fdem_int* slot_index,
    __global const REAL2* slot_force, __global const REAL* inv_mass,
    __global const fdem_int* node_fix, const REAL2 gravity, const REAL dt, const REAL t_next,
    __global const fdem_int* node_velocity_hist, __global const fdem_int* hist_int,
    __global const REAL* hist_real, __global const REAL* hist_table, __global REAL2* u,
    __global REAL2* v, __global const fdem_int* contact_offset,
    __global const fdem_int* contact_index, __global const REAL2* contact_force,
    __global ACC* reaction_work, __global StatusBlock* status, __local ACC* scratch, const int row,
    __global ACC* partial) {
  const int i = get_global_id(0);
  ACC q[NODE_SUMS] = {0, 0, 0, 0, 0, 0, 0};
  if (i < n_nodes) {
    const REAL2 v_old = v[i];
    integrate_node(i, slot_offset, slot_index, slot_force, inv_mass, node_fix, gravity, dt, t_next,
                   node_velocity_hist, hist_int, hist_real, hist_table, u, v, contact_offset,
                   contact_index, contact_force, reaction_work);
    node_sums(i, inv_mass, u, v, v_old, reaction_work, dt, gravity, status, q);
  }
  group_sums(q, NODE_SUMS, NODE_SUM_SPEED2, scratch, row, partial); /* its largest, not sum */
}

/* The nodes' sums (node_sums) per work group into row `row` of `partial`, run right after the
 * node update of step k: on a fully discrete mesh at a sample (v_prev holds v_{k-1/2}, written
 * by update_discrete_triangles_sampled), and at a status read for the largest speed and the
 * non-finite check (where the kinetic energy's v_prev is stale and unused). Any power-of-two
 * work-group size. */
__kernel void reduce_nodes(const int n_nodes, __global const REAL* inv_mass,
                           __global const REAL2* u, __global const REAL2* v,
                           __global const REAL2* v_prev, __global const ACC* reaction_work,
                           const REAL dt, const REAL2 gravity, __local ACC* scratch, const int row,
                           __global ACC* partial, __global StatusBlock* status) {
  const int i = get_global_id(0);
  ACC q[NODE_SUMS] = {0, 0, 0, 0, 0, 0, 0};
  if (i < n_nodes) node_sums(i, inv_mass, u, v, v_prev[i], reaction_work, dt, gravity, status, q);
  group_sums(q, NODE_SUMS, NODE_SUM_SPEED2, scratch, row, partial); /* its largest, not sum */
}

/* Per work-group sums of an ACC array into row `row` of `partial` (one value per group). */
__kernel void reduce_sum(const int n, __global const ACC* values, __local ACC* scratch,
                         const int row, __global ACC* partial) {
  const int i = get_global_id(0);
  const ACC value = i < n ? values[i] : 0;
  group_sums(&value, 1, -1, scratch, row, partial);
}
