// A fuzz test of the scene reader and the run (issue 14): whatever a user writes into a scene
// file, fdemcl answers with an exit code (0 success, 1 run failure, 2 bad input; README "Command
// line"), never with a crash (abort, segfault) or a hang; bad input names the scene file; and a
// run that reports success reports finite numbers (a NaN stable step, energy or speed must never
// come back as "completed"). Three small valid scenes (the CLI tests' 40-triangle bar, a blast
// block with a gas borehole, a contact and a [[joint_set]], and a square with a [[joint]] and
// every kind of boundary, history and initial condition) are mutated at the TOML level by a
// seeded generator: keys deleted, renamed or moved to another table, values replaced by wrong
// types and extreme numbers (0, -1, +-1e308, 1e-320, nan, inf, integers beyond int64, empty
// strings and arrays), array-of-tables entries duplicated or deleted, the file truncated, random
// bytes inserted. Every mutant goes through `fdemcl info`, and a sample of those info accepts
// with few steps through a short `fdemcl run`, in parallel child processes with a time and a
// memory limit (a mutant must not make fdemcl allocate without end either).
#include "json.hpp"
#include "temp_folder.hpp"
#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

namespace {

namespace fs = std::filesystem;
using fdemcl::testing::read_file;
using fdemcl::testing::write_file;
using Clock = std::chrono::steady_clock;

// The fixed seed: the same mutants on every run, so a failure found once is found again.
// FDEMCL_FUZZ_SEED=N draws other mutants and FDEMCL_FUZZ_ROUNDS=K K times as many, to search
// further by hand; the test in CI keeps the defaults.
constexpr std::uint64_t default_seed = 0x5eedf0e5'14c0ffeeULL;
// Mutants per base scene, 300 in all: each info costs 0.17-0.3 s of CPU, most of it fdemcl's
// start (the dynamic loader's relocations of its libraries, PoCL's platform), so the test takes
// some 75 s of CPU, half a minute or so on two idle cores. The blast scene's info meshes with
// gmsh's OpenCASCADE kernel and takes the longest, so it gets the fewest.
constexpr int bar_mutants = 110, joint_mutants = 105, blast_mutants = 85;
// Runs of mutants that info accepted, per base scene.
constexpr int runs_per_scene = 5;
// A run is "short" if info says it has at most this many steps.
constexpr double max_run_steps = 400;
// Past it a process counts as hung: the slowest mutant (gmsh meshing a hole of size_hole = 0
// for 2.6 s of CPU) took 9.3 s on a 2-core machine at a load of 8.
constexpr auto time_limit = std::chrono::seconds(30);
// The address space of each process: these scenes need some 160 MB, so a mutant that makes
// fdemcl allocate without end fails here (std::bad_alloc, counted as a failure) instead of
// taking the memory of everything else the machine runs.
constexpr rlim_t memory_limit = rlim_t(4) << 30;

// The CLI tests' bar (test_support.hpp small_bar_scene): 40 triangles, 10 steps to 1 ms.
// bar.geo is copied beside the scenes.
const std::string bar_scene = fdemcl::testing::small_bar_scene("fuzz_bar");

// tests/data/topo_joint_square.geo: a 1 m square cut by the vertical joint curve "joint", a
// cohesive fracture region, and on its sides each kind of boundary, history and initial state,
// so that every table the scene reader knows is in some base scene. About 60 triangles.
const std::string joint_scene = R"([run]
name = "fuzz_joint"
end_time = 2.0e-4
dt = "auto"
dt_safety = 0.8
status_interval = 10
precision = "double"
device = "auto"

[mesh]
file = ")" FDEMCL_SOURCE_DIR R"(/tests/data/topo_joint_square.geo"
size = 0.2

[[material]]
region = "rock"
density = 2650.0
young = 20.0e9
poisson = 0.25
damping = 0.05
fracture = "cohesive"
tensile_strength = 5.0e6
cohesion = 10.0e6
friction_angle = 30.0
GI = 50.0
GII = 250.0
penalty = "auto"

[[joint]]
curve = "joint"
model = "linear"
kn = 5.0e10
ks = 2.0e10
tensile_strength = 1.0e6
cohesion = 2.0e6
friction_angle = 30.0
residual_friction_angle = 25.0
max_closure = 1.0e-4
state = "intact"

[contact]
penalty = "auto"
tangential_penalty = 1.0e10
friction = 0.6
buffer = "auto"

[[boundary]]
curve = "bottom"
type = "fixed"
fix = "y"

[[boundary]]
curve = "left"
type = "velocity"
vx = { table = [[0.0, 0.0], [1.0e-4, 0.5], [2.0e-4, 0.5]] }

[[boundary]]
curve = "top"
type = "pressure"
pressure = { shape = "ramp", value = 1.0e6, duration = 1.0e-4, start = 0.0 }

[[boundary]]
curve = "right"
type = "traction"
tx = 0.0
ty = { shape = "half_sine", frequency = 2000.0, amplitude = -1.0e5, start = 1.0e-5 }

[[constraint]]
where = "bottom"
fix = "x"

[initial_stress]
type = "uniform"
sxx = -1.0e6
syy = -2.0e6
sxy = 0.0

[gravity]
g = [0.0, -9.81]
ramp = 1.0e-4

[[initial_velocity]]
region = "rock"
v = [0.1, 0.0]

[[monitor]]
name = "M.1"
point = [0.25, 0.5]

[output]
history_interval = 2.0e-5
frame_interval = 1.0e-4
oversize = 0.5
overlap = true
checkpoint_interval = 0.0
)";

// tests/data/blast_small.geo as the blast tests have it (test_support.hpp small_blast_rock), but
// coarser (331 triangles, so that info meshes it in a fraction of a second), with a borehole
// whose gas drives into the cracks, P0 from a decoupled charge (56 MPa: at the coarse wall a
// fully coupled one crushes rock through rock within the 25 steps), a persistent joint set
// through the hole and a failed set of one explicit segment.
std::string blast_scene() {
  std::string rock = fdemcl::testing::small_blast_rock("blast_small.geo");
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"size = 0.15", "size = 0.4"},
        std::pair<std::string, std::string>{"size_hole = 0.08", "size_hole = 0.12"}}) {
    const auto at = rock.find(from);
    EXPECT_NE(at, std::string::npos) << "small_blast_rock has no \"" << from << "\"";
    if (at != std::string::npos) rock.replace(at, from.size(), to);
  }
  return R"([run]
name = "fuzz_blast"
end_time = 1.0e-4
status_interval = 20
)" + rock +
         R"([[borehole]]
curve = "hole"
center = [0.0, 0.0]
radius = 0.05
detonation_time = 0.0
explosive = { density = 1150.0, detonation_velocity = 5000.0, gamma = 3.0, charge_diameter = 0.05 }
rise_time = 0.0
decay_time = 1.0e-3
gamma = 1.4
gas = true
gas_velocity = 200.0
chamber_area = "exact"
refresh_interval = 4
vent = true
vent_time = 1.0e-3
[[joint_set]]
region = "rock"
angle = 60.0
spacing = 1.0
origin = [0.4, 0.0]
kn = 1.0e10
ks = 5.0e9
friction_angle = 30.0
[[joint_set]]
region = "rock"
segments = [[-1.2, -1.0, -0.3, -1.6]]
model = "linear"
kn = 1.0e10
ks = 5.0e9
state = "failed"
[[monitor]]
name = "A"
point = [0.0, 0.9]
[output]
history_interval = 1.0e-5
frame_interval = 0.0
oversize = 0.5
)";
}

// Values a user (or a slip of the keyboard) might write where any value goes: zero and -1,
// the ends of the double range and a denormal, a wrong unit's factor (1e-9, 1e12), NaN and
// infinities, integers at and past the ends of int32 and int64, and wrong types (strings, empty
// arrays and tables, booleans, dates).
const std::vector<std::string> extreme_values = {
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-320",
    "1e-300",
    "1e-9",
    "1e12",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "2147483647",
    "2147483648",
    "-2147483649",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999",
    "1e999",
    "\"\"",
    "\"x\"",
    "\"auto\"",
    "\"" + std::string(300, 'a') + "\"",
    "[]",
    "[[]]",
    "[nan, inf]",
    "[1e308, -1e308, 0]",
    "{}",
    "true",
    "false",
    "1979-05-27T07:32:00Z",
};

// A span [begin, end) of the scene text.
struct Span {
  std::size_t begin = 0, end = 0;
};

// A `key = value` of the scene: a line of a table, a member of an inline table or an element
// of an array (no key then). `whole` is what deleting it removes (its line, or the member and
// one comma beside it).
struct Entry {
  Span whole, key, value;
  std::string path;  // for the mutant's description: "boundary.wave.frequency", "borehole.center.1"
  bool line = false; // a whole line of a table
};

// A table or array-of-tables entry: its header line to the next header.
struct Block {
  Span whole;
  std::string header;
};

struct Structure {
  std::vector<Entry> entries;
  std::vector<Block> blocks;
};

bool blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

std::string trimmed(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && (blank(s[b]) || s[b] == '\n'))
    ++b;
  while (e > b && (blank(s[e - 1]) || s[e - 1] == '\n'))
    --e;
  return s.substr(b, e - b);
}

// The end of the value that starts at `i`: a bracketed value to its matching bracket, a string
// to its closing quote, anything else to the next comma, closing bracket or comment; never past
// the line's end (the base scenes write each value on one line), trailing blanks left out.
// Tolerates the broken text of earlier mutations: it always ends.
std::size_t value_end(const std::string& t, std::size_t i) {
  const std::size_t start = i;
  int depth = 0;
  for (; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '"') {
      for (++i; i < t.size() && t[i] != '"' && t[i] != '\n'; ++i)
        if (t[i] == '\\') ++i;
      if (i >= t.size() || t[i] == '\n') break; // unterminated
      if (depth == 0) return i + 1;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      if (depth == 0) break;
      if (--depth == 0) return i + 1;
    } else if (c == '\n' || (depth == 0 && (c == ',' || c == '#'))) {
      break;
    }
  }
  while (i > start && blank(t[i - 1]))
    --i;
  return i;
}

void scan_value(const std::string& t, const Span& value, const std::string& path, Structure& s);

// The members of the inline table or array whose bracket is at `open`, recursively.
void scan_members(const std::string& t, std::size_t open, std::size_t close,
                  const std::string& path, Structure& s) {
  const bool table = t[open] == '{';
  std::size_t i = open + 1;
  for (int index = 0; i < close; ++index) {
    while (i < close && (blank(t[i]) || t[i] == '\n'))
      ++i;
    if (i >= close || t[i] == '}' || t[i] == ']') return;
    Entry e;
    e.whole.begin = i;
    std::size_t v = i;
    std::string name = std::to_string(index);
    if (table) {
      const std::size_t eq = t.find('=', i);
      if (eq == std::string::npos || eq >= close) return;
      e.key = {i, eq};
      while (e.key.end > e.key.begin && blank(t[e.key.end - 1]))
        --e.key.end;
      name = t.substr(e.key.begin, e.key.end - e.key.begin);
      for (v = eq + 1; v < close && blank(t[v]);)
        ++v;
    }
    e.value = {v, std::min(value_end(t, v), close)};
    e.path = path + "." + name;
    // delete one comma beside the member: the one after it, else the one before it
    std::size_t after = e.value.end;
    while (after < close && blank(t[after]))
      ++after;
    if (after < close && t[after] == ',') {
      for (++after; after < close && blank(t[after]);)
        ++after;
      e.whole.end = after;
    } else {
      e.whole.end = e.value.end;
      std::size_t before = e.whole.begin;
      while (before > open + 1 && blank(t[before - 1]))
        --before;
      if (before > open + 1 && t[before - 1] == ',') e.whole.begin = before - 1;
    }
    s.entries.push_back(e);
    scan_value(t, e.value, e.path, s);
    if (after <= i) return; // no progress: broken text
    i = after;
  }
}

void scan_value(const std::string& t, const Span& value, const std::string& path, Structure& s) {
  if (value.end > value.begin + 1 && (t[value.begin] == '{' || t[value.begin] == '['))
    scan_members(t, value.begin, value.end - 1, path, s);
}

// The tables, keys and values of a scene, read line by line as a user sees them.
Structure scan(const std::string& t) {
  Structure s;
  std::string table;
  for (std::size_t line = 0; line < t.size();) {
    std::size_t next = t.find('\n', line);
    next = next == std::string::npos ? t.size() : next + 1;
    std::size_t i = line;
    while (i < next && blank(t[i]))
      ++i;
    if (i < next && t[i] == '[') {
      if (!s.blocks.empty()) s.blocks.back().whole.end = line;
      table = trimmed(t.substr(i, next - i));
      s.blocks.push_back({{line, t.size()}, table});
      table.erase(std::remove_if(table.begin(), table.end(),
                                 [](char c) { return c == '[' || c == ']' || blank(c); }),
                  table.end());
    } else if (const std::size_t eq = t.find('=', i); i < next && t[i] != '#' && eq < next) {
      Entry e;
      e.line = true;
      e.whole = {line, next};
      e.key = {i, eq};
      while (e.key.end > e.key.begin && blank(t[e.key.end - 1]))
        --e.key.end;
      std::size_t v = eq + 1;
      while (v < next && blank(t[v]))
        ++v;
      e.value = {v, value_end(t, v)};
      e.path = (table.empty() ? "" : table + ".") + t.substr(e.key.begin, e.key.end - e.key.begin);
      s.entries.push_back(e);
      scan_value(t, e.value, e.path, s);
    }
    line = next;
  }
  return s;
}

// One mutant: its text and what was done to the base scene.
struct Mutant {
  std::string base, text, description;
  int id = 0;
  bool extreme = false; // a value was replaced by one of extreme_values
};

// Applies one or more random edits to `text`. The random numbers come from one
// std::mt19937_64 per mutant, taken modulo (the standard distributions differ between
// libraries): the same mutants on every platform.
class Mutator {
public:
  explicit Mutator(std::uint64_t mutant_seed) : rng_(mutant_seed) {}

  Mutant mutate(const std::string& base_name, const std::string& base, int id) {
    Mutant m{base_name, base, "", id, false};
    // mostly one edit, the first check then sees it; sometimes two or three, which reach the
    // checks that come after a first mistake would have stopped the reader
    const std::uint64_t r = pick(20);
    const int edits = r < 13 ? 1 : r < 18 ? 2 : 3;
    for (int e = 0; e < edits; ++e) {
      if (!m.description.empty()) m.description += "; ";
      m.description += edit(m.text, m.extreme);
    }
    return m;
  }

private:
  std::uint64_t pick(std::uint64_t n) { return n == 0 ? 0 : rng_() % n; }

  std::string edit(std::string& t, bool& extreme) {
    const Structure s = scan(t);
    std::vector<const Entry*> lines;
    for (const auto& e : s.entries)
      if (e.line) lines.push_back(&e);
    const std::uint64_t kind = pick(100);
    if (s.entries.empty() || kind >= 92) { // the file cut short, as by a full disk
      const std::size_t at = pick(t.size() + 1);
      t.resize(at);
      return "truncated at byte " + std::to_string(at);
    }
    if (kind >= 84) { // random bytes, as from a corrupted copy or a wrong encoding
      const std::size_t at = pick(t.size() + 1), n = 1 + pick(8);
      std::string bytes;
      for (std::size_t i = 0; i < n; ++i)
        bytes += static_cast<char>(pick(256));
      t.insert(at, bytes);
      return std::to_string(n) + " random bytes inserted at byte " + std::to_string(at);
    }
    const Entry& e = s.entries[pick(s.entries.size())];
    const std::string value = t.substr(e.value.begin, e.value.end - e.value.begin);
    if (kind < 40) { // an extreme number or a wrong type
      const std::string& v = extreme_values[pick(extreme_values.size())];
      t.replace(e.value.begin, e.value.end - e.value.begin, v);
      extreme = true;
      return e.path + " = " + v.substr(0, 40) + " (was " + value + ")";
    }
    if (kind < 58) { // a key left out
      t.erase(e.whole.begin, e.whole.end - e.whole.begin);
      return "deleted " + e.path;
    }
    if (kind < 64) { // the value of another key: realistic wrong types and units
      const Entry& other = s.entries[pick(s.entries.size())];
      const std::string v = t.substr(other.value.begin, other.value.end - other.value.begin);
      t.replace(e.value.begin, e.value.end - e.value.begin, v);
      return e.path + " = " + v.substr(0, 40) + " (the value of " + other.path + ")";
    }
    if (kind < 70 && e.key.end > e.key.begin) { // a key of another table, or a misspelt key
      const Entry& other = s.entries[pick(s.entries.size())];
      std::string key = t.substr(other.key.begin, other.key.end - other.key.begin);
      if (key.empty() || pick(2) == 0) {
        key = t.substr(e.key.begin, e.key.end - e.key.begin);
        key.erase(pick(key.size()), 1);
      }
      if (key.empty()) key = "x";
      t.replace(e.key.begin, e.key.end - e.key.begin, key);
      return "renamed " + e.path + " to " + key;
    }
    if (kind < 80 && !s.blocks.empty()) { // an array-of-tables entry twice, or a table gone
      std::vector<const Block*> boundaries;
      for (const auto& b : s.blocks)
        if (b.header == "[[boundary]]") boundaries.push_back(&b);
      const Block& b = !boundaries.empty() && pick(2) == 0 ? *boundaries[pick(boundaries.size())]
                                                           : s.blocks[pick(s.blocks.size())];
      std::string copy = t.substr(b.whole.begin, b.whole.end - b.whole.begin);
      if (!copy.empty() && copy.back() != '\n') copy += '\n';
      if (kind < 77) {
        t.insert(b.whole.end, copy);
        return "duplicated the " + b.header + " at byte " + std::to_string(b.whole.begin);
      }
      t.erase(b.whole.begin, b.whole.end - b.whole.begin);
      return "deleted the " + b.header + " at byte " + std::to_string(b.whole.begin);
    }
    if (!lines.empty() && !s.blocks.empty()) { // a key line moved to another table, or twice
      const Entry& l = *lines[pick(lines.size())];
      std::string copy = t.substr(l.whole.begin, l.whole.end - l.whole.begin);
      const std::size_t length = copy.size();
      if (copy.back() != '\n') copy += '\n';
      const Block& to = s.blocks[pick(s.blocks.size())];
      std::size_t at = t.find('\n', to.whole.begin);
      at = at == std::string::npos ? t.size() : at + 1;
      const bool move = pick(2) == 0;
      t.insert(at, copy);
      if (move) t.erase(l.whole.begin + (at <= l.whole.begin ? copy.size() : 0), length);
      return (move ? "moved " : "copied ") + l.path + " into " + to.header;
    }
    t.erase(e.whole.begin, e.whole.end - e.whole.begin);
    return "deleted " + e.path;
  }

  std::mt19937_64 rng_;
};

// One fdemcl process to run and what came of it.
struct Job {
  std::vector<std::string> args;
  fs::path cwd, out, err;
};

struct Outcome {
  bool exited = false, hung = false;
  int code = -1, signal = 0;           // exit code if it exited, else the signal that ended it
  double seconds = 0, cpu_seconds = 0; // wall and CPU time
  std::string out, err;
};

double cpu_seconds(const rusage& u) {
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Starts fdemcl in `job.cwd` with its output in files (no pipes to drain); -1 if fork fails.
pid_t start(const Job& job) {
  std::vector<std::string> all{FDEMCL_BINARY};
  all.insert(all.end(), job.args.begin(), job.args.end());
  std::vector<char*> argv;
  for (auto& a : all)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  // the child: only async-signal-safe calls until exec; its own process group, so that a kill
  // ends whatever it may have started too
  ::setpgid(0, 0);
  const int in = ::open("/dev/null", O_RDONLY);
  const int out = ::open(job.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = ::open(job.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in < 0 || out < 0 || err < 0 || ::chdir(job.cwd.c_str()) != 0) ::_exit(127);
  const rlimit memory{memory_limit, memory_limit};
  ::setrlimit(RLIMIT_AS, &memory);
  ::dup2(in, 0);
  ::dup2(out, 1);
  ::dup2(err, 2);
  ::execv(FDEMCL_BINARY, argv.data());
  ::_exit(127);
}

// Runs the jobs, `parallel` at a time; one past `time_limit` is killed and counted as hung.
std::vector<Outcome> run_all(const std::vector<Job>& jobs, int parallel) {
  std::vector<Outcome> outcomes(jobs.size());
  struct Running {
    pid_t pid;
    std::size_t job;
    Clock::time_point started;
  };
  std::vector<Running> running;
  std::size_t next = 0;
  while (next < jobs.size() || !running.empty()) {
    while (next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      const pid_t pid = start(jobs[next]);
      if (pid < 0) {
        ADD_FAILURE() << "fork failed";
        return outcomes;
      }
      running.push_back({pid, next++, Clock::now()});
    }
    bool ended = false;
    for (auto r = running.begin(); r != running.end();) {
      int status = 0;
      rusage usage{};
      pid_t done = ::wait4(r->pid, &status, WNOHANG, &usage);
      Outcome& o = outcomes[r->job];
      if (done == 0 && Clock::now() - r->started > time_limit) {
        o.hung = true;
        ::kill(-r->pid, SIGKILL);
        done = ::wait4(r->pid, &status, 0, &usage);
      }
      if (done == 0) {
        ++r;
        continue;
      }
      o.seconds = std::chrono::duration<double>(Clock::now() - r->started).count();
      o.cpu_seconds = cpu_seconds(usage);
      o.exited = done > 0 && WIFEXITED(status);
      o.code = o.exited ? WEXITSTATUS(status) : -1;
      o.signal = done > 0 && WIFSIGNALED(status) ? WTERMSIG(status) : 0;
      o.out = read_file(jobs[r->job].out);
      o.err = read_file(jobs[r->job].err);
      r = running.erase(r);
      ended = true;
    }
    if (!ended) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return outcomes;
}

// The text with bytes that are not printable ASCII written as \xNN: a reproducer to paste.
std::string printable(const std::string& s, std::size_t limit = 6000) {
  std::string p;
  for (unsigned char c : s.substr(0, limit)) {
    if (c == '\n' || (c >= 32 && c < 127))
      p += static_cast<char>(c);
    else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      p += hex;
    }
  }
  return s.size() > limit ? p + "\n[... " + std::to_string(s.size() - limit) + " more bytes]" : p;
}

// At most `n` bytes of `s` for a line of the table, printable.
std::string shortened(const std::string& s, std::size_t n) {
  return printable(s.substr(0, n)) + (s.size() > n ? "..." : "");
}

// The first line of what fdemcl said on stderr, its error line if there is one, with the
// mutant's file named SCENE (so that the same message of two mutants counts once).
std::string first_line(std::string err, const fs::path& scene) {
  for (std::size_t at; (at = err.find(scene.string())) != std::string::npos;)
    err.replace(at, scene.string().size(), "SCENE");
  std::istringstream lines(err);
  std::string line, first;
  while (std::getline(lines, line)) {
    if (first.empty()) first = line;
    if (line.rfind("fdemcl:", 0) == 0) return line;
  }
  return first;
}

// The line of info's output from `label` on ("stable dt: 1.2e-05 s (...), set by triangles").
std::string info_line(const std::string& out, const std::string& label) {
  const auto at = out.find(label);
  if (at == std::string::npos) return {};
  return out.substr(at, out.find('\n', at) - at);
}

// Whether the line holds no word that printf makes of a NaN or an infinity ("nan", "-inf").
bool finite_number_line(const std::string& line) {
  std::istringstream words(line);
  for (std::string w; words >> w;) {
    w.erase(
        std::remove_if(w.begin(), w.end(), [](char c) { return c == '(' || c == ')' || c == ','; }),
        w.end());
    std::transform(w.begin(), w.end(), w.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (!w.empty() && (w[0] == '-' || w[0] == '+')) w.erase(0, 1);
    if (w == "nan" || w == "inf" || w == "infinity") return false;
  }
  return !line.empty();
}

// Whether summary.json's `key` of the object `parent` may be null by design (docs/outputs.md):
// the paths of checkpoints there are none of, the sizes of no fragments, the spacing of a set
// no scanline crosses twice.
bool documented_null(const fdemcl::Json& parent, const std::string& key) {
  if (key == "last" || key == "continued_from") return parent.contains("continued_at_step");
  if (key == "x50" || key == "x80" || key == "largest")
    return parent.contains("count") && parent["count"] == 0;
  if (key == "spacing") return parent.contains("spacing_samples") && parent["spacing_samples"] == 0;
  return false;
}

// The JSON paths of summary.json whose value is null where a number belongs: a NaN or infinity,
// which nlohmann's writer turns into null (JSON has neither).
void null_paths(const fdemcl::Json& j, const std::string& path, std::vector<std::string>& found) {
  if (j.is_null()) {
    found.push_back(path);
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items())
      if (!(v.is_null() && documented_null(j, k)))
        null_paths(v, path.empty() ? k : path + "." + k, found);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      null_paths(j[i], path + "." + std::to_string(i), found);
  }
}

class FuzzTest : public fdemcl::testing::TempFolderTest {
protected:
  void SetUp() override {
    TempFolderTest::SetUp();
    fs::copy_file(fs::path(FDEMCL_SOURCE_DIR) / "cases/bar_wave/bar.geo", dir / "bar.geo");
    if (!std::getenv("POCL_CACHE_DIR")) {
      const auto cache = fs::temp_directory_path() / "fdemcl_test_fuzz_pocl_cache";
      fs::create_directories(cache);
      ::setenv("POCL_CACHE_DIR", cache.c_str(), 1);
    }
  }

  // The checks every process must pass; a failure names the mutant, the command and the scene.
  void check(const Mutant& m, const Job& job, const Outcome& o, const fs::path& scene) {
    std::string cmd = "fdemcl";
    for (const auto& a : job.args)
      cmd += " " + a;
    const auto fail = [&](const std::string& what) {
      ADD_FAILURE() << "mutant " << m.id << " of the " << m.base << " scene (" << m.description
                    << "): " << what << "\ncommand (in " << job.cwd.string() << "): " << cmd
                    << "\nstderr:\n"
                    << printable(o.err, 2000)
                    << "\nscene (bar.geo is cases/bar_wave/bar.geo, the other meshes are named "
                       "by their path):\n"
                    << printable(m.text);
    };
    if (o.hung)
      return fail("still running after " + std::to_string(time_limit.count()) + " s (killed)");
    if (!o.exited) return fail("killed by signal " + std::to_string(o.signal));
    if (o.code < 0 || o.code > 2) return fail("exit code " + std::to_string(o.code));
    if (o.err.find("bad_alloc") != std::string::npos)
      return fail("ran out of memory (the limit is 4 GiB, the scene needs some 160 MB)");
    if (o.code == 2 && o.err.find(scene.string()) == std::string::npos)
      return fail("bad input (exit 2) without the scene file's name");
    if (o.code != 0) return;
    if (job.args.front() == "info") {
      for (const std::string label : {"stable dt:", "steps to"})
        if (!finite_number_line(info_line(o.out, label)))
          return fail("info succeeded but its \"" + label + "\" line is \"" +
                      info_line(o.out, label) + "\"");
      return;
    }
    const fs::path summary_file = fs::path(job.args[3]) / "summary.json";
    fdemcl::Json summary;
    try {
      summary = fdemcl::Json::parse(read_file(summary_file));
    } catch (const std::exception& e) {
      return fail("the run succeeded but its summary.json does not parse: " +
                  std::string(e.what()));
    }
    if (summary.value("status", "") != "completed")
      return fail("the run succeeded but summary.json's status is " + summary["status"].dump());
    std::vector<std::string> nulls;
    null_paths(summary, "", nulls);
    if (!nulls.empty()) {
      std::string list;
      for (const auto& p : nulls)
        list += " " + p;
      return fail("the run succeeded but summary.json reports NaN or infinity (null) at" + list);
    }
  }
};

// The exit codes and first lines seen, for the table at the end.
struct Tally {
  std::map<int, int> codes; // -1: ended by a signal or hung
  std::map<std::string, int> lines;
  double slowest = 0; // wall time
  std::string slowest_mutant;
  void add(const Outcome& o, const Mutant& m, const fs::path& scene) {
    ++codes[o.exited ? o.code : -1];
    if (o.seconds > slowest) {
      slowest = o.seconds;
      slowest_mutant = "mutant " + std::to_string(m.id) + " of the " + m.base + " scene (" +
                       m.description.substr(0, 80) + ")";
    }
    if (o.exited && o.code != 0) ++lines[first_line(o.err, scene)];
  }
  int total() const {
    int n = 0;
    for (const auto& [code, count] : codes)
      n += count;
    return n;
  }
};

TEST_F(FuzzTest, MutatedScenesEndWithAnExitCodeAndAMessage) {
  const auto started = Clock::now();
  // the three base scenes first, unmutated: each must pass, or the mutants test nothing
  std::vector<Mutant> mutants = {{"bar", bar_scene, "unmutated", 0},
                                 {"joint", joint_scene, "unmutated", 0},
                                 {"blast", blast_scene(), "unmutated", 0}};
  const std::size_t controls = mutants.size();
  const char* seed_variable = std::getenv("FDEMCL_FUZZ_SEED");
  const char* rounds_variable = std::getenv("FDEMCL_FUZZ_ROUNDS");
  const std::uint64_t seed =
      seed_variable ? std::strtoull(seed_variable, nullptr, 0) : default_seed;
  const int rounds = rounds_variable ? std::max(1, std::atoi(rounds_variable)) : 1;
  int id = 1;
  for (const auto& [name, base, count] :
       {std::tuple<std::string, std::string, int>{"bar", bar_scene, bar_mutants},
        std::tuple<std::string, std::string, int>{"joint", joint_scene, joint_mutants},
        std::tuple<std::string, std::string, int>{"blast", blast_scene(), blast_mutants}})
    for (int i = 0; i < count * rounds; ++i, ++id)
      mutants.push_back(Mutator(seed + static_cast<std::uint64_t>(id)).mutate(name, base, id));

  // PoCL's CPU device spreads each process over every core, so more processes at once than
  // cores only queue; two at least, so that one's start-up overlaps another's work
  const int parallel = std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 2, 4);
  std::vector<Job> info_jobs;
  std::vector<fs::path> scenes;
  std::vector<std::string> stems; // "<dir>/blast_17": the files of the blast scene's mutant 17
  for (const Mutant& m : mutants) {
    stems.push_back((dir / (m.base + "_" + std::to_string(m.id))).string());
    scenes.push_back(stems.back() + ".toml");
    write_file(scenes.back(), m.text);
    info_jobs.push_back({{"info", scenes.back().string()},
                         dir,
                         stems.back() + ".info.out",
                         stems.back() + ".info.err"});
  }
  const std::vector<Outcome> infos = run_all(info_jobs, parallel);
  const auto info_done = Clock::now();

  Tally info_tally;
  for (std::size_t i = 0; i < mutants.size(); ++i) {
    check(mutants[i], info_jobs[i], infos[i], scenes[i]);
    if (i < controls)
      EXPECT_EQ(infos[i].code, 0) << "the base scene " << mutants[i].base << " itself fails:\n"
                                  << infos[i].err;
    else
      info_tally.add(infos[i], mutants[i], scenes[i]);
  }

  // runs: the unmutated scenes and, of each base scene, runs_per_scene * rounds of the mutants
  // that info accepted with a short run: those with an extreme value first (what a run can
  // still trip over once the reader let it by), then the others, each evenly spread
  std::vector<std::size_t> run_mutants;
  std::map<std::string, std::array<std::vector<std::size_t>, 2>> accepted; // [extreme, other]
  for (std::size_t i = 0; i < mutants.size(); ++i) {
    const std::string line = info_line(infos[i].out, "steps to");
    const auto colon = line.rfind(": ");
    const double steps = colon == std::string::npos ? 1e300 : std::atof(line.c_str() + colon + 2);
    if (infos[i].code != 0 || !(steps <= max_run_steps)) continue;
    if (i < controls)
      run_mutants.push_back(i);
    else
      accepted[mutants[i].base][mutants[i].extreme ? 0 : 1].push_back(i);
  }
  for (const auto& [base, lists] : accepted) {
    std::size_t wanted = static_cast<std::size_t>(runs_per_scene * rounds);
    for (const auto& list : lists) {
      const std::size_t take = std::min(wanted, list.size());
      for (std::size_t k = 0; k < take; ++k)
        run_mutants.push_back(list[k * list.size() / take]);
      wanted -= take;
    }
  }
  std::vector<Job> run_jobs;
  for (std::size_t i : run_mutants) {
    run_jobs.push_back({{"run", scenes[i].string(), "--out", stems[i] + ".out", "--quiet"},
                        dir,
                        stems[i] + ".run.out",
                        stems[i] + ".run.err"});
  }
  const std::vector<Outcome> runs = run_all(run_jobs, parallel);
  Tally run_tally;
  for (std::size_t r = 0; r < run_mutants.size(); ++r) {
    const std::size_t i = run_mutants[r];
    check(mutants[i], run_jobs[r], runs[r], scenes[i]);
    if (i < controls)
      EXPECT_EQ(runs[r].code, 0) << "the base scene " << mutants[i].base << " does not run:\n"
                                 << runs[r].err;
    else
      run_tally.add(runs[r], mutants[i], scenes[i]);
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
  const double info_seconds = std::chrono::duration<double>(info_done - started).count();
  double cpu_seconds = 0;
  for (const auto* outcomes : {&infos, &runs})
    for (const Outcome& o : *outcomes)
      cpu_seconds += o.cpu_seconds;

  // the mutants must reach each outcome, or the generator tests less than it seems to
  const int n = info_tally.total();
  EXPECT_GE(n, 300 * rounds);
  EXPECT_GT(info_tally.codes[0], 0) << "no mutant was accepted";
  EXPECT_GT(info_tally.codes[2], n / 2) << "fewer than half the mutants were refused";
  EXPECT_GE(run_tally.total(), 6) << "too few runs";

  std::set<std::string> distinct;
  for (const Tally* t : {&info_tally, &run_tally})
    for (const auto& [line, count] : t->lines)
      distinct.insert(line);
  std::printf("\nfuzz: %d mutants of 3 scenes (seed %#llx), %d processes at a time\n", n,
              static_cast<unsigned long long>(seed), parallel);
  std::printf("  %-12s %6s %6s %6s %6s %6s\n", "", "total", "exit 0", "exit 1", "exit 2", "other");
  for (const auto& [what, t] : {std::pair<const char*, Tally*>{"fdemcl info", &info_tally},
                                std::pair<const char*, Tally*>{"fdemcl run", &run_tally}})
    std::printf("  %-12s %6d %6d %6d %6d %6d\n", what, t->total(), t->codes[0], t->codes[1],
                t->codes[2], t->total() - t->codes[0] - t->codes[1] - t->codes[2]);
  std::printf("  distinct first lines of error messages: %zu\n", distinct.size());
  std::printf("  slowest info %.1f s (the limit is %lld s): %s\n", info_tally.slowest,
              static_cast<long long>(time_limit.count()), info_tally.slowest_mutant.c_str());
  std::printf("  slowest run %.1f s: %s\n", run_tally.slowest, run_tally.slowest_mutant.c_str());
  std::printf("  wall time %.1f s (info %.1f s, runs %.1f s), the processes' CPU time %.1f s\n",
              seconds, info_seconds, seconds - info_seconds, cpu_seconds);
  std::printf("  runs:\n");
  for (std::size_t r = 0; r < run_mutants.size(); ++r) {
    const Mutant& m = mutants[run_mutants[r]];
    std::printf(
        "    exit %2d  %s %d (%s)%s%s\n", runs[r].exited ? runs[r].code : -1, m.base.c_str(), m.id,
        shortened(m.description, 70).c_str(), runs[r].code > 0 ? ": " : "",
        runs[r].code > 0 ? shortened(first_line(runs[r].err, scenes[run_mutants[r]]), 100).c_str()
                         : "");
  }
  std::map<int, std::vector<std::string>> by_count;
  for (const Tally* t : {&info_tally, &run_tally})
    for (const auto& [line, count] : t->lines)
      by_count[-count].push_back(line);
  std::printf("  most frequent:\n");
  int shown = 0;
  for (const auto& [count, lines] : by_count)
    for (const auto& line : lines)
      if (shown++ < 8) std::printf("  %5d  %s\n", -count, shortened(line, 150).c_str());

  RecordProperty("mutants", n);
  RecordProperty("info_exit_0", info_tally.codes[0]);
  RecordProperty("info_exit_1", info_tally.codes[1]);
  RecordProperty("info_exit_2", info_tally.codes[2]);
  RecordProperty("runs", run_tally.total());
  RecordProperty("run_exit_0", run_tally.codes[0]);
  RecordProperty("run_exit_1", run_tally.codes[1]);
  RecordProperty("run_exit_2", run_tally.codes[2]);
  RecordProperty("distinct_error_first_lines", static_cast<int>(distinct.size()));
  RecordProperty("wall_seconds", fmt::format("{:.1f}", seconds));
  RecordProperty("cpu_seconds", fmt::format("{:.1f}", cpu_seconds));
}

} // namespace
