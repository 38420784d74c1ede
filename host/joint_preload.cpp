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

namespace {

// The bounded closure of a linear joint of length h0 as the kernels take it (joint_element.h):
// its maximum closure vm and stiffest tangent k_max.
struct Closure {
  double vm, k_max;
};
Closure linear_closure(const std::array<double, JOINT_PARAMS>& p, double h0) {
  return {p[LINEAR_MAX_CLOSURE] + p[LINEAR_MAX_CLOSURE_STRAIN] * h0,
          p[LINEAR_CLOSURE_MODULUS] / h0};
}

// Whether a point of model m, of length h0, carries the in-situ traction `traction` at its
// preload intact: the linear law's own failure test at the preload (as the first step makes
// it), or below the cohesive law's peaks.
bool within_strength(const JointModel& m, double h0, const std::array<double, 2>& traction,
                     const std::array<double, 2>& preload) {
  const auto& p = m.values;
  if (m.model == FractureModel::cohesive)
    return traction[0] < p[COHESIVE_FT] &&
           std::abs(traction[1]) <
               p[COHESIVE_COHESION] + p[COHESIVE_TAN_PHI] * std::max(-traction[0], 0.0);
  const Closure closure = linear_closure(p, h0);
  int failed = 0, mode = MODE_NONE;
  double slip = 0;
  linear_joint_point(preload[0], preload[1], closure_law(p[LINEAR_KN], closure.vm, closure.k_max),
                     p[LINEAR_KS], p[LINEAR_FT], p[LINEAR_COHESION], p[LINEAR_TAN_PHI],
                     p[LINEAR_TAN_PHI_R], &failed, &slip, &mode);
  return !failed;
}

} // namespace

std::array<double, 2> joint_preload(const JointModel& m, double h0,
                                    const std::array<double, 2>& traction) {
  const auto& p = m.values;
  const double sigma = traction[0], tau = traction[1];
  if (m.model == FractureModel::cohesive)
    return {cohesive_opening(sigma, h0, p[COHESIVE_PENALTY], p[COHESIVE_FT]),
            cohesive_slip(sigma, tau, h0, p[COHESIVE_PENALTY], p[COHESIVE_COHESION],
                          p[COHESIVE_TAN_PHI])};
  const Closure closure = linear_closure(p, h0);
  return {linear_normal_opening(sigma, p[LINEAR_KN], closure.vm, closure.k_max),
          tau / p[LINEAR_KS]};
}

double joint_preload_energy(const JointModel& m, double h0, const std::array<double, 2>& preload,
                            bool failed) {
  const auto& p = m.values;
  if (m.model == FractureModel::cohesive)
    return cohesive_point_energy(preload[0], preload[1], h0, p[COHESIVE_PENALTY], p[COHESIVE_FT],
                                 p[COHESIVE_COHESION], p[COHESIVE_TAN_PHI], 0);
  const Closure closure = linear_closure(p, h0);
  return linear_point_energy(preload[0], preload[1], p[LINEAR_KN], p[LINEAR_KS], closure.vm,
                             closure.k_max, failed, 0);
}

std::vector<std::string> joint_preload_notes(const Model& model) {
  if (model.sigma0.empty() || model.joints.empty()) return {};
  double closure = 0, slip = 0;
  std::size_t beyond = 0, first = 0;
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    const Joint4& e = model.joints[j];
    closure = std::max(closure, -e.preload[0]);
    slip = std::max(slip, std::abs(e.preload[1]));
    if (!e.failed &&
        !within_strength(model.joint_models[e.model], std::hypot(e.ref[0], e.ref[1]),
                         in_situ_traction(model, e), e.preload) &&
        beyond++ == 0)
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
        "at ({:.6g}, {:.6g})): a linear joint fails in the first step, a cohesive one starts at "
        "its peak; a stress the rock mass cannot hold is released at once",
        beyond, x[0], x[1]));
  }
  return notes;
}

} // namespace fdemcl
