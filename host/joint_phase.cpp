#include "joint_phase.hpp"

#include "joint_preload.hpp"

#include <cmath>

namespace fdemcl {

template <class Real, class Acc>
JointPhase<Real, Acc>::JointPhase(Device& device, cl_program program, const Model& m,
                                  const FeaturePlan& plan, DeviceModel<Real, Acc>& dm, double dt,
                                  int ring_rows)
    : n_(m.joints.size()), groups_((n_ + device.work_group_size() - 1) / device.work_group_size()),
      slot_base_(m.joint_slot_base) {
  std::vector<std::array<int, 4>> nodes;
  std::vector<Real2> ref, preload;
  // the work done on each joint starts at what its preload stores, so that it has dissipated
  // nothing at the start (absorbed minus stored, host/diagnostics.cpp); 0 without a preload
  std::vector<Acc> work;
  std::vector<int> model_index, initial_flags;
  std::vector<Real> params;
  for (const auto& j : m.joints) {
    nodes.push_back(j.nodes);
    ref.push_back({Real(j.ref[0]), Real(j.ref[1])});
    model_index.push_back(j.model);
    int f = m.joint_models[j.model].model == FractureModel::cohesive ? JOINT_COHESIVE : 0;
    if (j.pre_existing) f |= JOINT_PRE_EXISTING;
    if (j.failed) f |= JOINT_POINTS | JOINT_BROKEN | (MODE_INITIAL << JOINT_MODE_SHIFT);
    initial_flags.push_back(f);
    const double h0 = std::hypot(j.ref[0], j.ref[1]);
    if (plan.initial_stress) preload.push_back({Real(j.preload[0]), Real(j.preload[1])});
    work.push_back(plan.initial_stress ? Acc(h0 * joint_preload_energy(m.joint_models[j.model], h0,
                                                                       j.preload, j.failed))
                                       : Acc(0));
  }
  for (const auto& jm : m.joint_models)
    for (double value : jm.values)
      params.push_back(Real(value));
  nodes_ = {device, nodes};
  ref_ = {device, ref};
  preload_ = {device, preload};
  model_index_ = {device, model_index};
  params_ = {device, params};
  flags = {device, initial_flags};
  state = {device, plan.fracture ? n_ : 0};
  work_ = {device, work};
  ring_ = {device, ring_rows * groups_ * JOINT_SUMS};

  forces_ = Kernel(program, "compute_joint_forces");
  forces_sampled_ = Kernel(program, "compute_joint_forces_sampled");
  for (Kernel* k : {&forces_, &forces_sampled_}) {
    bind_forces(*k);
    k->set("u", dm.u)
        .set("v", dm.v)
        .set("dt", Real(dt))
        .set("slot_force", dm.slot_force)
        .set("status", dm.status);
  }
  forces_sampled_.set("scratch", Kernel::Local{JOINT_SUMS * device.work_group_size() * sizeof(Acc)})
      .set("row", 0)
      .set("partial", ring_);
}

template <class Real, class Acc> void JointPhase<Real, Acc>::bind_forces(Kernel& k) const {
  k.set("n_joints", static_cast<int>(n_))
      .set("joint_slot_base", slot_base_)
      .set("joint_nodes", nodes_)
      .set("joint_ref", ref_)
      .set("joint_preload", preload_)
      .set("joint_param", model_index_)
      .set("params", params_)
      .set("joint_flags", flags)
      .set("joint_state", state)
      .set("joint_work", work_);
}

template <class Real, class Acc>
void JointPhase<Real, Acc>::compute_forces(PhaseTimer& timer, int row) {
  if (row < 0) return timer.launch(phase, forces_, n_);
  forces_sampled_.set("row", row);
  timer.launch(phase, forces_sampled_, n_);
}

template <class Real, class Acc>
std::vector<typename JointPhase<Real, Acc>::Sums> JointPhase<Real, Acc>::read_samples(int rows) {
  const std::vector<Acc>& raw = ring_.read(0, rows * groups_ * JOINT_SUMS);
  std::vector<Sums> out(rows, Sums{});
  for (int r = 0; r < rows; ++r)
    for (std::size_t g = 0; g < groups_; ++g)
      for (int k = 0; k < JOINT_SUMS; ++k)
        out[r][k] += double(raw[(r * groups_ + g) * JOINT_SUMS + k]);
  return out;
}

#define INSTANTIATE(R, A) template class JointPhase<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
