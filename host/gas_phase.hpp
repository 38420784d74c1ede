// Detonation gas (SPEC 7): the chambers found on the host from positions pulled back every
// refresh_interval steps (crack coalescence), their area and pressure recomputed on the device
// every step in between (update_chambers), and the chamber pressure on the gas faces
// (apply_gas_pressure). Left out of a scene without gas.
#pragma once

#include "blast.hpp"
#include "device_model.hpp"
#include "phase.hpp"

#include <chrono>
#include <future>
#include <optional>

namespace fdemcl {

template <class Real, class Acc> class GasPhase {
public:
  using Real2 = std::array<Real, 2>;

  GasPhase(Device& device, cl_program program, const Scene& scene, const Model& model,
           DeviceModel<Real, Acc>& dm, double dt, int ring_rows);
  // Waits for a refresh in flight: its thread and its reads use the members.
  ~GasPhase();
  GasPhase(const GasPhase&) = delete;
  GasPhase& operator=(const GasPhase&) = delete;

  bool refresh_due(long step) const { return step % blast_.refresh_interval() == 0; }
  int refresh_interval() const { return blast_.refresh_interval(); }
  // Finds the chambers from current positions and joint flags and uploads which chamber loads
  // each gas face, and the chambers' loops and constants.
  void refresh(double t, const std::vector<std::array<double, 2>>& x,
               const std::vector<int>& joint_flags);

  // The overlapped refresh (borehole.refresh_overlap): at each refresh the chambers found from
  // the positions and joint flags read at the refresh before take effect, found at this
  // refresh's time, and the next ones are found on a host thread while the device runs on.
  bool refresh_overlapped() const { return blast_.refresh_overlapped(); }
  // A refresh started at the refresh before has chambers to take effect now.
  bool refresh_pending() const { return in_flight_.valid() || next_ready_; }
  // Takes those chambers (waiting for the thread if it is still at work) and uploads them. The
  // wait counts as waiting for the device until the thread's reads had completed, and as the
  // refresh's host time after.
  void finish_refresh(PhaseTimer& timer);
  // Reads the positions and the joint flags (none: a mesh without joints) without waiting, and
  // starts the thread that finds the chambers they make at time t.
  void start_refresh(double t, const DeviceArray<int>* joint_flags);
  // Chamber areas and pressures at t, then the pressure on the faces.
  void apply(PhaseTimer& timer, long step, double t);

  void sample(PhaseTimer& timer, int row);
  struct Sample {
    double work = 0;                              // gas work so far
    std::vector<std::array<double, 3>> boreholes; // per hole: pressure, area, front radius
  };
  std::vector<Sample> read_samples(int rows);
  // Saves or restores the chambers (host and device) and the faces' work (at a status read: no
  // pending samples).
  void checkpoint(CheckpointIO& io);

  static constexpr const char* phase = "gas";
  static constexpr const char* refresh_phase = "gas chamber refresh";

private:
  Device& device_;
  const Model& model_;
  Blast blast_; // the chambers the device has
  const DeviceArray<Real2>& u_;
  // overlapped refresh: the Blast the thread refreshes, from the state of blast_ and back
  std::optional<Blast> next_;
  std::future<void> in_flight_;
  bool next_ready_ = false;   // next_ refreshed and taken off its thread (or from a checkpoint)
  std::vector<Real2> u_read_; // what the refresh in flight reads
  std::vector<int> flags_read_;
  std::vector<std::array<double, 2>> x_read_;     // the positions they give
  std::chrono::steady_clock::time_point read_at_; // when its reads had completed
  std::size_t faces_ = 0, holes_ = 0, groups_ = 0;
  std::size_t chambers_ = 0, segment_capacity_ = 0;
  DeviceArray<std::array<int, 2>> face_nodes_, segments_;
  DeviceArray<Real2> face_ref_;
  DeviceArray<int> face_chamber_, segment_offset_;
  DeviceArray<Real> pressure_, area_, chamber_real_, chamber_ring_;
  DeviceArray<Acc> work_, ring_;
  Kernel chambers_kernel_, faces_kernel_, reduce_;
  std::vector<std::vector<HoleState>> pending_holes_; // the holes' state at each pending sample
  void upload();
  // what the last upload wrote, kept until the queue has run it
  std::vector<int> upload_offset_;
  std::vector<std::array<int, 2>> upload_segments_;
  std::vector<Real> upload_constants_;
};

} // namespace fdemcl
