// `fdemcl bench`, the standard benchmark (DESIGN.md "Performance principles": measure, don't
// guess). Three generated scenes (bench_scenes.hpp: elastic continuum; joints on every edge;
// fractured blocks in contact) in float and double for growing mesh sizes, each run through the
// real solver for a fixed number of steps. Reports element updates per second, the global memory
// traffic of a step counted from the kernels' arguments (bench_traffic.hpp), the bandwidth that
// traffic achieves, and the device's own copy bandwidth and launch overhead measured in the same
// run.
#pragma once

#include "bench_traffic.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace fdemcl {

struct BenchOptions {
  std::string device = "auto"; // as `run --device`
  long min_triangles = 1000, max_triangles = 100000;
  std::vector<long> sizes;             // target triangle counts; empty: bench_sizes(min, max)
  std::vector<std::string> kinds;      // elastic, joints, fractured; empty: all three
  std::vector<std::string> precisions; // float, double; empty: both
  long steps = 0;                      // steps per case; 0: bench_steps(elements)
  std::filesystem::path json = "results/bench/bench.json";
  // size of each copy array; 0: 4 x the device's cache, at least 256 MiB; at most one
  // allocation and a quarter of the device's memory
  double copy_mib = 0;
  int copy_repeats = 5, launch_repeats = 1000;
  bool keep = false;             // keep the temporary folder (meshes, scenes, run outputs)
  bool separate_kernels = false; // as `run --separate-kernels`
  bool quiet = false;            // no progress lines on stderr
};

// Target sizes: half decades from `min` (1000, 3162, 10000, ...) up to 1e5, whole decades
// above, and `max` itself when it lies well past the last of them.
std::vector<long> bench_sizes(long min, long max);

// Default steps of a case with this many triangles + joints: about 1e8 element updates, at
// least 500 (10 status intervals of 50 steps, for the median time per step) and at most 4000.
long bench_steps(long elements);

struct BenchKernel {
  std::string name;
  double share = 0;            // of the profiled step-kernel time (kernel_time_share)
  double seconds_per_step = 0; // share x the case's seconds_per_step
  double bytes_per_step = 0;   // from step_traffic
};

struct BenchCase {
  std::string kind, precision;
  std::string status; // "completed", "unstable: ...", "skipped: ..."
  long target = 0, triangles = 0, joints = 0, nodes = 0, contact_pairs = 0;
  long steps = 0; // as the solver counts them; the loop runs steps + 1 passes
  double dt = 0;
  double wall_seconds = 0; // of the step loop
  // time per step: the median over the loop's status intervals (the whole loop's mean when
  // it has fewer than 3), so that bursts of other work on a shared machine barely move it
  double seconds_per_step = 0;
  int intervals = 0;                 // status intervals behind the median (0: the mean)
  double mean_seconds_per_step = 0;  // wall / passes, everything included
  double updates_per_second = 0;     // (triangles + joints) / seconds_per_step
  double bytes_per_element_step = 0; // a step's traffic / (triangles + joints)
  double gbps = 0;                   // a step's traffic / time per pass
  double copy_fraction = 0;          // gbps / copy bandwidth
  // the step kernels' own time per step (their profiling events), and what the step takes
  // beyond it: launches, the gaps between kernels and the host's share of the loop
  double kernel_seconds_per_step = 0, overhead_seconds_per_step = 0;
  std::vector<BenchKernel> kernels;
};

struct BenchReport {
  std::string device, device_name;
  bool is_gpu = false, fp64 = false;
  double copy_bytes = 0;   // per array
  double copy_gbps = 0;    // (read + write) / best event time, before and after the cases
  double copy_seconds = 0; // best of copy_repeats, before and after
  double copy_gbps_before = 0, copy_gbps_after = 0; // each on its own
  int copy_repeats = 0;
  // empty kernel: wall clock of back-to-back launches / count; event END - START; event START
  // to next START; launch + clFinish (median)
  double launch_wall = 0, launch_event = 0, launch_interval = 0, launch_round_trip = 0;
  int launch_repeats = 0;
  std::vector<BenchCase> cases;
};

// Measures the device, then runs every case (kinds x sizes x precisions) in a temporary folder.
// Throws InputError for a bad option (unknown kind, precision, device).
BenchReport run_bench(const BenchOptions& options);

// The stdout table and the JSON file's text.
std::string bench_table(const BenchReport& report);
std::string bench_json(const BenchReport& report);

// `fdemcl bench`: run_bench, the table on stdout, the JSON written to options.json. Returns the
// exit code: 0, or 1 when a case stopped unstable.
int bench_command(const BenchOptions& options);

} // namespace fdemcl
