#include "element_update.hpp"

namespace fdemcl {

template <class Real, class Acc>
void set_triangle_args(Kernel& k, const Model& m, DeviceModel<Real, Acc>& dm, double dt) {
  dm.set_triangle_state_args(k);
  k.set("n_triangles", static_cast<int>(m.n_triangles()))
      .set("tri_area", dm.tri_area)
      .set("tri_damping_work", dm.tri_damping_work)
      .set("tri_initial_stress_work", dm.tri_initial_stress_work)
      .set("status", dm.status)
      .set("dt", Real(dt));
}

namespace {

// The arguments of the node update (node_update.h), shared by integrate_nodes and the fused
// kernel.
template <class Real, class Acc>
void set_node_args(Kernel& k, DeviceModel<Real, Acc>& dm, double dt) {
  k.set("slot_force", dm.slot_force)
      .set("inv_mass", dm.inv_mass)
      .set("node_fix", dm.node_fix)
      .set("gravity", std::array<Real, 2>{0, 0})
      .set("dt", Real(dt))
      .set("t_next", Real(0))
      .set("node_velocity_hist", dm.node_velocity_history)
      .set("hist_int", dm.hist_int)
      .set("hist_real", dm.hist_real)
      .set("hist_table", dm.hist_table)
      .set("u", dm.u)
      .set("v", dm.v)
      .set("reaction_work", dm.reaction_work);
}

} // namespace

template <class Real, class Acc>
ElementUpdate<Real, Acc>::ElementUpdate(cl_program program, const Model& model,
                                        const FeaturePlan& plan, DeviceModel<Real, Acc>& dm,
                                        double dt)
    : model_(model), plan_(plan), dt_(dt) {
  if (plan.discrete) {
    discrete_ = Kernel(program, "update_discrete_triangles");
    discrete_sampled_ = Kernel(program, "update_discrete_triangles_sampled");
    for (Kernel* k : {&discrete_, &discrete_sampled_}) {
      set_triangle_args(*k, model, dm, dt);
      set_node_args(*k, dm, dt);
      k->set("corner_offset", dm.slot_offset).set("corner_index", dm.slot_index);
    }
  } else {
    triangles_ = Kernel(program, "compute_triangle_forces");
    triangles_sampled_ = Kernel(program, "compute_triangle_forces_sampled");
    for (Kernel* k : {&triangles_, &triangles_sampled_}) {
      set_triangle_args(*k, model, dm, dt);
      k->set("slot_force", dm.slot_force);
    }
    nodes_ = Kernel(program, "integrate_nodes");
    nodes_sampled_ = Kernel(program, "integrate_nodes_sampled");
    for (Kernel* k : {&nodes_, &nodes_sampled_}) {
      set_node_args(*k, dm, dt);
      k->set("n_nodes", static_cast<int>(model.n_nodes()))
          .set("slot_offset", dm.slot_offset)
          .set("slot_index", dm.slot_index);
    }
    nodes_sampled_.set("status", dm.status);
  }
  // without contact the kernels never read these (WITH_CONTACT = 0); with it, contact binds its
  // lists before the first step
  use_contact_forces({}, {}, {});
}

template <class Real, class Acc>
void ElementUpdate<Real, Acc>::sample_into(const DeviceArray<Acc>& triangle_sums,
                                           const DeviceArray<Acc>& node_sums,
                                           const DeviceArray<Real2>& v_prev,
                                           std::size_t work_group) {
  const Kernel::Local triangle_scratch{TRIANGLE_SUMS * work_group * sizeof(Acc)};
  if (plan_.discrete) {
    discrete_sampled_.set("v_prev", v_prev)
        .set("scratch", triangle_scratch)
        .set("row", 0)
        .set("partial", triangle_sums);
    return;
  }
  triangles_sampled_.set("scratch", triangle_scratch).set("row", 0).set("partial", triangle_sums);
  nodes_sampled_.set("scratch", Kernel::Local{NODE_SUMS * work_group * sizeof(Acc)})
      .set("row", 0)
      .set("partial", node_sums);
}

template <class Real, class Acc>
void ElementUpdate<Real, Acc>::compute_forces(PhaseTimer& timer, int row) {
  if (plan_.discrete) return;
  if (row < 0) return timer.launch(phase, triangles_, model_.n_triangles());
  triangles_sampled_.set("row", row);
  timer.launch(phase, triangles_sampled_, model_.n_triangles());
}

template <class Real, class Acc>
void ElementUpdate<Real, Acc>::update_nodes(PhaseTimer& timer, Real2 gravity, double t, int row) {
  Kernel& k = update_kernel(row >= 0);
  k.set("gravity", gravity).set("t_next", Real(t + 0.5 * dt_));
  if (row >= 0) k.set("row", row);
  timer.launch(phase, k, plan_.discrete ? model_.n_triangles() : model_.n_nodes());
}

template <class Real, class Acc>
void ElementUpdate<Real, Acc>::use_contact_forces(const DeviceArray<int>& offset,
                                                  const DeviceArray<int>& index,
                                                  const DeviceArray<Real2>& force) {
  for (bool sampled : {false, true})
    update_kernel(sampled)
        .set("contact_offset", offset)
        .set("contact_index", index)
        .set("contact_force", force);
}

#define INSTANTIATE(R, A)                                                                          \
  template class ElementUpdate<R, A>;                                                              \
  template void set_triangle_args(Kernel&, const Model&, DeviceModel<R, A>&, double);
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
