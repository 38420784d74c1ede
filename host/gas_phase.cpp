#include "gas_phase.hpp"

#include <algorithm>

namespace fdemcl {

template <class Real, class Acc>
GasPhase<Real, Acc>::GasPhase(Device& device, cl_program program, const Scene& scene,
                              const Model& m, DeviceModel<Real, Acc>& dm, double dt, int ring_rows)
    : device_(device), model_(m), blast_(scene, m), u_(dm.u), faces_(m.gas_faces.size()),
      holes_(m.holes.size()),
      groups_((faces_ + device.work_group_size() - 1) / device.work_group_size()) {
  std::vector<std::array<int, 2>> nodes;
  std::vector<Real2> ref;
  for (const auto& f : m.gas_faces) {
    nodes.push_back({f[0], f[1]});
    ref.push_back({Real(m.X[f[1]][0] - m.X[f[0]][0]), Real(m.X[f[1]][1] - m.X[f[0]][1])});
  }
  face_nodes_ = {device, nodes};
  face_ref_ = {device, ref};
  face_chamber_ = {device, std::vector<int>(faces_, -1)};
  const std::size_t max_chambers = std::max<std::size_t>(1, holes_); // at most one per hole
  pressure_ = {device, max_chambers};
  area_ = {device, max_chambers};
  chamber_real_ = {device, max_chambers * CHAMBER_REALS};
  segment_offset_ = {device, holes_ + 1};
  work_ = {device, faces_};
  ring_ = {device, ring_rows * groups_};
  chamber_ring_ = {device, ring_rows * 2 * max_chambers};

  faces_kernel_ = Kernel(program, "apply_gas_pressure");
  faces_kernel_.set("n_faces", static_cast<int>(faces_))
      .set("slot_base", m.gas_slot_base)
      .set("face_nodes", face_nodes_)
      .set("face_ref", face_ref_)
      .set("face_chamber", face_chamber_)
      .set("chamber_pressure", pressure_)
      .set("chamber_real", chamber_real_)
      .set("X", dm.X)
      .set("u", dm.u)
      .set("v", dm.v)
      .set("dt", Real(dt))
      .set("first_step", 1)
      .set("face_work", work_)
      .set("slot_force", dm.slot_force);
  reduce_ = Kernel(program, "reduce_sum");
  reduce_.set("n", static_cast<int>(faces_))
      .set("values", work_)
      .set("scratch", Kernel::Local{device.work_group_size() * sizeof(Acc)})
      .set("row", 0)
      .set("partial", ring_);
  if (blast_.refresh_overlapped()) next_.emplace(scene, m);
  chambers_kernel_ = Kernel(program, "update_chambers");
  chambers_kernel_.set("segment_offset", segment_offset_)
      .set("segments", segments_)
      .set("X", dm.X)
      .set("u", dm.u)
      .set("chamber_real", chamber_real_)
      .set("t", Real(0))
      .set("scratch", Kernel::Local{device.work_group_size() * sizeof(Real)})
      .set("chamber_pressure", pressure_)
      .set("chamber_area", area_);
}

template <class Real, class Acc> GasPhase<Real, Acc>::~GasPhase() {
  if (in_flight_.valid()) in_flight_.wait();
}

template <class Real, class Acc>
void GasPhase<Real, Acc>::refresh(double t, const std::vector<std::array<double, 2>>& x,
                                  const std::vector<int>& joint_flags) {
  blast_.refresh(t, x, joint_flags);
  upload();
}

template <class Real, class Acc> void GasPhase<Real, Acc>::finish_refresh(PhaseTimer& timer) {
  if (in_flight_.valid()) {
    const auto start = std::chrono::steady_clock::now();
    in_flight_.get();
    const auto end = std::chrono::steady_clock::now();
    const auto read = std::clamp(read_at_, start, end);
    timer.add_host(PhaseTimer::wait_phase, std::chrono::duration<double>(read - start).count());
    timer.add_host(refresh_phase, std::chrono::duration<double>(end - read).count());
  }
  const HostTime host(timer, refresh_phase);
  next_ready_ = false;
  blast_.set_state(next_->state());
  // The last upload's data may be overwritten now: the thread's read came after its writes in
  // the in-order queue and has completed.
  upload();
}

template <class Real, class Acc>
void GasPhase<Real, Acc>::start_refresh(double t, const DeviceArray<int>* joint_flags) {
  next_->set_state(blast_.state());
  Event u_read = u_.enqueue_read_into(u_read_);
  Event flags_read;
  if (joint_flags)
    flags_read = joint_flags->enqueue_read_into(flags_read_);
  else
    flags_read_.clear();
  in_flight_ = std::async(std::launch::async, [this, t, u_read = std::move(u_read),
                                               flags_read = std::move(flags_read)] {
    u_read.wait();
    flags_read.wait();
    read_at_ = std::chrono::steady_clock::now();
    current_positions(model_, u_read_, x_read_); // as Simulation::positions()
    next_->refresh(t, x_read_, flags_read_);
  });
}

// The refreshed chambers onto the device, without waiting: each blocking write would wait for
// the queue's round trip (about 0.1 ms on a CPU device). The data stays as it is until the next
// refresh, which starts with the queue drained (Simulation::refresh_gas) or, overlapped, once the
// thread's read, enqueued after these writes, has completed (finish_refresh).
template <class Real, class Acc> void GasPhase<Real, Acc>::upload() {
  face_chamber_.enqueue_write(blast_.face_chamber());
  // the chambers' loops and constants, from which update_chambers recomputes area and pressure
  // every step until the next refresh
  std::vector<int>& offset = upload_offset_;
  std::vector<std::array<int, 2>>& segments = upload_segments_;
  std::vector<Real>& constants = upload_constants_;
  offset.assign(1, 0);
  segments.clear();
  constants.clear();
  for (const auto& c : blast_.chambers()) {
    segments.insert(segments.end(), c.segments.begin(), c.segments.end());
    offset.push_back(static_cast<int>(segments.size()));
    // in the order of CHAMBER_AMOUNT ... CHAMBER_REACH
    constants.insert(constants.end(), {Real(c.amount), Real(c.gamma), Real(c.vent_start),
                                       Real(c.vent_time), Real(c.area), Real(c.floor),
                                       Real(c.center[0]), Real(c.center[1]), Real(c.reach)});
  }
  chambers_ = blast_.chambers().size();
  if (segments.size() > segment_capacity_) { // grow, never shrink: chambers only grow
    segment_capacity_ = std::max(2 * segment_capacity_, segments.size());
    segments_ = {device_, segment_capacity_};
    chambers_kernel_.set("segments", segments_);
  }
  segment_offset_.enqueue_write(offset);
  segments_.enqueue_write(segments);
  chamber_real_.enqueue_write(constants);
}

template <class Real, class Acc>
void GasPhase<Real, Acc>::apply(PhaseTimer& timer, long step, double t) {
  if (chambers_ > 0) {
    chambers_kernel_.set("t", Real(t));
    timer.launch(phase, chambers_kernel_, chambers_ * device_.work_group_size());
  }
  faces_kernel_.set("first_step", int(step == 0));
  timer.launch(phase, faces_kernel_, faces_);
}

template <class Real, class Acc> void GasPhase<Real, Acc>::sample(PhaseTimer& timer, int row) {
  reduce_.set("row", row);
  timer.launch_sample(PhaseTimer::sample_phase, reduce_, faces_);
  // chamber pressures and areas of this step, and which chamber each hole is in now
  pressure_.copy_to(chamber_ring_, holes_, 2 * row * holes_);
  area_.copy_to(chamber_ring_, holes_, (2 * row + 1) * holes_);
  pending_holes_.push_back(blast_.holes());
}

template <class Real, class Acc>
std::vector<typename GasPhase<Real, Acc>::Sample> GasPhase<Real, Acc>::read_samples(int rows) {
  const std::vector<Acc>& work = ring_.read(0, rows * groups_);
  const std::vector<Real>& chambers = chamber_ring_.read(0, rows * 2 * holes_);
  std::vector<Sample> out(rows);
  for (int r = 0; r < rows; ++r) {
    for (std::size_t g = 0; g < groups_; ++g)
      out[r].work += double(work[r * groups_ + g]);
    for (std::size_t i = 0; i < holes_; ++i) {
      const HoleState& h = pending_holes_[r][i];
      const bool active = h.chamber >= 0;
      out[r].boreholes.push_back({active ? double(chambers[(2 * r) * holes_ + h.chamber]) : 0.0,
                                  active ? double(chambers[(2 * r + 1) * holes_ + h.chamber]) : 0.0,
                                  h.front_radius});
    }
  }
  pending_holes_.clear();
  return out;
}

template <class Real, class Acc> void GasPhase<Real, Acc>::checkpoint(CheckpointIO& io) {
  CheckpointIO blast = io.group("blast");
  blast_.checkpoint(blast);
  if (blast_.refresh_overlapped()) {
    // the refresh in flight, finished here: its chambers take effect at the next refresh
    if (in_flight_.valid()) {
      in_flight_.get();
      next_ready_ = true;
    }
    int pending = next_ready_;
    io.value("refresh_pending", pending);
    if (pending) {
      CheckpointIO next = io.group("blast_next");
      next_->checkpoint(next);
    }
    next_ready_ = pending != 0;
  }
  io.array("pressure", pressure_);
  io.array("area", area_);
  io.array("work", work_);
  if (io.loading()) upload();
}

#define INSTANTIATE(R, A) template class GasPhase<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
