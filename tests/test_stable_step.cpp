// The stable step of SPEC 5 on an irregular mesh: Gershgorin's bound and the eigenvalue's (Lanczos)
// against the true critical step 2 / sqrt(lambda_max(M^-1 K)), with and without damping.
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

// M^-1/2 of every dof, for the symmetric M^-1/2 K M^-1/2 similar to M^-1 K.
Eigen::VectorXd inverse_sqrt_mass(const Model& model) {
  Eigen::VectorXd inv_sqrt_m(static_cast<Eigen::Index>(2 * model.n_nodes()));
  for (Eigen::Index i = 0; i < inv_sqrt_m.size(); ++i)
    inv_sqrt_m[i] = 1 / std::sqrt(model.mass[i / 2]);
  return inv_sqrt_m;
}

// The largest eigenvalue of M^-1 K by the dense eigensolver.
double dense_largest_eigenvalue(const Eigen::SparseMatrix<double>& k,
                                const Eigen::VectorXd& inv_sqrt_m) {
  const Eigen::MatrixXd a = inv_sqrt_m.asDiagonal() * Eigen::MatrixXd(k) * inv_sqrt_m.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(a).eigenvalues().maxCoeff();
}

} // namespace

TEST(StableStep, GershgorinBoundIsBetween70And100PercentOfTheTrueCriticalStep) {
  const Scene scene = load_scene(fdemcl::testing::write_scene("gershgorin", square_scene("")));
  const Model model = build_model(scene);
  ASSERT_GT(model.n_triangles(), 200u);
  const StableStep bound = stable_step(model, 1.0, std::nullopt, false, scene.file);
  const auto k = assemble_stiffness(model);
  const Eigen::VectorXd inv_sqrt_m = inverse_sqrt_mass(model);
  const double lambda = power_iteration(k, inv_sqrt_m, 20000);
  // the dense eigensolver confirms that the power iteration converged
  const double lambda_exact = dense_largest_eigenvalue(k, inv_sqrt_m);
  EXPECT_NEAR(lambda, lambda_exact, 1e-3 * lambda_exact);
  const double dt_true = 2 / std::sqrt(lambda);
  const double ratio = bound.dt_critical / dt_true;
  std::printf("Gershgorin dt %.6g s, true critical dt %.6g s, ratio %.4f\n", bound.dt_critical,
              dt_true, ratio);
  EXPECT_GE(ratio, 0.7);
  EXPECT_LE(ratio, 1.0);
}

// run.stable_step = "eigenvalue": Lanczos finds the largest eigenvalue itself, so its step is the
// true critical step of the undamped system (to its 1e-6 convergence), longer than Gershgorin's.
TEST(StableStep, EigenvalueStepIsTheTrueCriticalStep) {
  const Scene scene = load_scene(fdemcl::testing::write_scene("eigenvalue", square_scene("")));
  const Model model = build_model(scene);
  const double dt_true =
      2 / std::sqrt(dense_largest_eigenvalue(assemble_stiffness(model), inverse_sqrt_mass(model)));
  const StableStep gershgorin = stable_step(model, 1.0, std::nullopt, false, scene.file);
  const StableStep eigen =
      stable_step(model, 1.0, std::nullopt, false, scene.file, {}, StepBound::eigenvalue);
  std::printf("eigenvalue step %.9g s (%s), true %.9g s, Gershgorin %.6g s\n", eigen.dt_critical,
              eigen.limit.c_str(), dt_true, gershgorin.dt_critical);
  EXPECT_NEAR(eigen.dt_critical / dt_true, 1.0, 1e-6);
  EXPECT_GT(eigen.dt_critical, gershgorin.dt_critical);
  EXPECT_NE(eigen.limit.find("largest eigenvalue"), std::string::npos) << eigen.limit;
  EXPECT_DOUBLE_EQ(eigen.dt, eigen.dt_critical); // safety 1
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

// A viscosity is the material's, the same eta in every element. The fact checked: the step the
// bound gives a viscous solid is stable, and not wastefully small. The leapfrog with the damping
// stress on last half step's velocity, v' = v - dt M^-1 (K u + C v), u' = u + dt v', is stable
// while the spectral radius of its amplification matrix on (u, v) is at most 1; at the bound it
// must be, and the true critical step (by bisection on that radius) must lie within a factor
// of two above the bound. Four viscosities: element damping ratios eta / (h_min sqrt(rho M))
// from 0.02 (light) to 20 (every element overdamped, the step set by diffusion).
TEST(StableStep, ViscousBoundIsStableAndWithinAFactorTwoOfTheTrueCriticalStep) {
  Scene scene = load_scene(fdemcl::testing::write_scene("viscous", square_scene("")));
  scene.mesh.size = 0.2; // a few hundred dofs: the amplification matrix is dense
  for (double eta : {2e4, 2e5, 2e6, 2e7}) {
    Scene viscous = scene;
    viscous.materials[0].viscosity = eta;
    const Model model = build_model(viscous);
    ASSERT_EQ(model.eta.size(), model.n_triangles());
    for (double e : model.eta)
      EXPECT_EQ(e, eta); // the same in every element
    // C = sum over triangles of A B^T diag(eta, eta, eta / 2) B (the damping stress eta D)
    const Eigen::Index n = static_cast<Eigen::Index>(2 * model.n_nodes());
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t t = 0; t < model.n_triangles(); ++t) {
      const auto& g = model.f0inv[t];
      const double bx[3] = {-g[0] - g[2], g[0], g[2]}, by[3] = {-g[1] - g[3], g[1], g[3]};
      const double a = model.area[t];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const int ni = model.triangles[t][i], nj = model.triangles[t][j];
          c(2 * ni, 2 * nj) += a * eta * (bx[i] * bx[j] + 0.5 * by[i] * by[j]);
          c(2 * ni, 2 * nj + 1) += a * eta * 0.5 * by[i] * bx[j];
          c(2 * ni + 1, 2 * nj) += a * eta * 0.5 * bx[i] * by[j];
          c(2 * ni + 1, 2 * nj + 1) += a * eta * (by[i] * by[j] + 0.5 * bx[i] * bx[j]);
        }
    }
    const Eigen::MatrixXd k = Eigen::MatrixXd(assemble_stiffness(model));
    Eigen::VectorXd inv_m(n);
    for (Eigen::Index r = 0; r < n; ++r)
      inv_m[r] = 1.0 / model.mass[r / 2];
    const Eigen::MatrixXd mk = inv_m.asDiagonal() * k, mc = inv_m.asDiagonal() * c;
    const Eigen::MatrixXd one = Eigen::MatrixXd::Identity(n, n);
    auto radius = [&](double dt) {
      Eigen::MatrixXd amp(2 * n, 2 * n);
      amp << one - dt * dt * mk, dt * (one - dt * mc), -dt * mk, one - dt * mc;
      return amp.eigenvalues().cwiseAbs().maxCoeff();
    };
    const double bound = stable_step(model, 1, {}, false, scene.file).dt_critical;
    const double eigen =
        stable_step(model, 1, {}, false, scene.file, {}, StepBound::eigenvalue).dt_critical;
    double stable = bound, unstable = 4 * bound;
    ASSERT_GT(radius(unstable), 1 + 1e-6);
    for (int it = 0; it < 14; ++it) { // to 2e-4 of the bound
      const double mid = 0.5 * (stable + unstable);
      (radius(mid) <= 1 + 1e-6 ? stable : unstable) = mid;
    }
    const auto& mat = model.materials[0];
    double h_min = INFINITY;
    for (const auto& tri : model.triangles)
      h_min = std::min(h_min, smallest_altitude(model.X[tri[0]], model.X[tri[1]], model.X[tri[2]]));
    std::printf("eta %g Pa s (element damping ratio up to %.3g): bound %.4g s, eigenvalue "
                "bound %.4g s, true critical %.4g s (ratios %.3f, %.3f)\n",
                eta, eta / (h_min * std::sqrt(mat.density * (mat.lambda + 2 * mat.mu))), bound,
                eigen, stable, bound / stable, eigen / stable);
    EXPECT_LE(radius(bound), 1 + 1e-6) << eta;
    EXPECT_GE(bound / stable, 0.5) << eta;
    EXPECT_LE(bound / stable, 1.0) << eta;
    // the eigenvalue's step with the same damping rows: stable, and no shorter
    EXPECT_LE(radius(eigen), 1 + 1e-6) << eta;
    EXPECT_GE(eigen, bound) << eta;
    EXPECT_LE(eigen / stable, 1.0) << eta;
  }
}
