#include "solver.hpp"

#include "../kernels/fdem_shared.h"
#include "boundary_loads.hpp"
#include "checkpoint.hpp"
#include "contact_phase.hpp"
#include "device_model.hpp"
#include "diagnostics.hpp"
#include "element_update.hpp"
#include "fused_forces.hpp"
#include "gas_phase.hpp"
#include "joint_phase.hpp"
#include "output_estimate.hpp"
#include "output_folder.hpp"
#include "overlap_check.hpp"
#include "phase.hpp"
#include "progress.hpp"
#include "run_summary.hpp"
#include "snapshots.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>

namespace fdemcl {

static_assert(sizeof(StatusBlock) == 32, "StatusBlock layout shared with the kernels");

FeaturePlan plan_features(const Scene& scene, const Model& model, bool fuse) {
  FeaturePlan p;
  p.damping = !model.eta.empty();
  p.initial_stress = !model.sigma0.empty();
  p.prescribed_velocity = model.has_prescribed_velocity();
  p.boundary_loads = !model.edges.empty();
  p.gravity = model.gravity && (model.gravity->g[0] != 0 || model.gravity->g[1] != 0);
  auto note = [&](const char* what, bool on, const std::string& why) {
    p.notes.emplace_back(what, fmt::format("{}: {}", on ? "on" : "off", why));
  };
  note("damping", p.damping,
       p.damping ? "a material has damping or a viscosity" : "no material has damping");
  note("initial stress", p.initial_stress,
       p.initial_stress ? "[initial_stress] is set" : "no [initial_stress]");
  note("boundary edge loads", p.boundary_loads,
       p.boundary_loads ? fmt::format("{} viscous, traction or pressure edges", model.edges.size())
                        : "no viscous, traction or pressure boundary");
  note("viscous dashpots", model.has_viscous_boundary(),
       model.has_viscous_boundary() ? "a viscous boundary" : "no viscous boundary");
  note("prescribed velocity", p.prescribed_velocity,
       p.prescribed_velocity ? "a velocity boundary" : "no velocity boundary");
  note("gravity", p.gravity, p.gravity ? "[gravity] is set" : "no [gravity]");
  p.joints = !model.joints.empty();
  p.fracture = model.joints_can_break();
  p.cohesive = model.has_cohesive_joints();
  note("joints", p.joints,
       p.joints ? fmt::format("{} joint elements", model.joints.size())
                : "no [[joint]] curve and no fracture region");
  note("fracture", p.fracture,
       p.fracture ? "joints can break (finite strengths, cohesive, or state = \"failed\")"
       : p.joints ? "no joint can break (infinite strengths) and no fracture region: no failure "
                    "checks, no fracture counters"
                  : "no joints");
  p.contact = contact_possible(model);
  note("contact", p.contact,
       p.contact ? (p.fracture ? "joints can break or start failed: broken faces go to contact"
                               : "the mesh has several bodies")
                 : "one continuous body and no joint can break: nothing can touch, no contact "
                   "lists are built");
  p.gas = !model.gas_faces.empty();
  note("gas / chambers", p.gas,
       p.gas ? fmt::format("{} borehole(s), gas on {} candidate faces", scene.boreholes.size(),
                           model.gas_faces.size())
       : scene.boreholes.empty() ? "no [[borehole]]: no gas or chamber machinery"
                                 : "boreholes without gas: the blast pulse on their walls only");
  p.overlap = (p.joints || p.contact) && scene.output.overlap;
  note("overlap check", p.overlap,
       p.overlap               ? "joints or several bodies: at each sample, the exact overlap of "
                                 "nearby triangles that share no node"
       : !scene.output.overlap ? "output.overlap = false"
                               : "one continuous body: it cannot overlap itself without inverting");
  // With damping the triangle kernel also adds the step's dissipated work, which a history
  // sample of step k reads before the node update: fused into the update it would lag a step.
  // (The initial stress's work would lag the same way; the fused update's sampled twin adds the
  // missing step to its sums.)
  const bool discrete = model.every_node_in_one_triangle();
  p.discrete = discrete && fuse && !p.damping;
  note("fused update", p.discrete,
       p.discrete  ? "every node is a corner of one triangle (a joint on every edge): each "
                     "triangle advances its own nodes"
       : !discrete ? "triangles share nodes: corner forces go through slots to integrate_nodes"
       : p.damping ? "damping: its work of step k must be in the sample of step k, taken "
                     "before the node update"
                   : "--separate-kernels");
  // The force kernels that read only state k and write only their own slots, in one launch
  // where there are two or more of them.
  const int fusable = int(p.joints) + int(p.boundary_loads) + int(!p.discrete);
  if (fuse && fusable >= 2) {
    p.fused_joints = p.joints;
    p.fused_edges = p.boundary_loads;
    p.fused_triangles = !p.discrete;
  }
  std::vector<std::string> fused_parts;
  if (p.fused_joints) fused_parts.push_back("joints");
  if (p.fused_edges) fused_parts.push_back("boundary edges");
  if (p.fused_triangles) fused_parts.push_back("triangles' slots");
  note("fused forces", p.fused_forces(),
       p.fused_forces() ? fmt::format("{} in one launch (compute_forces_fused) on the steps "
                                      "without sums or profiling",
                                      fmt::join(fused_parts, " + "))
       : !fuse          ? "--separate-kernels"
                        : "fewer than two of joints, boundary edges and triangles' slots");
  // in the order the step launches them (Simulation::step), on profiled steps
  if (p.joints) p.step_kernels.push_back("compute_joint_forces");
  if (p.contact) p.step_kernels.push_back("compute_contact_forces");
  if (p.gas) p.step_kernels.insert(p.step_kernels.end(), {"update_chambers", "apply_gas_pressure"});
  if (p.boundary_loads) p.step_kernels.push_back("apply_boundary_loads");
  if (!p.discrete) p.step_kernels.push_back("compute_triangle_forces");
  p.step_kernels.push_back(p.discrete ? "update_discrete_triangles" : "integrate_nodes");
  if (p.fused_forces()) {
    const std::set<std::string> fused{"compute_joint_forces", "apply_boundary_loads",
                                      "compute_triangle_forces"};
    p.fused_step_kernels.push_back("compute_forces_fused");
    for (const auto& k : p.step_kernels)
      if (!fused.count(k)) p.fused_step_kernels.push_back(k);
  }
  return p;
}

std::string build_options(const FeaturePlan& plan, Precision precision, bool fp64) {
  const bool dbl = precision == Precision::double_;
  const char* real = dbl ? "double" : "float";
  const char* acc = fp64 ? "double" : "float";
  // Denormal floats take microcode assists on CPUs (waves start from exact zeros); flush them.
  // The argument names let the host set kernel arguments by name (Kernel::set).
  return fmt::format("-cl-std=CL1.2 -cl-kernel-arg-info -cl-denorms-are-zero -DREAL={0} "
                     "-DREAL2={0}2 -DREAL4={0}4 -DACC={1} "
                     "-DWITH_DAMPING={2} -DWITH_INITIAL_STRESS={3} -DWITH_PRESCRIBED_VELOCITY={4} "
                     "-DWITH_FRACTURE={5} -DWITH_COHESIVE={6} -DWITH_CONTACT={7} "
                     "-DWITH_FUSED_JOINTS={8} -DWITH_FUSED_EDGES={9} -DWITH_FUSED_TRIANGLES={10}",
                     real, acc, int(plan.damping), int(plan.initial_stress),
                     int(plan.prescribed_velocity), int(plan.fracture), int(plan.cohesive),
                     int(plan.contact), int(plan.fused_joints), int(plan.fused_edges),
                     int(plan.fused_triangles));
}

namespace {

using Clock = std::chrono::steady_clock;

// What a checkpoint of this run records, and a continuation must match (checkpoint.hpp).
RunIdentity run_identity(const Scene& scene, const RunSetup& setup, const Device& device) {
  RunIdentity id;
  id.version = program_version();
  const bool dbl = scene.run.precision == Precision::double_, fp64 = device.info().fp64;
  std::string kernels = build_options(setup.plan, scene.run.precision, fp64);
  for (const auto& file : embedded_kernel_files())
    kernels += "\n" + file + "\n" + kernel_source(file);
  id.kernels = digest(kernels);
  id.precision = dbl ? "double" : fp64 ? "float, energies in double" : "float";
  id.settings = identity_settings(scene);
  id.model = model_digest(setup.model);
  id.dt = setup.step.dt;
  id.device = device.info().describe();
  id.work_group = static_cast<int>(device.work_group_size());
  return id;
}

cl_program build_program(Device& device, const FeaturePlan& plan, Precision precision) {
  std::vector<std::string> files{"triangles.cl", "nodes.cl"};
  if (plan.joints) files.push_back("joints.cl");
  if (plan.contact) files.push_back("contact.cl");
  if (plan.gas) files.push_back("gas.cl");
  if (plan.discrete) files.push_back("discrete.cl");
  if (plan.overlap) files.push_back("overlap.cl");
  if (plan.fused_forces()) files.push_back("forces.cl");
  return device.build(files, build_options(plan, precision, device.info().fp64));
}

// One run on the device: the phases the plan chose (each owns its arrays and kernels, see
// host/README.md), stepped in SPEC 5's order and timed by phase.
template <class Real, class Acc> class Simulation {
public:
  using Real2 = std::array<Real, 2>;

  Simulation(const Scene& scene, const RunSetup& setup, Device& device, const OutputFolder& folder,
             bool quiet, RunIdentity identity)
      : identity_(std::move(identity)), scene_(scene), model_(setup.model), plan_(setup.plan),
        dt_(setup.step.dt), status_every_(scene.run.status_interval), setup_(setup),
        device_(device),
        program_(build_program(
            device, plan_, std::is_same_v<Real, double> ? Precision::double_ : Precision::single)),
        timer_(device), dm_(device, model_, plan_), elements_(program_, model_, plan_, dm_, dt_),
        progress_(scene.run.end_time, quiet), folder_(folder), out_dir_(folder.work()) {
    const int ring_rows = sample_ring_rows(scene, dt_);
    if (plan_.joints) joints_.emplace(device, program_, model_, plan_, dm_, dt_, ring_rows);
    if (plan_.contact) {
      contact_.emplace(device, program_, model_, dm_, joints_ ? joints_->flags : no_joint_flags_,
                       *setup.broad, setup.contact, dt_, ring_rows);
      rebuild_contacts(0);
    }
    if (plan_.gas) gas_.emplace(device, program_, scene, model_, dm_, dt_, ring_rows);
    if (plan_.boundary_loads) loads_.emplace(device, program_, model_, dm_, dt_, ring_rows);
    if (plan_.fused_forces())
      fused_.emplace(program_, model_, plan_, dm_, dt_, opt(joints_), opt(loads_));
    if (plan_.overlap) {
      overlap_.emplace(device, program_, model_, dm_, setup.contact.buffer, dt_, ring_rows);
      rebuild_overlap_pairs();
    }
    diagnostics_.emplace(device, program_, scene, model_, plan_, dm_, elements_,
                         SampledPhases<Real, Acc>{opt(joints_), opt(contact_), opt(gas_),
                                                  opt(loads_), opt(overlap_)},
                         dt_);
    snapshots_.emplace(device, program_, scene, model_, dm_, opt(joints_), out_dir_);
  }

  // Continues from checkpoint `file`, open as `h5` (header read and checked): its state replaces
  // the initial one, and run() starts at its step.
  void restore(const std::filesystem::path& file, const h5::File& h5,
               const CheckpointHeader& header);
  RunResult run();

  static constexpr const char* checkpoint_phase = "checkpoint";

private:
  bool step(long k, bool last);
  // Everything that determines the rest of the run, saved or restored (at a status read).
  void state(CheckpointIO& io);
  bool checkpoint_due(long next_step);
  void write_checkpoint(long next_step);
  bool read_status(long k, double t, bool last);
  void rebuild_contacts(int fractures);
  void refresh_gas(long k);
  void rebuild_overlap_pairs();
  void wait_for_device();
  void read_back(bool flags);
  const std::vector<std::array<double, 2>>& positions();
  const std::vector<int>& joint_flags();
  Real2 gravity_at(double t) const;
  template <class P> static P* opt(std::optional<P>& p) { return p ? &*p : nullptr; }

  const RunIdentity identity_;
  const Scene& scene_;
  const Model& model_;
  const FeaturePlan& plan_;
  const double dt_;
  const int status_every_;
  const RunSetup& setup_;
  Device& device_;
  cl_program program_;
  PhaseTimer timer_;
  DeviceModel<Real, Acc> dm_;
  ElementUpdate<Real, Acc> elements_;
  DeviceArray<int> no_joint_flags_; // contact's view of the joints in a mesh without any
  std::optional<JointPhase<Real, Acc>> joints_;
  std::optional<ContactPhase<Real, Acc>> contact_;
  std::optional<GasPhase<Real, Acc>> gas_;
  std::optional<BoundaryLoads<Real, Acc>> loads_;
  std::optional<FusedForces<Real, Acc>> fused_;
  std::optional<OverlapCheck<Real, Acc>> overlap_;
  std::optional<Diagnostics<Real, Acc>> diagnostics_;
  std::optional<Snapshots<Real, Acc>> snapshots_;
  Progress progress_;
  const OutputFolder& folder_;
  const std::filesystem::path out_dir_; // where the run writes: the folder's working folder
  std::vector<std::array<double, 2>> positions_; // what positions() returns
  Clock::time_point start_ = Clock::now();
  long last_status_step_ = 0;
  double last_status_time_ = 0;
  RunResult result_;
  // checkpoints: where this segment of the run starts, the wall time of earlier segments, and
  // what was written
  long first_step_ = 0;
  double wall_before_ = 0;
  std::filesystem::path restarted_from_;
  double next_checkpoint_ = 0;      // simulated time of the next one (output.checkpoint_interval)
  double last_checkpoint_wall_ = 0; // wall time of the last one (output.checkpoint_every_s)
  int sequence_ = 0, checkpoints_ = 0; // the last one's number, and how many this segment wrote
  double checkpoint_seconds_ = 0;
  std::uintmax_t checkpoint_bytes_ = 0; // the last one's size
};

// Step k (SPEC 5): the forces of state k in the order of the physics, its history sample, the
// leapfrog update to k+1, and every status_interval steps the status read. False: stop.
template <class Real, class Acc> bool Simulation<Real, Acc>::step(long k, bool last) {
  const double t = k * dt_;
  if (snapshots_->frame_due(t, dt_, last)) {
    const HostTime frame(timer_, Snapshots<Real, Acc>::phase);
    snapshots_->write_frame(t);
  }
  timer_.begin_step(k % status_every_ == 0);
  // at a history sample of state k the step's own kernels add their sums of it (sums_row)
  const bool sample = diagnostics_->sample_due(t, last);
  const int sums_row = sample ? diagnostics_->sums_row() : -1;
  // joints, edges and triangles' slots depend on nothing of each other's: one launch or three
  const bool fused = fused_ && fused_->takes(timer_, sums_row);
  if (fused) fused_->compute_forces(timer_, t);
  if (joints_ && !fused) joints_->compute_forces(timer_, sums_row);
  if (contact_) contact_->compute_forces(timer_);
  if (gas_) {
    if (gas_->refresh_due(k)) refresh_gas(k);
    gas_->apply(timer_, k, t);
  }
  if (loads_ && !fused) loads_->apply(timer_, t);
  if (!fused) elements_.compute_forces(timer_, sums_row);
  if (sample) diagnostics_->sample_before_update(timer_, t);
  elements_.update_nodes(timer_, gravity_at(t), t, sums_row);
  if (sample) diagnostics_->sample_after_update(timer_, gravity_at(t));
  if (k % status_every_ == 0 || last || diagnostics_->rows_full()) return read_status(k, t, last);
  return true;
}

// The status read: samples into the histories, the instability checks, the progress line and
// the contact list's rebuild when bodies moved or cracks opened.
template <class Real, class Acc>
bool Simulation<Real, Acc>::read_status(long k, double t, bool last) {
  result_.message = diagnostics_->read_and_check(timer_, k, t, gravity_at(t));
  const double now = std::chrono::duration<double>(Clock::now() - start_).count();
  if (k % status_every_ == 0) {
    if (k > 0 && k - last_status_step_ == status_every_)
      result_.interval_seconds.push_back(now - last_status_time_);
    last_status_step_ = k;
    last_status_time_ = now;
  }
  timer_.collect();
  progress_.update(t, k, now, diagnostics_->fractures(), diagnostics_->max_speed(),
                   last || !result_.message.empty());
  if (!result_.message.empty()) return false;
  if (contact_ && contact_->rebuild_due(diagnostics_->max_speed(), status_every_,
                                        diagnostics_->status_fractures()))
    rebuild_contacts(diagnostics_->status_fractures());
  if (overlap_ && overlap_->rebuild_due(diagnostics_->max_speed(), status_every_))
    rebuild_overlap_pairs();
  // Checkpoints and interrupts at the regular status reads: nothing is pending there.
  if (k % status_every_ != 0 || last) return true;
  const int signal = InterruptGuard::received();
  if (signal || checkpoint_due(k + 1)) write_checkpoint(k + 1);
  if (!signal) return true;
  result_.interrupted = true;
  result_.message = fmt::format(
      "interrupted by {} at step {} (t = {:.6g} s): the state is in {}; continue with fdemcl run "
      "{} --resume {}",
      InterruptGuard::name(signal), k + 1, (k + 1) * dt_, result_.checkpoint.string(),
      scene_.file.string(), folder_.target().string());
  return false;
}

// A checkpoint is due every output.checkpoint_interval of simulated time and every
// output.checkpoint_every_s of wall time, whichever comes first.
template <class Real, class Acc> bool Simulation<Real, Acc>::checkpoint_due(long next_step) {
  const auto& o = scene_.output;
  const double t = next_step * dt_;
  bool due = false;
  if (o.checkpoint_interval > 0 && t >= next_checkpoint_ - 1e-9 * dt_) {
    next_checkpoint_ = (std::floor(t / o.checkpoint_interval + 1e-9) + 1) * o.checkpoint_interval;
    due = true;
  }
  const double now = std::chrono::duration<double>(Clock::now() - start_).count();
  return due || (o.checkpoint_every_s > 0 && now - last_checkpoint_wall_ >= o.checkpoint_every_s);
}

template <class Real, class Acc> void Simulation<Real, Acc>::write_checkpoint(long next_step) {
  wait_for_device();
  const HostTime host(timer_, checkpoint_phase);
  const auto begin = Clock::now();
  snapshots_->finish(); // the frames so far on disk, before a checkpoint says they are
  CheckpointHeader header;
  header.identity = identity_;
  header.scene_file = scene_.file.string();
  header.step = next_step;
  header.time = next_step * dt_;
  header.sequence = ++sequence_;
  header.frames = snapshots_->frames();
  header.wall_seconds = wall_before_ + std::chrono::duration<double>(begin - start_).count();
  const WrittenCheckpoint written =
      fdemcl::write_checkpoint(out_dir_, header, [&](CheckpointIO& io) { state(io); });
  const auto end = Clock::now();
  result_.checkpoint = written.file;
  ++checkpoints_;
  checkpoint_bytes_ = written.bytes;
  checkpoint_seconds_ += std::chrono::duration<double>(end - begin).count();
  last_checkpoint_wall_ = std::chrono::duration<double>(end - start_).count();
}

template <class Real, class Acc> void Simulation<Real, Acc>::state(CheckpointIO& io) {
  CheckpointIO model = io.group("model");
  dm_.checkpoint(model);
  if (joints_) {
    CheckpointIO g = io.group("joints");
    joints_->checkpoint(g);
  }
  if (contact_) {
    CheckpointIO g = io.group("contact");
    contact_->checkpoint(g);
    if (io.loading())
      elements_.use_contact_forces(contact_->node_offset(), contact_->node_index(),
                                   contact_->force());
  }
  if (gas_) {
    CheckpointIO g = io.group("gas");
    gas_->checkpoint(g);
  }
  if (loads_) {
    CheckpointIO g = io.group("loads");
    loads_->checkpoint(g);
  }
  if (overlap_) {
    CheckpointIO g = io.group("overlap");
    overlap_->checkpoint(g);
  }
  CheckpointIO diagnostics = io.group("diagnostics");
  diagnostics_->checkpoint(diagnostics);
  CheckpointIO frames = io.group("frames");
  snapshots_->checkpoint(frames);
}

template <class Real, class Acc>
void Simulation<Real, Acc>::restore(const std::filesystem::path& file, const h5::File& h5,
                                    const CheckpointHeader& header) {
  CheckpointIO io = CheckpointIO::loading(h5);
  state(io);
  first_step_ = header.step;
  wall_before_ = header.wall_seconds;
  sequence_ = header.sequence;
  restarted_from_ = file;
  progress_.start_at(header.time, header.step);
  const double interval = scene_.output.checkpoint_interval;
  if (interval > 0) next_checkpoint_ = (std::floor(header.time / interval + 1e-9) + 1) * interval;
}

template <class Real, class Acc> RunResult Simulation<Real, Acc>::run() {
  const long n_steps = std::max(1L, static_cast<long>(std::ceil(scene_.run.end_time / dt_ - 1e-9)));
  result_.out_dir = out_dir_;
  result_.target_dir = folder_.target();
  if (first_step_ > n_steps)
    throw InputError(fmt::format("{}: the checkpoint is at step {}, beyond this run's last step {}",
                                 restarted_from_.string(), first_step_, n_steps));
  start_ = Clock::now();
  if (scene_.output.checkpoint_interval > 0 && first_step_ == 0)
    next_checkpoint_ = scene_.output.checkpoint_interval;
  // The last pass (k = n_steps) also updates once more, for the kinetic energy at end_time
  // (SPEC 5 energy).
  long k = first_step_;
  // from here to the outputs written, a first SIGINT or SIGTERM stops the steps at the next
  // status read; after the last step it is too late for that and the run completes
  const InterruptGuard interrupts;
  for (; k <= n_steps; ++k)
    if (!step(k, k == n_steps) || k == n_steps) break;
  device_.finish();
  snapshots_->finish();
  result_.completed = result_.message.empty();
  // an interrupted run stops after step k's update: its state is that of step k + 1
  result_.steps = result_.interrupted ? k + 1 : k;
  const double segment = std::chrono::duration<double>(Clock::now() - start_).count();
  result_.wall_seconds = wall_before_ + segment;
  result_.element_updates_per_second =
      segment > 0
          ? double(model_.n_triangles() + model_.joints.size()) * (k - first_step_) / segment
          : 0;

  RunReport report;
  report.scene = &scene_;
  report.model = &model_;
  report.step = &setup_.step;
  report.device = device_.info().describe();
  report.precision = std::is_same_v<Real, double> ? "double" : "float";
  report.device_memory_bytes = device_.allocated_bytes();
  report.result = &result_;
  report.energy_in = diagnostics_->energy_in();
  report.balance_error = diagnostics_->balance_error();
  if (std::abs(report.energy_in) > 0 &&
      std::abs(report.balance_error) > 0.05 * std::abs(report.energy_in))
    report.warnings.push_back("energy balance error above 5% of the energy put in");
  report.histories = &diagnostics_->histories();
  report.final_state = snapshots_->take();
  report.fractures = diagnostics_->fracture_summary();
  report.peak_speeds = diagnostics_->peak_speeds();
  report.kernel_seconds = timer_.kernel_seconds();
  double total = 0;
  for (const auto& [name, sec] : report.kernel_seconds)
    total += sec;
  const auto contact_seconds = report.kernel_seconds.find("compute_contact_forces");
  report.phase_seconds = timer_.phase_seconds(k);
  double broad_seconds = 0;
  for (const auto& p : report.phase_seconds)
    if (p.phase == ContactPhase<Real, Acc>::broad_phase) broad_seconds = p.host;
  report.contact =
      contact_ ? contact_->summary(contact_seconds != report.kernel_seconds.end() && total > 0
                                       ? contact_seconds->second / total
                                       : 0.0,
                                   broad_seconds)
               : Json{{"active", false}};
  report.overlap = diagnostics_->overlap_summary();
  // paths as they will be: a completed run's outputs move from the working folder into place
  const auto path_or_null = [&](const std::filesystem::path& p) {
    if (p.empty()) return Json(nullptr);
    return Json((result_.completed ? folder_.committed(p) : p).string());
  };
  report.checkpoint = {
      {"interval", scene_.output.checkpoint_interval},
      {"every_s", scene_.output.checkpoint_every_s},
      {"written", checkpoints_},
      {"seconds", checkpoint_seconds_},
      {"seconds_per_checkpoint", checkpoints_ > 0 ? checkpoint_seconds_ / checkpoints_ : 0.0},
      {"bytes", static_cast<std::int64_t>(checkpoint_bytes_)},
      {"last", path_or_null(result_.checkpoint)},
      {"continued_from", path_or_null(restarted_from_)},
      {"continued_at_step", static_cast<std::int64_t>(first_step_)}};
  report.warnings.insert(report.warnings.end(), setup_.warnings.begin(), setup_.warnings.end());
  if (diagnostics_->overlap_above_half())
    report.warnings.push_back(fmt::format(
        "a triangle was overlapped by another over {:.0f}% of its area at t = {:.6g} s (rock "
        "passing through rock): see overlap/largest_fraction in the histories",
        100 * report.overlap["largest_fraction"].template get<double>(),
        report.overlap["largest_fraction_time"].template get<double>()));
  result_.summary = write_run_outputs(out_dir_, report);
  return result_;
}

// Host work that reads device state first waits for the queued kernels; that wait is the
// device's time, so it is kept out of the host work's phase.
template <class Real, class Acc> void Simulation<Real, Acc>::wait_for_device() {
  const HostTime wait(timer_, PhaseTimer::wait_phase);
  device_.finish();
}

// The host work below reads u (and the joints' flags) back behind the queued kernels: the reads
// are enqueued first and share the one wait for the device, each blocking read being a round
// trip of its own (about 0.1 ms on a CPU device).
template <class Real, class Acc> void Simulation<Real, Acc>::read_back(bool flags) {
  dm_.u.enqueue_read();
  if (flags && joints_) joints_->flags.enqueue_read();
  wait_for_device();
}

// Current positions x = X + u from the last read_back, for the host's broad phase and chambers
// (into one buffer kept between calls, not a fresh one allocated and faulted in at every refresh
// and rebuild).
template <class Real, class Acc>
const std::vector<std::array<double, 2>>& Simulation<Real, Acc>::positions() {
  current_positions(model_, dm_.u.host(), positions_);
  return positions_;
}

// The joints' flags from the last read_back(true).
template <class Real, class Acc> const std::vector<int>& Simulation<Real, Acc>::joint_flags() {
  static const std::vector<int> none;
  return joints_ ? joints_->flags.host() : none;
}

template <class Real, class Acc> void Simulation<Real, Acc>::rebuild_contacts(int fractures) {
  read_back(true);
  const HostTime host(timer_, ContactPhase<Real, Acc>::broad_phase);
  contact_->rebuild(positions(), joint_flags(), fractures);
  elements_.use_contact_forces(contact_->node_offset(), contact_->node_index(), contact_->force());
}

template <class Real, class Acc> void Simulation<Real, Acc>::rebuild_overlap_pairs() {
  read_back(false);
  const HostTime host(timer_, OverlapCheck<Real, Acc>::phase);
  overlap_->rebuild(positions());
}

// Crack coalescence (SPEC 7): the chambers from positions and joint states pulled back, at
// step k; overlapped, those of the refresh before, and the next ones found while the device
// runs on (the phase's time is then the wait for them).
template <class Real, class Acc> void Simulation<Real, Acc>::refresh_gas(long k) {
  if (gas_->refresh_pending()) {
    gas_->finish_refresh(timer_);
  } else {
    read_back(true);
    const HostTime host(timer_, GasPhase<Real, Acc>::refresh_phase);
    gas_->refresh(k * dt_, positions(), joint_flags());
  }
  if (gas_->refresh_overlapped()) {
    const HostTime host(timer_, GasPhase<Real, Acc>::refresh_phase);
    gas_->start_refresh((k + gas_->refresh_interval()) * dt_, joints_ ? &joints_->flags : nullptr);
  }
}

template <class Real, class Acc>
typename Simulation<Real, Acc>::Real2 Simulation<Real, Acc>::gravity_at(double t) const {
  if (!plan_.gravity) return {0, 0};
  const auto& g = *model_.gravity;
  const double r = g.ramp > 0 ? std::min(1.0, t / g.ramp) : 1.0;
  return {Real(r * g.g[0]), Real(r * g.g[1])};
}

} // namespace

namespace {

// A half-sine load shorter than a step is sampled once at most, or not at all: the run would
// leave out the load it was set up for.
// A pulse resolved by fewer than this many steps is distorted by the step (issue 14).
constexpr double fewest_steps_per_pulse = 4;

// Load pulses the step resolves: shorter than dt is an error (the run would miss it), shorter
// than fewest_steps_per_pulse dt an error unless `force_dt`, and then a warning (returned).
std::vector<std::string> check_loads_resolved(const Scene& scene, double dt, bool force_dt) {
  std::vector<std::string> warnings;
  const auto check = [&](const std::string& key, const char* what, double lasts) {
    if (lasts < dt)
      input_error(scene.file, key,
                  fmt::format("the {} lasts {:.6g} s, less than the time step {:.6g} s: the run "
                              "would miss it; a longer pulse or a smaller run.dt",
                              what, lasts, dt));
    if (lasts >= fewest_steps_per_pulse * dt) return;
    const std::string text =
        fmt::format("the {} lasts {:.6g} s, {:.2g} time steps of {:.6g} s (fewer than {:.0f}): "
                    "the step distorts it",
                    what, lasts, lasts / dt, dt, fewest_steps_per_pulse);
    if (!force_dt)
      input_error(scene.file, key,
                  text + "; a longer pulse or a smaller run.dt (--force-dt runs it anyway)");
    warnings.push_back(key + ": " + text);
  };
  for (std::size_t i = 0; i < scene.boreholes.size(); ++i) {
    const Borehole& b = scene.boreholes[i];
    if (b.rise_time > 0)
      check(fmt::format("borehole.{}.rise_time", i), "pressure rise", b.rise_time);
    if (!b.gas) check(fmt::format("borehole.{}.decay_time", i), "pulse's decay", b.decay_time);
  }
  for (std::size_t i = 0; i < scene.boundaries.size(); ++i) {
    const Boundary& b = scene.boundaries[i];
    const History* wave = b.wave ? &b.wave->velocity : nullptr;
    const std::pair<const char*, const History*> loads[] = {
        {"vx", b.vx ? &*b.vx : nullptr},
        {"vy", b.vy ? &*b.vy : nullptr},
        {"tx", b.tx ? &*b.tx : nullptr},
        {"ty", b.ty ? &*b.ty : nullptr},
        {"pressure", b.pressure ? &*b.pressure : nullptr},
        {"wave", wave}};
    for (const auto& [key, h] : loads) {
      if (!h || h->shape != History::Shape::half_sine) continue;
      check(fmt::format("boundary.{}.{}", i, key), "half sine", 0.5 / h->frequency);
    }
  }
  return warnings;
}

} // namespace

std::unique_ptr<RunSetup> prepare_run(const Scene& scene, bool force_dt, bool fuse, bool quiet) {
  auto setup = std::make_unique<RunSetup>();
  setup->model = build_model(scene, quiet);
  const Model& model = setup->model;
  setup->plan = plan_features(scene, model, fuse);
  setup->contact = contact_parameters(scene, model);
  ContactStiffness contact;
  if (setup->plan.contact) {
    setup->broad.emplace(model, setup->contact.buffer);
    contact = contact_stiffness(model, setup->broad->triangles(), setup->contact.penalty);
  }
  setup->step = stable_step(model, scene.run.dt_safety, scene.run.dt, force_dt, scene.file, contact,
                            scene.run.stable_step);
  // A step count beyond this cannot finish (a year at 3e4 steps a second), and far beyond it
  // the count would overflow: such an end_time or dt is a mistake.
  setup->warnings = check_loads_resolved(scene, setup->step.dt, force_dt);
  constexpr double most_steps = 1e12;
  const double steps = scene.run.end_time / setup->step.dt;
  if (!(steps <= most_steps))
    input_error(scene.file, "run.end_time",
                fmt::format("end_time / dt = {:.6g} s / {:.6g} s = {:.3g} steps, more than a run "
                            "can take ({:.0e}): a shorter end_time or a larger dt",
                            scene.run.end_time, setup->step.dt, steps, most_steps));
  return setup;
}

RunResult run_scene(const Scene& scene, const RunOptions& options) {
  const auto setup = prepare_run(scene, options.force_dt, !options.separate_kernels, options.quiet);
  const Model& model = setup->model;
  const StableStep& step = setup->step;
  const DeviceInfo info = select_device(scene.run.device, scene.file.string() + ": run.device");
  if (scene.run.precision == Precision::double_ && !info.fp64)
    throw InputError(fmt::format("{}: run.precision: \"double\" needs cl_khr_fp64, which {} lacks: "
                                 "use --precision float",
                                 scene.file.string(), info.name));
  Device device(info);
  const auto out_dir = options.out_dir.empty() ? scene.output.dir : options.out_dir;
  RunIdentity identity = run_identity(scene, *setup, device);
  // A continuation is checked before the folder is touched: a refused one changes nothing.
  std::optional<CheckpointHeader> from;
  std::optional<h5::File> from_file; // open before the folder is set up, which may remove it
  std::optional<ContinuedFrom> continued;
  if (!options.restart.empty()) {
    from = read_checkpoint_header(options.restart);
    from_file.emplace(open_checkpoint(options.restart));
    for (const auto& warning : check_identity(options.restart, from->identity, identity))
      std::fprintf(stderr, "fdemcl: warning: %s\n", warning.c_str());
    continued = ContinuedFrom{options.restart, from->frames,
                              std::max(from->sequence, checkpoint_sequence(options.restart))};
  }
  const std::string out_what =
      options.out_dir.empty() ? scene.file.string() + ": output.dir" : std::string("--out");
  const OutputEstimate outputs = estimate_outputs(scene, model, step.dt);
  require_space(out_dir, out_what, outputs.bytes, outputs.parts);
  OutputFolder folder(out_dir, out_what, continued);
  if (!options.quiet)
    std::fprintf(stderr, "fdemcl: %s on %s, %s, %zu nodes, %zu triangles, dt = %.4g s (%s)\n",
                 scene.run.name.c_str(), info.describe().c_str(),
                 scene.run.precision == Precision::double_ ? "double" : "float", model.n_nodes(),
                 model.n_triangles(), step.dt, step.limit.c_str());
  if (from && !options.quiet)
    std::fprintf(stderr, "fdemcl: continuing from %s at step %ld (t = %.6g s)\n",
                 options.restart.c_str(), from->step, from->time);
  const auto run = [&](auto&& simulation) {
    if (from) simulation.restore(options.restart, *from_file, *from);
    RunResult r = simulation.run();
    if (r.completed) { // only a completed run's outputs replace what the folder held
      folder.commit();
      r.out_dir = folder.target();
      r.checkpoint = folder.committed(r.checkpoint);
    }
    return r;
  };
  // energies accumulate in double wherever the device has it (STYLE 10)
  if (scene.run.precision == Precision::double_)
    return run(Simulation<double, double>(scene, *setup, device, folder, options.quiet,
                                          std::move(identity)));
  if (info.fp64)
    return run(Simulation<float, double>(scene, *setup, device, folder, options.quiet,
                                         std::move(identity)));
  return run(
      Simulation<float, float>(scene, *setup, device, folder, options.quiet, std::move(identity)));
}

} // namespace fdemcl
