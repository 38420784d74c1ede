// The broad phase of contact (SPEC 4): which triangles can touch, and the candidate pairs near
// each other, found on the host by cell binning with a buffer distance. The device computes the
// forces (kernels/contact.cl); the solver rebuilds the list when the largest accumulated
// displacement exceeds half the buffer.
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
  // Contact-capable triangles: those with a face on the outer boundary or on a joint.
  BroadPhase(const Model& model, double buffer);

  // Candidate pairs for current node positions x among the triangles with a free face now (SPEC
  // 4: on the outer boundary, or on a joint broken according to joint_flags): bounding boxes,
  // grown by the buffer, overlap. Pairs that share a node are left out (their contact is the
  // continuum's or a joint tip's).
  ContactPairs find(const std::vector<std::array<double, 2>>& x,
                    const std::vector<int>& joint_flags) const;

  const std::vector<int>& triangles() const { return candidates_; }
  std::size_t n_candidate_triangles() const { return candidates_.size(); }

private:
  const Model& model_;
  double buffer_;
  std::vector<int> candidates_;  // can ever take part
  std::vector<bool> outer_free_; // has a face on the outer boundary
};

// The pairs (c, d), c < d, of positions in `subset` whose triangles' bounding boxes, each grown
// by margin / 2, overlap (cell binning; in no particular order).
std::vector<std::array<int, 2>> near_pairs(const std::vector<std::array<int, 3>>& triangles,
                                           const std::vector<int>& subset,
                                           const std::vector<std::array<double, 2>>& x,
                                           double margin);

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
