// The kernels stay valid OpenCL C 1.2 for other vendors' compilers, checked without their
// devices: clang compiles every kernel file, for every plan the solver can emit, in each
// precision, for NVIDIA (nvptx64-nvidia-nvcl), AMD (amdgcn-amd-amdhsa) and SPIR (spir64), with
// -Werror. PoCL alone accepts what other compilers reject: a macro only some compilers define,
// an extension a GPU lacks. The source and the options are the solver's own (kernel_source,
// build_options), so a new kernel file or switch is covered without editing this test.
//
// FDEMCL_PORTABILITY_KEEP=DIR keeps every source, output and command in DIR (one
// <target>.tsv manifest per target): tools/kernel_resources.py reads them for its table.
#include "../host/device.hpp"
#include "../host/solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace fdemcl;
namespace fs = std::filesystem;

namespace {

struct Target {
  std::string triple;
  std::vector<std::string> flags; // target, CPU, and what to emit
  std::string extension;          // of the output file
};
// Assembly where the target has it (the resource tool reads it), object code for SPIR, which
// is LLVM bitcode. gfx90a: a current AMD GPU with full-rate fp64 (MI200); -nogpulib: no ROCm
// device library is needed to compile, only to link.
const std::vector<Target> targets{
    {"nvptx64-nvidia-nvcl", {"-target", "nvptx64-nvidia-nvcl", "-S"}, "ptx"},
    {"amdgcn-amd-amdhsa", {"-target", "amdgcn-amd-amdhsa", "-mcpu=gfx90a", "-nogpulib", "-S"}, "s"},
    {"spir64", {"-target", "spir64", "-c", "-emit-llvm"}, "bc"},
};

// names the test in ctest's list, instead of the parameter's bytes
void PrintTo(const Target& t, std::ostream* os) {
  *os << t.triple;
}

// The precisions the solver builds: float and double on a device with fp64 (float then still
// accumulates energies in double), and float on one without.
struct Build {
  std::string label;
  Precision precision;
  bool fp64;
};
const std::vector<Build> precisions{
    {"float", Precision::single, true},
    {"double", Precision::double_, true},
    {"float-no-fp64", Precision::single, false},
};

// Device::build's prelude, which the kernels are compiled behind.
std::string prelude(bool fp64) {
  return fp64 ? "#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n" : "";
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;)
    out.push_back(w);
  return out;
}

// The plan's switches: the -DWITH_*=0 options of an empty plan.
std::vector<std::string> plan_switches() {
  std::vector<std::string> names;
  for (const auto& w : words(build_options(FeaturePlan{}, Precision::single, true)))
    if (w.rfind("-DWITH_", 0) == 0 && w.size() > 4 && w.substr(w.size() - 2) == "=0")
      names.push_back(w.substr(2, w.size() - 4));
  return names;
}

// Plans plan_features cannot produce (host/solver.cpp): breakable joints always plan contact
// (contact_possible), a cohesive joint model exists only for a joint that uses it and can
// always break, and the fused update (discrete.cl) is planned only without damping. The fused
// forces (forces.cl) fuse two or three of joints, edges and triangles' slots, and every one of
// them the scene has: fracture needs joints, and damping a mesh whose triangles share nodes
// (no fused update), so both come with those parts fused. Impossible: `on` on (or `on` empty)
// with every switch of `off` off.
struct Impossible {
  std::string file; // empty: every file
  std::string on;
  std::vector<std::string> off;
};
const std::vector<Impossible> impossible{
    {"", "WITH_FRACTURE", {"WITH_CONTACT"}},
    {"", "WITH_COHESIVE", {"WITH_FRACTURE"}},
    {"discrete.cl", "WITH_DAMPING", {}},
    {"forces.cl", "", {"WITH_FUSED_JOINTS", "WITH_FUSED_EDGES", "WITH_FUSED_TRIANGLES"}},
    {"forces.cl", "WITH_FUSED_JOINTS", {"WITH_FUSED_EDGES", "WITH_FUSED_TRIANGLES"}},
    {"forces.cl", "WITH_FUSED_EDGES", {"WITH_FUSED_JOINTS", "WITH_FUSED_TRIANGLES"}},
    {"forces.cl", "WITH_FUSED_TRIANGLES", {"WITH_FUSED_JOINTS", "WITH_FUSED_EDGES"}},
    {"forces.cl", "WITH_FRACTURE", {"WITH_FUSED_JOINTS"}},
    {"forces.cl", "WITH_DAMPING", {"WITH_FUSED_TRIANGLES"}},
};

bool possible(const std::string& file, const std::set<std::string>& on) {
  return std::none_of(impossible.begin(), impossible.end(), [&](const Impossible& i) {
    return (i.file.empty() || i.file == file) && (i.on.empty() || on.count(i.on)) &&
           std::none_of(i.off.begin(), i.off.end(),
                        [&](const std::string& s) { return on.count(s) > 0; });
  });
}

bool reads(const std::string& source, const std::string& name) {
  return std::regex_search(source, std::regex("\\b" + name + "\\b"));
}

// The switch sets worth compiling a file with: every possible plan, reduced to the switches
// the file reads (the others cannot change its text), each distinct one once.
std::vector<std::set<std::string>> plans_for(const std::string& file, const std::string& source,
                                             const std::vector<std::string>& switches) {
  std::set<std::set<std::string>> seen;
  std::vector<std::set<std::string>> plans;
  for (unsigned bits = 0; bits < (1u << switches.size()); ++bits) {
    std::set<std::string> on, read;
    for (std::size_t i = 0; i < switches.size(); ++i)
      if (bits >> i & 1) on.insert(switches[i]);
    if (!possible(file, on)) continue;
    for (const auto& s : on)
      if (reads(source, s)) read.insert(s);
    if (seen.insert(read).second) plans.push_back(read);
  }
  return plans;
}

std::string options(const Build& b, const std::set<std::string>& on) {
  std::string opts = build_options(FeaturePlan{}, b.precision, b.fp64);
  for (const auto& s : on) {
    const auto at = opts.find("-D" + s + "=0");
    opts.replace(at, s.size() + 4, "-D" + s + "=1");
  }
  return opts;
}

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Job {
  std::string file, precision, switches;
  std::vector<std::string> argv;
  std::string output; // the compiler's messages
  int status = 0;
};

void run(Job& job) {
  std::string command;
  for (const auto& a : job.argv)
    command += quoted(a) + " ";
  FILE* pipe = popen((command + "2>&1").c_str(), "r");
  if (!pipe) {
    job.status = -1;
    job.output = "popen failed";
    return;
  }
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;)
    job.output.append(buffer, n);
  job.status = pclose(pipe);
}

// Runs the jobs on one thread per core: each compile is a process of its own.
void run_all(std::vector<Job>& jobs) {
  std::atomic<std::size_t> next{0};
  std::vector<std::jthread> pool;
  for (unsigned t = 0; t < std::max(1u, std::thread::hardware_concurrency()); ++t)
    pool.emplace_back([&] {
      for (std::size_t i; (i = next++) < jobs.size();)
        run(jobs[i]);
    });
}

std::vector<std::string> kernel_files() {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(FDEMCL_SOURCE_DIR) / "kernels"))
    if (e.path().extension() == ".cl") files.push_back(e.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

class ClangTarget : public ::testing::TestWithParam<Target> {};

TEST_P(ClangTarget, EveryKernelFileBuildsForEveryPlanAndPrecision) {
  const std::string clang = FDEMCL_CLANG;
  if (clang.empty())
    GTEST_SKIP() << "no clang found at configure time (clang-15, clang-14 or clang; Debian "
                    "package clang, installed by tools/setup.sh): the kernels' portability to "
                    "other vendors' compilers is not checked";
  const Target& target = GetParam();
  const char* keep = std::getenv("FDEMCL_PORTABILITY_KEEP");
  const fs::path dir =
      keep ? fs::path(keep) / target.triple
           : fs::temp_directory_path() /
                 ("fdemcl_portability_" + std::to_string(::getpid()) + "_" + target.triple);
  fs::remove_all(dir);
  fs::create_directories(dir);

  const auto switches = plan_switches();
  std::vector<Job> jobs;
  std::map<std::string, std::size_t> plans_per_file;
  for (const auto& file : kernel_files()) {
    const std::string source = kernel_source(file);
    const auto plans = plans_for(file, source, switches);
    plans_per_file[file] = plans.size();
    const std::string stem = fs::path(file).stem().string();
    for (const auto& b : precisions) {
      const fs::path src = dir / (stem + "." + b.label + ".cl");
      std::ofstream(src) << prelude(b.fp64) << source;
      for (std::size_t p = 0; p < plans.size(); ++p) {
        Job job{file, b.label, "", {clang, "-x", "cl"}, "", 0};
        for (const auto& s : plans[p])
          job.switches += (job.switches.empty() ? "" : "+") + s;
        for (auto& w : words(options(b, plans[p])))
          job.argv.push_back(w);
        // -Werror for the kernels' code; the options the solver passes that do nothing for a
        // target (-cl-denorms-are-zero outside AMD) are no fault of the code. The default
        // header declares the builtins, as every OpenCL compiler does.
        job.argv.insert(job.argv.end(), {"-Werror", "-Wno-unused-command-line-argument", "-Xclang",
                                         "-finclude-default-header"});
        job.argv.insert(job.argv.end(), target.flags.begin(), target.flags.end());
        const fs::path out =
            dir / (stem + "." + b.label + "." + std::to_string(p) + "." + target.extension);
        job.argv.insert(job.argv.end(), {src.string(), "-o", out.string()});
        jobs.push_back(std::move(job));
      }
    }
  }

  const auto start = std::chrono::steady_clock::now();
  run_all(jobs);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::size_t failed = 0;
  std::ofstream manifest;
  if (keep) manifest.open(fs::path(keep) / (target.triple + ".tsv"));
  for (const auto& job : jobs) {
    if (keep) {
      manifest << job.file << '\t' << job.precision << '\t'
               << (job.switches.empty() ? "-" : job.switches);
      for (const auto& a : job.argv)
        manifest << '\t' << a;
      manifest << '\n';
    }
    if (job.status == 0) continue;
    // the first few in full: one fault usually fails every plan of its file
    if (++failed <= 3) {
      std::string command;
      for (const auto& a : job.argv)
        command += a + " ";
      ADD_FAILURE() << job.file << " (" << job.precision
                    << ", switches on: " << (job.switches.empty() ? "none" : job.switches)
                    << ") does not build for " << target.triple << ":\n"
                    << command << "\n"
                    << job.output;
    }
  }
  EXPECT_EQ(failed, 0u) << "of " << jobs.size() << " builds failed for " << target.triple;
  std::string per_file;
  for (const auto& [file, n] : plans_per_file)
    per_file += (per_file.empty() ? "" : ", ") + file + " " + std::to_string(n);
  std::printf("%s: %zu builds = %zu precisions x %zu (kernel file, plan) pairs (%s), %zu "
              "failed; %s, %.1f s\n",
              target.triple.c_str(), jobs.size(), precisions.size(),
              jobs.size() / precisions.size(), per_file.c_str(), failed, clang.c_str(), seconds);
  if (!keep) fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Portability, ClangTarget, ::testing::ValuesIn(targets),
                         [](const auto& info) {
                           std::string name = info.param.triple;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// Every switch a kernel reads is one build_options sets: a switch it never sets reads as 0 in
// #if, silently, and the builds above would never turn it on.
TEST(Portability, KernelsReadOnlySwitchesTheSolverSets) {
  const auto switches = plan_switches();
  ASSERT_FALSE(switches.empty());
  const std::regex with("\\bWITH_[A-Z0-9_]+\\b");
  for (const auto& file : kernel_files()) {
    const std::string source = kernel_source(file);
    for (std::sregex_iterator m(source.begin(), source.end(), with), end; m != end; ++m)
      EXPECT_NE(std::find(switches.begin(), switches.end(), m->str()), switches.end())
          << file << " reads " << m->str() << ", which build_options never sets";
  }
  // and the impossible plans name real switches, so they do not silently stop applying
  for (const auto& i : impossible) {
    std::vector<std::string> named = i.off;
    if (!i.on.empty()) named.push_back(i.on);
    for (const auto& s : named)
      EXPECT_NE(std::find(switches.begin(), switches.end(), s), switches.end()) << s;
  }
}

} // namespace
