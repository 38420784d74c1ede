// The gas chamber of a borehole (SPEC 7): which broken joints the gas has reached (crack
// coalescence), the faces it loads, and the chamber's area by the two methods, `exact` (the void
// enclosed by the faces, closed at mesh vertices) and `approx` (the seed's Eq. 2). Everything
// is evaluated at the current positions x (node copy -> position); the adjacency it needs is
// built once from the model.
#pragma once

#include "model.hpp"

#include <array>
#include <vector>

namespace fdemcl {

// A face the gas loads, directed with the gas on its left: a hole-wall edge traversed b -> a, or
// a face of a chamber joint: face A traversed a1 -> a0, face B traversed b0 -> b1. `triangle`
// is the triangle it belongs to; its counter-clockwise order runs to -> from.
struct GasFace {
  int from = 0, to = 0;
  int triangle = 0;
  int joint = -1; // -1: hole wall
};

class ChamberGeometry {
public:
  // Precomputes mesh vertex -> joints, mesh vertex -> triangle corners in counter-clockwise
  // order about it, and the holes' areas; the triangles of a joint's faces come from the model
  // (Joint4::faces). Keeps a reference to `model`, which must outlive it.
  explicit ChamberGeometry(const Model& model);

  // SPEC 7 crack coalescence: the broken joints (joint_flags[j] & JOINT_BROKEN) whose midpoint
  // (the mean of their 4 current positions) lies within `radius` of `center` and that are
  // reachable from hole `hole` through such joints sharing a mesh vertex (node_origin), starting
  // from the ones that touch a vertex of the hole's wall. Sorted joint indices.
  std::vector<int> reach(int hole, const std::vector<int>& joint_flags,
                         const std::vector<std::array<double, 2>>& x, std::array<double, 2> center,
                         double radius) const;

  // The gas faces of a chamber made of the holes `holes` (one, or several merged) and the joints
  // `chamber_joints` (duplicates allowed: merged chambers share joints): every wall edge of the
  // holes, then both faces of every joint, each once.
  std::vector<GasFace> faces(const std::vector<int>& holes,
                             const std::vector<int>& chamber_joints) const;

  // SPEC 7 exact area: the sum over the faces of (x_from y_to - x_to y_from) / 2 plus the closing
  // segments. Every face arrives at a corner of its triangle (its `to`) and every face departs
  // from one (its `from`). From each arrival corner the walk turns counter-clockwise about the
  // mesh vertex through the triangles still bonded to each other (across edges that are not
  // chamber edges) until it reaches a departure corner; the closing segment runs from the
  // vertex's copy in the first triangle of that fan to its copy in the last. Where the walk meets
  // a boundary edge that is not in the chamber (the model's outer boundary, another hole) it
  // continues to the next triangle about the vertex, so a chamber open to the outside is closed
  // across its mouth. An inner loop (a block surrounded by gas) runs clockwise and subtracts.
  // `chamber_joints` are the joints whose faces are in `faces` (checked: a face of any other
  // joint throws std::invalid_argument).
  // The directed segments whose cross products sum to the exact area: the faces and the
  // closing segments of exact_area, which depend on the chamber's topology only (not on
  // positions), so the device can recompute the area every step between refreshes.
  std::vector<std::array<int, 2>> loop_segments(const std::vector<GasFace>& faces,
                                                const std::vector<int>& chamber_joints) const;
  double exact_area(const std::vector<GasFace>& faces, const std::vector<int>& chamber_joints,
                    const std::vector<std::array<double, 2>>& x) const;

  // SPEC 7 approx (the seed's Eq. 2): disc_area(center, radius) - the current areas of the
  // triangles with all 3 current vertices within `radius` - half the current areas of the
  // triangles the circle cuts (part of the triangle within `radius`, part beyond), floored at
  // 1e-6 of hole `hole`'s reference area.
  double approx_area(int hole, std::array<double, 2> center, double radius,
                     const std::vector<std::array<double, 2>>& x) const;

  // The area of the disc of radius `radius` about `center` within the model's outer boundary,
  // the holes included, from the reference mesh: the exact disc/triangle intersection areas
  // summed over the triangles plus the exact disc/polygon intersection areas of the holes (each
  // a sum over the polygon's edges of disc/triangle(center, edge) areas, closed form: circular
  // sectors and straight triangles split where an edge crosses the circle).
  double disc_area(std::array<double, 2> center, double radius) const;

  // Reference area of hole `hole` (shoelace of its wall).
  double hole_area(int hole) const { return hole_area_.at(hole); }

private:
  const Model* model_;
  // mesh vertex v -> joints touching it: vertex_joints_[vertex_joint_offset_[v] .. [v + 1])
  std::vector<int> vertex_joint_offset_, vertex_joints_;
  // mesh vertex v -> its triangle corners (3 t + k) counter-clockwise about it:
  // ring_[ring_offset_[v] .. [v + 1]); ring_position_[3 t + k] is the corner's place there
  std::vector<int> ring_offset_, ring_, ring_position_;
  std::vector<std::vector<int>> hole_vertices_; // mesh vertices of each hole's wall
  std::vector<double> hole_area_;
};

// Area enclosed by directed segments (p, q): the sum of (x_p y_q - x_q y_p) / 2.
double loop_area(const std::vector<std::array<int, 2>>& segments,
                 const std::vector<std::array<double, 2>>& x);

} // namespace fdemcl
