// `fdemcl bench` (DESIGN.md "Performance principles"). What it runs, and why:
//
// - elastic:   a structured rectangle (gmsh Transfinite, Alternate diagonals) of one elastic
//              material: compute_triangle_forces -> integrate_nodes.
// - joints:    the same rectangle as a fracture region (a linear joint on every interior edge,
//              kn = ks = 6e9 Pa/m) with infinite strengths: nothing can break, so the plan has
//              no fracture checks and no contact: + compute_joint_forces (intact path).
// - fractured: the rectangle cut into separate 8 x 8-cell blocks that touch (no shared nodes,
//              so several bodies: contact is on), each block a fracture region as above but
//              with finite (1e12 Pa, never reached) strengths, so the joints run the fracture
//              path a blasting scene runs (WITH_FRACTURE, WITH_CONTACT). Gravity presses the
//              blocks onto each other and onto the fixed base: every triangle on a block face
//              is in candidate pairs with the triangles across the face (about 0.47 pairs per
//              triangle); those pairs have no joint between them, so compute_contact_forces
//              runs its full edge clipping and friction on each. About a fifth of the pairs
//              (two face triangles of one block that an intact joint joins: 9408 of 47266 at
//              1e5 triangles) take the kernel's short path instead, as a pair across a
//              still-acting broken joint does; the traffic table counts every pair as a full
//              one. Nothing breaks and nothing travels far, so the broad phase is built once,
//              before the timed loop.
// All three: rock of 2700 kg/m3, E = 50 GPa, nu = 0.25, cells of 0.1 m, gravity, the base
// fixed; dt the solver's stable step ("auto", found once per kind on the smallest mesh, then
// set, so every size runs exactly the same number of steps); histories sampled only at the
// start and the end, no frames, the status block every 50 steps (the default). A step's time
// is the median over the loop's status intervals (RunResult::interval_seconds, at least 10 of
// them) divided by 50, so it holds what a production run's loop holds apart from history
// sampling (the step kernels, the status reads and their reductions) while bursts of other
// work on a shared machine barely move it; the whole loop's mean is reported beside it.
//
// Each case runs in-process through load_scene + run_scene; the per-kernel split comes from
// summary.json's kernel_time_share (OpenCL profiling events of one step per status read)
// times the time per step, so each kernel also carries its share of the host's overhead.
#include "bench.hpp"

#include "device.hpp"
#include "output.hpp"
#include "scene.hpp"
#include "solver.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unistd.h>

namespace fdemcl {

namespace fs = std::filesystem;

// Steps between status reads in the bench's scenes, as in a production run (the default).
constexpr int status_interval = 50;

// ---------------------------------------------------------------------------------------------
// Global memory traffic of the step kernels, counted from their arguments (kernels/*.cl) for
// the feature plans of the bench's scenes: no damping (tri_eta, tri_damping_work and the
// velocity terms are compiled out), no initial stress (tri_sigma0), no prescribed velocity, no
// loaded boundary edges, no gas. Conventions:
// - every access to an element's own data counts once; data gathered through node indices
//   counts once per access (3 u per triangle), as if nothing stayed in cache between elements:
//   the traffic of a cache-less machine, which real caches can only lower;
// - a value read twice by one work item (tri_f0inv in compute_triangle_forces, v in
//   compute_contact_forces) counts once;
// - read + write of the same value counts twice;
// - the per-model parameter table of the joints (JOINT_PARAMS REALs per model, the same few
//   for every joint) stays in cache and is not counted; nor are the status block's atomics
//   (only on an inverted triangle or a new break) or the reaction work of constrained nodes
//   (ACC read + write at the fixed base nodes only, O(sqrt N));
// - the reductions at status reads (every 50 steps) are not counted.
// Bytes are ints + reals x sizeof(REAL) + accs x sizeof(ACC).
namespace {

enum class Per { triangle, joint, joint_fracture, pair, node, slot, contact_node, contact_slot };

const char* per_name(Per p) {
  switch (p) {
  case Per::triangle:
    return "triangle";
  case Per::joint:
    return "joint";
  case Per::joint_fracture:
    return "joint (fracture)";
  case Per::pair:
    return "pair";
  case Per::node:
    return "node";
  case Per::slot:
    return "slot";
  case Per::contact_node:
    return "node (contact)";
  case Per::contact_slot:
    return "contact slot";
  }
  return "?";
}

struct TrafficRow {
  const char* kernel;
  Per per;
  const char* what; // argument: type, access
  int ints;         // bytes of int data
  int reals;        // REAL values
  int accs;         // ACC values
};

constexpr const char* k_tri = "compute_triangle_forces";
constexpr const char* k_joint = "compute_joint_forces";
constexpr const char* k_contact = "compute_contact_forces";
constexpr const char* k_nodes = "integrate_nodes";
constexpr const char* k_discrete = "update_discrete_triangles";

// clang-format off
constexpr TrafficRow traffic_table[] = {
  // compute_triangle_forces (triangles.cl), per triangle: 16 + 19 REAL
  {k_tri, Per::triangle, "tri_nodes: int4, read",                          16,  0, 0},
  {k_tri, Per::triangle, "tri_f0inv: REAL4, read (twice, once from DRAM)",  0,  4, 0},
  {k_tri, Per::triangle, "tri_area: REAL, read",                             0,  1, 0},
  {k_tri, Per::triangle, "tri_lame: REAL2, read",                            0,  2, 0},
  {k_tri, Per::triangle, "u: 3 x REAL2 gathered, read",                      0,  6, 0},
  {k_tri, Per::triangle, "slot_force: 3 x REAL2, write",                     0,  6, 0},
  // compute_joint_forces (joints.cl), per joint: 20 + 14 REAL
  {k_joint, Per::joint, "joint_nodes: int4, read",                          16,  0, 0},
  {k_joint, Per::joint, "joint_ref: REAL2, read",                            0,  2, 0},
  {k_joint, Per::joint, "joint_param: int, read",                            4,  0, 0},
  {k_joint, Per::joint, "u: 4 x REAL2 gathered, read",                       0,  8, 0},
  {k_joint, Per::joint, "slot_force: 2 x REAL2 (the a face's), write",       0,  4, 0},
  // ... with WITH_FRACTURE (joints that can break keep their work), per joint: + 8 + 20 REAL
  // + 2 ACC
  {k_joint, Per::joint_fracture, "joint_flags: int, read + write",           8,  0, 0},
  {k_joint, Per::joint_fracture, "joint_state: REAL4, read + write",         0,  8, 0},
  {k_joint, Per::joint_fracture, "v: 4 x REAL2 gathered, read (work)",       0,  8, 0},
  {k_joint, Per::joint_fracture, "slot_force: 2 x REAL2 read (last forces, work)", 0, 4, 0},
  {k_joint, Per::joint_fracture, "joint_work: ACC, read + write",            0,  0, 2},
  // compute_contact_forces (contact.cl), per candidate pair in contact (no acting joint):
  // 44 + 72 REAL + 2 ACC. A pair an acting joint joins reads joint_flags (4), not X, u or the
  // springs (it writes them zero): 48 + 36 REAL + 2 ACC; counted as a full pair here.
  {k_contact, Per::pair, "pairs: int2, read",                                8,  0, 0},
  {k_contact, Per::pair, "pair_joint: int, read",                            4,  0, 0},
  {k_contact, Per::pair, "tri_nodes: 2 x int4 gathered, read",              32,  0, 0},
  {k_contact, Per::pair, "X: 6 x REAL2 gathered, read",                      0, 12, 0},
  {k_contact, Per::pair, "u: 6 x REAL2 gathered, read",                      0, 12, 0},
  {k_contact, Per::pair, "v: 6 x REAL2 gathered, read (twice, once from DRAM)", 0, 12, 0},
  {k_contact, Per::pair, "friction: 6 x REAL, read + write",                 0, 12, 0},
  {k_contact, Per::pair, "contact_force: 6 x REAL2, read (work) + write",    0, 24, 0},
  {k_contact, Per::pair, "contact_work: ACC, read + write",                  0,  0, 2},
  // integrate_nodes (nodes.cl): per node 8 + 9 REAL, per gathered slot 4 + 2 REAL (a joint's
  // slot is gathered twice: by its a nodes and, negated, by its b nodes)
  {k_nodes, Per::node, "slot_offset: int, read (offset[i+1] is node i+1's offset[i])", 4, 0, 0},
  {k_nodes, Per::node, "inv_mass: REAL, read",                               0,  1, 0},
  {k_nodes, Per::node, "node_fix: int, read",                                4,  0, 0},
  {k_nodes, Per::node, "v: REAL2, read + write",                             0,  4, 0},
  {k_nodes, Per::node, "u: REAL2, read + write",                             0,  4, 0},
  {k_nodes, Per::slot, "slot_index: int, read",                              4,  0, 0},
  {k_nodes, Per::slot, "slot_force: REAL2 gathered, read",                   0,  2, 0},
  // ... with WITH_CONTACT: per node + 4, per contact slot (6 per pair) + 4 + 2 REAL
  {k_nodes, Per::contact_node, "contact_offset: int, read",                  4,  0, 0},
  {k_nodes, Per::contact_slot, "contact_index: int, read",                   4,  0, 0},
  {k_nodes, Per::contact_slot, "contact_force: REAL2 gathered, read",        0,  2, 0},
  // update_discrete_triangles (discrete.cl), in place of the triangle and node kernels on a
  // fully discrete mesh: per triangle 28 + 34 REAL (its 3 nodes' u, v read + written, u read
  // once), per gathered slot (not the triangle's own) 4 + 2 REAL
  {k_discrete, Per::triangle, "tri_nodes: int4, read",                       16,  0, 0},
  {k_discrete, Per::triangle, "tri_f0inv: REAL4, read",                       0,  4, 0},
  {k_discrete, Per::triangle, "tri_area: REAL, read",                         0,  1, 0},
  {k_discrete, Per::triangle, "tri_lame: REAL2, read",                        0,  2, 0},
  {k_discrete, Per::triangle, "corner_offset: 3 x int, read",                12,  0, 0},
  {k_discrete, Per::triangle, "inv_mass: 3 x REAL, read",                     0,  3, 0},
  {k_discrete, Per::triangle, "node_fix: 3 x int, read",                     12,  0, 0},
  {k_discrete, Per::triangle, "u: 3 x REAL2, read + write",                   0, 12, 0},
  {k_discrete, Per::triangle, "v: 3 x REAL2, read + write",                   0, 12, 0},
  {k_discrete, Per::slot, "corner_index: int, read",                          4,  0, 0},
  {k_discrete, Per::slot, "slot_force: REAL2 gathered, read",                 0,  2, 0},
  {k_discrete, Per::contact_node, "contact_offset: int, read",                4,  0, 0},
  {k_discrete, Per::contact_slot, "contact_index: int, read",                 4,  0, 0},
  {k_discrete, Per::contact_slot, "contact_force: REAL2 gathered, read",      0,  2, 0},
};
// clang-format on

long row_bytes(const TrafficRow& r, int real_bytes, int acc_bytes) {
  return r.ints + long(r.reals) * real_bytes + long(r.accs) * acc_bytes;
}

double items(Per p, const StepCounts& c) {
  switch (p) {
  case Per::triangle:
    return double(c.triangles);
  case Per::joint:
    return double(c.joints);
  case Per::joint_fracture:
    return c.fracture ? double(c.joints) : 0.0;
  case Per::pair:
    return c.contact ? double(c.contact_pairs) : 0.0;
  case Per::node:
    return double(c.nodes);
  case Per::slot:
    return double(c.slots);
  case Per::contact_node:
    return c.contact ? double(c.nodes) : 0.0;
  case Per::contact_slot:
    return c.contact ? 6.0 * double(c.contact_pairs) : 0.0;
  }
  return 0.0;
}

} // namespace

std::vector<TrafficTerm> traffic_per_item(int real_bytes, int acc_bytes) {
  std::vector<TrafficTerm> out;
  for (const auto& r : traffic_table) {
    auto it = std::find_if(out.begin(), out.end(), [&](const TrafficTerm& t) {
      return t.kernel == r.kernel && t.per == per_name(r.per);
    });
    if (it == out.end()) {
      out.push_back({r.kernel, per_name(r.per), 0});
      it = out.end() - 1;
    }
    it->bytes += row_bytes(r, real_bytes, acc_bytes);
  }
  return out;
}

std::vector<KernelTraffic> step_traffic(const StepCounts& counts, int real_bytes, int acc_bytes) {
  std::vector<KernelTraffic> out;
  for (const char* k : {k_tri, k_joint, k_contact, k_nodes, k_discrete}) {
    const std::string_view name = k;
    if ((name == k_tri || name == k_nodes) && counts.discrete) continue;
    if (name == k_discrete && !counts.discrete) continue;
    if (name == k_joint && counts.joints == 0) continue;
    if (name == k_contact && !(counts.contact && counts.contact_pairs > 0)) continue;
    KernelTraffic kt{k, 0.0};
    for (const auto& r : traffic_table)
      if (name == r.kernel)
        kt.bytes += items(r.per, counts) * double(row_bytes(r, real_bytes, acc_bytes));
    out.push_back(kt);
  }
  return out;
}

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
  return std::clamp(std::lround(target / double(std::max(1L, elements))), 10L * status_interval,
                    4000L);
}

namespace {

// ---------------------------------------------------------------------------------------------
// A small JSON value: parses summary.json, writes bench.json.

struct Json {
  enum class Type { null, boolean, number, string, array, object };
  Type type = Type::null;
  bool boolean = false;
  double number = 0;
  std::string text;
  std::vector<Json> items;
  std::vector<std::pair<std::string, Json>> members;

  Json() = default;
  Json(double v) : type(Type::number), number(v) {}
  Json(int v) : type(Type::number), number(v) {}
  Json(long v) : type(Type::number), number(double(v)) {}
  Json(bool v) : type(Type::boolean), boolean(v) {}
  Json(const char* v) : type(Type::string), text(v) {}
  Json(std::string v) : type(Type::string), text(std::move(v)) {}
  static Json object() {
    Json j;
    j.type = Type::object;
    return j;
  }
  static Json array() {
    Json j;
    j.type = Type::array;
    return j;
  }
  Json& set(std::string key, Json value) {
    members.emplace_back(std::move(key), std::move(value));
    return *this;
  }
  const Json* get(std::string_view key) const {
    for (const auto& [k, v] : members)
      if (k == key) return &v;
    return nullptr;
  }
  double num(std::string_view key, double fallback = 0) const {
    const Json* v = get(key);
    return v && v->type == Type::number ? v->number : fallback;
  }
};

class JsonParser {
public:
  explicit JsonParser(const std::string& s) : s_(s) {}
  Json parse() {
    Json v = value();
    space();
    if (i_ != s_.size()) fail("trailing text");
    return v;
  }

private:
  [[noreturn]] void fail(const char* what) {
    throw std::runtime_error(fmt::format("JSON: {} at offset {}", what, i_));
  }
  void space() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
  }
  bool eat(char c) {
    space();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  std::string string() {
    if (!eat('"')) fail("expected a string");
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\' && i_ < s_.size()) {
        const char e = s_[i_++];
        switch (e) {
        case 'n':
          c = '\n';
          break;
        case 't':
          c = '\t';
          break;
        case 'r':
          c = '\r';
          break;
        case 'b':
          c = '\b';
          break;
        case 'f':
          c = '\f';
          break;
        case 'u': { // keeps ASCII, replaces the rest: enough for reading numbers back
          const unsigned code = std::stoul(s_.substr(i_, 4), nullptr, 16);
          i_ += 4;
          c = code < 128 ? char(code) : '?';
          break;
        }
        default:
          c = e;
        }
      }
      out += c;
    }
    if (!eat('"')) fail("unterminated string");
    return out;
  }
  Json value() {
    space();
    if (i_ >= s_.size()) fail("unexpected end");
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      Json o = Json::object();
      if (eat('}')) return o;
      do {
        std::string key = string();
        if (!eat(':')) fail("expected ':'");
        o.set(std::move(key), value());
      } while (eat(','));
      if (!eat('}')) fail("expected '}'");
      return o;
    }
    if (c == '[') {
      ++i_;
      Json a = Json::array();
      if (eat(']')) return a;
      do
        a.items.push_back(value());
      while (eat(','));
      if (!eat(']')) fail("expected ']'");
      return a;
    }
    if (c == '"') return Json(string());
    for (auto [word, v] : {std::pair{"true", 1}, {"false", 0}, {"null", -1}})
      if (s_.compare(i_, std::strlen(word), word) == 0) {
        i_ += std::strlen(word);
        return v < 0 ? Json() : Json(v == 1);
      }
    char* end = nullptr;
    const double x = std::strtod(s_.c_str() + i_, &end);
    if (end == s_.c_str() + i_) fail("unexpected character");
    i_ = static_cast<std::size_t>(end - s_.c_str());
    return Json(x);
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

void append_quoted(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += fmt::format("\\u{:04x}", int(c));
    } else {
      out += c;
    }
  }
  out += '"';
}

void dump(std::string& out, const Json& v, int depth) {
  const auto newline = [&](int d) { out += '\n' + std::string(2 * d, ' '); };
  switch (v.type) {
  case Json::Type::null:
    out += "null";
    break;
  case Json::Type::boolean:
    out += v.boolean ? "true" : "false";
    break;
  case Json::Type::number:
    out += std::isfinite(v.number) ? fmt::format("{}", v.number) : "null";
    break;
  case Json::Type::string:
    append_quoted(out, v.text);
    break;
  case Json::Type::array:
    out += '[';
    for (std::size_t i = 0; i < v.items.size(); ++i) {
      out += i ? "," : "";
      newline(depth + 1);
      dump(out, v.items[i], depth + 1);
    }
    if (!v.items.empty()) newline(depth);
    out += ']';
    break;
  case Json::Type::object:
    out += '{';
    for (std::size_t i = 0; i < v.members.size(); ++i) {
      out += i ? "," : "";
      newline(depth + 1);
      append_quoted(out, v.members[i].first);
      out += ": ";
      dump(out, v.members[i].second, depth + 1);
    }
    if (!v.members.empty()) newline(depth);
    out += '}';
    break;
  }
}

// ---------------------------------------------------------------------------------------------
// The generated meshes and scenes.

enum class Kind { elastic, joints, fractured };
constexpr Kind all_kinds[] = {Kind::elastic, Kind::joints, Kind::fractured};

const char* kind_name(Kind k) {
  return k == Kind::elastic ? "elastic" : k == Kind::joints ? "joints" : "fractured";
}

constexpr double cell = 0.1;   // m
constexpr int block_cells = 8; // fractured: cells along a block's side

// nx x ny cells, two triangles each (Alternate diagonals).
const char* rect_geo =
    R"(// fdemcl bench: a structured rectangle of nx x ny square cells of side h, two triangles
// each with alternating diagonals (written by `fdemcl bench`).
If (!Exists(nx)) nx = 10; EndIf
If (!Exists(ny)) ny = 10; EndIf
If (!Exists(h)) h = 0.1; EndIf
Point(1) = {0, 0, 0};
Point(2) = {nx * h, 0, 0};
Point(3) = {nx * h, ny * h, 0};
Point(4) = {0, ny * h, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = nx + 1;
Transfinite Curve{2, 4} = ny + 1;
Transfinite Surface{1} = {1, 2, 3, 4} Alternate;
Physical Surface("rock") = {1};
Physical Curve("base") = {1};
)";

// bx x by blocks of b x b cells; each block has its own points and lines, so blocks that touch
// share no nodes (separate bodies).
const char* blocks_geo =
    R"(// fdemcl bench: bx x by separate square blocks of b x b structured cells of side h that
// touch but share no points, lines or nodes (written by `fdemcl bench`).
If (!Exists(bx)) bx = 2; EndIf
If (!Exists(by)) by = 2; EndIf
If (!Exists(b)) b = 8; EndIf
If (!Exists(h)) h = 0.1; EndIf
Geometry.AutoCoherence = 0; // keep coincident corner points apart
base() = {};
blocks() = {};
For j In {0 : by - 1}
  For i In {0 : bx - 1}
    x0 = i * b * h;
    y0 = j * b * h;
    p1 = newp; Point(p1) = {x0, y0, 0};
    p2 = newp; Point(p2) = {x0 + b * h, y0, 0};
    p3 = newp; Point(p3) = {x0 + b * h, y0 + b * h, 0};
    p4 = newp; Point(p4) = {x0, y0 + b * h, 0};
    l1 = newl; Line(l1) = {p1, p2};
    l2 = newl; Line(l2) = {p2, p3};
    l3 = newl; Line(l3) = {p3, p4};
    l4 = newl; Line(l4) = {p4, p1};
    loop = newll; Curve Loop(loop) = {l1, l2, l3, l4};
    s = news; Plane Surface(s) = {loop};
    Transfinite Curve{l1, l2, l3, l4} = b + 1;
    Transfinite Surface{s} = {p1, p2, p3, p4} Alternate;
    blocks() += {s};
    If (j == 0) base() += {l1}; EndIf
  EndFor
EndFor
Physical Surface("rock") = {blocks()};
Physical Curve("base") = {base()};
)";

struct MeshPlan {
  long n = 0;         // cells per side (elastic, joints) or blocks per side (fractured)
  long triangles = 0; // exact
  long joints = 0;    // exact: interior edges of each fracture region
};

MeshPlan mesh_plan(Kind kind, long target) {
  MeshPlan m;
  if (kind == Kind::fractured) {
    const long b = block_cells;
    m.n = std::max(1L, std::lround(std::sqrt(double(target) / (2.0 * b * b))));
    m.triangles = 2 * b * b * m.n * m.n;
    m.joints = (3 * b * b - 2 * b) * m.n * m.n; // interior edges of a b x b block
  } else {
    m.n = std::max(2L, std::lround(std::sqrt(double(target) / 2.0)));
    m.triangles = 2 * m.n * m.n;
    // edges: n (n + 1) horizontal, n (n + 1) vertical, n^2 diagonals; 4 n on the boundary
    m.joints = kind == Kind::joints ? 3 * m.n * m.n - 2 * m.n : 0;
  }
  return m;
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

// The scene of one case: dt <= 0 means "auto" (to find the stable step).
std::string scene_text(Kind kind, const MeshPlan& m, double dt, long steps) {
  const bool blocks = kind == Kind::fractured;
  const double end_time = dt > 0 ? double(steps) * dt : 1.0;
  std::string s = fmt::format(
      "# fdemcl bench: {} scene, {} triangles, {} joints (written by `fdemcl bench`)\n"
      "[run]\nname = \"bench_{}_{}\"\nend_time = {:.17g}\ndt = {}\nstatus_interval = {}\n\n"
      "[mesh]\nfile = \"{}\"\nparameters = {}\n\n"
      "[[material]]\nregion = \"rock\"\ndensity = 2700.0\nyoung = 50.0e9\npoisson = 0.25\n",
      kind_name(kind), m.triangles, m.joints, kind_name(kind), m.triangles, end_time,
      dt > 0 ? fmt::format("{:.17g}", dt) : std::string("\"auto\""), status_interval,
      blocks ? "blocks.geo" : "rect.geo",
      blocks ? fmt::format("{{ bx = {0}, by = {0}, b = {1}, h = {2} }}", m.n, block_cells, cell)
             : fmt::format("{{ nx = {0}, ny = {0}, h = {1} }}", m.n, cell));
  if (kind == Kind::joints)
    s += "fracture = \"linear\"     # a joint on every interior edge that can never break\n"
         "kn = 6.0e9\nks = 6.0e9\ntensile_strength = inf\ncohesion = inf\nfriction_angle = 30.0\n";
  if (kind == Kind::fractured)
    s += "fracture = \"linear\"     # finite strengths: the fracture path runs, nothing breaks\n"
         "kn = 6.0e9\nks = 6.0e9\ntensile_strength = 1.0e12\ncohesion = 1.0e12\n"
         "friction_angle = 30.0\n";
  s += "\n[[boundary]]\ncurve = \"base\"\ntype = \"fixed\"\n\n[gravity]\ng = [0.0, -9.81]\n\n";
  // samples at the start and at the end only; no frames
  s += fmt::format("[output]\nhistory_interval = {:.17g}\nframe_interval = 0.0\n", end_time);
  return s;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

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

  // Runs one scene; returns the summary (empty object when the run's outputs are gone).
  RunResult run(const fs::path& scene_file, const std::string& precision, Json& summary,
                const fs::path& out) {
    const Scene scene = load_scene(scene_file, {"run.precision=" + toml_string(precision),
                                                "run.device=" + toml_string(o.device)});
    RunOptions ro;
    ro.out_dir = out;
    ro.quiet = true;
    ro.separate_kernels = o.separate_kernels;
    const RunResult r = run_scene(scene, ro);
    summary = JsonParser(read_file(out / "summary.json")).parse();
    std::error_code ignored;
    if (!o.keep) fs::remove_all(out, ignored);
    return r;
  }

  // The stable step of a kind, from its smallest mesh (the cells are the same at every size).
  double stable_dt(Kind kind, const MeshPlan& m) {
    const fs::path file = dir / fmt::format("{}_probe.toml", kind_name(kind));
    write_file(file, scene_text(kind, m, 0, 0));
    return prepare_run(load_scene(file), false)->step.dt;
  }

  BenchCase measure(Kind kind, long target, const MeshPlan& m, double dt, long steps,
                    const std::string& precision) {
    BenchCase c;
    c.kind = kind_name(kind);
    c.precision = precision;
    c.target = target;
    c.dt = dt;
    const std::string name = fmt::format("{}_{}", kind_name(kind), m.triangles);
    const fs::path file = dir / (name + ".toml");
    if (!fs::exists(file)) write_file(file, scene_text(kind, m, dt, steps));
    Json s;
    const RunResult r = run(file, precision, s, dir / (name + "_" + precision));
    c.status = r.completed ? "completed" : "unstable: " + r.message;
    c.triangles = long(s.num("triangles"));
    c.joints = long(s.num("joints"));
    c.nodes = long(s.num("nodes"));
    const Json* contact = s.get("contact");
    const bool contact_on = contact && contact->get("active") && contact->get("active")->boolean;
    c.contact_pairs = contact_on ? long(contact->num("candidate_pairs")) : 0;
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
      c.seconds_per_step = t[t.size() / 2] / status_interval;
    }
    const double per_pass = c.seconds_per_step;
    c.updates_per_second = per_pass > 0 ? elements / per_pass : 0;
    StepCounts counts;
    counts.triangles = c.triangles;
    counts.joints = c.joints;
    counts.nodes = c.nodes;
    const Json* shares = s.get("kernel_time_share");
    counts.discrete = shares && shares->get(k_discrete);
    // gathers; no loaded boundary edges, no gas
    counts.slots = (counts.discrete ? 0 : 3 * c.triangles) + 4 * c.joints;
    counts.contact_pairs = c.contact_pairs;
    counts.contact = contact_on;
    counts.fracture = kind == Kind::fractured;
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
      k.share = shares ? shares->num(t.kernel) : 0;
      k.seconds_per_step = k.share * per_pass;
      k.bytes_per_step = t.bytes;
      c.kernels.push_back(k);
    }
    return c;
  }
};

Kind parse_kind(const std::string& s) {
  for (Kind k : all_kinds)
    if (s == kind_name(k)) return k;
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
  std::vector<Kind> kinds;
  for (const auto& k : o.kinds)
    kinds.push_back(parse_kind(k));
  if (kinds.empty()) kinds.assign(std::begin(all_kinds), std::end(all_kinds));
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
  write_file(tmp.path / "rect.geo", rect_geo);
  write_file(tmp.path / "blocks.geo", blocks_geo);
  Runner runner{o, info, tmp.path, info.fp64 ? 8 : 4};

  for (Kind kind : kinds) {
    const MeshPlan smallest = mesh_plan(kind, sizes.front());
    const double dt = runner.stable_dt(kind, smallest);
    // warm-up: the first launch of each kernel compiles it on PoCL; 60 steps pass a status read
    for (const auto& p : precisions) {
      if (p == "double" && !info.fp64) continue;
      const fs::path file = tmp.path / fmt::format("{}_warmup.toml", kind_name(kind));
      write_file(file, scene_text(kind, smallest, dt, 60));
      Json ignored;
      runner.run(file, p, ignored, tmp.path / fmt::format("{}_warmup_{}", kind_name(kind), p));
    }
    for (long target : sizes) {
      const MeshPlan m = mesh_plan(kind, target);
      const long steps = o.steps > 0 ? o.steps : bench_steps(m.triangles + m.joints);
      for (const auto& p : precisions) {
        if (p == "double" && !info.fp64) {
          BenchCase c;
          c.kind = kind_name(kind);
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
  s += fmt::format("{:<9} {:<6} {:>8} {:>8} {:>8} {:>7} {:>5} {:>7} {:>8} {:>6} {:>7} {:>6} | "
                   "{:>8} {:>8} {:>8} {:>8} {:>9}\n",
                   "kind", "prec", "triangles", "joints", "nodes", "pairs", "steps", "wall s",
                   "Mupd/s", "B/upd", "GB/s", "copy%", "triangle", "joint", "contact", "nodes",
                   "tri+nodes");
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
                     "{:>7.2f} {:>5.0f}% | {} {} {} {} {:>9}\n",
                     c.kind, c.precision, c.triangles, c.joints, c.nodes, c.contact_pairs, c.steps,
                     c.wall_seconds, 1e-6 * c.updates_per_second, c.bytes_per_element_step, c.gbps,
                     100 * c.copy_fraction, kernel_us(k_tri), kernel_us(k_joint),
                     kernel_us(k_contact), kernel_us(k_nodes), kernel_us(k_discrete));
  }
  s += "(wall s: the whole step loop; Mupd/s, GB/s and the kernel columns from the median time per "
       "step over the status intervals; kernel columns: us per step, the profiled share of each "
       "step kernel times the time per step; tri+nodes: update_discrete_triangles, which "
       "replaces the triangle and node kernels on a fully discrete mesh; B/upd: bytes a step moves "
       "per triangle or joint, "
       "from the kernels' arguments)\n";
  return s;
}

std::string bench_json(const BenchReport& r) {
  Json root = Json::object();
  root.set("fdemcl_bench", 1).set("date", now_text());
  root.set("device", Json::object()
                         .set("name", r.device_name)
                         .set("description", r.device)
                         .set("gpu", r.is_gpu)
                         .set("fp64", r.fp64));
  root.set("copy", Json::object()
                       .set("gbps", r.copy_gbps)
                       .set("bytes_per_array", r.copy_bytes)
                       .set("best_seconds", r.copy_seconds)
                       .set("repeats", r.copy_repeats)
                       .set("gbps_before_cases", r.copy_gbps_before)
                       .set("gbps_after_cases", r.copy_gbps_after)
                       .set("method", "out[i] = in[i] over float4 arrays, (read + write bytes) / "
                                      "best event time"));
  root.set("launch_overhead",
           Json::object()
               .set("launches", r.launch_repeats)
               .set("wall_seconds", r.launch_wall)
               .set("event_seconds", r.launch_event)
               .set("event_start_interval_seconds", r.launch_interval)
               .set("round_trip_seconds", r.launch_round_trip)
               .set("method", "empty kernel of one work group: wall clock of back-to-back "
                              "launches / count; mean event END - START; mean START to next "
                              "START; median of launch + clFinish"));
  Json model = Json::object();
  for (const auto& [label, real] : {std::pair{"double", 8}, {"float", 4}}) {
    Json terms = Json::array();
    for (const auto& t : traffic_per_item(real, r.fp64 ? 8 : 4))
      terms.items.push_back(
          Json::object().set("kernel", t.kernel).set("per", t.per).set("bytes", t.bytes));
    model.set(label, terms);
  }
  root.set("bytes_per_item", model);
  Json cases = Json::array();
  for (const auto& c : r.cases) {
    Json kernels = Json::object();
    for (const auto& k : c.kernels)
      kernels.set(k.name, Json::object()
                              .set("share", k.share)
                              .set("seconds_per_step", k.seconds_per_step)
                              .set("bytes_per_step", k.bytes_per_step)
                              .set("gbps", k.seconds_per_step > 0
                                               ? k.bytes_per_step / k.seconds_per_step / 1e9
                                               : 0.0));
    cases.items.push_back(Json::object()
                              .set("kind", c.kind)
                              .set("precision", c.precision)
                              .set("status", c.status)
                              .set("target_triangles", c.target)
                              .set("triangles", c.triangles)
                              .set("joints", c.joints)
                              .set("nodes", c.nodes)
                              .set("contact_pairs", c.contact_pairs)
                              .set("steps", c.steps)
                              .set("dt", c.dt)
                              .set("wall_seconds", c.wall_seconds)
                              .set("seconds_per_step", c.seconds_per_step)
                              .set("status_intervals", c.intervals)
                              .set("mean_seconds_per_step", c.mean_seconds_per_step)
                              .set("element_updates_per_second", c.updates_per_second)
                              .set("bytes_per_element_step", c.bytes_per_element_step)
                              .set("gbps", c.gbps)
                              .set("copy_fraction", c.copy_fraction)
                              .set("kernels", kernels));
  }
  root.set("cases", cases);
  std::string out;
  dump(out, root, 0);
  return out + "\n";
}

int bench_command(const BenchOptions& options) {
  const BenchReport report = run_bench(options);
  std::fputs(bench_table(report).c_str(), stdout);
  std::fflush(stdout);
  if (!options.json.empty()) {
    if (options.json.has_parent_path()) fs::create_directories(options.json.parent_path());
    const std::string text = bench_json(report);
    write_atomically(options.json, [&](const fs::path& tmp) { write_file(tmp, text); });
    if (!options.quiet) std::fprintf(stderr, "bench: results in %s\n", options.json.c_str());
  }
  for (const auto& c : report.cases)
    if (c.status.rfind("unstable", 0) == 0) return 1;
  return 0;
}

} // namespace fdemcl
