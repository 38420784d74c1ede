#include "stable_step.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

namespace fdemcl {

Eigen::SparseMatrix<double> assemble_stiffness(const Model& model) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(36 * model.n_triangles());
  for (std::size_t t = 0; t < model.n_triangles(); ++t) {
    const auto& m = model.materials[model.material[t]];
    const auto& g = model.f0inv[t];
    // gradients of the shape functions: node 1 = row 0 of F0^-1, node 2 = row 1, node 0 = -sum
    const double bx[3] = {-g[0] - g[2], g[0], g[2]};
    const double by[3] = {-g[1] - g[3], g[1], g[3]};
    const double c11 = m.lambda + 2 * m.mu, c12 = m.lambda, c33 = m.mu;
    const double a = model.area[t];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        // K_ij = A B_i^T C B_j (plane strain, engineering shear strain)
        const double kxx = a * (c11 * bx[i] * bx[j] + c33 * by[i] * by[j]);
        const double kxy = a * (c12 * bx[i] * by[j] + c33 * by[i] * bx[j]);
        const double kyx = a * (c12 * by[i] * bx[j] + c33 * bx[i] * by[j]);
        const double kyy = a * (c11 * by[i] * by[j] + c33 * bx[i] * bx[j]);
        const int ni = model.triangles[t][i], nj = model.triangles[t][j];
        triplets.emplace_back(2 * ni, 2 * nj, kxx);
        triplets.emplace_back(2 * ni, 2 * nj + 1, kxy);
        triplets.emplace_back(2 * ni + 1, 2 * nj, kyx);
        triplets.emplace_back(2 * ni + 1, 2 * nj + 1, kyy);
      }
  }
  const auto n = static_cast<Eigen::Index>(2 * model.n_nodes());
  Eigen::SparseMatrix<double> k(n, n);
  k.setFromTriplets(triplets.begin(), triplets.end());
  return k;
}

StableStep stable_step(const Model& model, double safety, std::optional<double> user_dt, bool force,
                       const std::filesystem::path& scene_file) {
  const auto k = assemble_stiffness(model);
  // Gershgorin: every eigenvalue of M^-1 K lies within max_i sum_j |K_ij| / m_i. Fixed dofs
  // are kept: constraining only lowers the eigenvalues.
  Eigen::VectorXd row_sum = Eigen::VectorXd::Zero(k.rows());
  for (Eigen::Index col = 0; col < k.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(k, col); it; ++it)
      row_sum[it.row()] += std::abs(it.value());
  double lambda_max = 0;
  Eigen::Index worst = 0;
  for (Eigen::Index r = 0; r < row_sum.size(); ++r) {
    const double l = row_sum[r] / model.mass[r / 2];
    if (l > lambda_max) {
      lambda_max = l;
      worst = r;
    }
  }
  StableStep s;
  for (const auto& m : model.materials)
    s.damping_factor = std::min(s.damping_factor, std::sqrt(1 + m.damping * m.damping) - m.damping);
  s.dt_critical = 2.0 / std::sqrt(lambda_max) * s.damping_factor;
  const auto& x = model.X[worst / 2];
  s.limit = fmt::format("triangles at node {} ({:.6g}, {:.6g})", worst / 2, x[0], x[1]);
  if (s.damping_factor < 1)
    s.limit += fmt::format(", reduced by damping to {:.3f} of it", s.damping_factor);
  s.dt = safety * s.dt_critical;
  if (user_dt) {
    if (*user_dt > s.dt_critical && !force)
      input_error(scene_file, "run.dt",
                  fmt::format("dt = {:.6g} s is above the stable step {:.6g} s (set by {}): use "
                              "dt = \"auto\", a smaller dt, or --force-dt",
                              *user_dt, s.dt_critical, s.limit));
    s.dt = *user_dt;
  }
  return s;
}

} // namespace fdemcl
