// Element forces and the node update, the step's last phase (SPEC 2, 5): the triangles' corner
// forces (compute_triangle_forces) and the gather of every slot into the leapfrog update
// (integrate_nodes), or, on a fully discrete mesh, both in one kernel in which each triangle
// advances its own three nodes (update_discrete_triangles). At a history sample their *_sampled
// twins also add the triangles' and nodes' sums of the sample into the sampling rings, so a
// sample costs no kernels of its own for them.
#pragma once

#include "device_model.hpp"
#include "phase.hpp"

namespace fdemcl {

// Sets the arguments the triangle kernels share (triangle_element.h), by name: the triangles'
// arrays, the state, dt and the status block.
template <class Real, class Acc>
void set_triangle_args(Kernel& k, const Model& m, DeviceModel<Real, Acc>& dm, double dt);

template <class Real, class Acc> class ElementUpdate {
public:
  using Real2 = std::array<Real, 2>;

  ElementUpdate(cl_program program, const Model& model, const FeaturePlan& plan,
                DeviceModel<Real, Acc>& dm, double dt);

  // The rings the sampled kernels add their sums to (Diagnostics'; per sample row and work
  // group, TRIANGLE_SUMS and NODE_SUMS values), and where the fused update keeps v_{k-1/2} for
  // the kinetic energy; bound once, before the first step.
  void sample_into(const DeviceArray<Acc>& triangle_sums, const DeviceArray<Acc>& node_sums,
                   const DeviceArray<Real2>& v_prev, std::size_t work_group);
  // Corner forces of state k into the triangles' slots (nothing on a fused plan: the update
  // computes them); at a sample with sums (row >= 0) the triangles' sums into ring row `row`.
  void compute_forces(PhaseTimer& timer, int row);
  // Sums every node's slots and contact forces and advances it to u_{k+1}, v_{k+1/2};
  // `gravity` at t_k, prescribed velocities at t_k + dt/2. At a sample with sums (row >= 0) the
  // nodes' sums into ring row `row`; on a fused plan the triangles' sums and v_{k-1/2} instead,
  // and Diagnostics reduces the nodes after it.
  void update_nodes(PhaseTimer& timer, Real2 gravity, double t, int row);
  // The contact forces the gather adds: each node's CSR list into the pairs' slots, rebound
  // after every contact list rebuild.
  void use_contact_forces(const DeviceArray<int>& offset, const DeviceArray<int>& index,
                          const DeviceArray<Real2>& force);

  static constexpr const char* phase = "element forces and node update";

private:
  const Model& model_;
  const FeaturePlan& plan_;
  double dt_;
  // discrete_ in place of the other two on a fused plan; each with its twin for samples
  Kernel triangles_, nodes_, discrete_;
  Kernel triangles_sampled_, nodes_sampled_, discrete_sampled_;
  Kernel& update_kernel(bool sampled) {
    if (plan_.discrete) return sampled ? discrete_sampled_ : discrete_;
    return sampled ? nodes_sampled_ : nodes_;
  }
};

} // namespace fdemcl
