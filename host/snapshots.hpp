// Snapshots of the state (DESIGN.md "Outputs"): positions, velocities, joint states and the
// fragments they form (SPEC 8), read back for the VTK frames (written beside the loop by
// FrameWriter) and for the final state and fragments of a run.
#pragma once

#include "device_model.hpp"
#include "fragments.hpp"
#include "frame_writer.hpp"
#include "joint_phase.hpp"

#include <filesystem>
#include <optional>

namespace fdemcl {

struct Snapshot {
  std::vector<std::array<double, 2>> u, v, x;
  std::vector<int> joint_flags;
  std::vector<std::array<double, 3>> joint_state;
  std::vector<Fragment> fragments;
  std::vector<int> fragment_of;
};

template <class Real, class Acc> class Snapshots {
public:
  Snapshots(Device& device, cl_program program, const Scene& scene, const Model& model,
            DeviceModel<Real, Acc>& dm, JointPhase<Real, Acc>* joints,
            std::filesystem::path out_dir);

  // Whether a frame is due at t (every frame_interval, and the last step).
  bool frame_due(double t, double dt, bool last);
  void write_frame(double t);
  Snapshot take();
  // Waits for the frames still being written; throws a writer's error.
  void finish();
  // Saves (after finish(): every frame so far on disk) or restores the frame count and times.
  // A restored run lists in frames.pvd the earlier frames that are in its folder.
  void checkpoint(CheckpointIO& io);
  int frames() const { return frame_index_; } // frames so far

  static constexpr const char* phase = "frames";

private:
  JointFrame joint_frame(const Snapshot& snap, double t) const;
  std::vector<std::string> frame_files(int index) const;

  Device& device_;
  const Scene& scene_;
  const Model& model_;
  DeviceModel<Real, Acc>& dm_;
  JointPhase<Real, Acc>* joints_;
  std::filesystem::path out_dir_;
  DeviceArray<std::array<Real, 4>> stress_;
  Kernel stress_kernel_;
  double next_frame_ = 0;
  int frame_index_ = 0;
  std::vector<double> frame_times_;   // of the frames so far
  std::optional<FrameWriter> frames_; // from the first frame on
};

} // namespace fdemcl
