#include "phase.hpp"

#include <algorithm>
#include <string_view>

namespace fdemcl {

namespace {

// A step kernel's sampled twin (NAME_sampled, at history samples) counts as the kernel itself:
// the step's kernels keep their names in the summary whichever ran on the profiled steps.
std::string step_kernel(const std::string& name) {
  constexpr std::string_view twin = "_sampled";
  return name.ends_with(twin) ? name.substr(0, name.size() - twin.size()) : name;
}

} // namespace

void PhaseTimer::note(const char* phase) {
  if (std::find(order_.begin(), order_.end(), phase) == order_.end()) order_.push_back(phase);
}

void PhaseTimer::begin_step(bool profile) {
  profile_ = profile;
  if (profile) ++profiled_steps_;
}

// Unprofiled launches do no bookkeeping: they are most launches, and the first step is profiled,
// so every phase is noted (in order of first use) there.
void PhaseTimer::launch(const char* phase, const Kernel& kernel, std::size_t n) {
  if (!profile_) return device_.launch(kernel, n);
  note(phase);
  if (n == 0) return;
  cl_event e = nullptr;
  device_.launch(kernel, n, &e);
  if (e) pending_.push_back({phase, &kernel, e, Timing::profiled_step});
}

void PhaseTimer::launch_sample(const char* phase, const Kernel& kernel, std::size_t n) {
  note(phase);
  if (n == 0) return;
  SampleKernel& s = sample_kernels_[&kernel];
  s.phase = phase;
  ++s.launches;
  if (s.pending) return device_.launch(kernel, n);
  cl_event e = nullptr;
  device_.launch(kernel, n, &e);
  if (!e) return;
  s.pending = true;
  ++s.timed;
  pending_.push_back({phase, &kernel, e, Timing::sample});
}

void PhaseTimer::launch_timed(const char* phase, const Kernel& kernel, std::size_t n) {
  note(phase);
  if (n == 0) return;
  cl_event e = nullptr;
  device_.launch(kernel, n, &e);
  if (e) pending_.push_back({phase, &kernel, e, Timing::every_time});
}

void PhaseTimer::collect() {
  for (const auto& p : pending_) {
    cl_ulong start = 0, end = 0;
    clGetEventProfilingInfo(p.event, CL_PROFILING_COMMAND_START, sizeof start, &start, nullptr);
    clGetEventProfilingInfo(p.event, CL_PROFILING_COMMAND_END, sizeof end, &end, nullptr);
    const double s = 1e-9 * double(end - start);
    switch (p.timing) {
    case Timing::every_time:
      timed_device_[p.phase] += s;
      break;
    case Timing::sample: {
      SampleKernel& k = sample_kernels_.at(p.kernel);
      k.seconds += s;
      k.pending = false;
      break;
    }
    case Timing::profiled_step:
      kernel_seconds_[step_kernel(p.kernel->name())] += s;
      phase_device_[p.phase] += s;
      break;
    }
    clReleaseEvent(p.event);
  }
  pending_.clear();
}

std::vector<PhaseTimer::PhaseSeconds> PhaseTimer::phase_seconds(long steps) const {
  const double scale = profiled_steps_ > 0 ? double(steps) / double(profiled_steps_) : 0.0;
  std::map<std::string, double> sampled; // each sample kernel's timed launches scaled to all
  for (const auto& [kernel, k] : sample_kernels_)
    if (k.timed > 0) sampled[k.phase] += k.seconds * double(k.launches) / double(k.timed);
  std::vector<std::string> phases = order_;
  for (const auto& [phase, s] : host_)
    if (std::find(phases.begin(), phases.end(), phase) == phases.end()) phases.push_back(phase);
  std::vector<PhaseSeconds> out;
  for (const auto& phase : phases) {
    const auto d = phase_device_.find(phase);
    const auto timed = timed_device_.find(phase);
    const auto from_samples = sampled.find(phase);
    const auto h = host_.find(phase);
    out.push_back({phase,
                   (d != phase_device_.end() ? d->second * scale : 0.0) +
                       (timed != timed_device_.end() ? timed->second : 0.0) +
                       (from_samples != sampled.end() ? from_samples->second : 0.0),
                   h != host_.end() ? h->second : 0.0});
  }
  return out;
}

} // namespace fdemcl
