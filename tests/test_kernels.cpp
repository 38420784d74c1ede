// Kernel tests on the OpenCL CPU device: triangle stresses and forces against independent host
// computations in long double (SPEC 2), the node update's conservation of momentum, and the
// blast pulse on a hole wall only where the wall bounds the cavity (SPEC 7).
#include "boundary_loads.hpp"
#include "kernel_harness.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using namespace fdemcl;
using fdemcl::testing::KernelRunner;
using fdemcl::testing::small_model;

namespace {

using LD = long double;
struct M2 {
  LD xx, xy, yx, yy;
};
M2 mul(M2 a, M2 b) {
  return {a.xx * b.xx + a.xy * b.yx, a.xx * b.xy + a.xy * b.yy, a.yx * b.xx + a.yy * b.yx,
          a.yx * b.xy + a.yy * b.yy};
}
M2 tr(M2 a) {
  return {a.xx, a.yx, a.xy, a.yy};
}

// Cauchy stress of St Venant-Kirchhoff for F = I + H, plane strain, from the definitions:
// C = F^T F, E = (C - I)/2 in long double (enough digits for strains of 1e-3), S, F S F^T / J.
M2 reference_cauchy(M2 h, LD lambda, LD mu) {
  const M2 f{1 + h.xx, h.xy, h.yx, 1 + h.yy};
  const M2 c = mul(tr(f), f);
  const M2 e{(c.xx - 1) / 2, c.xy / 2, c.yx / 2, (c.yy - 1) / 2};
  const LD t = lambda * (e.xx + e.yy);
  const M2 s{t + 2 * mu * e.xx, 2 * mu * e.xy, 2 * mu * e.yx, t + 2 * mu * e.yy};
  const LD j = f.xx * f.yy - f.xy * f.yx;
  const M2 p = mul(mul(f, s), tr(f));
  return {p.xx / j, p.xy / j, p.yx / j, p.yy / j};
}

// A small irregular patch: 5 nodes, 4 triangles around an off-centre node.
const std::vector<std::array<double, 2>> patch_nodes{
    {0.0, 0.0}, {1.3, 0.1}, {1.1, 0.9}, {-0.2, 1.2}, {0.47, 0.52}};
const std::vector<std::array<int, 3>> patch_triangles{{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};

template <class Real>
std::vector<std::array<Real, 2>> homogeneous_displacement(const Model& m, M2 h) {
  std::vector<std::array<Real, 2>> u;
  for (const auto& x : m.X)
    u.push_back({Real(h.xx * x[0] + h.xy * x[1]), Real(h.yx * x[0] + h.yy * x[1])});
  return u;
}

template <class Real> void check_homogeneous(M2 h, double tolerance) {
  const Model m = small_model(patch_nodes, patch_triangles);
  KernelRunner<Real> k(m);
  k.set_state(homogeneous_displacement<Real>(m, h),
              std::vector<std::array<Real, 2>>(m.n_nodes(), {0, 0}));
  const auto s = k.triangle_stress();
  const M2 ref = reference_cauchy(h, m.materials[0].lambda, m.materials[0].mu);
  const double scale = double(std::max({std::fabs(ref.xx), std::fabs(ref.yy), std::fabs(ref.xy)}));
  for (std::size_t t = 0; t < m.n_triangles(); ++t) {
    EXPECT_NEAR(s[4 * t], double(ref.xx), tolerance * scale) << "sxx, triangle " << t;
    EXPECT_NEAR(s[4 * t + 1], double(ref.yy), tolerance * scale) << "syy, triangle " << t;
    EXPECT_NEAR(s[4 * t + 2], double(ref.xy), tolerance * scale) << "sxy, triangle " << t;
  }
}

} // namespace

// A homogeneous deformation gives every triangle the analytic Cauchy stress (issue 2: relative
// error 1e-12 in double, 1e-5 in float).
TEST(TriangleKernel, HomogeneousStretchDouble) {
  check_homogeneous<double>({1e-3, 0, 0, 0}, 1e-12);
}
TEST(TriangleKernel, HomogeneousStretchFloat) {
  check_homogeneous<float>({1e-3, 0, 0, 0}, 1e-5);
}
TEST(TriangleKernel, HomogeneousShearDouble) {
  check_homogeneous<double>({0, 1e-3, 0, 0}, 1e-12);
}
TEST(TriangleKernel, HomogeneousShearFloat) {
  check_homogeneous<float>({0, 1e-3, 0, 0}, 1e-5);
}
TEST(TriangleKernel, BiaxialStretchDouble) {
  check_homogeneous<double>({1e-3, 0, 0, -4e-4}, 1e-12);
}

// A rigid rotation of 90 degrees strains nothing: stresses and nodal forces stay below ten
// machine epsilons times E (frame invariance of E computed from H).
template <class Real> void check_rigid_rotation() {
  const Model m = small_model(patch_nodes, patch_triangles);
  KernelRunner<Real> k(m);
  const M2 h{-1, -1, 1, -1}; // R - I for R = [[0, -1], [1, 0]]
  k.set_state(homogeneous_displacement<Real>(m, h),
              std::vector<std::array<Real, 2>>(m.n_nodes(), {0, 0}));
  const double bound = 10 * std::numeric_limits<Real>::epsilon() * m.materials[0].young;
  const auto s = k.triangle_stress();
  for (std::size_t t = 0; t < m.n_triangles(); ++t) {
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(std::fabs(double(s[4 * t + c])), bound) << t << " " << c;
    EXPECT_NEAR(s[4 * t + 3], 1.0, 1e-5) << "J of a rotation";
  }
  // forces in N per metre of thickness; the patch's edges are about 1 m, so the same bound
  for (Real f : k.triangle_forces())
    EXPECT_LT(std::fabs(double(f)), bound);
}
TEST(TriangleKernel, RigidRotationDouble) {
  check_rigid_rotation<double>();
}
TEST(TriangleKernel, RigidRotationFloat) {
  check_rigid_rotation<float>();
}

// The kernel's corner forces (-A0 P grad N, Nanson) equal SPEC 2's sigma n_i / 2 with n_i the
// current outward normal of the edge opposite node i, for a large general deformation.
TEST(TriangleKernel, CornerForcesAreSigmaTimesOppositeEdgeNormal) {
  const Model m = small_model(patch_nodes, patch_triangles);
  KernelRunner<double> k(m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-0.05, 0.05);
  std::vector<std::array<double, 2>> u;
  for (std::size_t i = 0; i < m.n_nodes(); ++i)
    u.push_back({d(rng), d(rng)});
  k.set_state(u, std::vector<std::array<double, 2>>(m.n_nodes(), {0, 0}));
  const auto f = k.triangle_forces();
  const auto s = k.triangle_stress();
  for (std::size_t t = 0; t < m.n_triangles(); ++t) {
    const auto& n = m.triangles[t];
    for (int i = 0; i < 3; ++i) {
      const int a = n[(i + 1) % 3], b = n[(i + 2) % 3]; // opposite edge a -> b, CCW
      const double xa = m.X[a][0] + u[a][0], ya = m.X[a][1] + u[a][1];
      const double xb = m.X[b][0] + u[b][0], yb = m.X[b][1] + u[b][1];
      const double nx = yb - ya, ny = xa - xb; // outward normal times length
      const double fx = 0.5 * (s[4 * t] * nx + s[4 * t + 2] * ny);
      const double fy = 0.5 * (s[4 * t + 2] * nx + s[4 * t + 1] * ny);
      const double scale = std::hypot(fx, fy) + 1.0;
      EXPECT_NEAR(f[6 * t + 2 * i], fx, 1e-10 * scale) << "triangle " << t << " corner " << i;
      EXPECT_NEAR(f[6 * t + 2 * i + 1], fy, 1e-10 * scale) << "triangle " << t << " corner " << i;
    }
  }
}

// With no loads or constraints, internal forces sum to zero, so the node update keeps the total
// momentum sum(m v) (to round-off of the sum of |m v|).
TEST(NodeKernel, ConservesMomentum) {
  const Model m = small_model(patch_nodes, patch_triangles);
  KernelRunner<double> k(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1e-3, 1e-3);
  std::vector<std::array<double, 2>> u, v;
  for (std::size_t i = 0; i < m.n_nodes(); ++i) {
    u.push_back({d(rng), d(rng)});
    v.push_back({1e3 * d(rng), 1e3 * d(rng)});
  }
  k.set_state(u, v);
  auto momentum = [&](const std::vector<double>& vv, double& scale) {
    std::array<double, 2> p{0, 0};
    scale = 0;
    for (std::size_t i = 0; i < m.n_nodes(); ++i) {
      p[0] += m.mass[i] * vv[2 * i];
      p[1] += m.mass[i] * vv[2 * i + 1];
      scale += m.mass[i] * std::hypot(vv[2 * i], vv[2 * i + 1]);
    }
    return p;
  };
  double scale0 = 0;
  const auto p0 = momentum(k.read(k.v, 2 * m.n_nodes()), scale0);
  for (int step = 0; step < 200; ++step) {
    k.triangle_forces();
    k.integrate(1e-5);
  }
  double scale = 0;
  const auto p = momentum(k.read(k.v, 2 * m.n_nodes()), scale);
  EXPECT_GT(scale, 0.1 * scale0); // the patch really moved
  EXPECT_NEAR(p[0], p0[0], 1e-12 * std::max(scale, scale0));
  EXPECT_NEAR(p[1], p0[1], 1e-12 * std::max(scale, scale0));
}

// Without gas, a hole wall carries the blast pulse p(t) = P0 exp(-t / t_decay) only while it
// bounds the cavity (docs/physics.md 7.2): its midpoint within 2 R0 of the centre and its outward
// normal facing the centre. Two wall triangles, one right of and one above a hole of R0 = 1 off
// the origin, each with a wall edge of length 1 at distance 1. An edge in place, one moved
// outward to 1.9 R0, and one stretched to length 1.5 get p times their current length along the
// inward normal, half on each node (closed form); an edge moved to 2.1 R0, and one turned round
// (its triangle rotated by 180 degrees about its centroid, the edge still within 2 R0), get
// nothing. The host builds the edges from the scene (add_boreholes), the device tests them.
template <class Real> void wall_pulse_follows_the_cavity() {
  const std::array<double, 2> c{0.3, -0.2};
  auto at = [&](double x, double y) { return std::array<double, 2>{c[0] + x, c[1] + y}; };
  Mesh mesh;
  // right of the hole: wall edge (1, 0.5) -> (1, -0.5); above it: wall edge (-0.5, 1) -> (0.5, 1)
  mesh.nodes = {at(1, -0.5), at(2, 0), at(1, 0.5), at(-0.5, 1), at(0.5, 1), at(0, 2)};
  mesh.triangles = {{0, 1, 2}, {3, 4, 5}};
  mesh.triangle_region = {0, 0};
  mesh.regions = {"rock"};
  mesh.curves["hole"] = {{2, 0}, {3, 4}};
  Scene scene;
  scene.file = "test.toml";
  Material rock;
  rock.region = "rock";
  rock.density = 2700;
  rock.young = 50e9;
  rock.poisson = 0.25;
  scene.materials = {rock};
  Borehole hole;
  hole.curve = "hole";
  hole.center = c;
  hole.radius = 1;
  hole.peak_pressure = 2e8;
  hole.rise_time = 0;
  hole.decay_time = 1e-3;
  hole.gas = false;
  scene.boreholes = {hole};
  const Model m = build_model(scene, split_mesh(scene, mesh));
  ASSERT_EQ(m.edges.size(), 2u);

  Device device(select_device("cpu", "test"));
  FeaturePlan plan;
  plan.boundary_loads = true;
  const Precision precision = std::is_same_v<Real, double> ? Precision::double_ : Precision::single;
  cl_program program =
      device.build({"nodes.cl"}, build_options(plan, precision, device.info().fp64));
  DeviceModel<Real, double> dm(device, m, plan);
  BoundaryLoads<Real, double> loads(device, program, m, dm, 1e-7, 1);
  PhaseTimer timer(device);
  const double t = 2e-4, p = 2e8 * std::exp(-t / 1e-3);

  // Node forces of edge e, (fa, fb), for displacements u(X) of the nodes.
  auto forces = [&](auto u_of) {
    std::vector<std::array<Real, 2>> u;
    for (const auto& x : m.X) {
      const std::array<double, 2> d = u_of(std::array<double, 2>{x[0] - c[0], x[1] - c[1]});
      u.push_back({Real(d[0]), Real(d[1])});
    }
    dm.u.write(u);
    loads.apply(timer, t);
    return dm.slot_force.read(m.edge_slot_base, 2 * m.edges.size());
  };
  // edge 0 is the right one, edge 1 the upper one (their triangles by reference position)
  const bool right_first = m.X[m.edges[0].a][0] > c[0] + 0.5;
  const std::size_t right = right_first ? 0 : 1, upper = right_first ? 1 : 0;
  auto is_right = [](const std::array<double, 2>& x) { return x[0] > 0.75; };
  const double tol = (std::is_same_v<Real, double> ? 1e-12 : 1e-6) * p;
  auto expect = [&](const std::vector<std::array<Real, 2>>& f, std::size_t e,
                    std::array<double, 2> half, const char* what) {
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(f[2 * e + k][0], half[0], tol) << what << ", node " << k;
      EXPECT_NEAR(f[2 * e + k][1], half[1], tol) << what << ", node " << k;
    }
  };

  // in place: p L / 2 on each node, away from the centre
  auto f = forces([](std::array<double, 2>) { return std::array<double, 2>{0, 0}; });
  expect(f, right, {p / 2, 0}, "right edge in place");
  expect(f, upper, {0, p / 2}, "upper edge in place");

  // the right triangle 0.9 R0 outward (midpoint at 1.9 R0), the upper one 1.1 R0 (at 2.1 R0)
  f = forces([&](std::array<double, 2> x) {
    return is_right(x) ? std::array<double, 2>{0.9, 0} : std::array<double, 2>{0, 1.1};
  });
  expect(f, right, {p / 2, 0}, "right edge at 1.9 R0");
  expect(f, upper, {0, 0}, "upper edge at 2.1 R0");

  // the right triangle turned round about its centroid (4/3, 0): its wall edge at x = 5/3 faces
  // away from the centre; the upper wall stretched to length 1.5 at y = 1.25
  f = forces([&](std::array<double, 2> x) {
    if (is_right(x)) return std::array<double, 2>{2 * (4.0 / 3 - x[0]), -2 * x[1]};
    if (x[1] > 1.5) return std::array<double, 2>{0, 0};
    return std::array<double, 2>{x[0] < 0 ? -0.25 : 0.25, 0.25};
  });
  expect(f, right, {0, 0}, "right edge turned round");
  expect(f, upper, {0, 1.5 * p / 2}, "upper edge stretched");
}

TEST(BoundaryLoadKernel, WallPulseOnlyWhileTheEdgeBoundsTheCavityDouble) {
  wall_pulse_follows_the_cavity<double>();
}
TEST(BoundaryLoadKernel, WallPulseOnlyWhileTheEdgeBoundsTheCavityFloat) {
  wall_pulse_follows_the_cavity<float>();
}

// The kernels compile without a warning (-Werror) in float and double, with every optional
// feature off, all on, and fracture without contact: a warning in one feature combination is
// often code that only that combination compiles wrongly.
TEST(KernelBuild, EveryFeatureCombinationBuildsWithoutWarnings) {
  Device device(select_device("cpu", "test"));
  const std::vector<std::string> files{"triangles.cl", "nodes.cl",    "joints.cl", "contact.cl",
                                       "gas.cl",       "discrete.cl", "forces.cl"};
  FeaturePlan none, all, fracture_only;
  all.damping = all.initial_stress = all.prescribed_velocity = true;
  all.fracture = all.cohesive = all.contact = true;
  all.fused_joints = all.fused_edges = all.fused_triangles = true;
  fracture_only.fracture = fracture_only.cohesive = true;
  for (const FeaturePlan* plan : {&none, &all, &fracture_only})
    for (Precision p : {Precision::single, Precision::double_})
      EXPECT_NO_THROW(device.build(files, build_options(*plan, p, device.info().fp64) + " -Werror"))
          << build_options(*plan, p, device.info().fp64);
}
