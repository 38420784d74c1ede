// The fdemcl command: run, info, fragments, bench (docs/outputs.md). Turns exceptions into exit
// codes: 0 success, 1 run failure (instability, device error), 2 bad input.
#include "bench.hpp"
#include "checkpoint.hpp"
#include "device.hpp"
#include "fragments.hpp"
#include "joint_preload.hpp"
#include "joint_set_mesh.hpp"
#include "kernels/fdem_shared.h"
#include "mesh.hpp"
#include "model.hpp"
#include "output.hpp"
#include "output_estimate.hpp"
#include "rock_mass.hpp"
#include "scene.hpp"
#include "solver.hpp"
#include "stable_step.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>

namespace {

using namespace fdemcl;

void print_devices() {
  std::printf("OpenCL devices:\n");
  for (const auto& d : list_devices())
    std::printf("  %d: %s [%s]\n", d.index, d.describe().c_str(), d.version.c_str());
}

// The device buffers of the static model (contact pairs and rings come on top): per node u, v,
// v_prev, 1/m, fix, gather offset, reaction work; per triangle nodes, F0^-1, area, Lame, three
// slots and their indices; per joint nodes, reference, model, flags, state, work, four slots and
// indices; per gas face nodes, reference, chamber, work, two slots and indices; per boundary
// edge its record, energies, two slots and indices.
std::size_t model_bytes(const Model& m, Precision p) {
  const std::size_t r = p == Precision::double_ ? 8 : 4, acc = 8;
  const std::size_t per_node = 6 * r + r + 4 + 4 + acc;
  const std::size_t per_triangle = 16 + 4 * r + r + 2 * r + 3 * (2 * r + 4);
  const std::size_t per_joint = 16 + 2 * r + 4 + 4 + 4 * r + acc + 4 * (2 * r + 4);
  const std::size_t per_gas_face = 8 + 2 * r + 4 + acc + 2 * (2 * r + 4);
  const std::size_t per_edge =
      4 * EDGE_INTS + r * EDGE_REALS + acc * EDGE_ENERGIES + 2 * (2 * r + 4);
  return m.n_nodes() * per_node + m.n_triangles() * per_triangle + m.joints.size() * per_joint +
         m.gas_faces.size() * per_gas_face + m.edges.size() * per_edge;
}

// The joint sets as meshed and the in-situ blocks the pre-existing joints enclose (issue 13).
// The thinnest triangle: its height sets the stable step of the whole model (docs/physics.md);
// tools/mesh_quality.py lists more of them from a run's first frame.
void print_thinnest_triangle(const Model& model) {
  double thinnest = std::numeric_limits<double>::infinity(), longest = 0;
  std::array<double, 2> where{};
  for (const auto& t : model.triangles) {
    const auto &a = model.X[t[0]], &b = model.X[t[1]], &c = model.X[t[2]];
    const double h = smallest_altitude(a, b, c);
    if (h >= thinnest) continue;
    thinnest = h;
    longest = std::max({std::hypot(b[0] - a[0], b[1] - a[1]), std::hypot(c[0] - b[0], c[1] - b[1]),
                        std::hypot(a[0] - c[0], a[1] - c[1])});
    where = {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3};
  }
  std::printf("  thinnest triangle: %.4g m high, %.2f of its longest side, at (%g, %g)\n", thinnest,
              thinnest / longest, where[0], where[1]);
}

void print_rock_mass(const Scene& scene, const Model& model) {
  for (const JointSetStats& s : joint_set_stats(scene, model)) {
    std::printf("  joint set %d (%s): %d joints, %d elements, length %.6g m over %.6g m2, "
                "P21 = %.4g m/m2, mean orientation %.4g deg, ",
                s.set, joint_set_curve(s.set).c_str(), s.joints, s.elements, s.length, s.area,
                s.p21, s.orientation);
    if (s.spacing_samples > 0)
      std::printf("mean spacing %.4g m (%d spacings on %d scanlines normal to it)\n", s.spacing,
                  s.spacing_samples, s.scanlines);
    else
      std::printf("spacing not measured (no scanline of %d crosses two joints)\n", s.scanlines);
  }
  const bool jointed = std::any_of(model.joints.begin(), model.joints.end(),
                                   [](const Joint4& j) { return j.pre_existing; });
  if (!jointed) return;
  const FragmentStats b = fragment_stats(insitu_blocks(model), scene.output.oversize);
  std::printf("  in-situ blocks (enclosed by the [[joint]] and [[joint_set]] joints): %d; X50 = "
              "%.4g m, X80 = %.4g m, largest %.4g m, %.1f%% of the area above %.4g m\n",
              b.count, b.x50, b.x80, b.largest, 100 * b.oversize_fraction, b.oversize);
}

int info(const std::string& scene_file, const std::vector<std::string>& overrides,
         const std::vector<std::string>& removals) {
  print_devices();
  if (scene_file.empty()) return 0;
  const Scene scene = load_scene(scene_file, overrides, removals);
  const auto setup = prepare_run(scene, true);
  const Model& model = setup->model;
  const StableStep& step = setup->step;
  const FeaturePlan& plan = setup->plan;
  const DeviceInfo device = select_device(scene.run.device, scene.file.string() + ": run.device");
  std::printf("\nscene %s (%s)\n", scene.file.c_str(), scene.run.name.c_str());
  std::printf("  mesh: %zu nodes, %zu triangles, %zu materials, %zu boundary load edges\n",
              model.n_nodes(), model.n_triangles(), model.materials.size(), model.edges.size());
  for (const auto& m : model.materials) {
    std::printf("  material: rho = %g kg/m3, E = %g Pa, nu = %g, Cp = %.6g m/s, Cs = %.6g m/s\n",
                m.density, m.young, m.poisson, m.cp, m.cs);
    if (m.viscosity > 0) // P waves in a Kelvin-Voigt solid: 1 / Q = eta omega / M
      std::printf("    viscosity %g Pa s: P-wave quality factor Q = %.3g at 100 Hz, %.3g at 1 kHz, "
                  "%.3g at 10 kHz\n",
                  m.viscosity, p_wave_quality(m, 100.0), p_wave_quality(m, 1e3),
                  p_wave_quality(m, 1e4));
  }
  std::printf(
      "  joints: %zu elements, %zu models%s\n", model.joints.size(), model.joint_models.size(),
      model.joints.empty() ? "" : (model.joints_can_break() ? ", can break" : ", cannot break"));
  for (const auto& jm : model.joint_models) {
    const auto& v = jm.values;
    if (jm.model == FractureModel::cohesive)
      std::printf(
          "    cohesive: p = %g Pa, ft = %g Pa, c = %g Pa, tan(phi) = %g, GI = %g, GII = %g\n",
          v[0], v[1], v[2], v[3], v[4], v[5]);
    else {
      std::printf("    linear: kn = %g Pa/m, ks = %g Pa/m, ft = %g Pa, c = %g Pa, tan(phi) = %g, "
                  "tan(phi_r) = %g\n",
                  v[0], v[1], v[2], v[3], v[4], v[5]);
      if (v[LINEAR_MAX_CLOSURE] > 0)
        std::printf("      closure: hyperbolic (Bandis-Barton), max_closure = %g m, linear beyond "
                    "the tangent 10 E / h0 = %g Pa / h0\n",
                    v[LINEAR_MAX_CLOSURE], v[LINEAR_CLOSURE_MODULUS]);
      else if (v[LINEAR_MAX_CLOSURE_STRAIN] > 0)
        std::printf("      closure: hyperbolic (Bandis-Barton), max_closure = %g h0 (the joint's "
                    "length), linear beyond the tangent 10 E / h0 = %g Pa / h0\n",
                    v[LINEAR_MAX_CLOSURE_STRAIN], v[LINEAR_CLOSURE_MODULUS]);
      else
        std::printf("      closure: linear (kn in compression, unbounded)\n");
    }
  }
  for (const auto& line : fracture_region_notes(scene, model))
    std::printf("  %s\n", line.c_str());
  for (const auto& line : joint_preload_notes(model))
    std::printf("  %s\n", line.c_str());
  print_rock_mass(scene, model);
  for (std::size_t i = 0; i < model.holes.size(); ++i)
    std::printf(
        "  borehole %zu: P0 = %.4g Pa (%s), %zu wall edges, %s\n", i, model.holes[i].peak_pressure,
        scene.boreholes[i].explosive ? "from the explosive" : "given", model.holes[i].edges.size(),
        !scene.boreholes[i].gas            ? "stress wave only (pulse on the wall)"
        : scene.boreholes[i].gas_in_cracks ? "detonation gas in the cracks it reaches"
                                           : "detonation gas in the hole alone (enters no crack)");
  print_thinnest_triangle(model);
  std::printf("  stable dt: %.6g s (stable step %.6g s x safety %g), set by %s\n", step.dt,
              step.dt_critical, scene.run.dt_safety, step.limit.c_str());
  for (const auto& warning : setup->warnings)
    std::printf("  WARNING: %s (run needs --force-dt)\n", warning.c_str());
  if (scene.run.dt)
    std::printf("  user dt: %.6g s%s\n", *scene.run.dt,
                *scene.run.dt > step.dt_critical ? " (ABOVE the stable step: needs --force-dt)"
                                                 : "");
  std::printf("  steps to %.6g s: %.0f\n", scene.run.end_time,
              std::ceil(scene.run.end_time / step.dt));
  std::printf("  features:\n");
  for (const auto& [what, why] : plan.notes)
    std::printf("    %-20s %s\n", what.c_str(), why.c_str());
  if (plan.contact)
    std::printf("  contact: %zu candidate triangles, penalty %g Pa, tangential %g Pa, friction %g, "
                "buffer %g m\n",
                setup->broad->n_candidate_triangles(), setup->contact.penalty,
                setup->contact.tangential_penalty, setup->contact.friction, setup->contact.buffer);
  const auto in_order = [](const std::vector<std::string>& kernels) {
    std::string s;
    for (const auto& k : kernels)
      s += (s.empty() ? "" : " -> ") + k;
    return s;
  };
  std::printf("  kernels per step: %s\n", in_order(plan.step_kernels).c_str());
  if (!plan.fused_step_kernels.empty())
    std::printf("  kernels per step without sums or profiling: %s\n",
                in_order(plan.fused_step_kernels).c_str());
  std::printf("  device: %s\n", device.describe().c_str());
  std::printf("  build options: %s\n",
              build_options(plan, scene.run.precision, device.fp64).c_str());
  std::printf("  device memory: about %.1f MiB for the model's arrays; the contact and overlap "
              "pair lists and the sampling rings, sized as the run starts, come on top "
              "(summary.json's device_memory_bytes: what a run allocated)\n",
              static_cast<double>(model_bytes(model, scene.run.precision)) / (1 << 20));
  const OutputEstimate outputs = estimate_outputs(scene, model, step.dt);
  std::printf("  outputs: about %s (%s)\n", describe_bytes(double(outputs.bytes)).c_str(),
              outputs.parts.c_str());
  return 0;
}

// Fragments of a finished run from its state.h5 (SPEC 8): rewrites fragments.csv, prints the
// passing-curve figures.
int fragments(const std::filesystem::path& dir, std::optional<double> oversize) {
  FinalState state;
  try {
    state = read_final_state(dir);
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
  std::vector<bool> intact;
  for (int flags : state.joint_flags)
    intact.push_back(!(flags & JOINT_BROKEN));
  const auto found = find_fragments(state.x, state.v, state.triangles, state.joint_nodes, intact);
  write_fragments_csv(dir / "fragments.csv", found);
  const FragmentStats s = fragment_stats(found, oversize.value_or(state.oversize));
  std::printf("%s at t = %.6g s: %d fragments; X50 = %.4g m, X80 = %.4g m, largest %.4g m, "
              "%.1f%% of the area above %.4g m\n(written to %s)\n",
              dir.c_str(), state.time, s.count, s.x50, s.x80, s.largest, 100 * s.oversize_fraction,
              s.oversize, (dir / "fragments.csv").c_str());
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"fdemcl: 2D combined finite-discrete element blasting solver on OpenCL"};
  app.require_subcommand(1);

  std::string scene_file, out_dir, device, precision, restart, resume;
  std::vector<std::string> overrides, removals;
  bool quiet = false, force_dt = false, separate_kernels = false;

  auto* run = app.add_subcommand("run", "run a scene");
  run->add_option("scene", scene_file, "scene file (.toml)")->required();
  run->add_option("--out", out_dir, "output folder (default: the scene's output.dir)");
  run->add_option("--device", device, "auto | cpu | gpu | index | part of a name");
  run->add_option("--precision", precision, "float | double")
      ->check(CLI::IsMember({"float", "double"}));
  run->add_option("--set", overrides, "override a scene key: dotted.key=value (repeatable)");
  run->add_option("--unset", removals,
                  "remove a scene key or array item, after the --set: joint_set.1 (repeatable)");
  run->add_flag("--force-dt", force_dt,
                "accept a dt above the stable step, and load pulses of fewer than 4 steps");
  run->add_flag("--quiet", quiet, "no progress output");
  run->add_flag("--separate-kernels", separate_kernels,
                "every kernel on its own: no fused update of a fully discrete mesh, no fused "
                "force kernel (same results; to compare)");
  run->add_option("--restart", restart, "continue from this checkpoint file");
  run->add_option("--resume", resume,
                  "continue the run of this output folder from its newest checkpoint");

  auto* inf = app.add_subcommand("info", "list devices; for a scene: mesh, features, stable dt");
  inf->add_option("scene", scene_file, "scene file (.toml)");
  inf->add_option("--set", overrides, "override a scene key: dotted.key=value (repeatable)");
  inf->add_option("--unset", removals,
                  "remove a scene key or array item, after the --set: joint_set.1 (repeatable)");

  std::string run_dir;
  std::optional<double> oversize;
  auto* frag = app.add_subcommand("fragments", "fragments of a finished run (from DIR/state.h5)");
  frag->add_option("dir", run_dir, "the run's output folder")->required();
  frag->add_option("--oversize", oversize, "oversize threshold (m); default: the scene's");

  BenchOptions bench_options;
  auto* bench = app.add_subcommand("bench", "standard benchmark: element updates/s and memory "
                                            "bandwidth against a copy kernel, growing meshes");
  bench->add_option("--device", bench_options.device, "auto | cpu | gpu | index | part of a name");
  bench->add_option("--max-triangles", bench_options.max_triangles, "largest mesh (default 1e5)")
      ->check(CLI::Range(1000L, 10000000L));
  bench->add_option("--min-triangles", bench_options.min_triangles, "smallest mesh (default 1e3)")
      ->check(CLI::Range(1000L, 10000000L));
  bench->add_option("--kinds", bench_options.kinds, "elastic,joints,fractured (default all)")
      ->delimiter(',');
  bench->add_option("--precision", bench_options.precisions, "float,double (default both)")
      ->delimiter(',');
  bench->add_option("--steps", bench_options.steps,
                    "steps per case (default ~1e8 updates, at least 500)");
  bench->add_option("--json", bench_options.json, "results (default results/bench/bench.json)");
  bench->add_flag("--keep", bench_options.keep, "keep the generated meshes, scenes and runs");
  bench->add_flag("--separate-kernels", bench_options.separate_kernels,
                  "as run --separate-kernels");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*inf) return info(scene_file, overrides, removals);
    if (*frag) return fragments(run_dir, oversize);
    if (*bench) return bench_command(bench_options);
    if (!device.empty()) overrides.push_back("run.device=\"" + device + "\"");
    if (!precision.empty()) overrides.push_back("run.precision=\"" + precision + "\"");
    RunOptions options;
    options.out_dir = out_dir;
    if (!restart.empty() && !resume.empty())
      throw InputError("--restart and --resume: give one (--resume DIR takes DIR's newest "
                       "checkpoint)");
    if (!resume.empty()) {
      std::error_code error;
      if (!out_dir.empty() && !std::filesystem::equivalent(out_dir, resume, error))
        throw InputError(fmt::format("--out \"{}\" with --resume \"{}\": the run continues in "
                                     "the folder it resumes; leave --out out, or use --restart "
                                     "FILE to continue into another folder",
                                     out_dir, resume));
      options.out_dir = resume;
      options.restart = newest_checkpoint(resume);
    }
    if (!restart.empty()) options.restart = restart;
    const Scene scene = load_scene(scene_file, overrides, removals);
    options.quiet = quiet;
    options.force_dt = force_dt;
    options.separate_kernels = separate_kernels;
    const RunResult r = run_scene(scene, options);
    // a run that does not complete leaves its outputs in the working folder, and the output
    // folder as the last completed run left it
    const auto so_far = [&] {
      return fmt::format("  results so far are in {} ({} keeps the last completed run's)",
                         r.out_dir.string(), r.target_dir.string());
    };
    if (r.interrupted) {
      std::fprintf(stderr, "fdemcl: run %s\n%s\n", r.message.c_str(), so_far().c_str());
      return 1;
    }
    if (!r.completed) {
      std::fprintf(stderr, "fdemcl: run stopped: %s\n%s\n", r.message.c_str(), so_far().c_str());
      return 1;
    }
    if (!quiet)
      std::fprintf(stderr,
                   "fdemcl: done, %ld steps in %.3g s (%.3g element updates/s); results in %s\n",
                   r.steps, r.wall_seconds, r.element_updates_per_second, r.out_dir.c_str());
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "fdemcl: error: %s\n", e.what());
    return 2;
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "fdemcl: device error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fdemcl: error: %s\n", e.what());
    return 1;
  }
}
