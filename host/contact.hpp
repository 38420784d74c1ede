// The broad phase of contact (SPEC 4): which triangles can touch, and the candidate pairs near
// each other, found on the host by cell binning with a buffer distance. The device computes the
// forces (kernels/contact.cl); the solver rebuilds the list when the largest accumulated
// displacement exceeds half the buffer or joints have broken.
//
// The candidate rule (SPEC 4, issue 12): every pair of triangles not joined by an acting joint
// can touch. A near pair (ta, tb) of contact-capable triangles is a candidate when at least one
// of the two has a free face now (on the outer boundary, or on a broken joint), so a loose
// element meets the intact rock it is pushed into, and
// - they share no node (triangles sharing a node are one continuum there);
// - joined by a joint across a side (edge neighbours): that joint has broken; the pair carries
//   the joint, and the kernel keeps it out of contact until the joint is handed over;
// - meeting only at vertices of the unsplit mesh (vertex neighbours): at each shared vertex,
//   no chain of the triangles around it, each joined to the next by an unbroken joint or a
//   shared node, leads from ta to tb (the rock between them has come apart there).
#pragma once

#include "model.hpp"

#include <array>
#include <vector>

namespace fdemcl {

struct ContactPairs {
  std::vector<std::array<int, 2>> pairs; // triangle indices, first < second
  std::vector<int> joint;                // the joint joining the pair (acts until handed over), -1
};

class BroadPhase {
public:
  // Contact-capable triangles: those with a face on the outer boundary or on a joint. The
  // triangles around each vertex of the unsplit mesh and the links between them (shared
  // nodes, joints), for the vertex neighbours' rule.
  BroadPhase(const Model& model, double buffer);

  // Candidate pairs for current node positions x and joint states joint_flags (the rule above):
  // bounding boxes, grown by half the buffer each, overlap. Sorted, so runs are reproducible.
  ContactPairs find(const std::vector<std::array<double, 2>>& x,
                    const std::vector<int>& joint_flags) const;

  const std::vector<int>& triangles() const { return candidates_; }
  std::size_t n_candidate_triangles() const { return candidates_.size(); }

private:
  // Whether ta and tb, which meet at a vertex of the unsplit mesh, are apart there: in the fan
  // around `origin`, no chain of triangles joined by unbroken joints or shared nodes links
  // them. `label` caches each fan's components for this find (-1: not yet computed).
  bool apart_at(int origin, int ta, int tb, const std::vector<int>& joint_flags,
                std::vector<int>& label) const;

  const Model& model_;
  double buffer_;
  std::vector<int> candidates_;  // can ever take part
  std::vector<bool> outer_free_; // has a face on the outer boundary
  // Fans, per vertex of the unsplit mesh (node_origin): its triangles fan_triangle_[
  // fan_offset_[v] .. fan_offset_[v+1]), in increasing order, and the links between them,
  // fan_link_[link_offset_[v] ..), by position in the fan.
  struct FanLink {
    int joint; // joined while this joint is unbroken; -1: they share the vertex's node copy
    int a, b;  // positions in the fan
  };
  std::vector<int> fan_offset_, fan_triangle_, link_offset_;
  std::vector<FanLink> fan_link_;
};

// The pairs (c, d), c < d, of positions in `subset` whose triangles' bounding boxes, each grown
// by margin / 2, overlap (cell binning; in no particular order). With `seed` (by position in
// subset), only pairs with at least one seed: all positions are binned, only the seeds' cells
// are searched, so the cost follows the seeds.
std::vector<std::array<int, 2>> near_pairs(const std::vector<std::array<int, 3>>& triangles,
                                           const std::vector<int>& subset,
                                           const std::vector<std::array<double, 2>>& x,
                                           double margin, const std::vector<bool>& seed = {});

// Whether bodies can touch (DESIGN.md feature plan): more than one body in the mesh, or a joint
// that can break or starts failed.
bool contact_possible(const Model& model);

// [contact] resolved (SPEC 4 defaults): penalty 10 E of the stiffest rock, tangential 0.1 of
// it, buffer a fifth of the mean triangle size (sqrt of the mean area).
struct ContactParameters {
  double penalty = 0, tangential_penalty = 0, friction = 0, buffer = 0;
};
ContactParameters contact_parameters(const Scene& scene, const Model& model);

} // namespace fdemcl
