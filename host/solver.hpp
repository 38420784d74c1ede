// The time loop (SPEC 5) on the device, and the feature plan that decides which kernels and
// buffers a scene needs (DESIGN.md "Leave out what a scene does not need").
#pragma once

#include "contact.hpp"
#include "device.hpp"
#include "json.hpp"
#include "model.hpp"
#include "scene.hpp"
#include "stable_step.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fdemcl {

struct FeaturePlan {
  bool damping = false, initial_stress = false, prescribed_velocity = false;
  bool boundary_loads = false, gravity = false;
  bool joints = false, fracture = false, cohesive = false, contact = false, gas = false;
  bool discrete = false; // every node in one triangle: update_discrete_triangles (discrete.cl)
  bool overlap = false;  // the overlap diagnostic at samples (measure_overlaps, overlap.cl)
  // the step's joint, edge and triangle forces that compute_forces_fused (forces.cl) takes in
  // one launch on the steps without sums or profiling: at least two of them, or none
  bool fused_joints = false, fused_edges = false, fused_triangles = false;
  bool fused_forces() const { return fused_joints || fused_edges || fused_triangles; }
  std::vector<std::string> step_kernels;       // launched every step, in order (with fusion: the
                                               // profiled steps and those with sums)
  std::vector<std::string> fused_step_kernels; // the other steps, with fusion; else empty
  std::vector<std::pair<std::string, std::string>> notes; // feature -> "on/off: why"
};
// fuse = false keeps compute_triangle_forces + integrate_nodes even on a fully discrete mesh,
// and each force kernel on its own (`--separate-kernels`: to compare the paths).
FeaturePlan plan_features(const Scene& scene, const Model& model, bool fuse = true);

// The -D option string for a plan and precision (STYLE 5); logged by `fdemcl info`.
std::string build_options(const FeaturePlan& plan, Precision precision, bool fp64);

// Everything a run decides before it touches a device: scene -> model -> feature plan ->
// contact parameters and broad phase -> stable step. Shared by `run` and `info`. Held by
// pointer because the broad phase refers to the model.
struct RunSetup {
  Model model;
  FeaturePlan plan;
  ContactParameters contact;
  std::optional<BroadPhase> broad;
  StableStep step;
  std::vector<std::string> warnings; // for summary.json (and `info`): e.g. a pulse of few steps
};
std::unique_ptr<RunSetup> prepare_run(const Scene& scene, bool force_dt, bool fuse = true,
                                      bool quiet = false);

struct RunOptions {
  std::filesystem::path out_dir; // empty: the scene's output.dir
  bool quiet = false;
  bool force_dt = false;
  bool separate_kernels = false; // no fused triangle + node update (plan_features)
  // A checkpoint to continue from (`--restart FILE`, or the newest of `--resume DIR`): the run
  // goes on from its state. When it is one of the output folder's (or of its working folder's),
  // the frames and checkpoints up to it are kept (OutputFolder).
  std::filesystem::path restart;
};

struct RunResult {
  bool completed = false;           // false: stopped as unstable or interrupted (exit code 1)
  bool interrupted = false;         // stopped by SIGINT or SIGTERM after writing a checkpoint
  std::string message;              // why it stopped, when it did
  std::filesystem::path checkpoint; // the last checkpoint written, if any
  long steps = 0;
  double wall_seconds = 0;
  double element_updates_per_second = 0;
  // wall time of each full status interval (status_interval steps from one status read to the
  // next): a benchmark takes their median, which a busy shared machine's bursts barely move
  std::vector<double> interval_seconds;
  std::filesystem::path out_dir;    // where the outputs are: the output folder once completed,
                                    // else its working folder (output_folder.hpp)
  std::filesystem::path target_dir; // the output folder
  Json summary; // what summary.json holds, for callers that want figures without reading it
};

// Builds the model, runs it to end_time on the chosen device and writes the outputs.
RunResult run_scene(const Scene& scene, const RunOptions& options);

} // namespace fdemcl
