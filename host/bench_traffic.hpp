// Global memory traffic of the step kernels (STYLE 11 "Count what you move"): the bytes each
// kernel reads and writes per item, counted from its arguments in kernels/*.cl, and a step's
// bytes per kernel for given mesh counts. `fdemcl bench` turns them into achieved bandwidth.
#pragma once

#include <string>
#include <vector>

namespace fdemcl {

// The step kernels, named as the solver's kernel_time_share (summary.json) names them.
namespace step_kernel {
inline constexpr const char* triangle_forces = "compute_triangle_forces";
inline constexpr const char* joint_forces = "compute_joint_forces";
inline constexpr const char* contact_forces = "compute_contact_forces";
inline constexpr const char* integrate_nodes = "integrate_nodes";
inline constexpr const char* discrete_update = "update_discrete_triangles";
} // namespace step_kernel

// What one step's global memory traffic depends on.
struct StepCounts {
  long triangles = 0, joints = 0, nodes = 0;
  long slots = 0;         // element slots gathered by integrate_nodes: 3 per triangle, 4 per
                          // joint, 2 per loaded boundary edge (update_discrete_triangles: all
                          // but the triangles')
  long contact_pairs = 0; // candidate pairs (compute_contact_forces runs when > 0)
  bool fracture = false;  // WITH_FRACTURE: joint flags and state read and written
  bool contact = false;   // WITH_CONTACT: the node gather also reads the contact slots
  bool discrete = false;  // update_discrete_triangles in place of the triangle and node kernels
};

// Bytes one step kernel moves per item (triangle, joint, pair, node, slot, ...), summed from
// the table in bench_traffic.cpp for REAL of `real_bytes` and ACC of `acc_bytes` (8 where the
// device has fp64, else 4).
struct TrafficTerm {
  std::string kernel, per; // per: "triangle", "joint", "joint (fracture)", "pair", "node", ...
  long bytes = 0;          // per item
};
std::vector<TrafficTerm> traffic_per_item(int real_bytes, int acc_bytes);

// Bytes each step kernel reads and writes in one step (kernels in launch order).
struct KernelTraffic {
  std::string kernel;
  double bytes = 0;
};
std::vector<KernelTraffic> step_traffic(const StepCounts& counts, int real_bytes, int acc_bytes);

} // namespace fdemcl
