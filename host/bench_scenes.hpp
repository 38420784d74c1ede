// The generated scenes of `fdemcl bench` (bench.hpp), and why each is what it is:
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
// start and the end, no frames, the status block every 50 steps (the default).
#pragma once

#include <filesystem>
#include <string>

namespace fdemcl {

// Steps between status reads in the bench's scenes, as in a production run (the default).
inline constexpr int bench_status_interval = 50;

enum class BenchKind { elastic, joints, fractured };
inline constexpr BenchKind all_bench_kinds[] = {BenchKind::elastic, BenchKind::joints,
                                                BenchKind::fractured};

// "elastic", "joints", "fractured".
const char* bench_kind_name(BenchKind kind);

// The mesh of a case for a target triangle count, with its exact element counts.
struct BenchMesh {
  long n = 0;         // cells per side (elastic, joints) or blocks per side (fractured)
  long triangles = 0; // exact
  long joints = 0;    // exact: interior edges of each fracture region
};
BenchMesh bench_mesh(BenchKind kind, long target);

// Writes rect.geo and blocks.geo, the geometries the scenes name, into `dir`.
void write_bench_geometries(const std::filesystem::path& dir);

// The scene file of one case, to be written beside the geometries: `steps` steps of `dt`; dt <= 0
// means "auto" (to find the stable step) and a long end time.
std::string bench_scene_text(BenchKind kind, const BenchMesh& mesh, double dt, long steps);

// `text` as a TOML basic string, quoted and escaped (for --set style overrides).
std::string toml_string(const std::string& text);

} // namespace fdemcl
