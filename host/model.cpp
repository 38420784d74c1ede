#include "model.hpp"

#include "joint_preload.hpp"
#include "model_loads.hpp"

#include "../kernels/fdem_shared.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace fdemcl {

MaterialConstants material_constants(const Material& m) {
  MaterialConstants c;
  c.density = m.density;
  c.young = m.young;
  c.poisson = m.poisson;
  c.damping = m.damping;
  c.viscosity = m.viscosity;
  c.lambda = m.young * m.poisson / ((1 + m.poisson) * (1 - 2 * m.poisson));
  c.mu = m.young / (2 * (1 + m.poisson));
  c.cp = std::sqrt((c.lambda + 2 * c.mu) / m.density);
  c.cs = std::sqrt(c.mu / m.density);
  return c;
}

double smallest_altitude(const std::array<double, 2>& x0, const std::array<double, 2>& x1,
                         const std::array<double, 2>& x2) {
  const double a = x1[0] - x0[0], b = x2[0] - x0[0];
  const double c = x1[1] - x0[1], d = x2[1] - x0[1];
  const double longest = std::max({std::hypot(a, c), std::hypot(b, d), std::hypot(b - a, d - c)});
  return std::abs(a * d - b * c) / longest;
}

bool Model::has_prescribed_velocity() const {
  return std::any_of(velocity_history.begin(), velocity_history.end(),
                     [](const auto& h) { return h[0] >= 0 || h[1] >= 0; });
}

// The stiffest tangent the normal law reaches: the stable step must follow it (SPEC 5).
double JointModel::normal_stiffness(double h0) const {
  if (model == FractureModel::cohesive) return values[COHESIVE_PENALTY] / h0;
  if (values[LINEAR_MAX_CLOSURE] > 0 || values[LINEAR_MAX_CLOSURE_STRAIN] > 0)
    return std::max(values[LINEAR_KN], values[LINEAR_CLOSURE_MODULUS] / h0);
  return values[LINEAR_KN];
}
double JointModel::shear_stiffness(double h0) const {
  return model == FractureModel::cohesive ? values[COHESIVE_PENALTY] / h0 : values[LINEAR_KS];
}
bool JointModel::can_break() const {
  return model == FractureModel::cohesive || std::isfinite(values[LINEAR_FT]) ||
         std::isfinite(values[LINEAR_COHESION]);
}

bool Model::every_node_in_one_triangle() const {
  std::vector<int> corners(X.size(), 0);
  for (const auto& tri : triangles)
    for (int n : tri)
      ++corners[n];
  return std::all_of(corners.begin(), corners.end(), [](int c) { return c == 1; });
}

CornerGather corner_gather(const Model& model) {
  CornerGather g;
  g.offset.reserve(3 * model.triangles.size() + 1);
  g.offset.push_back(0);
  for (std::size_t t = 0; t < model.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const int n = model.triangles[t][c];
      const int begin = model.slot_offset[n], end = model.slot_offset[n + 1];
      if (end == begin || model.slot_index[begin] != 3 * static_cast<int>(t) + c)
        throw std::logic_error("corner_gather: a node whose first slot is not its triangle's");
      g.index.insert(g.index.end(), model.slot_index.begin() + begin + 1,
                     model.slot_index.begin() + end);
      g.offset.push_back(static_cast<int>(g.index.size()));
    }
  return g;
}

bool Model::joints_can_break() const {
  return std::any_of(joints.begin(), joints.end(), [&](const Joint4& j) {
    return j.failed || joint_models[j.model].can_break();
  });
}

bool Model::has_cohesive_joints() const {
  return std::any_of(joint_models.begin(), joint_models.end(),
                     [](const JointModel& m) { return m.model == FractureModel::cohesive; });
}

double explosive_pressure(const Explosive& e, double hole_radius) {
  const double p = e.density * e.detonation_velocity * e.detonation_velocity / (2 * (e.gamma + 1));
  if (!e.charge_diameter) return p;
  return p * std::pow(*e.charge_diameter / (2 * hole_radius), 2 * e.gamma);
}

bool Model::has_viscous_boundary() const {
  return std::any_of(edges.begin(), edges.end(),
                     [](const auto& e) { return e.type == BoundaryEdge::Type::viscous; });
}

namespace {

void add_materials(const Scene& scene, const Mesh& mesh, Model& model) {
  std::vector<int> material_of_region(mesh.regions.size(), -1);
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const auto& m = scene.materials[i];
    const int r = mesh.region_index(m.region);
    if (r < 0)
      input_error(scene.file, fmt::format("material.{}.region", i),
                  fmt::format("no physical surface \"{}\" in {} (surfaces: {})", m.region,
                              scene.mesh.file.filename().string(), list_names(mesh.regions)));
    material_of_region[r] = static_cast<int>(i);
    model.materials.push_back(material_constants(m));
  }
  for (std::size_t r = 0; r < mesh.regions.size(); ++r)
    if (material_of_region[r] < 0)
      input_error(scene.file, "material",
                  fmt::format("physical surface \"{}\" of {} has no [[material]] with region = "
                              "\"{}\"",
                              mesh.regions[r], scene.mesh.file.filename().string(),
                              mesh.regions[r]));
  for (int r : mesh.triangle_region)
    model.material.push_back(material_of_region[r]);
}

void add_triangles(const Scene& scene, const Mesh& mesh, Model& model) {
  const bool damping = std::any_of(model.materials.begin(), model.materials.end(),
                                   [](const auto& m) { return m.damping > 0 || m.viscosity > 0; });
  model.X = mesh.nodes;
  model.mass.assign(mesh.nodes.size(), 0.0);
  model.triangles = mesh.triangles;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& n = mesh.triangles[t];
    const auto& x0 = mesh.nodes[n[0]];
    const auto& x1 = mesh.nodes[n[1]];
    const auto& x2 = mesh.nodes[n[2]];
    // F0 = [X1-X0, X2-X0] (columns)
    const double a = x1[0] - x0[0], b = x2[0] - x0[0];
    const double c = x1[1] - x0[1], d = x2[1] - x0[1];
    const double det = a * d - b * c;
    if (!(det > 0))
      input_error(scene.file, "mesh.file",
                  fmt::format("triangle {} at ({:.6g}, {:.6g}) has zero area", t, x0[0], x0[1]));
    model.f0inv.push_back({d / det, -b / det, -c / det, a / det});
    const double area = 0.5 * det;
    model.area.push_back(area);
    const auto& mat = model.materials[model.material[t]];
    for (int k : n)
      model.mass[k] += mat.density * area / 3.0;
    if (damping) // a viscosity is the material's; xi scales with each element (SPEC 2)
      model.eta.push_back(mat.viscosity > 0
                              ? mat.viscosity
                              : mat.damping * smallest_altitude(x0, x1, x2) *
                                    std::sqrt(mat.density * (mat.lambda + 2 * mat.mu)));
    if (scene.initial_stress) {
      const double yc = (x0[1] + x1[1] + x2[1]) / 3.0;
      model.sigma0.push_back(initial_stress_at(scene, yc, mat.density));
    }
  }
}

// Joints as stiff as rock in compression are 10 E stiff over their length (SPEC 3.2: the cohesive
// joint's default penalty); the bounded closure's stiffest tangent is the same 10 E / h0.
constexpr double stiff_joint_modulus_over_young = 10.0;

double radians(double degrees) {
  return degrees * 3.14159265358979323846 / 180.0;
}

JointModel joint_model(const JointParams& p, const MaterialConstants& rock) {
  JointModel m;
  m.model = p.model;
  // in the order of kernels/fdem_shared.h: COHESIVE_PENALTY ... COHESIVE_GII, LINEAR_KN ...
  // LINEAR_CLOSURE_MODULUS
  if (p.model == FractureModel::cohesive)
    m.values = {p.penalty.value_or(stiff_joint_modulus_over_young * rock.young),
                p.tensile_strength,
                p.cohesion,
                std::tan(radians(p.friction_angle)),
                p.GI,
                p.GII};
  else
    m.values = {p.kn,
                p.ks,
                p.tensile_strength,
                p.cohesion,
                std::tan(radians(p.friction_angle)),
                std::tan(radians(p.residual_friction_angle)),
                p.max_closure,
                stiff_joint_modulus_over_young * rock.young,
                p.max_closure_strain};
  return m;
}

// Joint elements with their model: one model per (joint source, rock of triangle A), since a
// cohesive "auto" penalty is 10 E of the rock.
void add_joints(const Scene& scene, const Topology& topo, Model& model) {
  std::map<std::pair<int, int>, int> model_of;
  const int n_joints = static_cast<int>(scene.joints.size());
  model.halfedge_joint.assign(3 * model.triangles.size(), -1);
  for (const auto& j : topo.joints) {
    const int rock = model.material[j.triangle_a];
    const auto key = std::pair{j.source, rock};
    auto it = model_of.find(key);
    if (it == model_of.end()) {
      const JointParams& p = j.source < 0          ? scene.materials[-1 - j.source].joint
                             : j.source < n_joints ? scene.joints[j.source].params
                                                   : scene.joint_sets[j.source - n_joints].params;
      model.joint_models.push_back(joint_model(p, model.materials[rock]));
      it = model_of.emplace(key, static_cast<int>(model.joint_models.size()) - 1).first;
    }
    Joint4 e;
    e.nodes = j.nodes;
    const auto& x0 = model.X[j.nodes[0]];
    const auto& x1 = model.X[j.nodes[1]];
    e.ref = {x1[0] - x0[0], x1[1] - x0[1]};
    e.model = it->second;
    e.failed =
        j.source >= 0 && (j.source < n_joints ? scene.joints[j.source].failed
                                              : scene.joint_sets[j.source - n_joints].failed);
    e.pre_existing = j.source >= 0;
    e.joint_set = j.source >= n_joints ? j.source - n_joints : -1;
    e.faces = j.faces;
    if (!model.sigma0.empty())
      e.preload = joint_preload(model.joint_models[e.model], std::hypot(e.ref[0], e.ref[1]),
                                in_situ_traction(model, e));
    for (int h : j.faces)
      model.halfedge_joint[h] = static_cast<int>(model.joints.size());
    model.joints.push_back(e);
  }
}

void build_gather(Model& model) {
  const int n_tri = static_cast<int>(model.triangles.size());
  model.joint_slot_base = 3 * n_tri;
  model.edge_slot_base = model.joint_slot_base + 2 * static_cast<int>(model.joints.size());
  model.gas_slot_base = model.edge_slot_base + 2 * static_cast<int>(model.edges.size());
  model.n_slots = model.gas_slot_base + 2 * static_cast<int>(model.gas_faces.size());
  std::vector<std::vector<int>> slots(model.X.size());
  for (int t = 0; t < n_tri; ++t)
    for (int k = 0; k < 3; ++k)
      slots[model.triangles[t][k]].push_back(3 * t + k);
  for (std::size_t j = 0; j < model.joints.size(); ++j)
    for (int k = 0; k < 2; ++k) {
      const int slot = model.joint_slot_base + 2 * static_cast<int>(j) + k;
      slots[model.joints[j].nodes[k]].push_back(slot);      // a0, a1
      slots[model.joints[j].nodes[k + 2]].push_back(~slot); // b0, b1: minus the same force
    }
  for (std::size_t e = 0; e < model.edges.size(); ++e) {
    slots[model.edges[e].a].push_back(model.edge_slot_base + 2 * static_cast<int>(e));
    slots[model.edges[e].b].push_back(model.edge_slot_base + 2 * static_cast<int>(e) + 1);
  }
  for (std::size_t f = 0; f < model.gas_faces.size(); ++f)
    for (int k = 0; k < 2; ++k)
      slots[model.gas_faces[f][k]].push_back(model.gas_slot_base + 2 * static_cast<int>(f) + k);
  model.slot_offset.assign(1, 0);
  for (const auto& s : slots) {
    model.slot_index.insert(model.slot_index.end(), s.begin(), s.end());
    model.slot_offset.push_back(static_cast<int>(model.slot_index.size()));
  }
}

} // namespace

std::vector<std::string> fracture_region_notes(const Scene& scene, const Model& model) {
  std::vector<std::string> notes;
  double load = 0; // the largest stress the scene applies (Pa)
  for (const auto& h : model.holes)
    load = std::max(load, h.peak_pressure);
  for (const auto& s : model.sigma0)
    load = std::max({load, std::abs(s[0]), std::abs(s[1]), std::abs(s[2])});
  for (const auto& b : scene.boundaries)
    for (const auto& h : {b.tx, b.ty, b.pressure})
      if (h) load = std::max({load, std::abs(h->value), std::abs(h->amplitude)});
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    const auto& mat = scene.materials[m];
    if (mat.fracture == FractureModel::none) continue;
    double area = 0, shortest = 1e300;
    int count = 0;
    for (std::size_t t = 0; t < model.n_triangles(); ++t) {
      if (model.material[t] != static_cast<int>(m)) continue;
      area += model.area[t];
      ++count;
      const auto& n = model.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const auto& a = model.X[n[k]];
        const auto& b = model.X[n[(k + 1) % 3]];
        shortest = std::min(shortest, std::hypot(b[0] - a[0], b[1] - a[1]));
      }
    }
    if (count == 0) continue;
    const double h = std::sqrt(4 * area / count / std::sqrt(3.0)); // equilateral of mean area
    const double kn =
        mat.fracture == FractureModel::linear
            ? mat.joint.kn
            : mat.joint.penalty.value_or(stiff_joint_modulus_over_young * mat.young) / h;
    const double effective = 1 / (1 / mat.young + std::sqrt(3.0) / (kn * h));
    notes.push_back(fmt::format("fracture region \"{}\": mean element {:.3g} m, effective modulus "
                                "{:.4g} Pa ({:.3g} of E)",
                                mat.region, h, effective, effective / mat.young));
    if (mat.fracture == FractureModel::cohesive && !(mat.damping > 0) && !(mat.viscosity > 0))
      notes.push_back(fmt::format(
          "NOTE: \"{}\" breaks by the cohesive law with neither damping nor viscosity: what each "
          "break releases rings at the elements' scale and breaks more bonds (in "
          "cases/bench_blast two thirds of the cracks); a viscosity matched to the rock's Q "
          "removes it (docs/physics.md 2.3)",
          mat.region));
    // a bounded closure (docs/physics.md 3.1) closes by at most V_m + sigma h0 / (10 E)
    const double vm = mat.fracture == FractureModel::linear
                          ? mat.joint.max_closure + mat.joint.max_closure_strain * shortest
                          : 0.0;
    const double closure =
        vm > 0 ? std::min(load / kn,
                          vm + load * shortest / (stiff_joint_modulus_over_young * mat.young))
               : load / kn;
    if (load > 0 && closure > 0.1 * shortest)
      notes.push_back(fmt::format("WARNING: the load of {:.3g} Pa closes the joints of \"{}\" by "
                                  "{:.3g} m, more than a tenth of its smallest element ({:.3g} m): "
                                  "triangles may pass through each other; use a stiffer kn, a "
                                  "max_closure (or max_closure_strain) or larger elements there",
                                  load, mat.region, closure, shortest));
  }
  return notes;
}

Model build_model(const Scene& scene, const Topology& topology) {
  const Mesh& mesh = topology.mesh;
  Model model;
  add_materials(scene, mesh, model);
  add_triangles(scene, mesh, model);
  model.adjacency = topology.adjacency;
  add_joints(scene, topology, model);
  model.node_origin = topology.node_origin;
  add_boundaries(scene, mesh, model);
  add_boreholes(scene, mesh, model);
  if (std::any_of(scene.boreholes.begin(), scene.boreholes.end(), [](auto& b) { return b.gas; })) {
    for (const auto& hole : model.holes)
      for (const auto& e : hole.edges)
        model.gas_faces.push_back({e[0], e[1]});
    for (const auto& j : model.joints) {
      model.gas_faces.push_back({j.nodes[0], j.nodes[1]});
      model.gas_faces.push_back({j.nodes[3], j.nodes[2]});
    }
  }
  add_constraints(scene, mesh, model);
  add_initial_velocities(scene, mesh, model);
  add_monitors(scene, model);
  model.gravity = scene.gravity;
  build_gather(model);
  return model;
}

Model build_model(const Scene& scene, bool quiet) {
  return build_model(scene, split_mesh(scene, load_mesh(scene, quiet)));
}

} // namespace fdemcl
