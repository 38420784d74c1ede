// The stable time step of SPEC 5: Gershgorin's bound on the largest eigenvalue of M^-1 K.
#pragma once

#include "model.hpp"

#include <Eigen/SparseCore>

#include <string>
#include <vector>

namespace fdemcl {

struct StableStep {
  double dt_critical = 0;    // guaranteed bound 2 / sqrt(max row sum / m), with damping's factor
  double dt = 0;             // safety * dt_critical, or the user's dt
  std::string limit;         // what sets it, e.g. "triangles at node 12 (75.0, 0.5)"
  double damping_factor = 1; // sqrt(1 + xi^2) - xi of the most damped material
};

// The assembled initial (small-strain) stiffness of the triangles, 2 dofs per node (x, y).
Eigen::SparseMatrix<double> assemble_stiffness(const Model& model);

// Contact's share of the stiffness (SPEC 5: it enters when contact is possible): a node of a
// contact-capable triangle pressed face to face gets about 3 p_c from each direction of the
// pair; its Gershgorin row is taken as 6 p_c.
struct ContactStiffness {
  double penalty = 0;     // p_c (Pa)
  std::vector<int> nodes; // nodes of the triangles that take part
};

// Gershgorin bound and its limiting part. `user_dt` (if set) above dt_critical is an InputError
// naming run.dt unless `force`.
StableStep stable_step(const Model& model, double safety, std::optional<double> user_dt, bool force,
                       const std::filesystem::path& scene_file,
                       const ContactStiffness& contact = {});

} // namespace fdemcl
