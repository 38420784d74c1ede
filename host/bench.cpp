// `fdemcl bench` (DESIGN.md "Performance principles"): the scenes are in bench_scenes.hpp, the
// byte counts in bench_traffic.cpp; this file measures the device and runs the cases.
//
// A step's time is the median over the loop's status intervals (RunResult::interval_seconds, at
// least 10 of them) divided by the 50 steps of each, so it holds what a production run's loop
// holds apart from history sampling (the step kernels, the status reads and their reductions)
// while bursts of other work on a shared machine barely move it; the whole loop's mean is
// reported beside it.
//
// Each case runs in-process through load_scene + run_scene; the per-kernel split comes from the
// run's kernel_time_share (RunResult::summary, what summary.json holds: OpenCL profiling events
// of one step per status read) times the time per step, so each kernel also carries its share of
// the host's overhead.
#include "bench.hpp"

#include "atomic_file.hpp"
#include "bench_scenes.hpp"
#include "device.hpp"
#include "json.hpp"
#include "scene.hpp"
#include "solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <stdexcept>

namespace fdemcl {

namespace fs = std::filesystem;

std::vector<long> bench_sizes(long min, long max) {
  std::vector<long> out;
  for (int k = 0; k < 40; ++k) {
    const double t = std::pow(10.0, k / 2.0);
    if (t > 1.0001 * double(max)) break;
    if (t < 0.9999 * double(min)) continue;
    if (t > 1.0001e5 && k % 2) continue; // above 1e5: whole decades
    out.push_back(std::lround(t));
  }
  if (out.empty() || double(max) > 1.2 * double(out.back())) out.push_back(max);
  return out;
}

long bench_steps(long elements) {
  // about 1e8 updates, and at least 10 status intervals for the median
  const double target = 1e8;
  return std::clamp(std::lround(target / double(std::max(1L, elements))),
                    10L * bench_status_interval, 4000L);
}

namespace {

using step_kernel::contact_forces;
using step_kernel::discrete_update;
using step_kernel::integrate_nodes;
using step_kernel::joint_forces;
using step_kernel::triangle_forces;

// A fresh folder under the system's temporary folder, removed at the end unless kept.
struct TempDir {
  fs::path path;
  bool keep = false;
  TempDir(bool keep_it) : keep(keep_it) {
    std::string pattern = (fs::temp_directory_path() / "fdemcl-bench-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot make a temporary folder");
    path = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    if (!keep) fs::remove_all(path, ignored);
  }
};

// ---------------------------------------------------------------------------------------------
// Device measurements.

double event_seconds(cl_event e, cl_profiling_info from = CL_PROFILING_COMMAND_START,
                     cl_profiling_info to = CL_PROFILING_COMMAND_END) {
  check_cl(clWaitForEvents(1, &e), "clWaitForEvents");
  cl_ulong a = 0, b = 0;
  check_cl(clGetEventProfilingInfo(e, from, sizeof a, &a, nullptr), "clGetEventProfilingInfo");
  check_cl(clGetEventProfilingInfo(e, to, sizeof b, &b, nullptr), "clGetEventProfilingInfo");
  return 1e-9 * double(b - a);
}

cl_ulong event_start(cl_event e) {
  cl_ulong a = 0;
  check_cl(clGetEventProfilingInfo(e, CL_PROFILING_COMMAND_START, sizeof a, &a, nullptr),
           "clGetEventProfilingInfo");
  return a;
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Copy bandwidth, best of o.copy_repeats: the best of this and earlier measurements goes to
// r.copy_gbps (the roofline is what the device can reach; a shared machine's bandwidth varies
// over a run), this one's own figure is returned.
double measure_copy(Device& dev, Kernel& copy, const BenchOptions& o, BenchReport& r) {
  const DeviceInfo& info = dev.info();

  // copy: two float4 arrays much larger than the last-level cache
  cl_ulong cache = 0;
  clGetDeviceInfo(info.id, CL_DEVICE_GLOBAL_MEM_CACHE_SIZE, sizeof cache, &cache, nullptr);
  double bytes =
      o.copy_mib > 0 ? o.copy_mib * 1048576.0 : std::max(256.0 * 1048576.0, 4.0 * double(cache));
  bytes = std::min({bytes, double(info.max_allocation), double(info.global_memory) / 4});
  const std::size_t n = static_cast<std::size_t>(bytes / 16);
  r.copy_bytes = double(n) * 16;
  Buffer in = dev.buffer(n * 16), out = dev.buffer(n * 16);
  dev.fill_zero(in);
  dev.fill_zero(out);
  copy.args(static_cast<int>(n), in, out);
  dev.launch(copy, n); // first touch of the pages, JIT
  dev.finish();
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < std::max(1, o.copy_repeats); ++k) {
    cl_event e = nullptr;
    dev.launch(copy, n, &e);
    best = std::min(best, event_seconds(e));
    clReleaseEvent(e);
  }
  r.copy_repeats = std::max(1, o.copy_repeats);
  if (!(r.copy_seconds > 0) || best < r.copy_seconds) r.copy_seconds = best;
  r.copy_gbps = 2 * r.copy_bytes / r.copy_seconds / 1e9; // read + write
  return 2 * r.copy_bytes / best / 1e9;
}

// The copy bandwidth (before the cases) and the launch overhead.
void measure_device(Device& dev, Kernel& copy, Kernel& empty, const BenchOptions& o,
                    BenchReport& r) {
  r.copy_gbps_before = measure_copy(dev, copy, o, r);

  // launch overhead: an empty kernel of one work group
  const int count = std::max(10, o.launch_repeats);
  empty.args(0);
  for (int k = 0; k < 10; ++k)
    dev.launch(empty, 1);
  dev.finish();
  auto t0 = Clock::now();
  for (int k = 0; k < count; ++k)
    dev.launch(empty, 1);
  dev.finish();
  r.launch_wall = seconds_since(t0) / count;
  std::vector<cl_event> events(count);
  for (auto& e : events)
    dev.launch(empty, 1, &e);
  dev.finish();
  double busy = 0;
  for (auto e : events)
    busy += event_seconds(e);
  r.launch_event = busy / count;
  r.launch_interval =
      1e-9 * double(event_start(events.back()) - event_start(events.front())) / double(count - 1);
  for (auto e : events)
    clReleaseEvent(e);
  std::vector<double> trips;
  for (int k = 0; k < std::min(count, 200); ++k) {
    t0 = Clock::now();
    dev.launch(empty, 1);
    dev.finish();
    trips.push_back(seconds_since(t0));
  }
  std::nth_element(trips.begin(), trips.begin() + trips.size() / 2, trips.end());
  r.launch_round_trip = trips[trips.size() / 2];
  r.launch_repeats = count;
}

// ---------------------------------------------------------------------------------------------
// Cases.

struct Runner {
  const BenchOptions& o;
  const DeviceInfo& info;
  fs::path dir;
  int acc_bytes;

  // Runs one scene; its outputs are removed afterwards unless kept.
  RunResult run(const fs::path& scene_file, const std::string& precision, const fs::path& out) {
    const Scene scene = load_scene(scene_file, {"run.precision=" + toml_string(precision),
                                                "run.device=" + toml_string(o.device)});
    RunOptions ro;
    ro.out_dir = out;
    ro.quiet = true;
    ro.separate_kernels = o.separate_kernels;
    RunResult r = run_scene(scene, ro);
    std::error_code ignored;
    if (!o.keep) fs::remove_all(out, ignored);
    return r;
  }

  // The stable step of a kind, from its smallest mesh (the cells are the same at every size).
  double stable_dt(BenchKind kind, const BenchMesh& m) {
    const fs::path file = dir / fmt::format("{}_probe.toml", bench_kind_name(kind));
    write_text_atomically(file, bench_scene_text(kind, m, 0, 0));
    return prepare_run(load_scene(file), false)->step.dt;
  }

  BenchCase measure(BenchKind kind, long target, const BenchMesh& m, double dt, long steps,
                    const std::string& precision) {
    BenchCase c;
    c.kind = bench_kind_name(kind);
    c.precision = precision;
    c.target = target;
    c.dt = dt;
    const std::string name = fmt::format("{}_{}", bench_kind_name(kind), m.triangles);
    const fs::path file = dir / (name + ".toml");
    if (!fs::exists(file)) write_text_atomically(file, bench_scene_text(kind, m, dt, steps));
    const RunResult r = run(file, precision, dir / (name + "_" + precision));
    const Json& s = r.summary; // every run that returns has one
    c.status = r.completed ? "completed" : "unstable: " + r.message;
    c.triangles = s.at("triangles").get<long>();
    c.joints = s.at("joints").get<long>();
    c.nodes = s.at("nodes").get<long>();
    const Json& contact = s.at("contact");
    const bool contact_on = contact.at("active").get<bool>();
    c.contact_pairs = contact_on ? contact.at("candidate_pairs").get<long>() : 0;
    c.steps = r.steps;
    c.wall_seconds = r.wall_seconds;
    const double passes = double(r.steps + 1); // the last pass updates once more (solver.cpp)
    const double elements = double(c.triangles + c.joints);
    c.mean_seconds_per_step = r.wall_seconds / passes;
    c.seconds_per_step = c.mean_seconds_per_step;
    if (r.interval_seconds.size() >= 3) {
      std::vector<double> t = r.interval_seconds;
      std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
      c.intervals = static_cast<int>(t.size());
      c.seconds_per_step = t[t.size() / 2] / bench_status_interval;
    }
    const double per_pass = c.seconds_per_step;
    c.updates_per_second = per_pass > 0 ? elements / per_pass : 0;
    // the step phases' device seconds are their kernels' profiled time per step times the
    // steps; the overlap diagnostic runs at the two samples only and is left out
    double kernel_seconds = 0;
    for (const auto& [phase, seconds] : s.at("phase_seconds").items())
      if (phase != "overlap check") kernel_seconds += seconds.at("device").get<double>();
    c.kernel_seconds_per_step = kernel_seconds / double(std::max(1L, r.steps));
    c.overhead_seconds_per_step = std::max(0.0, per_pass - c.kernel_seconds_per_step);
    StepCounts counts;
    counts.triangles = c.triangles;
    counts.joints = c.joints;
    counts.nodes = c.nodes;
    const Json& shares = s.at("kernel_time_share");
    counts.discrete = shares.contains(discrete_update);
    // gathers; no loaded boundary edges, no gas
    counts.slots = (counts.discrete ? 0 : 3 * c.triangles) + 4 * c.joints;
    counts.contact_pairs = c.contact_pairs;
    counts.contact = contact_on;
    counts.fracture = kind == BenchKind::fractured;
    const int real_bytes = precision == "double" ? 8 : 4;
    const auto traffic = step_traffic(counts, real_bytes, acc_bytes);
    double bytes = 0;
    for (const auto& t : traffic)
      bytes += t.bytes;
    c.bytes_per_element_step = elements > 0 ? bytes / elements : 0;
    c.gbps = per_pass > 0 ? bytes / per_pass / 1e9 : 0;
    for (const auto& t : traffic) {
      BenchKernel k;
      k.name = t.kernel;
      k.share = shares.value(t.kernel, 0.0); // a kernel never profiled has no share
      k.seconds_per_step = k.share * per_pass;
      k.bytes_per_step = t.bytes;
      c.kernels.push_back(k);
    }
    return c;
  }
};

BenchKind parse_kind(const std::string& s) {
  for (BenchKind k : all_bench_kinds)
    if (s == bench_kind_name(k)) return k;
  throw InputError(fmt::format("--kinds: expected elastic, joints or fractured, got \"{}\"", s));
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S%z", std::localtime(&t));
  return buf;
}

} // namespace

BenchReport run_bench(const BenchOptions& o) {
  std::vector<BenchKind> kinds;
  for (const auto& k : o.kinds)
    kinds.push_back(parse_kind(k));
  if (kinds.empty()) kinds.assign(std::begin(all_bench_kinds), std::end(all_bench_kinds));
  std::vector<std::string> precisions = o.precisions;
  for (const auto& p : precisions)
    if (p != "float" && p != "double")
      throw InputError(fmt::format("--precision: expected float or double, got \"{}\"", p));
  if (precisions.empty()) precisions = {"float", "double"};
  std::vector<long> sizes =
      o.sizes.empty() ? bench_sizes(o.min_triangles, o.max_triangles) : o.sizes;
  std::sort(sizes.begin(), sizes.end());
  if (sizes.empty() || sizes.front() < 100)
    throw InputError("--max-triangles / --sizes: expected sizes of at least 100 triangles");

  const DeviceInfo info = select_device(o.device, "--device");
  Device dev(info);
  cl_program program = dev.build({"copy.cl"}, "-cl-std=CL1.2");
  Kernel copy(program, "bench_copy"), empty(program, "bench_empty");
  BenchReport report;
  report.device = info.describe();
  report.device_name = info.name;
  report.is_gpu = info.is_gpu;
  report.fp64 = info.fp64;
  auto say = [&](const std::string& line) {
    if (!o.quiet) std::fprintf(stderr, "bench: %s\n", line.c_str());
  };
  say("device " + report.device);
  measure_device(dev, copy, empty, o, report);
  say(fmt::format("copy bandwidth {:.4g} GB/s; empty launch {:.3g} us", report.copy_gbps,
                  1e6 * report.launch_wall));

  TempDir tmp(o.keep);
  if (o.keep) say("meshes, scenes and runs in " + tmp.path.string());
  write_bench_geometries(tmp.path);
  Runner runner{o, info, tmp.path, info.fp64 ? 8 : 4};

  for (BenchKind kind : kinds) {
    const BenchMesh smallest = bench_mesh(kind, sizes.front());
    const double dt = runner.stable_dt(kind, smallest);
    // warm-up: the first launch of each kernel compiles it on PoCL; 60 steps pass a status read
    for (const auto& p : precisions) {
      if (p == "double" && !info.fp64) continue;
      const fs::path file = tmp.path / fmt::format("{}_warmup.toml", bench_kind_name(kind));
      write_text_atomically(file, bench_scene_text(kind, smallest, dt, 60));
      runner.run(file, p, tmp.path / fmt::format("{}_warmup_{}", bench_kind_name(kind), p));
    }
    for (long target : sizes) {
      const BenchMesh m = bench_mesh(kind, target);
      const long steps = o.steps > 0 ? o.steps : bench_steps(m.triangles + m.joints);
      for (const auto& p : precisions) {
        if (p == "double" && !info.fp64) {
          BenchCase c;
          c.kind = bench_kind_name(kind);
          c.precision = p;
          c.target = target;
          c.triangles = m.triangles;
          c.joints = m.joints;
          c.status = "skipped: the device has no cl_khr_fp64";
          report.cases.push_back(c);
          continue;
        }
        const auto t0 = Clock::now();
        BenchCase c = runner.measure(kind, target, m, dt, steps, p);
        say(fmt::format("{:<9} {:<6} {:>8} triangles {:>8} joints {:>5} steps: {:.3g} updates/s, "
                        "{:.3g} GB/s ({:.1f} s with set-up)",
                        c.kind, c.precision, c.triangles, c.joints, c.steps, c.updates_per_second,
                        c.gbps, seconds_since(t0)));
        report.cases.push_back(std::move(c));
      }
    }
  }
  report.copy_gbps_after = measure_copy(dev, copy, o, report);
  say(fmt::format("copy bandwidth {:.4g} GB/s after the cases", report.copy_gbps_after));
  for (auto& c : report.cases)
    c.copy_fraction = report.copy_gbps > 0 ? c.gbps / report.copy_gbps : 0;
  return report;
}

std::string bench_table(const BenchReport& r) {
  std::string s = fmt::format("fdemcl bench on {}\n", r.device);
  s += fmt::format("copy bandwidth: {:.4g} GB/s (read + write of {:.0f} MiB float4 arrays, best "
                   "of {} by events; {:.4g} before the cases, {:.4g} after)\n",
                   r.copy_gbps, r.copy_bytes / 1048576.0, r.copy_repeats, r.copy_gbps_before,
                   r.copy_gbps_after);
  s += fmt::format("launch overhead (empty kernel, {} launches): {:.3g} us back to back (wall), "
                   "{:.3g} us device time (events), {:.3g} us start to start, {:.3g} us launch + "
                   "finish\n\n",
                   r.launch_repeats, 1e6 * r.launch_wall, 1e6 * r.launch_event,
                   1e6 * r.launch_interval, 1e6 * r.launch_round_trip);
  s += fmt::format("{:<9} {:<6} {:>8} {:>8} {:>8} {:>7} {:>5} {:>7} {:>8} {:>6} {:>7} {:>6} "
                   "{:>8} {:>8} | {:>8} {:>8} {:>8} {:>8} {:>9}\n",
                   "kind", "prec", "triangles", "joints", "nodes", "pairs", "steps", "wall s",
                   "Mupd/s", "B/upd", "GB/s", "copy%", "kernels", "overhead", "triangle", "joint",
                   "contact", "nodes", "tri+nodes");
  for (const auto& c : r.cases) {
    if (c.status.rfind("completed", 0) != 0) {
      s += fmt::format("{:<9} {:<6} {:>8} {:>8}  {}\n", c.kind, c.precision, c.triangles, c.joints,
                       c.status);
      continue;
    }
    auto kernel_us = [&](const char* name) {
      for (const auto& k : c.kernels)
        if (k.name == name) return fmt::format("{:8.1f}", 1e6 * k.seconds_per_step);
      return fmt::format("{:>8}", "-");
    };
    s += fmt::format("{:<9} {:<6} {:>8} {:>8} {:>8} {:>7} {:>5} {:>7.3f} {:>8.2f} {:>6.1f} "
                     "{:>7.2f} {:>5.0f}% {:>8.1f} {:>8.1f} | {} {} {} {} {:>9}\n",
                     c.kind, c.precision, c.triangles, c.joints, c.nodes, c.contact_pairs, c.steps,
                     c.wall_seconds, 1e-6 * c.updates_per_second, c.bytes_per_element_step, c.gbps,
                     100 * c.copy_fraction, 1e6 * c.kernel_seconds_per_step,
                     1e6 * c.overhead_seconds_per_step, kernel_us(triangle_forces),
                     kernel_us(joint_forces), kernel_us(contact_forces), kernel_us(integrate_nodes),
                     kernel_us(discrete_update));
  }
  s += "(wall s: the whole step loop; Mupd/s, GB/s and the kernel columns from the median time per "
       "step over the status intervals; kernels: us per step of the step kernels' own time "
       "(profiling events), overhead: the rest of the time per step (launches, gaps between "
       "kernels, host work); kernel columns: us per step, the profiled share of each "
       "step kernel times the time per step; tri+nodes: update_discrete_triangles, which "
       "replaces the triangle and node kernels on a fully discrete mesh; B/upd: bytes a step moves "
       "per triangle or joint, "
       "from the kernels' arguments)\n";
  return s;
}

std::string bench_json(const BenchReport& r) {
  Json root;
  root["fdemcl_bench"] = 1;
  root["date"] = now_text();
  root["device"] = {
      {"name", r.device_name}, {"description", r.device}, {"gpu", r.is_gpu}, {"fp64", r.fp64}};
  root["copy"] = {{"gbps", r.copy_gbps},
                  {"bytes_per_array", r.copy_bytes},
                  {"best_seconds", r.copy_seconds},
                  {"repeats", r.copy_repeats},
                  {"gbps_before_cases", r.copy_gbps_before},
                  {"gbps_after_cases", r.copy_gbps_after},
                  {"method", "out[i] = in[i] over float4 arrays, (read + write bytes) / best event "
                             "time"}};
  root["launch_overhead"] = {
      {"launches", r.launch_repeats},
      {"wall_seconds", r.launch_wall},
      {"event_seconds", r.launch_event},
      {"event_start_interval_seconds", r.launch_interval},
      {"round_trip_seconds", r.launch_round_trip},
      {"method", "empty kernel of one work group: wall clock of back-to-back launches / count; "
                 "mean event END - START; mean START to next START; median of launch + clFinish"}};
  Json model = Json::object();
  for (const auto& [label, real] : {std::pair{"double", 8}, {"float", 4}}) {
    Json terms = Json::array();
    for (const auto& t : traffic_per_item(real, r.fp64 ? 8 : 4))
      terms.push_back({{"kernel", t.kernel}, {"per", t.per}, {"bytes", t.bytes}});
    model[label] = std::move(terms);
  }
  root["bytes_per_item"] = std::move(model);
  Json cases = Json::array();
  for (const auto& c : r.cases) {
    Json kernels = Json::object();
    for (const auto& k : c.kernels)
      kernels[k.name] = {
          {"share", k.share},
          {"seconds_per_step", k.seconds_per_step},
          {"bytes_per_step", k.bytes_per_step},
          {"gbps", k.seconds_per_step > 0 ? k.bytes_per_step / k.seconds_per_step / 1e9 : 0.0}};
    cases.push_back({{"kind", c.kind},
                     {"precision", c.precision},
                     {"status", c.status},
                     {"target_triangles", c.target},
                     {"triangles", c.triangles},
                     {"joints", c.joints},
                     {"nodes", c.nodes},
                     {"contact_pairs", c.contact_pairs},
                     {"steps", c.steps},
                     {"dt", c.dt},
                     {"wall_seconds", c.wall_seconds},
                     {"seconds_per_step", c.seconds_per_step},
                     {"status_intervals", c.intervals},
                     {"mean_seconds_per_step", c.mean_seconds_per_step},
                     {"element_updates_per_second", c.updates_per_second},
                     {"bytes_per_element_step", c.bytes_per_element_step},
                     {"gbps", c.gbps},
                     {"copy_fraction", c.copy_fraction},
                     {"kernel_seconds_per_step", c.kernel_seconds_per_step},
                     {"overhead_seconds_per_step", c.overhead_seconds_per_step},
                     {"kernels", kernels}});
  }
  root["cases"] = std::move(cases);
  return json_text(root) + "\n";
}

int bench_command(const BenchOptions& options) {
  const BenchReport report = run_bench(options);
  std::fputs(bench_table(report).c_str(), stdout);
  std::fflush(stdout);
  if (!options.json.empty()) {
    write_text_atomically(options.json, bench_json(report));
    if (!options.quiet) std::fprintf(stderr, "bench: results in %s\n", options.json.c_str());
  }
  for (const auto& c : report.cases)
    if (c.status.rfind("unstable", 0) == 0) return 1;
  return 0;
}

} // namespace fdemcl
