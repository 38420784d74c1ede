// Joints (SPEC 3): the joint elements' arrays and their kernels: forces and failure every step
// (compute_joint_forces), stored and absorbed energies and broken length at history samples
// (compute_joint_forces_sampled). Left out of a scene without joints.
#pragma once

#include "checkpoint.hpp"
#include "device_model.hpp"
#include "phase.hpp"

namespace fdemcl {

template <class Real, class Acc> class JointPhase {
public:
  using Real2 = std::array<Real, 2>;
  using Real4 = std::array<Real, 4>;
  using Sums = std::array<double, JOINT_SUMS>;

  JointPhase(Device& device, cl_program program, const Model& model, const FeaturePlan& plan,
             DeviceModel<Real, Acc>& dm, double dt, int ring_rows);

  // The joints' step; at a sample with sums (row >= 0) also their sums into ring row `row`
  // (compute_joint_forces_sampled).
  void compute_forces(PhaseTimer& timer, int row);
  // Sets the joints' own arguments of a force kernel by name (compute_joint_forces, its sampled
  // twin, compute_forces_fused): their count, slots and arrays.
  void bind_forces(Kernel& k) const;
  // Reads rows [0, rows) of the ring: the sums of each row over all work groups (JOINT_SUM_*).
  std::vector<Sums> read_samples(int rows);
  // Saves or restores the joints' flags, state and work.
  void checkpoint(CheckpointIO& io) {
    io.array("flags", flags);
    io.array("state", state);
    io.array("work", work_);
  }

  // joint_flags bits (JOINT_*), per joint; contact reads them to know which joints still act
  DeviceArray<int> flags;
  // per joint: the three points' state (linear: plastic slip; cohesive: damage), with fracture
  DeviceArray<Real4> state;

  static constexpr const char* phase = "joints";

private:
  std::size_t n_ = 0, groups_ = 0;
  int slot_base_ = 0;
  DeviceArray<std::array<int, 4>> nodes_;
  DeviceArray<Real2> ref_, preload_; // preload: empty without initial stress
  DeviceArray<int> model_index_;
  DeviceArray<Real> params_;
  DeviceArray<Acc> work_, ring_;
  Kernel forces_, forces_sampled_;
};

} // namespace fdemcl
