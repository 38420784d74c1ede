#include "blast.hpp"

#include "model_loads.hpp"

#include "union_find.hpp"

#include "../kernels/fdem_shared.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace fdemcl {

double gas_amount(const std::vector<double>& p0_r, const std::vector<double>& v0, double gamma) {
  double amount = 0;
  for (std::size_t i = 0; i < p0_r.size(); ++i)
    amount += std::pow(p0_r[i], 1 / gamma) * v0[i];
  return amount;
}

double chamber_pressure(const std::vector<double>& p0_r, const std::vector<double>& v0, double v,
                        double gamma) {
  return std::pow(gas_amount(p0_r, v0, gamma) / v, gamma);
}

Blast::Blast(const Scene& scene, const Model& model)
    : scene_(scene), model_(model), geometry_(model) {
  state_.holes.resize(scene.boreholes.size());
  refresh_interval_ = 1 << 30;
  for (const auto& b : scene.boreholes) {
    if (!b.gas) continue;
    refresh_interval_ = std::min(refresh_interval_, b.refresh_interval);
    refresh_overlapped_ = refresh_overlapped_ || b.refresh_overlap;
  }
  state_.face_chamber.assign(model.gas_faces.size(), -1);
  // the free surface (SPEC 7 venting): the sides with no triangle across them that are no hole
  // wall (joint faces have their other face across); marked by mesh vertex, since copies of a
  // vertex share its place
  const MeshAdjacency& adjacency = model.adjacency;
  std::vector<bool> hole_wall(adjacency.n_halfedges(), false);
  for (const auto& h : model.holes)
    for (const auto& e : h.edges)
      hole_wall[adjacency.halfedge(e[0], e[1])] = true;
  int vertices = 0;
  for (int o : model.node_origin)
    vertices = std::max(vertices, o + 1);
  std::vector<bool> vertex_free(vertices, false);
  for (int h = 0; h < static_cast<int>(adjacency.n_halfedges()); ++h)
    if (adjacency.twin(h) == MeshAdjacency::none && !hole_wall[h]) {
      vertex_free[model.node_origin[adjacency.from(h)]] = true;
      vertex_free[model.node_origin[adjacency.to(h)]] = true;
    }
  on_free_surface_.assign(model.n_nodes(), false);
  for (std::size_t i = 0; i < model.n_nodes(); ++i)
    on_free_surface_[i] = vertex_free[model.node_origin[i]];
}

int Blast::face_index(const GasFace& f) const {
  // gas faces run gas-on-left; model.gas_faces are stored rock-on-left (the reverse)
  int hole_edges = 0;
  for (const auto& h : model_.holes)
    hole_edges += static_cast<int>(h.edges.size());
  if (f.joint >= 0) {
    const auto& n = model_.joints[f.joint].nodes;
    return hole_edges + 2 * f.joint + (f.from == n[1] && f.to == n[0] ? 0 : 1);
  }
  for (int i = 0; i < hole_edges; ++i)
    if (model_.gas_faces[i][0] == f.to && model_.gas_faces[i][1] == f.from) return i;
  return -1;
}

// The gas in the hole alone loads the wall faces within its cavity's reach (docs/physics.md
// 7.3): a chamber of that hole takes the centre and reach; a chamber of cracks has none.
namespace {
void set_cavity(ChamberLoad& load, const Borehole& b) {
  if (b.gas_in_cracks) return;
  load.center = b.center;
  load.reach = cavity_reach * b.radius;
}
} // namespace

void Blast::refresh(double t, const std::vector<std::array<double, 2>>& x,
                    const std::vector<int>& joint_flags) {
  const std::size_t nh = state_.holes.size();
  std::vector<std::vector<int>> reached(nh);
  for (std::size_t i = 0; i < nh; ++i) {
    const auto& b = scene_.boreholes[i];
    auto& h = state_.holes[i];
    h.chamber = -1;
    if (!b.gas || t < b.detonation_time) continue;
    if (!b.gas_in_cracks) { // the chamber is the hole: no front, no crack, no merging
      h.front_radius = b.radius;
      continue;
    }
    h.front_radius = b.radius + b.gas_velocity * (t - b.detonation_time);
    reached[i] = geometry_.reach(static_cast<int>(i), joint_flags, x, b.center, h.front_radius);
  }
  // holes whose chambers share a crack share one chamber (SPEC 7 merged chambers)
  UnionFind merged(nh);
  std::map<int, int> owner; // joint -> first hole that reached it
  for (std::size_t i = 0; i < nh; ++i)
    for (int j : reached[i]) {
      const auto [it, fresh] = owner.emplace(j, static_cast<int>(i));
      if (!fresh) merged.unite(static_cast<int>(i), it->second);
    }
  std::fill(state_.face_chamber.begin(), state_.face_chamber.end(), -1);
  state_.chamber_pressure.clear();
  state_.chambers.clear();
  // the detonated holes of each chamber, chambers in order of their first hole
  std::vector<std::vector<int>> groups;
  std::vector<int> group_of_root(nh, -1);
  for (std::size_t i = 0; i < nh; ++i)
    if (scene_.boreholes[i].gas && t >= scene_.boreholes[i].detonation_time) {
      int& g = group_of_root[merged.find(static_cast<int>(i))];
      if (g < 0) {
        g = static_cast<int>(groups.size());
        groups.emplace_back();
      }
      groups[g].push_back(static_cast<int>(i));
    }
  std::vector<ChamberTopology> topologies;
  for (const auto& members : groups) {
    std::set<int> joints;
    for (int i : members)
      joints.insert(reached[i].begin(), reached[i].end());
    const std::vector<int> chamber_joints(joints.begin(), joints.end());
    const bool exact = std::any_of(members.begin(), members.end(), [&](int i) {
      return scene_.boreholes[i].chamber_area == Borehole::AreaMethod::exact;
    });
    const ChamberTopology& topology =
        topologies.emplace_back(chamber_topology(members, chamber_joints, exact));
    double area = 0;
    ChamberLoad load;
    set_cavity(load, scene_.boreholes[members.front()]);
    if (exact) {
      load.segments = topology.segments;
      area = loop_area(load.segments, x);
    } else
      for (int i : members)
        area +=
            geometry_.approx_area(i, scene_.boreholes[i].center, state_.holes[i].front_radius, x);
    const int c = static_cast<int>(state_.chamber_pressure.size());
    std::vector<double> p0_r, v0;
    double vent_time = 0;
    for (int i : members) {
      auto& h = state_.holes[i];
      const auto& b = scene_.boreholes[i];
      if (!h.detonated) { // V0: this hole's chamber at detonation
        h.detonated = true;
        h.initial_area =
            members.size() == 1 ? area : geometry_.exact_area(geometry_.faces({i}, {}), {}, x);
      }
      const double rise =
          b.rise_time > 0 ? std::min(1.0, (t - b.detonation_time) / b.rise_time) : 1.0;
      p0_r.push_back(model_.holes[i].peak_pressure * rise);
      v0.push_back(h.initial_area);
      if (b.vent && vent_time == 0) vent_time = b.vent_time;
    }
    const double gamma = scene_.boreholes[members.front()].gamma;
    double p = fdemcl::chamber_pressure(p0_r, v0, area, gamma);
    // venting: once a chamber crack reaches the free surface the gas escapes (SPEC 7)
    bool open = false;
    for (int j : chamber_joints)
      for (int n : model_.joints[j].nodes)
        open = open || on_free_surface_[n];
    double vent_start = -1;
    for (int i : members) {
      auto& h = state_.holes[i];
      if (open && h.vent_start < 0) h.vent_start = t;
      if (h.vent_start >= 0 && (vent_start < 0 || h.vent_start < vent_start))
        vent_start = h.vent_start;
    }
    if (vent_time > 0 && vent_start >= 0) p *= std::exp(-(t - vent_start) / vent_time);
    state_.chamber_pressure.push_back(p);
    load.gamma = gamma;
    load.amount = gas_amount(p0_r, v0, gamma);
    load.vent_start = vent_time > 0 ? vent_start : -1;
    load.vent_time = vent_time;
    load.area = area;
    double v0_total = 0;
    for (double v : v0)
      v0_total += v;
    load.floor = 1e-6 * v0_total;
    state_.chambers.push_back(std::move(load));
    for (int i : members) {
      state_.holes[i].chamber = c;
      state_.holes[i].pressure = p;
      state_.holes[i].area = area;
      state_.holes[i].cracks = static_cast<int>(chamber_joints.size());
    }
    for (int k : topology.gas_faces)
      state_.face_chamber[k] = c;
  }
  last_topologies_ = std::move(topologies);
}

// Faces and loop depend on the chamber's holes and joints alone: a chamber that has not changed
// since the last refresh (no crack joined it, no chambers merged) takes them from there.
Blast::ChamberTopology Blast::chamber_topology(const std::vector<int>& members,
                                               const std::vector<int>& chamber_joints,
                                               bool exact) const {
  for (const auto& t : last_topologies_)
    if (t.members == members && t.joints == chamber_joints && t.exact == exact) return t;
  ChamberTopology t{members, chamber_joints, exact, {}, {}};
  const auto faces = geometry_.faces(members, chamber_joints);
  for (const auto& f : faces)
    if (const int k = face_index(f); k >= 0) t.gas_faces.push_back(k);
  if (exact) t.segments = geometry_.loop_segments(faces, chamber_joints);
  return t;
}

void Blast::checkpoint(CheckpointIO& io) {
  // holes: one row each of the flags and one of the numbers
  std::vector<std::array<int, 3>> hole_ints;
  std::vector<std::array<double, 5>> hole_reals;
  for (const auto& h : state_.holes) {
    hole_ints.push_back({int(h.detonated), h.chamber, h.cracks});
    hole_reals.push_back({h.pressure, h.area, h.front_radius, h.initial_area, h.vent_start});
  }
  // chambers: their constants, and their loops one after the other (offsets)
  std::vector<std::array<double, 6>> loads;
  std::vector<int> offset{0};
  std::vector<std::array<int, 2>> segments;
  for (const auto& c : state_.chambers) {
    loads.push_back({c.amount, c.gamma, c.vent_start, c.vent_time, c.area, c.floor});
    segments.insert(segments.end(), c.segments.begin(), c.segments.end());
    offset.push_back(static_cast<int>(segments.size()));
  }
  io.values("hole_flags", hole_ints);
  io.values("hole_values", hole_reals);
  io.values("face_chamber", state_.face_chamber);
  io.values("chamber_pressure", state_.chamber_pressure);
  io.values("chamber_constants", loads);
  io.values("chamber_segment_offset", offset);
  io.values("chamber_segments", segments);
  if (!io.loading()) return;
  if (hole_ints.size() != state_.holes.size() || hole_reals.size() != state_.holes.size())
    io.mismatch("hole_flags", fmt::format("expected {} holes", state_.holes.size()));
  if (state_.face_chamber.size() != model_.gas_faces.size())
    io.mismatch("face_chamber", fmt::format("expected {} gas faces", model_.gas_faces.size()));
  if (offset.size() != loads.size() + 1 || offset.back() != static_cast<int>(segments.size()))
    io.mismatch("chamber_segment_offset", "does not fit the chambers and their segments");
  for (std::size_t i = 0; i < state_.holes.size(); ++i) {
    auto& h = state_.holes[i];
    h.detonated = hole_ints[i][0] != 0;
    h.chamber = hole_ints[i][1];
    h.cracks = hole_ints[i][2];
    h.pressure = hole_reals[i][0];
    h.area = hole_reals[i][1];
    h.front_radius = hole_reals[i][2];
    h.initial_area = hole_reals[i][3];
    h.vent_start = hole_reals[i][4];
  }
  state_.chambers.clear();
  for (std::size_t c = 0; c < loads.size(); ++c) {
    ChamberLoad load;
    load.amount = loads[c][0];
    load.gamma = loads[c][1];
    load.vent_start = loads[c][2];
    load.vent_time = loads[c][3];
    load.area = loads[c][4];
    load.floor = loads[c][5];
    load.segments.assign(segments.begin() + offset[c], segments.begin() + offset[c + 1]);
    state_.chambers.push_back(std::move(load));
  }
  for (std::size_t i = 0; i < state_.holes.size(); ++i) // the cavities follow from the scene
    if (const int c = state_.holes[i].chamber; c >= 0 && c < static_cast<int>(loads.size()))
      set_cavity(state_.chambers[c], scene_.boreholes[i]);
}

} // namespace fdemcl
