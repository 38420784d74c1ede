#include "bench_scenes.hpp"

#include "atomic_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fdemcl {

namespace {

constexpr double cell = 0.1;   // m
constexpr int block_cells = 8; // fractured: cells along a block's side

// nx x ny cells, two triangles each (Alternate diagonals).
const char* const rect_geo =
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
const char* const blocks_geo =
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

} // namespace

const char* bench_kind_name(BenchKind k) {
  return k == BenchKind::elastic ? "elastic" : k == BenchKind::joints ? "joints" : "fractured";
}

BenchMesh bench_mesh(BenchKind kind, long target) {
  BenchMesh m;
  if (kind == BenchKind::fractured) {
    const long b = block_cells;
    m.n = std::max(1L, std::lround(std::sqrt(double(target) / (2.0 * b * b))));
    m.triangles = 2 * b * b * m.n * m.n;
    m.joints = (3 * b * b - 2 * b) * m.n * m.n; // interior edges of a b x b block
  } else {
    m.n = std::max(2L, std::lround(std::sqrt(double(target) / 2.0)));
    m.triangles = 2 * m.n * m.n;
    // edges: n (n + 1) horizontal, n (n + 1) vertical, n^2 diagonals; 4 n on the boundary
    m.joints = kind == BenchKind::joints ? 3 * m.n * m.n - 2 * m.n : 0;
  }
  return m;
}

std::string toml_string(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

std::string bench_scene_text(BenchKind kind, const BenchMesh& m, double dt, long steps) {
  const bool blocks = kind == BenchKind::fractured;
  const double end_time = dt > 0 ? double(steps) * dt : 1.0;
  std::string s = fmt::format(
      "# fdemcl bench: {} scene, {} triangles, {} joints (written by `fdemcl bench`)\n"
      "[run]\nname = \"bench_{}_{}\"\nend_time = {:.17g}\ndt = {}\nstatus_interval = {}\n\n"
      "[mesh]\nfile = \"{}\"\nparameters = {}\n\n"
      "[[material]]\nregion = \"rock\"\ndensity = 2700.0\nyoung = 50.0e9\npoisson = 0.25\n",
      bench_kind_name(kind), m.triangles, m.joints, bench_kind_name(kind), m.triangles, end_time,
      dt > 0 ? fmt::format("{:.17g}", dt) : std::string("\"auto\""), bench_status_interval,
      blocks ? "blocks.geo" : "rect.geo",
      blocks ? fmt::format("{{ bx = {0}, by = {0}, b = {1}, h = {2} }}", m.n, block_cells, cell)
             : fmt::format("{{ nx = {0}, ny = {0}, h = {1} }}", m.n, cell));
  if (kind == BenchKind::joints)
    s += "fracture = \"linear\"     # a joint on every interior edge that can never break\n"
         "kn = 6.0e9\nks = 6.0e9\ntensile_strength = inf\ncohesion = inf\nfriction_angle = 30.0\n";
  if (kind == BenchKind::fractured)
    s += "fracture = \"linear\"     # finite strengths: the fracture path runs, nothing breaks\n"
         "kn = 6.0e9\nks = 6.0e9\ntensile_strength = 1.0e12\ncohesion = 1.0e12\n"
         "friction_angle = 30.0\n";
  s += "\n[[boundary]]\ncurve = \"base\"\ntype = \"fixed\"\n\n[gravity]\ng = [0.0, -9.81]\n\n";
  // samples at the start and at the end only; no frames
  s += fmt::format("[output]\nhistory_interval = {:.17g}\nframe_interval = 0.0\n", end_time);
  return s;
}

void write_bench_geometries(const std::filesystem::path& dir) {
  write_text_atomically(dir / "rect.geo", rect_geo);
  write_text_atomically(dir / "blocks.geo", blocks_geo);
}

} // namespace fdemcl
