#include "joint_preload.hpp"

#define REAL double
#include "kernels/joint_physics.h"
#undef REAL

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fdemcl {

std::array<double, 2> joint_traction(const std::array<double, 3>& sigma0,
                                     const std::array<double, 2>& ref) {
  const double h = std::hypot(ref[0], ref[1]);
  const double tx = ref[0] / h, ty = ref[1] / h, nx = -ty, ny = tx;
  const double qx = sigma0[0] * nx + sigma0[2] * ny, qy = sigma0[2] * nx + sigma0[1] * ny;
  return {qx * nx + qy * ny, qx * tx + qy * ty};
}

std::array<double, 2> in_situ_traction(const Model& model, const Joint4& e) {
  const auto& sa = model.sigma0[e.faces[0] / 3];
  const auto& sb = model.sigma0[e.faces[1] / 3];
  return joint_traction({0.5 * (sa[0] + sb[0]), 0.5 * (sa[1] + sb[1]), 0.5 * (sa[2] + sb[2])},
                        e.ref);
}

std::array<double, 2> joint_preload(const JointModel& m, double h0,
                                    const std::array<double, 2>& traction) {
  const auto& p = m.values;
  const double sigma = traction[0], tau = traction[1];
  if (m.model == FractureModel::cohesive)
    return {cohesive_opening(sigma, h0, p[COHESIVE_PENALTY], p[COHESIVE_FT]),
            cohesive_slip(sigma, tau, h0, p[COHESIVE_PENALTY], p[COHESIVE_COHESION],
                          p[COHESIVE_TAN_PHI])};
  const double vm = p[LINEAR_MAX_CLOSURE] + p[LINEAR_MAX_CLOSURE_STRAIN] * h0;
  return {linear_normal_opening(sigma, p[LINEAR_KN], vm, p[LINEAR_CLOSURE_MODULUS] / h0),
          tau / p[LINEAR_KS]};
}

double joint_preload_energy(const JointModel& m, double h0, const std::array<double, 2>& preload,
                            bool failed) {
  const auto& p = m.values;
  if (m.model == FractureModel::cohesive)
    return cohesive_point_energy(preload[0], preload[1], h0, p[COHESIVE_PENALTY], p[COHESIVE_FT],
                                 p[COHESIVE_COHESION], p[COHESIVE_TAN_PHI], 0);
  return linear_point_energy(preload[0], preload[1], p[LINEAR_KN], p[LINEAR_KS],
                             p[LINEAR_MAX_CLOSURE] + p[LINEAR_MAX_CLOSURE_STRAIN] * h0,
                             p[LINEAR_CLOSURE_MODULUS] / h0, failed, 0);
}

namespace {

// Whether a point of model m carries the traction (sigma, tau) intact: below the linear law's
// Mohr-Coulomb envelope and tensile strength, or below the cohesive law's peaks.
bool within_strength(const JointModel& m, double sigma, double tau) {
  const auto& p = m.values;
  if (m.model == FractureModel::cohesive)
    return sigma < p[COHESIVE_FT] &&
           std::abs(tau) < p[COHESIVE_COHESION] + p[COHESIVE_TAN_PHI] * std::max(-sigma, 0.0);
  return sigma <= p[LINEAR_FT] &&
         std::abs(tau) <= p[LINEAR_COHESION] + p[LINEAR_TAN_PHI] * std::max(-sigma, 0.0);
}

} // namespace

std::vector<std::string> joint_preload_notes(const Model& model) {
  if (model.sigma0.empty() || model.joints.empty()) return {};
  double closure = 0, slip = 0;
  std::size_t beyond = 0, first = 0;
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint4& e = model.joints[j];
    closure = std::max(closure, -e.preload[0]);
    slip = std::max(slip, std::abs(e.preload[1]));
    const auto q = in_situ_traction(model, e);
    if (!e.failed && !within_strength(model.joint_models[e.model], q[0], q[1]) && beyond++ == 0)
      first = j;
  }
  std::vector<std::string> notes{
      fmt::format("joints preloaded by the initial stress (docs/physics.md 3.4): largest closure "
                  "{:.3g} m, largest slip {:.3g} m",
                  closure, slip)};
  if (beyond > 0) {
    const auto& x = model.X[model.joints[first].nodes[0]];
    notes.push_back(fmt::format(
        "WARNING: {} joint elements carry more in-situ traction than their strength (the first "
        "at ({:.6g}, {:.6g})) and fail in the first step; a stress the rock mass cannot hold is "
        "released at once",
        beyond, x[0], x[1]));
  }
  return notes;
}

} // namespace fdemcl
