// The stable step of SPEC 5 on an irregular mesh: Gershgorin's bound against the true critical
// step 2 / sqrt(lambda_max(M^-1 K)), and a run at the bound that stays bounded.
#include "mesh.hpp"
#include "model.hpp"
#include "scene.hpp"
#include "solver.hpp"
#include "stable_step.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

using namespace fdemcl;

namespace {

std::string square_scene(const std::string& extra) {
  return "[run]\nname = \"square\"\nend_time = 1.0e-3\ndt_safety = 1.0\n"
         "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/tests/data/square.geo\"\nsize = 0.08\n"
         "[[material]]\nregion = \"rock\"\ndensity = 2650.0\nyoung = 20.0e9\npoisson = 0.25\n" +
         extra;
}

// Largest eigenvalue of M^-1 K by power iteration on the similar symmetric M^-1/2 K M^-1/2.
double power_iteration(const Eigen::SparseMatrix<double>& k, const Eigen::VectorXd& inv_sqrt_m,
                       int iterations) {
  std::mt19937 rng(1);
  std::normal_distribution<double> d;
  Eigen::VectorXd x(k.rows());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    x[i] = d(rng);
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    x.normalize();
    const Eigen::VectorXd y = inv_sqrt_m.asDiagonal() * (k * (inv_sqrt_m.asDiagonal() * x));
    lambda = x.dot(y);
    x = y;
  }
  return lambda;
}

} // namespace

TEST(StableStep, GershgorinBoundIsBetween70And100PercentOfTheTrueCriticalStep) {
  const Scene scene = load_scene(fdemcl::testing::write_scene("gershgorin", square_scene("")));
  const Model model = build_model(scene);
  ASSERT_GT(model.n_triangles(), 200u);
  const StableStep bound = stable_step(model, 1.0, std::nullopt, false, scene.file);
  const auto k = assemble_stiffness(model);
  Eigen::VectorXd inv_sqrt_m(k.rows());
  for (Eigen::Index i = 0; i < k.rows(); ++i)
    inv_sqrt_m[i] = 1 / std::sqrt(model.mass[i / 2]);
  const double lambda = power_iteration(k, inv_sqrt_m, 20000);
  // the dense eigensolver confirms that the power iteration converged
  const Eigen::MatrixXd a = inv_sqrt_m.asDiagonal() * Eigen::MatrixXd(k) * inv_sqrt_m.asDiagonal();
  const double lambda_exact =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues().maxCoeff();
  EXPECT_NEAR(lambda, lambda_exact, 1e-3 * lambda_exact);
  const double dt_true = 2 / std::sqrt(lambda);
  const double ratio = bound.dt_critical / dt_true;
  std::printf("Gershgorin dt %.6g s, true critical dt %.6g s, ratio %.4f\n", bound.dt_critical,
              dt_true, ratio);
  EXPECT_GE(ratio, 0.7);
  EXPECT_LE(ratio, 1.0);
}

TEST(StableStep, UserDtAboveTheBoundIsRefusedUnlessForced) {
  const Scene scene = load_scene(fdemcl::testing::write_scene("userdt", square_scene("")));
  const Model model = build_model(scene);
  const double dt = stable_step(model, 1.0, std::nullopt, false, scene.file).dt_critical;
  EXPECT_THROW(stable_step(model, 0.8, 1.01 * dt, false, scene.file), InputError);
  EXPECT_DOUBLE_EQ(stable_step(model, 0.8, 1.01 * dt, true, scene.file).dt, 1.01 * dt);
  EXPECT_DOUBLE_EQ(stable_step(model, 0.8, 0.5 * dt, false, scene.file).dt, 0.5 * dt);
}

TEST(StableStep, DampingShortensTheStep) {
  const Scene scene = load_scene(fdemcl::testing::write_scene("damped", square_scene("")));
  Scene damped = scene;
  damped.materials[0].damping = 0.2;
  const double plain = stable_step(build_model(scene), 1, {}, false, scene.file).dt_critical;
  const double with = stable_step(build_model(damped), 1, {}, false, scene.file).dt_critical;
  EXPECT_NEAR(with / plain, std::sqrt(1 + 0.04) - 0.2, 1e-12);
}

// A viscosity is the material's, the same in every element: the triangles of the square get
// eta itself, and the step is shortened as by damping xi = eta / (h_min sqrt(rho M)) of the
// smallest triangle at the limiting node, between the factors of the smallest and largest xi.
TEST(StableStep, ViscosityIsEachElementsEtaAndShortensTheStepByItsDampingRatio) {
  const Scene scene = load_scene(fdemcl::testing::write_scene("viscous", square_scene("")));
  Scene viscous = scene;
  viscous.materials[0].viscosity = 2e4;
  const Model model = build_model(viscous);
  ASSERT_EQ(model.eta.size(), model.n_triangles());
  for (double eta : model.eta)
    EXPECT_EQ(eta, 2e4);
  const auto& m = model.materials[0];
  double xi_low = INFINITY, xi_high = 0;
  for (std::size_t t = 0; t < model.n_triangles(); ++t) {
    const auto& n = model.triangles[t];
    const double xi = 2e4 / (smallest_altitude(model.X[n[0]], model.X[n[1]], model.X[n[2]]) *
                             std::sqrt(m.density * (m.lambda + 2 * m.mu)));
    xi_low = std::min(xi_low, xi);
    xi_high = std::max(xi_high, xi);
  }
  const double plain = stable_step(build_model(scene), 1, {}, false, scene.file).dt_critical;
  const double with = stable_step(model, 1, {}, false, scene.file).dt_critical;
  std::printf("element xi %.4f - %.4f, step factor %.4f\n", xi_low, xi_high, with / plain);
  EXPECT_LE(with / plain, std::sqrt(1 + xi_low * xi_low) - xi_low);
  EXPECT_GE(with / plain, std::sqrt(1 + xi_high * xi_high) - xi_high);
}
