#include "joint_preload.hpp"

#define REAL double
#include "kernels/joint_physics.h"
#undef REAL

#include <cmath>

namespace fdemcl {

std::array<double, 2> joint_traction(const std::array<double, 3>& sigma0,
                                     const std::array<double, 2>& ref) {
  const double h = std::hypot(ref[0], ref[1]);
  const double tx = ref[0] / h, ty = ref[1] / h, nx = -ty, ny = tx;
  const double qx = sigma0[0] * nx + sigma0[2] * ny, qy = sigma0[2] * nx + sigma0[1] * ny;
  return {qx * nx + qy * ny, qx * tx + qy * ty};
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

} // namespace fdemcl
