#include "fused_forces.hpp"

#include "element_update.hpp"

namespace fdemcl {

template <class Real, class Acc>
FusedForces<Real, Acc>::FusedForces(cl_program program, const Model& model, const FeaturePlan& plan,
                                    DeviceModel<Real, Acc>& dm, double dt,
                                    const JointPhase<Real, Acc>* joints,
                                    const BoundaryLoads<Real, Acc>* loads)
    : kernel_(program, "compute_forces_fused") {
  kernel_.set("u", dm.u)
      .set("v", dm.v)
      .set("dt", Real(dt))
      .set("slot_force", dm.slot_force)
      .set("status", dm.status);
  if (plan.fused_joints) {
    joints->bind_forces(kernel_);
    n_ += model.joints.size();
  }
  if (plan.fused_edges) {
    loads->bind_loads(kernel_, dm);
    n_ += model.edges.size();
    edges_ = true;
  }
  if (plan.fused_triangles) {
    set_triangle_args(kernel_, model, dm, dt);
    n_ += model.n_triangles();
  }
}

template <class Real, class Acc>
void FusedForces<Real, Acc>::compute_forces(PhaseTimer& timer, double t) {
  if (edges_) kernel_.set("t", Real(t));
  timer.launch(phase, kernel_, n_);
}

#define INSTANTIATE(R, A) template class FusedForces<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
