// Element forces and the node update, the step's last phase (SPEC 2, 5): the triangles' corner
// forces (compute_triangle_forces) and the gather of every slot into the leapfrog update
// (integrate_nodes), or, on a fully discrete mesh, both in one kernel in which each triangle
// advances its own three nodes (update_discrete_triangles).
#pragma once

#include "device_model.hpp"
#include "phase.hpp"

namespace fdemcl {

template <class Real, class Acc> class ElementUpdate {
public:
  using Real2 = std::array<Real, 2>;

  ElementUpdate(cl_program program, const Model& model, const FeaturePlan& plan,
                DeviceModel<Real, Acc>& dm, double dt);

  // Corner forces of state k into the triangles' slots (nothing on a fused plan: the update
  // computes them).
  void compute_forces(PhaseTimer& timer);
  // Sums every node's slots and contact forces and advances it to u_{k+1}, v_{k+1/2};
  // `gravity` at t_k, prescribed velocities at t_k + dt/2.
  void update_nodes(PhaseTimer& timer, Real2 gravity, double t);
  // The contact forces the gather adds: each node's CSR list into the pairs' slots, rebound
  // after every contact list rebuild.
  void use_contact_forces(const DeviceArray<int>& offset, const DeviceArray<int>& index,
                          const DeviceArray<Real2>& force);

  static constexpr const char* phase = "element forces and node update";

private:
  const Model& model_;
  const FeaturePlan& plan_;
  double dt_;
  Kernel triangles_, nodes_, discrete_; // discrete_ in place of the other two on a fused plan
  Kernel& update_kernel() { return plan_.discrete ? discrete_ : nodes_; }
};

} // namespace fdemcl
