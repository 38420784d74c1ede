#include "stable_step.hpp"

#include "../kernels/fdem_shared.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace fdemcl {

namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

// Plane-strain moduli (c11, c12, c33) with engineering shear: the stress of a strain, or with
// `viscous` the damping stress eta D of a strain rate (eta D_xy is eta / 2 per unit shear rate).
struct Moduli {
  double c11, c12, c33;
};

// The triangles' K (elastic moduli), or with `viscous` their damping matrix C of the viscosity
// materials (the elements' eta, no bulk term); triangles without a viscosity add nothing to C.
void add_triangles(const Model& model, Triplets& triplets, bool viscous = false) {
  for (std::size_t t = 0; t < model.n_triangles(); ++t) {
    const auto& m = model.materials[model.material[t]];
    if (viscous && !(m.viscosity > 0)) continue;
    const auto& g = model.f0inv[t];
    // gradients of the shape functions: node 1 = row 0 of F0^-1, node 2 = row 1, node 0 = -sum
    const double bx[3] = {-g[0] - g[2], g[0], g[2]};
    const double by[3] = {-g[1] - g[3], g[1], g[3]};
    const auto [c11, c12, c33] = viscous ? Moduli{model.eta[t], 0.0, 0.5 * model.eta[t]}
                                         : Moduli{m.lambda + 2 * m.mu, m.lambda, m.mu};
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
}

// Joint stiffness (SPEC 3, 5): with C = kn n n^T + ks t t^T and the Simpson points, the force
// on a0 is -h C (d0 / 3 + d1 / 6) for face separations d_k = u_ak - u_bk, so the 8 x 8 matrix
// over (a0, a1, b0, b1) is h C times [[1/3, 1/6, -1/3, -1/6], [1/6, 1/3, -1/6, -1/3], ...].
void add_joints(const Model& model, Triplets& triplets) {
  for (const auto& j : model.joints) {
    const double h = std::hypot(j.ref[0], j.ref[1]);
    const double tx = j.ref[0] / h, ty = j.ref[1] / h, nx = -ty, ny = tx;
    const auto& m = model.joint_models[j.model];
    const double kn = m.normal_stiffness(h), ks = m.shear_stiffness(h);
    const double c[2][2] = {{kn * nx * nx + ks * tx * tx, kn * nx * ny + ks * tx * ty},
                            {kn * ny * nx + ks * ty * tx, kn * ny * ny + ks * ty * ty}};
    const double w[2][2] = {{1.0 / 3, 1.0 / 6}, {1.0 / 6, 1.0 / 3}};
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        const double sign = (a < 2) == (b < 2) ? 1.0 : -1.0;
        const double weight = sign * h * w[a % 2][b % 2];
        for (int r = 0; r < 2; ++r)
          for (int s = 0; s < 2; ++s)
            triplets.emplace_back(2 * j.nodes[a] + r, 2 * j.nodes[b] + s, weight * c[r][s]);
      }
  }
}

Eigen::SparseMatrix<double> assemble(const Model& model, const Triplets& triplets) {
  const auto n = static_cast<Eigen::Index>(2 * model.n_nodes());
  Eigen::SparseMatrix<double> k(n, n);
  k.setFromTriplets(triplets.begin(), triplets.end());
  return k;
}

Eigen::VectorXd absolute_row_sums(const Eigen::SparseMatrix<double>& k) {
  Eigen::VectorXd row_sum = Eigen::VectorXd::Zero(k.rows());
  for (Eigen::Index col = 0; col < k.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(k, col); it; ++it)
      row_sum[it.row()] += std::abs(it.value());
  return row_sum;
}

// A reproducible start vector for Lanczos: splitmix64 of each index, in [-1, 1), so that every
// standard library and every run takes the same steps and finds the same dt.
Eigen::VectorXd start_vector(Eigen::Index n) {
  Eigen::VectorXd x(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t z = static_cast<std::uint64_t>(i) + 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    x[i] = static_cast<double>(z >> 11) * 0x1.0p-52 - 1;
  }
  return x;
}

struct Mode {
  double lambda = 0; // the largest eigenvalue of S A S, plus the residual bound of its estimate
  Eigen::VectorXd x; // its mode, in the coordinates of S A S (unit length)
  int steps = 0;     // Lanczos steps taken
  bool converged = false;
};

// The largest eigenvalue of the symmetric S A S (S = M^-1/2, zero on fixed dofs, so that the
// constrained system's) by Lanczos without reorthogonalisation, whose largest Ritz value
// converges to it from below in a few hundred steps however large the mesh; lost orthogonality
// only repeats converged Ritz values. It stops once the residual bound beta_j |s_j| of the
// largest Ritz value theta is below 1e-6 theta (some eigenvalue lies within it of theta) or
// after `most_steps`, and returns theta plus that bound. A second pass over the same steps sums
// the Ritz vector, the mode, for the report of where it lies.
Mode largest_mode(const Eigen::SparseMatrix<double>& a, const Eigen::VectorXd& s, int most_steps) {
  const Eigen::Index n = a.rows();
  auto apply = [&](const Eigen::VectorXd& q) {
    return Eigen::VectorXd(s.cwiseProduct(a * s.cwiseProduct(q)));
  };
  const Eigen::VectorXd start =
      start_vector(n).cwiseProduct((s.array() > 0).cast<double>().matrix());
  Mode mode;
  if (!(start.norm() > 0)) return mode; // every dof fixed
  std::vector<double> alpha, beta;
  Eigen::VectorXd ritz;
  // one pass of Lanczos; with `y` the Ritz vector's coefficients, sums it
  auto lanczos = [&](int steps, const Eigen::VectorXd* y) {
    Eigen::VectorXd q_prev = Eigen::VectorXd::Zero(n), q = start.normalized();
    if (y) mode.x = Eigen::VectorXd::Zero(n);
    double b = 0;
    for (int j = 0; j < steps; ++j) {
      if (y) mode.x += (*y)[j] * q;
      Eigen::VectorXd w = apply(q) - b * q_prev;
      const double al = q.dot(w);
      w -= al * q;
      b = w.norm();
      if (!y) {
        alpha.push_back(al);
        beta.push_back(b);
        const int m = j + 1;
        if (m % 10 == 0 || m == steps || !(b > 0)) {
          // the Ritz values every 10 steps; the residual (the Ritz vector's last component)
          // once the largest has settled to 1e-9, since the eigenvectors of T cost m^3
          const Eigen::Map<Eigen::VectorXd> diag(alpha.data(), m), sub(beta.data(), m - 1);
          Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> t;
          t.computeFromTridiagonal(diag, sub, Eigen::EigenvaluesOnly);
          const double theta = t.eigenvalues()[m - 1];
          const bool settled = std::abs(theta - mode.lambda) <= 1e-9 * theta;
          mode.lambda = theta;
          mode.steps = m;
          if (settled || m == steps || !(b > 0)) {
            t.computeFromTridiagonal(diag, sub, Eigen::ComputeEigenvectors);
            ritz = t.eigenvectors().col(m - 1);
            const double residual = b * std::abs(ritz[m - 1]);
            mode.lambda = theta + residual;
            mode.converged = residual <= 1e-6 * theta;
            if (mode.converged || !(b > 0) || m == steps) return;
            mode.lambda = theta; // not yet: go on from the Ritz value
          }
        }
      }
      if (!(b > 0)) return;
      q_prev = q;
      q = w / b;
    }
  };
  lanczos(most_steps, nullptr);
  lanczos(mode.steps, &ritz);
  mode.x.normalize();
  return mode;
}

// The stable step from the largest eigenvalue of M^-1 (K + D), D the contact rows as a diagonal:
// a contact's stiffness matrix is at most the diagonal of its absolute row sums (their
// difference is diagonally dominant, so positive semidefinite), so the contact rows bound the
// share of the spectrum of any contact within them, as they bound its rows. Damping as in
// Gershgorin's bound, row by row, with each row's frequency bound omega_r capped at the largest
// frequency: every mode's frequency is below both. Both this step and Gershgorin's bound the
// true critical step from below; s keeps the longer, and says which.
void eigenvalue_step(const Model& model, const Eigen::SparseMatrix<double>& k,
                     const Eigen::SparseMatrix<double>& k_joints, const Eigen::VectorXd& row_sum,
                     const Eigen::VectorXd& contact_rows, double xi_material,
                     const std::vector<double>& dashpot, const Eigen::VectorXd& viscous,
                     StableStep& s) {
  const Eigen::Index n = k.rows();
  Triplets diagonal;
  for (Eigen::Index r = 0; r < n; ++r)
    if (contact_rows[r] > 0) diagonal.emplace_back(r, r, contact_rows[r]);
  const Eigen::SparseMatrix<double> a = k + assemble(model, diagonal);
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(n); // M^-1/2 on the free dofs
  for (Eigen::Index r = 0; r < n; ++r)
    if (!(model.fix[r / 2] & (r % 2 ? FIX_Y : FIX_X))) scale[r] = 1 / std::sqrt(model.mass[r / 2]);
  const Mode mode = largest_mode(a, scale, 2000);
  const double omega_max = std::sqrt(mode.lambda);
  if (!(omega_max > 0)) return;
  double dt = 2 / omega_max, factor = 1;
  Eigen::Index damped = -1;
  for (Eigen::Index r = 0; r < n; ++r) {
    if (!(scale[r] > 0)) continue;
    const double m = model.mass[r / 2];
    const double omega = std::min(std::sqrt(row_sum[r] / m), omega_max);
    if (!(omega > 0)) continue;
    const double xi = xi_material + (dashpot[r / 2] + viscous[r]) / (2 * m * omega);
    const double row_factor = std::sqrt(1 + xi * xi) - xi;
    if (2 / omega * row_factor < dt) {
      dt = 2 / omega * row_factor;
      factor = row_factor;
      damped = r;
    }
  }
  const std::string method =
      fmt::format("the largest eigenvalue of M^-1 K (Lanczos, {} steps{})", mode.steps,
                  mode.converged ? "" : ", not converged: its bound taken");
  if (!(dt > s.dt_critical)) {
    s.limit += fmt::format("; Gershgorin's bound, longer than that of {} ({:.6g} s)", method, dt);
    return;
  }
  // where the mode lies (the node of its largest share) and which stiffness carries it
  Eigen::Index node = 0;
  for (Eigen::Index i = 0; i < n / 2; ++i)
    if (mode.x.segment<2>(2 * i).squaredNorm() > mode.x.segment<2>(2 * node).squaredNorm())
      node = i;
  const Eigen::VectorXd y = scale.cwiseProduct(mode.x);
  const double total = y.dot(a * y), in_contact = y.dot(contact_rows.cwiseProduct(y));
  const double in_joints = y.dot(k_joints * y);
  const char* part = in_contact > 0.5 * total  ? "contact"
                     : in_joints > 0.5 * total ? "joints"
                                               : "triangles";
  const auto& x = model.X[node];
  s.dt_critical = dt;
  s.damping_factor = factor;
  s.limit = fmt::format("{}: its mode, mostly {}, largest at node {} ({:.6g}, {:.6g})", method,
                        part, node, x[0], x[1]);
  if (damped >= 0) {
    const auto& xd = model.X[damped / 2];
    s.limit += fmt::format(", reduced to {:.3f} of it by the damping at node {} ({:.6g}, {:.6g})",
                           factor, damped / 2, xd[0], xd[1]);
  }
}

} // namespace

Eigen::SparseMatrix<double> assemble_stiffness(const Model& model) {
  Triplets triplets;
  triplets.reserve(36 * model.n_triangles() + 64 * model.joints.size());
  add_triangles(model, triplets);
  add_joints(model, triplets);
  return assemble(model, triplets);
}

ContactStiffness contact_stiffness(const Model& model, const std::vector<int>& triangles,
                                   double penalty) {
  ContactStiffness rows(model.n_nodes(), 0.0);
  for (int t : triangles) {
    const auto& n = model.triangles[t];
    double longest = 0;
    for (int k = 0; k < 3; ++k) {
      const auto& a = model.X[n[k]];
      const auto& b = model.X[n[(k + 1) % 3]];
      longest = std::max(longest, std::hypot(b[0] - a[0], b[1] - a[1]));
    }
    const double h_min = 2 * model.area[t] / longest;
    for (int k : n)
      rows[k] = std::max(rows[k], 48 * penalty * longest / h_min);
  }
  return rows;
}

// Dashpot coefficient (N s/m) of each node's viscous boundary edges, lumped by half lengths.
std::vector<double> dashpots(const Model& model) {
  std::vector<double> c(model.n_nodes(), 0.0);
  for (const auto& e : model.edges)
    if (e.type == BoundaryEdge::Type::viscous) {
      const double half = 0.5 * std::hypot(e.normal[0], e.normal[1]);
      c[e.a] += half * std::max(e.zp, e.zs);
      c[e.b] += half * std::max(e.zp, e.zs);
    }
  return c;
}

// Gershgorin row sums of the viscosity materials' damping matrix C (zero without one): a row's
// damping rate c_r / (2 m_r) bounds that of the modes it takes part in as the discs bound omega
// (exactly where C is proportional to K), and 2 / (sqrt(omega_r^2 + rate^2) + rate), the step of a
// mode of frequency omega_r so damped, falls as either grows (tests/test_stable_step.cpp measures
// the bound against the damped leapfrog's true critical step). A sliver's large eta / h_min thus
// damps its own rows only as much as it damps its own modes, not rows that contact or joints make
// stiffer.
Eigen::VectorXd viscous_damping_rows(const Model& model) {
  Triplets triplets;
  add_triangles(model, triplets, true);
  return absolute_row_sums(assemble(model, triplets));
}

StableStep stable_step(const Model& model, double safety, std::optional<double> user_dt, bool force,
                       const std::filesystem::path& scene_file, const ContactStiffness& contact,
                       StepBound bound) {
  // Gershgorin: the eigenvalues of M^-1 K lie within the discs of its rows, so row i bounds
  // omega_i^2 = sum_j |K_ij| / m_i. Fixed dofs are kept: constraining only lowers them.
  // Damping (SPEC 5) multiplies a row's step 2 / omega_i by sqrt(1 + xi^2) - xi, with xi the
  // material's damping plus the node's dashpots, c / (2 m omega), which the explicit velocity
  // of the viscous boundary needs (a run at the undamped bound with dashpots diverges).
  const Eigen::SparseMatrix<double> k = assemble_stiffness(model);
  Eigen::VectorXd row_sum = absolute_row_sums(k);
  Eigen::VectorXd contact_rows = Eigen::VectorXd::Zero(row_sum.size());
  for (std::size_t n = 0; n < contact.size(); ++n)
    contact_rows[2 * n] = contact_rows[2 * n + 1] = contact[n];
  row_sum += contact_rows;
  const std::vector<double> c = dashpots(model);
  double xi_material = 0;
  for (const auto& m : model.materials)
    xi_material = std::max(xi_material, m.damping);
  const Eigen::VectorXd viscous = viscous_damping_rows(model);
  StableStep s;
  s.dt_critical = std::numeric_limits<double>::infinity();
  Eigen::Index worst = 0;
  double worst_xi_dashpot = 0, worst_xi_damping = 0;
  for (Eigen::Index r = 0; r < row_sum.size(); ++r) {
    // a fixed dof has no row in the constrained system, whose rows here only bound it further
    if (model.fix[r / 2] & (r % 2 ? FIX_Y : FIX_X)) continue;
    const double m = model.mass[r / 2];
    const double omega = std::sqrt(row_sum[r] / m);
    if (!(omega > 0)) continue;
    const double xi_dashpot = c[r / 2] / (2 * m * omega);
    const double xi_viscous = viscous[r] / (2 * m * omega);
    const double xi = xi_material + xi_viscous + xi_dashpot;
    const double factor = std::sqrt(1 + xi * xi) - xi;
    const double dt = 2 / omega * factor;
    if (dt < s.dt_critical) {
      s.dt_critical = dt;
      s.damping_factor = factor;
      worst = r;
      worst_xi_dashpot = xi_dashpot;
      worst_xi_damping = xi - xi_dashpot;
    }
  }
  // which part sets it: the larger share of the limiting row
  Triplets joint_triplets;
  add_joints(model, joint_triplets);
  const Eigen::SparseMatrix<double> k_joints = assemble(model, joint_triplets);
  const double joint_share = absolute_row_sums(k_joints)[worst];
  const char* part = contact_rows[worst] > 0.5 * row_sum[worst] ? "contact"
                     : joint_share > 0.5 * row_sum[worst]       ? "joints"
                                                                : "triangles";
  const auto& x = model.X[worst / 2];
  s.limit = fmt::format("{} at node {} ({:.6g}, {:.6g})", part, worst / 2, x[0], x[1]);
  if (s.damping_factor < 1)
    s.limit += fmt::format(", reduced to {:.3f} of it by {}", s.damping_factor,
                           worst_xi_dashpot > 0 && worst_xi_damping > 0 ? "damping and dashpots"
                           : worst_xi_dashpot > 0 ? "viscous-boundary dashpots"
                                                  : "damping");
  if (bound == StepBound::eigenvalue)
    eigenvalue_step(model, k, k_joints, row_sum, contact_rows, xi_material, c, viscous, s);
  // A zero or undefined bound is a stiffness that is not finite (a modulus, kn or penalty of
  // 1e308): no step is stable, and a run with dt = 0 would never advance.
  if (!(s.dt_critical > 0))
    input_error(scene_file, "run.dt",
                fmt::format("the stable time step is {:.6g} s (set by {}): a stiffness there is "
                            "not finite; check the Young's modulus, kn, ks and penalty values",
                            s.dt_critical, s.limit));
  s.dt = safety * s.dt_critical;
  if (user_dt) {
    if (*user_dt > s.dt_critical && !force)
      input_error(scene_file, "run.dt",
                  fmt::format("dt = {:.6g} s is above the stable step {:.6g} s (set by {}): use "
                              "dt = \"auto\", a smaller dt, or --force-dt",
                              *user_dt, s.dt_critical, s.limit));
    s.dt = *user_dt;
  }
  // A subnormal step (a user's 1e-320) loses digits in every t += dt and v += a dt: refused,
  // however few steps end_time makes of it.
  if (!std::isnormal(s.dt))
    input_error(scene_file, "run.dt",
                fmt::format("dt = {:.6g} s is below the smallest normal number ({:.3g}): the "
                            "step would lose precision in every update; use a larger dt",
                            s.dt, std::numeric_limits<double>::min()));
  return s;
}

} // namespace fdemcl
