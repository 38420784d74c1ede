// What the step phases share (STYLE 3, 12): the precision pairs they are compiled for, and the
// timer that gives each phase its device time (profiling events of the kernels it launches) and
// its host time (the host work it does: broad phase, chamber refresh, reads, frames).
#pragma once

#include "device.hpp"

#include <chrono>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace fdemcl {

// The (Real, Acc) pairs a run uses: REAL for the state and ACC for energy sums (double where the
// device has fp64, STYLE 10). Each phase's .cpp instantiates its templates for these.
#define FDEMCL_FOR_EACH_PRECISION(X) X(double, double) X(float, double) X(float, float)

class PhaseTimer {
public:
  explicit PhaseTimer(Device& device) : device_(device) {}

  // Marks the start of a step; kernels of a profiled step record their events.
  void begin_step(bool profile);
  // Whether the current step is profiled.
  bool profiling() const { return profile_; }
  // Enqueues `kernel` over n items as part of `phase`: a step kernel, timed on profiled steps.
  void launch(const char* phase, const Kernel& kernel, std::size_t n);
  // Enqueues a kernel of a history sample. The first launch of each such kernel after a status
  // read is timed, and its phase's device time scaled from the timed launches to all of them.
  void launch_sample(const char* phase, const Kernel& kernel, std::size_t n);
  // Enqueues a kernel that does not run every step and costs more than its event, timed every
  // time (the overlap diagnostic, the status check's sums).
  void launch_timed(const char* phase, const Kernel& kernel, std::size_t n);
  // Adds the finished profiled kernels' device times (after the queue drained at a status read).
  void collect();
  // The host's wait for queued kernels before it reads device state: the device's time seen
  // from the host, so it is reported but not counted as a phase's work.
  static constexpr const char* wait_phase = "waiting for the device";
  // The history samples' kernels and reads (Diagnostics and the phases whose sums it takes).
  static constexpr const char* sample_phase = "sampling";

  // Adds host seconds to a phase.
  void add_host(const std::string& phase, double seconds) { host_[phase] += seconds; }

  // Device seconds of each step kernel over the profiled steps, by kernel name (a sampled twin
  // under its kernel's).
  const std::map<std::string, double>& kernel_seconds() const { return kernel_seconds_; }
  // Seconds of each phase over the run: its device time scaled from the profiled steps to all
  // `steps`, and its host time; keys in order of first use.
  struct PhaseSeconds {
    std::string phase;
    double device = 0, host = 0;
  };
  std::vector<PhaseSeconds> phase_seconds(long steps) const;

private:
  Device& device_;
  bool profile_ = false;
  long profiled_steps_ = 0;
  enum class Timing { profiled_step, sample, every_time };
  struct Pending {
    std::string phase;
    const Kernel* kernel;
    cl_event event;
    Timing timing;
  };
  std::vector<Pending> pending_;
  struct SampleKernel {
    std::string phase;
    long launches = 0, timed = 0;
    double seconds = 0;   // of the timed launches
    bool pending = false; // a timed launch since the last collect()
  };
  std::map<const Kernel*, SampleKernel> sample_kernels_;
  std::map<std::string, double> kernel_seconds_, phase_device_, timed_device_, host_;
  std::vector<std::string> order_; // phases in order of first use
  void note(const char* phase);
};

// Times a block of host work as part of a phase.
class HostTime {
public:
  HostTime(PhaseTimer& timer, std::string phase)
      : timer_(timer), phase_(std::move(phase)), start_(std::chrono::steady_clock::now()) {}
  ~HostTime() {
    timer_.add_host(
        phase_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  HostTime(const HostTime&) = delete;
  HostTime& operator=(const HostTime&) = delete;

private:
  PhaseTimer& timer_;
  std::string phase_;
  std::chrono::steady_clock::time_point start_;
};

} // namespace fdemcl
