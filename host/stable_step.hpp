// The stable time step of SPEC 5: Gershgorin's bound on the largest eigenvalue of M^-1 K, or
// that eigenvalue itself (run.stable_step = "eigenvalue").
#pragma once

#include "model.hpp"

#include <Eigen/SparseCore>

#include <string>
#include <vector>

namespace fdemcl {

struct StableStep {
  double dt_critical = 0;    // 2 / sqrt(max row sum / m) or 2 / sqrt(lambda_max), damping's factor
  double dt = 0;             // safety * dt_critical, or the user's dt
  std::string limit;         // what sets it, e.g. "triangles at node 12 (75.0, 0.5)"
  double damping_factor = 1; // sqrt(1 + xi^2) - xi of the most damped material
};

// The assembled initial (small-strain) stiffness of the triangles, 2 dofs per node (x, y).
Eigen::SparseMatrix<double> assemble_stiffness(const Model& model);

// Contact's share of the stiffness (SPEC 5: it enters when contact is possible), per node.
using ContactStiffness = std::vector<double>;

// An edge of length L pressed flat into a target of altitude h at depth d carries
// p_c 3 L d / h (phi = 3 d / h along it) from each side of the pair, so about 3 p_c L / h per
// node and a Gershgorin row, with the couplings to the edge's other node and to the target,
// of 12 p_c L / h. Measured on a head-on impact of two blocks (tests/test_contact.cpp), that
// row at dt_safety 0.8 gained 4.4% energy, at 0.4 0.6%, at 0.2 0.02%: contact that starts
// within a step needs margin, so the row is taken as 48 p_c L / h (the step halved), with L the
// longest edge and h the smallest altitude of the node's contact triangles.
ContactStiffness contact_stiffness(const Model& model, const std::vector<int>& triangles,
                                   double penalty);

// Gershgorin's bound and its limiting part; with StepBound::eigenvalue the step of the largest
// eigenvalue (Lanczos) where that is longer. `user_dt` (if set) above dt_critical is an
// InputError naming run.dt unless `force`.
StableStep stable_step(const Model& model, double safety, std::optional<double> user_dt, bool force,
                       const std::filesystem::path& scene_file,
                       const ContactStiffness& contact = {},
                       StepBound bound = StepBound::gershgorin);

} // namespace fdemcl
