// The results of a finished (or stopped) run (DESIGN.md "Outputs"): histories.h5/.csv,
// fragments.csv and state.h5 from the final snapshot, and summary.json, the run's record: device,
// precision, time step and what set it, speed, fractures, energy balance, peak particle
// velocities, the time share of each kernel and each phase, contact and fragment statistics.
#pragma once

#include "output.hpp"
#include "phase.hpp"
#include "scene.hpp"
#include "snapshots.hpp"
#include "solver.hpp"
#include "stable_step.hpp"

namespace fdemcl {

struct RunReport {
  const Scene* scene = nullptr;
  const Model* model = nullptr;
  const StableStep* step = nullptr;
  std::string device, precision;
  std::size_t device_memory_bytes = 0;
  const RunResult* result = nullptr;
  std::vector<std::string> warnings;
  const Histories* histories = nullptr;
  Snapshot final_state;
  Json fractures, contact, overlap, checkpoint;
  std::vector<double> peak_speeds; // per monitor
  double balance_error = 0, energy_in = 0;
  std::map<std::string, double> kernel_seconds;
  std::vector<PhaseTimer::PhaseSeconds> phase_seconds;
};

// Writes the run's outputs into dir; returns the summary written to summary.json.
Json write_run_outputs(const std::filesystem::path& dir, const RunReport& report);

} // namespace fdemcl
