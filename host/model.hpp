// The model: the mesh turned into the arrays the kernels use (structure of arrays, reference
// quantities precomputed in double), with materials, loads, constraints and monitors resolved
// against the mesh's physical groups. Built once from scene and mesh; read by the solver.
#pragma once

#include "mesh.hpp"
#include "mesh_adjacency.hpp"
#include "scene.hpp"
#include "topology.hpp"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace fdemcl {

struct MaterialConstants {
  double density = 0, young = 0, poisson = 0, damping = 0, viscosity = 0;
  double lambda = 0, mu = 0; // plane strain Lame constants (SPEC 2)
  double cp = 0, cs = 0;     // wave speeds
};
MaterialConstants material_constants(const Material& m);

// The quality factor of P waves of frequency f (Hz) in a material with a viscosity: a Kelvin-Voigt
// solid's 1 / Q = eta omega / (lambda + 2 mu), for Q >> 1.
inline double p_wave_quality(const MaterialConstants& m, double f) {
  return (m.lambda + 2 * m.mu) / (m.viscosity * 2 * 3.14159265358979323846 * f);
}

// A triangle's smallest altitude, 2 A / longest edge: the length its highest mode spans.
double smallest_altitude(const std::array<double, 2>& x0, const std::array<double, 2>& x1,
                         const std::array<double, 2>& x2);

// A loaded boundary edge, oriented a -> b with the body on its left.
struct BoundaryEdge {
  // wall: a hole wall's blast pulse without gas, a pressure while the edge bounds the cavity
  enum class Type { viscous, traction, pressure, wall } type = Type::viscous;
  int a = 0, b = 0;
  std::array<double, 2> normal{};          // reference outward normal times length
  double zp = 0, zs = 0;                   // viscous: rho Cp, rho Cs of the adjacent rock
  std::array<double, 2> static_traction{}; // viscous: sigma0 n of the initial stress
  int history0 = -1, history1 = -1;        // viscous: wave history, wave kind; traction: tx, ty;
                                           // pressure, wall: p
  std::array<double, 2> to_center{};       // wall: hole centre minus the reference midpoint
  double reach = 0;                        // wall: the cavity's reach from the centre
};

// One joint model's constants as the kernels use them (SPEC 3): linear kn, ks, ft, c,
// tan(phi), tan(phi_r); cohesive p, ft, c, tan(phi), GI, GII.
struct JointModel {
  FractureModel model = FractureModel::linear;
  std::array<double, JOINT_PARAMS> values{}; // the device's table (kernels/fdem_shared.h)
  double normal_stiffness(double h0) const;  // kn, or p / h0, or the closure law's 10 E / h0 (Pa/m)
  double shear_stiffness(double h0) const;   // ks, or p / h0
  bool can_break() const;                    // finite strength (linear) or cohesive
};

struct Joint4 {
  std::array<int, 4> nodes{};  // a0, a1, b0, b1
  std::array<double, 2> ref{}; // reference a0 -> a1
  int model = 0;               // index into joint_models
  bool failed = false;         // state = "failed": broken from the start
  // Its origin: a pre-existing joint (a [[joint]] or [[joint_set]] curve's edge) or intact rock
  // (an edge of a fracture region); joint_set is the [[joint_set]] index, -1 for none.
  bool pre_existing = false;
  int joint_set = -1;
  // half-edges of Model::adjacency: face A (a0 -> a1 in triangle A), face B (b1 -> b0 in B)
  std::array<int, 2> faces{};
  // opening and slip at which it carries the initial stress (host/joint_preload.hpp); 0 without
  std::array<double, 2> preload{};
};

// A borehole (SPEC 7): its meshed wall, edges oriented a -> b with the rock on the left (the gas
// on the right), and its peak pressure, given or computed from the explosive.
struct HoleWall {
  std::vector<std::array<int, 3>> edges; // a, b, triangle
  double peak_pressure = 0;              // P0 (Pa)
};

// P0 = rho_e D^2 / (2 (gamma_e + 1)) (half the Chapman-Jouguet pressure), times
// (d_c / d_b)^(2 gamma_e) for a charge of diameter d_c decoupled in a hole of diameter d_b.
double explosive_pressure(const Explosive& e, double hole_radius);

struct MonitorPoint {
  std::string name;
  std::array<double, 2> point{};
  int triangle = 0;
  std::array<double, 3> weights{}; // area coordinates of the point in that triangle
};

struct Model {
  // nodes
  std::vector<std::array<double, 2>> X;             // reference positions
  std::vector<double> mass;                         // lumped, rho A0 / 3 from each triangle
  std::vector<int> fix;                             // FIX_X | FIX_Y
  std::vector<std::array<int, 2>> velocity_history; // prescribed vx, vy histories (-1 none)
  std::vector<std::array<double, 2>> initial_velocity;

  // triangles
  std::vector<std::array<int, 3>> triangles;
  // Which triangle lies across each side (SPEC 1), from topology: the twins of the unsplit mesh,
  // so across a joint the joint's other face (Joint4::faces); none on the outer boundary and
  // the hole walls. Node -> corners for the node copies.
  MeshAdjacency adjacency;
  std::vector<int> material;                 // per triangle, index into materials
  std::vector<std::array<double, 4>> f0inv;  // F0^-1 row-major
  std::vector<double> area;                  // A0
  std::vector<double> eta;                   // damping viscosity (SPEC 2); empty without damping
  std::vector<std::array<double, 3>> sigma0; // initial stress sxx, syy, sxy; empty without
  std::vector<MaterialConstants> materials;

  // joints
  std::vector<Joint4> joints;
  std::vector<JointModel> joint_models;
  std::vector<int> node_origin;    // node copy -> node of the unsplit mesh
  std::vector<int> halfedge_joint; // per half-edge 3 t + k, the joint whose face it is; -1

  std::vector<HoleWall> holes; // one per [[borehole]], in scene order

  // Faces detonation gas may load (SPEC 7), fixed so each has its own slots: every hole-wall
  // edge (holes in order), then for joint j its face A (a0 -> a1) and face B (b1 -> b0); each
  // a -> b with the rock on its left. Empty unless a borehole has gas.
  std::vector<std::array<int, 2>> gas_faces;
  int gas_slot_base = 0;

  // loads and outputs
  std::vector<BoundaryEdge> edges;
  std::vector<History> histories; // referenced by index from edges and nodes
  std::optional<Gravity> gravity;
  std::vector<MonitorPoint> monitors;

  // The gather of DESIGN.md: slots 3 t + k are triangle corners, then 2 per joint (a0, a1: the
  // b face carries the opposite forces), then 2 per boundary edge, then 2 per gas face; node i
  // sums the slots slot_index[slot_offset[i] .. slot_offset[i+1]), where an entry s < 0 means
  // "subtract slot ~s" (the b nodes of joints).
  int joint_slot_base = 0;
  int edge_slot_base = 0; // gas faces follow the edges: gas_slot_base
  int n_slots = 0;
  std::vector<int> slot_offset, slot_index;

  // Fully discrete (a joint on every edge): every node is a corner of exactly one triangle, so
  // a triangle can advance its own nodes (kernels/discrete.cl).
  bool every_node_in_one_triangle() const;
  bool has_prescribed_velocity() const;
  bool joints_can_break() const; // any breakable or failed joint, so fracture bookkeeping
  bool has_cohesive_joints() const;
  bool has_viscous_boundary() const;
  std::size_t n_nodes() const { return X.size(); }
  std::size_t n_triangles() const { return triangles.size(); }
};

// The gather of a fully discrete model per triangle corner 3 t + c: the slots of its node other
// than the triangle's own (which comes first in the node's list), in the node's order.
struct CornerGather {
  std::vector<int> offset, index;
};
CornerGather corner_gather(const Model& model);

// For each fracture region (SPEC 3.1): its effective modulus (1/E + sqrt(3)/(kn h))^-1 with h
// the mean element size, and a warning when the largest load (borehole P0, initial stress,
// applied tractions) closes its joints by more than a tenth of its smallest element.
std::vector<std::string> fracture_region_notes(const Scene& scene, const Model& model);

// Resolves the scene against the split mesh. Names that match no physical group, triangles
// without a material and monitors outside the mesh are InputErrors naming the scene key.
Model build_model(const Scene& scene, const Topology& topology);

// Meshes, splits and builds in one go: scene -> mesh -> topology -> model (quiet: load_mesh's).
Model build_model(const Scene& scene, bool quiet = false);

} // namespace fdemcl
