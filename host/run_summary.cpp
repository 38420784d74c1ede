#include "run_summary.hpp"

#include "rock_mass.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fdemcl {

namespace {

// Each step kernel's share of the step time, from the profiled steps.
Json kernel_shares(const std::map<std::string, double>& seconds) {
  double total = 0;
  for (const auto& [name, s] : seconds)
    total += s;
  Json o = Json::object();
  for (const auto& [name, s] : seconds)
    o[name] = total > 0 ? s / total : 0.0;
  return o;
}

// Each phase's share of the time all phases worked: its kernels' device time (scaled from the
// profiled steps) and its host work. The host's waits for the device are the device's time
// again, so they are left out of the shares (phase_seconds has them).
Json phase_shares(const std::vector<PhaseTimer::PhaseSeconds>& phases) {
  const auto counted = [](const PhaseTimer::PhaseSeconds& p) {
    return p.phase == PhaseTimer::wait_phase ? 0.0 : p.device + p.host;
  };
  double total = 0;
  for (const auto& p : phases)
    total += counted(p);
  Json o = Json::object();
  for (const auto& p : phases)
    if (p.phase != PhaseTimer::wait_phase) o[p.phase] = total > 0 ? counted(p) / total : 0.0;
  return o;
}

Json phase_seconds(const std::vector<PhaseTimer::PhaseSeconds>& phases) {
  Json o = Json::object();
  for (const auto& p : phases)
    o[p.phase] = {{"device", p.device}, {"host", p.host}};
  return o;
}

} // namespace

Json write_run_outputs(const std::filesystem::path& dir, const RunReport& r) {
  const Scene& scene = *r.scene;
  const Model& model = *r.model;
  const StableStep& step = *r.step;
  const RunResult& result = *r.result;
  const long steps = result.steps;
  // fragments of the final state (SPEC 8)
  write_fragments_csv(dir / "fragments.csv", r.final_state.fragments);
  FinalState state;
  state.time = steps * step.dt;
  state.x = r.final_state.x;
  state.v = r.final_state.v;
  state.triangles.assign(model.triangles.begin(), model.triangles.end());
  for (const auto& j : model.joints)
    state.joint_nodes.push_back(j.nodes);
  state.joint_flags = r.final_state.joint_flags;
  state.oversize = scene.output.oversize;
  write_final_state(dir, state);
  Json fragments = fragment_summary(fragment_stats(r.final_state.fragments, scene.output.oversize));
  // the blocks the pre-existing joints enclose, for the passing curve before the blast
  const auto blocks = insitu_blocks(model);
  write_fragments_csv(dir / "insitu_blocks.csv", blocks);
  Json insitu = fragment_summary(fragment_stats(blocks, scene.output.oversize));
  write_histories(dir, *r.histories,
                  {{"scene", scene.file.string()},
                   {"version", "0.1.0"},
                   {"device", r.device},
                   {"precision", r.precision},
                   {"dt", fmt::format("{:.17g}", step.dt)},
                   {"steps", fmt::format("{}", steps)},
                   {"wall_time", fmt::format("{:.6g}", result.wall_seconds)}});
  Json monitors = Json::object(); // monitor names are unique (scene.cpp checks)
  for (std::size_t m = 0; m < model.monitors.size(); ++m)
    monitors[model.monitors[m].name] = {
        {"point", fmt::format("({}, {})", model.monitors[m].point[0], model.monitors[m].point[1])},
        {"peak_particle_velocity", r.peak_speeds[m]}};
  Json summary = {
      {"scene", scene.file.string()},
      {"status", result.completed     ? "completed"
                 : result.interrupted ? "interrupted"
                                      : "unstable"},
      {"message", result.message},
      {"device", r.device},
      {"precision", r.precision},
      {"nodes", static_cast<std::int64_t>(model.n_nodes())},
      {"triangles", static_cast<std::int64_t>(model.n_triangles())},
      {"joints", static_cast<std::int64_t>(model.joints.size())},
      {"dt", step.dt},
      {"dt_critical", step.dt_critical},
      {"dt_limit", step.limit},
      {"steps", static_cast<std::int64_t>(steps)},
      {"simulated_time", steps * step.dt},
      {"wall_time", result.wall_seconds},
      {"steps_per_second", result.wall_seconds > 0 ? steps / result.wall_seconds : 0.0},
      {"element_updates_per_second", result.element_updates_per_second},
      {"fractures", r.fractures},
      {"energy_balance_error", r.balance_error},
      {"energy_balance_error_relative", r.balance_error / std::max(std::abs(r.energy_in), 1e-300)},
      {"monitors", monitors},
      {"kernel_time_share", kernel_shares(r.kernel_seconds)},
      {"phase_time_share", phase_shares(r.phase_seconds)},
      {"phase_seconds", phase_seconds(r.phase_seconds)},
      {"device_memory_bytes", static_cast<std::int64_t>(r.device_memory_bytes)},
      {"contact", r.contact},
      {"overlap", r.overlap},
      {"fragments", fragments},
      {"joint_sets", joint_set_summary(joint_set_stats(scene, model))},
      {"insitu_blocks", insitu},
      {"checkpoint", r.checkpoint},
      {"warnings", r.warnings}};
  write_summary(dir, summary);
  return summary;
}

} // namespace fdemcl
