/* The step's joint, boundary-edge and triangle forces in one launch. Each of the three reads
 * only state k and writes its own slots (SPEC 5), so they need no order among them: one kernel
 * over the work items [joints | edges | triangles] computes what the three separate kernels do,
 * bit for bit, with one launch in place of two or three. It is for GPUs, where a launch costs
 * 5-10 us and a small mesh's elements less than that; on this project's CPU a launch costs about
 * 2.5 us against 25 us for 2,400 triangles' forces, and the fusion saves little there. Their
 * own slots include the old forces that the edges and breakable joints read for their work.
 *
 * The host (host/fused_forces.cpp) launches it on the steps that take no history sums and are
 * not profiled; those take the separate kernels (their sampled twins add per-group sums, and
 * the profiled steps time each phase on its own). The plan says which parts there are
 * (WITH_FUSED_JOINTS, _EDGES, _TRIANGLES: at least two); the triangles only where they write
 * slots, not on a fully discrete mesh, whose triangles advance their nodes (discrete.cl). */
#include "boundary_edge.h"
#include "joint_element.h"
#include "triangle_element.h"

__kernel void compute_forces_fused(
#if WITH_FUSED_JOINTS
    const int n_joints, const int joint_slot_base, __global const int4* joint_nodes,
    __global const REAL2* joint_ref, __global const REAL2* joint_preload,
    __global const fdem_int* joint_param, __global const REAL* params,
    __global fdem_int* joint_flags, __global REAL4* joint_state, __global ACC* joint_work,
#endif
#if WITH_FUSED_EDGES
    const int n_edges, const int edge_slot_base, __global const fdem_int* edge_int,
    __global const REAL* edge_real, __global const fdem_int* hist_int,
    __global const REAL* hist_real, __global const REAL* hist_table, const REAL t,
    __global ACC* edge_energy,
#endif
#if WITH_FUSED_TRIANGLES
    const int n_triangles, __global const int4* tri_nodes, __global const REAL4* tri_f0inv,
    __global const REAL* tri_area, __global const REAL2* tri_lame, __global const REAL* tri_eta,
    __global const REAL4* tri_sigma0, __global ACC* tri_damping_work,
    __global ACC* tri_initial_stress_work,
#endif
    __global const REAL2* u, __global const REAL2* v, const REAL dt, __global REAL2* slot_force,
    __global StatusBlock* status) {
  int i = get_global_id(0);
#if WITH_FUSED_JOINTS
  if (i < n_joints) {
    joint_forces(i, joint_slot_base, joint_nodes, joint_ref, joint_preload, joint_param, params,
                 joint_flags, joint_state, joint_work, u, v, dt, slot_force, status);
    return;
  }
  i -= n_joints;
#endif
#if WITH_FUSED_EDGES
  if (i < n_edges) {
    boundary_edge_loads(i, edge_slot_base, edge_int, edge_real, hist_int, hist_real, hist_table, u,
                        v, t, dt, edge_energy, slot_force);
    return;
  }
  i -= n_edges;
#endif
#if WITH_FUSED_TRIANGLES
  if (i < n_triangles)
    triangle_forces_into_slots(i, tri_nodes, tri_f0inv, tri_area, tri_lame, tri_eta, tri_sigma0, u,
                               v, dt, slot_force, tri_damping_work, tri_initial_stress_work,
                               status);
#endif
}
