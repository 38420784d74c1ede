#include "bench_traffic.hpp"

#include "../kernels/fdem_shared.h"

#include <algorithm>
#include <string_view>

namespace fdemcl {

// Global memory traffic of the step kernels, counted from their arguments (kernels/*.cl) for
// the feature plans of the bench's scenes: no damping (tri_eta, tri_damping_work and the
// velocity terms are compiled out), no initial stress (tri_sigma0, tri_initial_stress_work), no
// prescribed velocity, no loaded boundary edges, no gas. Conventions:
// - every access to an element's own data counts once; data gathered through node indices
//   counts once per access (3 u per triangle), as if nothing stayed in cache between elements:
//   the traffic of a cache-less machine, which real caches can only lower;
// - a value read twice by one work item (tri_f0inv in compute_triangle_forces, v in
//   compute_contact_forces) counts once;
// - read + write of the same value counts twice;
// - the per-model parameter table of the joints (JOINT_PARAMS REALs per model, the same few
//   for every joint) stays in cache and is not counted; nor are the status block's atomics
//   (only on an inverted triangle or a new break) or the reaction work of constrained nodes
//   (ACC read + write at the fixed base nodes only, O(sqrt N));
// - the reductions at status reads (every 50 steps) are not counted.
// Bytes are ints + reals x sizeof(REAL) + accs x sizeof(ACC).
namespace {

enum class Per { triangle, joint, joint_fracture, pair, node, slot, contact_node, contact_slot };

const char* per_name(Per p) {
  switch (p) {
  case Per::triangle:
    return "triangle";
  case Per::joint:
    return "joint";
  case Per::joint_fracture:
    return "joint (fracture)";
  case Per::pair:
    return "pair";
  case Per::node:
    return "node";
  case Per::slot:
    return "slot";
  case Per::contact_node:
    return "node (contact)";
  case Per::contact_slot:
    return "contact slot";
  }
  return "?";
}

struct TrafficRow {
  const char* kernel;
  Per per;
  const char* what; // argument: type, access
  int ints;         // bytes of int data
  int reals;        // REAL values
  int accs;         // ACC values
};

constexpr const char* k_tri = step_kernel::triangle_forces;
constexpr const char* k_joint = step_kernel::joint_forces;
constexpr const char* k_contact = step_kernel::contact_forces;
constexpr const char* k_nodes = step_kernel::integrate_nodes;
constexpr const char* k_discrete = step_kernel::discrete_update;

// clang-format off
constexpr TrafficRow traffic_table[] = {
  // compute_triangle_forces (triangles.cl), per triangle: 16 + 19 REAL
  {k_tri, Per::triangle, "tri_nodes: int4, read",                          16,  0, 0},
  {k_tri, Per::triangle, "tri_f0inv: REAL4, read (twice, once from DRAM)",  0,  4, 0},
  {k_tri, Per::triangle, "tri_area: REAL, read",                             0,  1, 0},
  {k_tri, Per::triangle, "tri_lame: REAL2, read",                            0,  2, 0},
  {k_tri, Per::triangle, "u: 3 x REAL2 gathered, read",                      0,  6, 0},
  {k_tri, Per::triangle, "slot_force: 3 x REAL2, write",                     0,  6, 0},
  // compute_joint_forces (joints.cl), per joint: 20 + 14 REAL
  {k_joint, Per::joint, "joint_nodes: int4, read",                          16,  0, 0},
  {k_joint, Per::joint, "joint_ref: REAL2, read",                            0,  2, 0},
  {k_joint, Per::joint, "joint_param: int, read",                            4,  0, 0},
  {k_joint, Per::joint, "u: 4 x REAL2 gathered, read",                       0,  8, 0},
  {k_joint, Per::joint, "slot_force: 2 x REAL2 (the a face's), write",       0,  4, 0},
  // ... with WITH_FRACTURE (joints that can break keep their work), per joint: + 8 + 20 REAL
  // + 2 ACC
  {k_joint, Per::joint_fracture, "joint_flags: int, read + write",           8,  0, 0},
  {k_joint, Per::joint_fracture, "joint_state: REAL4, read + write",         0,  8, 0},
  {k_joint, Per::joint_fracture, "v: 4 x REAL2 gathered, read (work)",       0,  8, 0},
  {k_joint, Per::joint_fracture, "slot_force: 2 x REAL2 read (last forces, work)", 0, 4, 0},
  {k_joint, Per::joint_fracture, "joint_work: ACC, read + write",            0,  0, 2},
  // compute_contact_forces (contact.cl), per candidate pair that pushes: 40 + 74 REAL + 2
  // ACC, an upper bound. A pair that neither pushes nor pushed last step (most candidates)
  // reads its entry, contact_loaded, its reference offsets, u and its state and writes nothing
  // that has not changed: 36 + 30 REAL. A pair an acting joint joins reads its entry,
  // joint_flags and its springs: 40 + 6 REAL. Both are counted as pairs that push here.
  {k_contact, Per::pair, "pair_nodes: int8 (six nodes, joint), read",       32,  0, 0},
  {k_contact, Per::pair, "pair_ref: 5 x REAL2, read",                        0, 10, 0},
  {k_contact, Per::pair, "u: 6 x REAL2 gathered, read",                      0, 12, 0},
  {k_contact, Per::pair, "v: 6 x REAL2 gathered, read (by a pair that pushes or pushed)", 0, 12, 0},
  {k_contact, Per::pair, "friction: CONTACT_STATE (8) x REAL, read + write", 0, 2 * CONTACT_STATE, 0},
  {k_contact, Per::pair, "contact_force: 6 x REAL2, read (work) + write",    0, 24, 0},
  {k_contact, Per::pair, "contact_loaded: int, read + write",                8,  0, 0},
  {k_contact, Per::pair, "contact_work: ACC, read + write",                  0,  0, 2},
  // integrate_nodes (nodes.cl): per node 8 + 9 REAL, per gathered slot 4 + 2 REAL (a joint's
  // slot is gathered twice: by its a nodes and, negated, by its b nodes)
  {k_nodes, Per::node, "slot_offset: int, read (offset[i+1] is node i+1's offset[i])", 4, 0, 0},
  {k_nodes, Per::node, "inv_mass: REAL, read",                               0,  1, 0},
  {k_nodes, Per::node, "node_fix: int, read",                                4,  0, 0},
  {k_nodes, Per::node, "v: REAL2, read + write",                             0,  4, 0},
  {k_nodes, Per::node, "u: REAL2, read + write",                             0,  4, 0},
  {k_nodes, Per::slot, "slot_index: int, read",                              4,  0, 0},
  {k_nodes, Per::slot, "slot_force: REAL2 gathered, read",                   0,  2, 0},
  // ... with WITH_CONTACT: per node + 4, per contact slot (6 per pair) + 4 + 2 REAL
  {k_nodes, Per::contact_node, "contact_offset: int, read",                  4,  0, 0},
  {k_nodes, Per::contact_slot, "contact_index: int, read",                   4,  0, 0},
  {k_nodes, Per::contact_slot, "contact_force: REAL2 gathered, read",        0,  2, 0},
  // update_discrete_triangles (discrete.cl), in place of the triangle and node kernels on a
  // fully discrete mesh: per triangle 28 + 34 REAL (its 3 nodes' u, v read + written, u read
  // once), per gathered slot (not the triangle's own) 4 + 2 REAL
  {k_discrete, Per::triangle, "tri_nodes: int4, read",                       16,  0, 0},
  {k_discrete, Per::triangle, "tri_f0inv: REAL4, read",                       0,  4, 0},
  {k_discrete, Per::triangle, "tri_area: REAL, read",                         0,  1, 0},
  {k_discrete, Per::triangle, "tri_lame: REAL2, read",                        0,  2, 0},
  {k_discrete, Per::triangle, "corner_offset: 3 x int, read",                12,  0, 0},
  {k_discrete, Per::triangle, "inv_mass: 3 x REAL, read",                     0,  3, 0},
  {k_discrete, Per::triangle, "node_fix: 3 x int, read",                     12,  0, 0},
  {k_discrete, Per::triangle, "u: 3 x REAL2, read + write",                   0, 12, 0},
  {k_discrete, Per::triangle, "v: 3 x REAL2, read + write",                   0, 12, 0},
  {k_discrete, Per::slot, "corner_index: int, read",                          4,  0, 0},
  {k_discrete, Per::slot, "slot_force: REAL2 gathered, read",                 0,  2, 0},
  {k_discrete, Per::contact_node, "contact_offset: int, read",                4,  0, 0},
  {k_discrete, Per::contact_slot, "contact_index: int, read",                 4,  0, 0},
  {k_discrete, Per::contact_slot, "contact_force: REAL2 gathered, read",      0,  2, 0},
};
// clang-format on

long row_bytes(const TrafficRow& r, int real_bytes, int acc_bytes) {
  return r.ints + long(r.reals) * real_bytes + long(r.accs) * acc_bytes;
}

double items(Per p, const StepCounts& c) {
  switch (p) {
  case Per::triangle:
    return double(c.triangles);
  case Per::joint:
    return double(c.joints);
  case Per::joint_fracture:
    return c.fracture ? double(c.joints) : 0.0;
  case Per::pair:
    return c.contact ? double(c.contact_pairs) : 0.0;
  case Per::node:
    return double(c.nodes);
  case Per::slot:
    return double(c.slots);
  case Per::contact_node:
    return c.contact ? double(c.nodes) : 0.0;
  case Per::contact_slot:
    return c.contact ? 6.0 * double(c.contact_pairs) : 0.0;
  }
  return 0.0;
}

} // namespace

std::vector<TrafficTerm> traffic_per_item(int real_bytes, int acc_bytes) {
  std::vector<TrafficTerm> out;
  for (const auto& r : traffic_table) {
    auto it = std::find_if(out.begin(), out.end(), [&](const TrafficTerm& t) {
      return t.kernel == r.kernel && t.per == per_name(r.per);
    });
    if (it == out.end()) {
      out.push_back({r.kernel, per_name(r.per), 0});
      it = out.end() - 1;
    }
    it->bytes += row_bytes(r, real_bytes, acc_bytes);
  }
  return out;
}

std::vector<KernelTraffic> step_traffic(const StepCounts& counts, int real_bytes, int acc_bytes) {
  std::vector<KernelTraffic> out;
  for (const char* k : {k_tri, k_joint, k_contact, k_nodes, k_discrete}) {
    const std::string_view name = k;
    if ((name == k_tri || name == k_nodes) && counts.discrete) continue;
    if (name == k_discrete && !counts.discrete) continue;
    if (name == k_joint && counts.joints == 0) continue;
    if (name == k_contact && !(counts.contact && counts.contact_pairs > 0)) continue;
    KernelTraffic kt{k, 0.0};
    for (const auto& r : traffic_table)
      if (name == r.kernel)
        kt.bytes += items(r.per, counts) * double(row_bytes(r, real_bytes, acc_bytes));
    out.push_back(kt);
  }
  return out;
}

} // namespace fdemcl
