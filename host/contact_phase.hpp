// Contact state on the device (SPEC 4): the candidate pairs of the host's broad phase, their
// friction springs, forces and work, rebuilt as bodies move or new cracks free faces, and the
// kernel that computes the pairs' forces every step. Left out when nothing can touch.
#pragma once

#include "checkpoint.hpp"
#include "contact.hpp"
#include "device_model.hpp"
#include "output.hpp"
#include "phase.hpp"

namespace fdemcl {

template <class Real, class Acc> class ContactPhase {
public:
  using Real2 = std::array<Real, 2>;

  ContactPhase(Device& device, cl_program program, const Model& model, DeviceModel<Real, Acc>& dm,
               const DeviceArray<int>& joint_flags, const BroadPhase& broad,
               const ContactParameters& parameters, double dt, int ring_rows);

  void compute_forces(PhaseTimer& timer);
  // Rebuilds the pair list from current positions x and joint flags: the springs, last forces
  // and work of pairs that stay in the list are carried over (friction remembers, the energy
  // bookkeeping stays continuous); the work of pairs that leave is kept on the host.
  void rebuild(const std::vector<std::array<double, 2>>& x, const std::vector<int>& joint_flags,
               int fractures);
  // After a status read `steps` steps after the last: whether the list must be rebuilt, because
  // bodies may have moved half the buffer since the last build (the largest speed bounds how far
  // anything moved) or new cracks freed faces.
  bool rebuild_due(double max_speed, int steps, int fractures);
  // Saves or restores the pairs, their springs, forces and work, and the rebuild bookkeeping
  // (at a status read: no pending rows). Then node_offset() and friends are new arrays.
  void checkpoint(CheckpointIO& io);

  void sample(PhaseTimer& timer, int row);
  // Work done on the contact penalties at rows [0, rows), the pairs that left the list included.
  std::vector<double> read_samples(int rows);

  // The gather's view of the pairs' forces: node -> its slots in the pairs' CSR list.
  const DeviceArray<int>& node_offset() const { return offset_; }
  const DeviceArray<int>& node_index() const { return index_; }
  const DeviceArray<Real2>& force() const { return force_; }

  // share_of_step_time: of the profiled kernel time; broad_phase_seconds: the host time of all
  // rebuilds (the phase timer's "contact broad phase": positions read, pairs found, list upload).
  Json summary(double share_of_step_time, double broad_phase_seconds) const;

  static constexpr const char* phase = "contact";
  static constexpr const char* broad_phase = "contact broad phase";

private:
  Device& device_;
  const Model& model_;
  DeviceModel<Real, Acc>& dm_;
  const DeviceArray<int>& joint_flags_;
  const BroadPhase& broad_;
  ContactParameters parameters_;
  double dt_;
  int ring_rows_;
  ContactPairs pairs_;
  DeviceArray<std::array<int, CONTACT_PAIR_INTS>> pair_nodes_;
  DeviceArray<Real2> pair_ref_;              // CONTACT_PAIR_REFS per pair
  DeviceArray<int> loaded_, offset_, index_; // loaded_: any of a pair's slots nonzero
  DeviceArray<Real> springs_;
  DeviceArray<Real2> force_;
  DeviceArray<Acc> work_, ring_;
  Kernel forces_, reduce_;
  void install(ContactPairs next, const std::vector<Real>& springs, const std::vector<Real2>& force,
               const std::vector<Acc>& work);
  std::size_t groups_ = 0, max_pairs_ = 0;
  double work_dropped_ = 0; // work of pairs that left the list at rebuilds
  double travel_ = 0;       // bound on the largest displacement since the last build
  int rebuilds_ = 0;
  int fractures_at_build_ = 0;
};

} // namespace fdemcl
