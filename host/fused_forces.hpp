// The step's joint, boundary-edge and triangle-slot forces in one launch
// (compute_forces_fused, kernels/forces.cl) where the plan fuses them
// (FeaturePlan::fused_forces): on the steps that take no history sums and are not profiled, in
// place of compute_joint_forces, apply_boundary_loads and compute_triangle_forces, with bitwise
// their results. It owns no arrays: each phase binds its own into the kernel.
#pragma once

#include "boundary_loads.hpp"
#include "device_model.hpp"
#include "joint_phase.hpp"
#include "phase.hpp"

namespace fdemcl {

template <class Real, class Acc> class FusedForces {
public:
  FusedForces(cl_program program, const Model& model, const FeaturePlan& plan,
              DeviceModel<Real, Acc>& dm, double dt, const JointPhase<Real, Acc>* joints,
              const BoundaryLoads<Real, Acc>* loads);

  // Whether a step takes the fused launch: not where its kernels add a sample's sums (the
  // separate kernels' sampled twins add them per work group) and not on a profiled step (where
  // each phase's kernels are timed on their own).
  bool takes(const PhaseTimer& timer, int sums_row) const {
    return sums_row < 0 && !timer.profiling();
  }
  // The forces of state k at time t.
  void compute_forces(PhaseTimer& timer, double t);

  // never profiled, so never in the phase table
  static constexpr const char* phase = "fused forces";

private:
  std::size_t n_ = 0; // work items: joints, then edges, then triangles
  bool edges_ = false;
  Kernel kernel_;
};

} // namespace fdemcl
