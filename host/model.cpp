#include "model.hpp"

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
  c.lambda = m.young * m.poisson / ((1 + m.poisson) * (1 - 2 * m.poisson));
  c.mu = m.young / (2 * (1 + m.poisson));
  c.cp = std::sqrt((c.lambda + 2 * c.mu) / m.density);
  c.cs = std::sqrt(c.mu / m.density);
  return c;
}

bool Model::has_prescribed_velocity() const {
  return std::any_of(velocity_history.begin(), velocity_history.end(),
                     [](const auto& h) { return h[0] >= 0 || h[1] >= 0; });
}

double JointModel::normal_stiffness(double h0) const {
  return model == FractureModel::cohesive ? values[COHESIVE_PENALTY] / h0 : values[LINEAR_KN];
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

std::string list_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names)
    s += (s.empty() ? "" : ", ") + ("\"" + n + "\"");
  return s.empty() ? "none" : s;
}

std::vector<std::string> curve_names(const Mesh& mesh) {
  std::vector<std::string> names;
  for (const auto& [name, edges] : mesh.curves)
    names.push_back(name);
  return names;
}

const std::vector<std::array<int, 2>>& find_curve(const Scene& scene, const Mesh& mesh,
                                                  const std::string& name, const std::string& key) {
  const auto it = mesh.curves.find(name);
  if (it == mesh.curves.end() || it->second.empty())
    input_error(scene.file, key,
                fmt::format("no physical curve \"{}\" with edges in {} (curves: {})", name,
                            scene.mesh.file.filename().string(), list_names(curve_names(mesh))));
  return it->second;
}

// Initial stress (sxx, syy, sxy) at height y in rock of the given density (SPEC 6).
std::array<double, 3> initial_stress_at(const Scene& scene, double y, double density) {
  const auto& s = *scene.initial_stress;
  if (s.type == InitialStress::Type::uniform) return {s.sxx, s.syy, s.sxy};
  const double g = scene.gravity ? std::hypot(scene.gravity->g[0], scene.gravity->g[1]) : 0.0;
  const double syy = density * g * (y - s.surface_y);
  return {s.k0 * syy, syy, 0.0};
}

// A curve edge {p, q} of the split mesh, seen from the triangles beside it.
struct EdgeSide {
  int halfedge = MeshAdjacency::none; // with one triangle beside it: that triangle's side
  int count = 0;                      // triangles beside it
};

// One triangle lies beside an edge of the split mesh when no triangle is across it or a joint
// is (its faces have their own nodes, SPEC 1); its half-edge runs with the body on its left.
EdgeSide edge_side(const Model& model, const std::array<int, 2>& e) {
  const int h = model.adjacency.edge(e[0], e[1]);
  if (h == MeshAdjacency::none) return {};
  if (model.adjacency.twin(h) == MeshAdjacency::none || model.halfedge_joint[h] >= 0) return {h, 1};
  return {MeshAdjacency::none, 2};
}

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
                                   [](const auto& m) { return m.damping > 0; });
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
    if (damping) {
      const double longest =
          std::max({std::hypot(a, c), std::hypot(b, d), std::hypot(b - a, d - c)});
      const double h_min = 2.0 * area / longest;
      model.eta.push_back(mat.damping * h_min * std::sqrt(mat.density * (mat.lambda + 2 * mat.mu)));
    }
    if (scene.initial_stress) {
      const double yc = (x0[1] + x1[1] + x2[1]) / 3.0;
      model.sigma0.push_back(initial_stress_at(scene, yc, mat.density));
    }
  }
}

int add_history(Model& model, const History& h) {
  model.histories.push_back(h);
  return static_cast<int>(model.histories.size()) - 1;
}

void add_boundaries(const Scene& scene, const Mesh& mesh, Model& model) {
  model.fix.assign(mesh.nodes.size(), 0);
  model.velocity_history.assign(mesh.nodes.size(), {-1, -1});
  for (std::size_t i = 0; i < scene.boundaries.size(); ++i) {
    const auto& bc = scene.boundaries[i];
    const std::string key = fmt::format("boundary.{}.curve", i);
    const auto& curve = find_curve(scene, mesh, bc.curve, key);
    if (bc.type == BoundaryType::fixed) {
      for (const auto& e : curve)
        for (int n : e)
          model.fix[n] |= bc.fix;
      continue;
    }
    if (bc.type == BoundaryType::velocity) {
      const int hx = bc.vx ? add_history(model, *bc.vx) : -1;
      const int hy = bc.vy ? add_history(model, *bc.vy) : -1;
      for (const auto& e : curve)
        for (int n : e) {
          if (hx >= 0) model.velocity_history[n][0] = hx;
          if (hy >= 0) model.velocity_history[n][1] = hy;
        }
      continue;
    }
    // edge loads: traction, pressure, viscous
    int h0 = -1, h1 = -1;
    BoundaryEdge::Type type = BoundaryEdge::Type::viscous;
    if (bc.type == BoundaryType::traction) {
      type = BoundaryEdge::Type::traction;
      h0 = bc.tx ? add_history(model, *bc.tx) : -1;
      h1 = bc.ty ? add_history(model, *bc.ty) : -1;
    } else if (bc.type == BoundaryType::pressure) {
      type = BoundaryEdge::Type::pressure;
      h0 = add_history(model, *bc.pressure);
    } else if (bc.wave) {
      h0 = add_history(model, bc.wave->velocity);
      h1 = bc.wave->kind == WaveKind::P ? WAVE_P : WAVE_S;
    }
    for (const auto& e : curve) {
      const EdgeSide side = edge_side(model, e);
      if (side.count != 1)
        input_error(scene.file, key,
                    fmt::format("curve \"{}\" must lie on the outer boundary of the mesh for a "
                                "{} load (edge {}-{} has {} triangles beside it)",
                                bc.curve,
                                type == BoundaryEdge::Type::viscous ? "viscous" : "surface", e[0],
                                e[1], side.count));
      BoundaryEdge edge;
      edge.type = type;
      edge.a = model.adjacency.from(side.halfedge);
      edge.b = model.adjacency.to(side.halfedge);
      const auto& xa = mesh.nodes[edge.a];
      const auto& xb = mesh.nodes[edge.b];
      edge.normal = {xb[1] - xa[1], -(xb[0] - xa[0])}; // right of a -> b: outward
      const auto& mat = model.materials[model.material[MeshAdjacency::triangle(side.halfedge)]];
      edge.zp = mat.density * mat.cp;
      edge.zs = mat.density * mat.cs;
      if (type == BoundaryEdge::Type::viscous && scene.initial_stress) {
        const double len = std::hypot(edge.normal[0], edge.normal[1]);
        const double nx = edge.normal[0] / len, ny = edge.normal[1] / len;
        const auto s = initial_stress_at(scene, 0.5 * (xa[1] + xb[1]), mat.density);
        edge.static_traction = {s[0] * nx + s[2] * ny, s[2] * nx + s[1] * ny};
      }
      edge.history0 = h0;
      edge.history1 = h1;
      model.edges.push_back(edge);
    }
  }
}

void add_boreholes(const Scene& scene, const Mesh& mesh, Model& model) {
  for (std::size_t i = 0; i < scene.boreholes.size(); ++i) {
    const auto& bh = scene.boreholes[i];
    const std::string key = fmt::format("borehole.{}.curve", i);
    HoleWall wall;
    for (const auto& e : find_curve(scene, mesh, bh.curve, key)) {
      const EdgeSide side = edge_side(model, e);
      if (side.count != 1)
        input_error(scene.file, key,
                    fmt::format("curve \"{}\" must be the wall of a meshed hole (a boundary of the "
                                "mesh); edge {}-{} has {} triangles beside it",
                                bh.curve, e[0], e[1], side.count));
      const int h = side.halfedge;
      wall.edges.push_back(
          {model.adjacency.from(h), model.adjacency.to(h), MeshAdjacency::triangle(h)});
    }
    wall.peak_pressure =
        bh.peak_pressure ? *bh.peak_pressure : explosive_pressure(*bh.explosive, bh.radius);
    if (!bh.gas) {
      // the stress wave only (SPEC 7): the wall carries the blast pulse, a pressure load
      History pulse;
      pulse.shape = History::Shape::pulse;
      pulse.value = wall.peak_pressure;
      pulse.start = bh.detonation_time;
      pulse.duration = bh.rise_time;
      pulse.decay = bh.decay_time;
      const int h = add_history(model, pulse);
      for (const auto& e : wall.edges) {
        BoundaryEdge edge;
        edge.type = BoundaryEdge::Type::pressure;
        edge.a = e[0];
        edge.b = e[1];
        const auto& xa = mesh.nodes[edge.a];
        const auto& xb = mesh.nodes[edge.b];
        edge.normal = {xb[1] - xa[1], -(xb[0] - xa[0])};
        edge.history0 = h;
        model.edges.push_back(edge);
      }
    }
    model.holes.push_back(wall);
  }
}

void add_constraints(const Scene& scene, const Mesh& mesh, Model& model) {
  for (std::size_t i = 0; i < scene.constraints.size(); ++i) {
    const auto& c = scene.constraints[i];
    if (c.where == "all") {
      for (int& f : model.fix)
        f |= c.fix;
    } else if (const int r = mesh.region_index(c.where); r >= 0) {
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        if (mesh.triangle_region[t] == r)
          for (int n : mesh.triangles[t])
            model.fix[n] |= c.fix;
    } else if (mesh.curves.count(c.where)) {
      for (const auto& e : mesh.curves.at(c.where))
        for (int n : e)
          model.fix[n] |= c.fix;
    } else {
      input_error(
          scene.file, fmt::format("constraint.{}.where", i),
          fmt::format("expected \"all\", a physical curve ({}) or a surface ({}), got \"{}\"",
                      list_names(curve_names(mesh)), list_names(mesh.regions), c.where));
    }
  }
}

void add_initial_velocities(const Scene& scene, const Mesh& mesh, Model& model) {
  model.initial_velocity.assign(mesh.nodes.size(), {0.0, 0.0});
  for (std::size_t i = 0; i < scene.initial_velocities.size(); ++i) {
    const auto& iv = scene.initial_velocities[i];
    const int r = mesh.region_index(iv.region);
    if (r < 0)
      input_error(scene.file, fmt::format("initial_velocity.{}.region", i),
                  fmt::format("no physical surface \"{}\" (surfaces: {})", iv.region,
                              list_names(mesh.regions)));
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      if (mesh.triangle_region[t] == r)
        for (int n : mesh.triangles[t])
          model.initial_velocity[n] = iv.v;
  }
}

// Area coordinates of p in triangle t.
std::array<double, 3> area_coordinates(const Model& model, int t, const std::array<double, 2>& p) {
  const auto& n = model.triangles[t];
  const auto& x0 = model.X[n[0]];
  const double dx = p[0] - x0[0], dy = p[1] - x0[1];
  const auto& g = model.f0inv[t];
  const double l1 = g[0] * dx + g[1] * dy;
  const double l2 = g[2] * dx + g[3] * dy;
  return {1.0 - l1 - l2, l1, l2};
}

void add_monitors(const Scene& scene, Model& model) {
  for (std::size_t i = 0; i < scene.monitors.size(); ++i) {
    const auto& m = scene.monitors[i];
    // the triangle whose smallest area coordinate is largest contains the point (or is the
    // nearest to it, when it lies within rounding of an edge)
    int best = -1;
    double best_min = -1e300;
    for (std::size_t t = 0; t < model.triangles.size(); ++t) {
      const auto w = area_coordinates(model, static_cast<int>(t), m.point);
      const double lo = std::min({w[0], w[1], w[2]});
      if (lo > best_min) {
        best_min = lo;
        best = static_cast<int>(t);
      }
    }
    if (best_min < -1e-9)
      input_error(scene.file, fmt::format("monitor.{}.point", i),
                  fmt::format("point ({}, {}) is outside the mesh", m.point[0], m.point[1]));
    model.monitors.push_back({m.name, m.point, best, area_coordinates(model, best, m.point)});
  }
}

double radians(double degrees) {
  return degrees * 3.14159265358979323846 / 180.0;
}

JointModel joint_model(const JointParams& p, const MaterialConstants& rock) {
  JointModel m;
  m.model = p.model;
  // in the order of kernels/fdem_shared.h: COHESIVE_PENALTY ... COHESIVE_GII, LINEAR_KN ...
  // LINEAR_TAN_PHI_R
  if (p.model == FractureModel::cohesive)
    m.values = {p.penalty.value_or(10.0 * rock.young),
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
                std::tan(radians(p.residual_friction_angle))};
  return m;
}

// Joint elements with their model: one model per (joint source, rock of triangle A), since a
// cohesive "auto" penalty is 10 E of the rock.
void add_joints(const Scene& scene, const Topology& topo, Model& model) {
  std::map<std::pair<int, int>, int> model_of;
  model.halfedge_joint.assign(3 * model.triangles.size(), -1);
  for (const auto& j : topo.joints) {
    const int rock = model.material[j.triangle_a];
    const auto key = std::pair{j.source, rock};
    auto it = model_of.find(key);
    if (it == model_of.end()) {
      const JointParams& p =
          j.source >= 0 ? scene.joints[j.source].params : scene.materials[-1 - j.source].joint;
      model.joint_models.push_back(joint_model(p, model.materials[rock]));
      it = model_of.emplace(key, static_cast<int>(model.joint_models.size()) - 1).first;
    }
    Joint4 e;
    e.nodes = j.nodes;
    const auto& x0 = model.X[j.nodes[0]];
    const auto& x1 = model.X[j.nodes[1]];
    e.ref = {x1[0] - x0[0], x1[1] - x0[1]};
    e.model = it->second;
    e.failed = j.source >= 0 && scene.joints[j.source].failed;
    e.faces = j.faces;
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
    const double kn = mat.fracture == FractureModel::linear
                          ? mat.joint.kn
                          : mat.joint.penalty.value_or(10 * mat.young) / h;
    const double effective = 1 / (1 / mat.young + std::sqrt(3.0) / (kn * h));
    notes.push_back(fmt::format("fracture region \"{}\": mean element {:.3g} m, effective modulus "
                                "{:.4g} Pa ({:.3g} of E)",
                                mat.region, h, effective, effective / mat.young));
    const double closure = load / kn;
    if (load > 0 && closure > 0.1 * shortest)
      notes.push_back(fmt::format("WARNING: the load of {:.3g} Pa closes the joints of \"{}\" by "
                                  "{:.3g} m, more than a tenth of its smallest element ({:.3g} m): "
                                  "triangles may pass through each other; use a stiffer kn or "
                                  "larger elements there",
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

Model build_model(const Scene& scene) {
  return build_model(scene, split_mesh(scene, load_mesh(scene)));
}

} // namespace fdemcl
