#include "model_loads.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace fdemcl {

std::string list_names(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names)
    s += (s.empty() ? "" : ", ") + ("\"" + n + "\"");
  return s.empty() ? "none" : s;
}

namespace {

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

} // namespace

// Initial stress (sxx, syy, sxy) at height y in rock of the given density (SPEC 6).
std::array<double, 3> initial_stress_at(const Scene& scene, double y, double density) {
  const auto& s = *scene.initial_stress;
  if (s.type == InitialStress::Type::uniform) return {s.sxx, s.syy, s.sxy};
  const double g = scene.gravity ? std::hypot(scene.gravity->g[0], scene.gravity->g[1]) : 0.0;
  const double syy = density * g * (y - s.surface_y);
  return {s.k0 * syy, syy, 0.0};
}

namespace {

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

int add_history(Model& model, const History& h) {
  model.histories.push_back(h);
  return static_cast<int>(model.histories.size()) - 1;
}

} // namespace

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

namespace {

// A borehole's center and radius describe its meshed hole: the gas's initial volume, the
// explosive's pressure and the front's start come from them, and a radius or center that is not
// the mesh's would give another blast without a word. The wall is a polygon about the circle:
// its nodes about equally far from the center, the radius between its edges' midpoints (a
// polygon inside the circle) and its nodes (one outside), within a tolerance for a hole not
// quite round.
void check_hole_circle(const Scene& scene, const Model& model, std::size_t i,
                       const HoleWall& wall) {
  const auto& bh = scene.boreholes[i];
  if (wall.edges.empty()) return;
  constexpr double tolerance = 0.05; // of the radius
  const auto distance = [&](std::array<double, 2> x) {
    return std::hypot(x[0] - bh.center[0], x[1] - bh.center[1]);
  };
  double nearest_node = std::numeric_limits<double>::infinity(), farthest_node = 0;
  double nearest_midpoint = std::numeric_limits<double>::infinity();
  for (const auto& e : wall.edges) {
    const auto &a = model.X[e[0]], &b = model.X[e[1]];
    for (const double d : {distance(a), distance(b)}) {
      nearest_node = std::min(nearest_node, d);
      farthest_node = std::max(farthest_node, d);
    }
    nearest_midpoint =
        std::min(nearest_midpoint, distance({0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])}));
  }
  if (farthest_node - nearest_node > 2 * tolerance * bh.radius)
    input_error(scene.file, fmt::format("borehole.{}.center", i),
                fmt::format("the wall of curve \"{}\" lies {:.6g} to {:.6g} m from ({:.6g}, "
                            "{:.6g}), not on a circle about it: the center of the meshed hole",
                            bh.curve, nearest_node, farthest_node, bh.center[0], bh.center[1]));
  if (bh.radius < (1 - tolerance) * nearest_midpoint || bh.radius > (1 + tolerance) * farthest_node)
    input_error(scene.file, fmt::format("borehole.{}.radius", i),
                fmt::format("{:.6g} m, but the wall of curve \"{}\" lies {:.6g} to {:.6g} m from "
                            "the center: the radius of the meshed hole",
                            bh.radius, bh.curve, nearest_midpoint, farthest_node));
}

} // namespace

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
    check_hole_circle(scene, model, i, wall);
    wall.peak_pressure =
        bh.peak_pressure ? *bh.peak_pressure : explosive_pressure(*bh.explosive, bh.radius);
    if (!bh.gas) {
      // the stress wave only (SPEC 7): the wall carries the blast pulse, a pressure load on
      // each edge while it bounds the cavity
      History pulse;
      pulse.shape = History::Shape::pulse;
      pulse.value = wall.peak_pressure;
      pulse.start = bh.detonation_time;
      pulse.duration = bh.rise_time;
      pulse.decay = bh.decay_time;
      const int h = add_history(model, pulse);
      for (const auto& e : wall.edges) {
        BoundaryEdge edge;
        edge.type = BoundaryEdge::Type::wall;
        edge.a = e[0];
        edge.b = e[1];
        const auto& xa = mesh.nodes[edge.a];
        const auto& xb = mesh.nodes[edge.b];
        edge.normal = {xb[1] - xa[1], -(xb[0] - xa[0])};
        edge.history0 = h;
        edge.to_center = {bh.center[0] - 0.5 * (xa[0] + xb[0]),
                          bh.center[1] - 0.5 * (xa[1] + xb[1])};
        edge.reach = cavity_reach * bh.radius;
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

namespace {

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

} // namespace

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

} // namespace fdemcl
