// The contact kernel (kernels/contact.cl) on one pair of triangles moved along prescribed closed
// paths: the force's work over a cycle, against the potential it is the gradient of.
#include "device.hpp"
#include "kernels/fdem_shared.h"
#include "solver.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

using namespace fdemcl;

namespace {

using Real2 = std::array<double, 2>;

struct Cycle {
  double work = 0;       // work done on the contact over the cycle (J/m: > 0 absorbed)
  double peak_force = 0; // the largest node force on the way
};

// Triangle A (nodes 0-2) fixed; triangle B (nodes 3-5) starts with its bottom edge across A's
// apex (the pair meets overlapped, as a pair whose joint let go closed), then is carried once
// round a circle of radius 0.02 m (deeper first) while it rocks by 0.05 sin(w t) rad about its
// centroid; `sense` = -1 goes round the other way. Node velocities are the chords of the path,
// so the kernel's trapezoidal work is the work of its forces along the path. No friction.
Cycle one_cycle(Device& device, cl_program program, int sense) {
  const std::vector<Real2> X{{0, 0}, {1, 0}, {0.5, 0.9}, {0, 0.75}, {1, 0.75}, {0.5, 1.65}};
  const std::vector<cl_int4> tri{{{0, 1, 2, 0}}, {{3, 4, 5, 0}}};
  const std::vector<cl_int2> pairs{{{0, 1}}};
  const std::vector<fdem_int> pair_joint{-1}, joint_flags{0};
  std::vector<double> state(CONTACT_STATE, 0.0);
  for (int k = 0; k < CONTACT_IGNORED; ++k)
    state[CONTACT_SPRINGS + k] = CONTACT_UNSET;
  const int steps = 4000;
  const double pc = 1e10, dt = 1e-6, w = 2 * std::numbers::pi / (steps * dt);
  const double cx = 0.5, cy = (0.75 + 0.75 + 1.65) / 3;
  auto displacement = [&](int step) {
    std::vector<Real2> u(6, Real2{0, 0});
    const double t = step * dt, a = 0.05 * std::sin(w * t);
    const double sx = sense * 0.02 * std::sin(w * t), sy = -0.02 * (1 - std::cos(w * t));
    for (int i = 3; i < 6; ++i) {
      const double x = X[i][0] - cx, y = X[i][1] - cy;
      u[i] = {cx + std::cos(a) * x - std::sin(a) * y + sx - X[i][0],
              cy + std::sin(a) * x + std::cos(a) * y + sy - X[i][1]};
    }
    return u;
  };
  Buffer b_pairs = device.buffer(pairs), b_joint = device.buffer(pair_joint),
         b_flags = device.buffer(joint_flags), b_tri = device.buffer(tri), b_x = device.buffer(X),
         b_u = device.buffer(6 * sizeof(Real2)), b_v = device.buffer(6 * sizeof(Real2)),
         b_state = device.buffer(state),
         b_force = device.buffer(std::vector<Real2>(CONTACT_SLOTS, Real2{0, 0})),
         b_work = device.buffer(std::vector<double>(1, 0.0));
  Kernel k(program, "compute_contact_forces");
  k.set("n_pairs", cl_int(1)).set("pairs", b_pairs).set("pair_joint", b_joint);
  k.set("joint_flags", b_flags).set("tri_nodes", b_tri).set("X", b_x).set("u", b_u);
  k.set("v", b_v).set("pc", pc).set("pt", 0.0).set("mu", 0.0).set("dt", dt);
  k.set("friction", b_state).set("contact_force", b_force).set("contact_work", b_work);
  Cycle c;
  std::vector<Real2> previous = displacement(0), force(CONTACT_SLOTS);
  for (int n = 0; n <= steps; ++n) {
    const std::vector<Real2> u = displacement(n);
    std::vector<Real2> v(6);
    for (int i = 0; i < 6; ++i)
      v[i] = {(u[i][0] - previous[i][0]) / dt, (u[i][1] - previous[i][1]) / dt};
    device.write(b_u, u.data(), u.size() * sizeof(Real2));
    device.write(b_v, v.data(), v.size() * sizeof(Real2));
    device.launch(k, 1);
    device.read(b_force, force);
    for (const auto& f : force)
      c.peak_force = std::max(c.peak_force, std::hypot(f[0], f[1]));
    previous = u;
  }
  std::vector<double> work(1);
  device.read(b_work, work);
  c.work = work[0];
  return c;
}

// Fact: a pair that meets overlapped ignores that overlap by a scale of its potential, which
// keeps the force a gradient: carried round a closed path either way it does no net work (to
// 1e-6 of the work it did on the way; the path's 4,000 chords leave 1e-15), so it neither pumps
// energy into a vibrating rock mass nor takes it out. The per-edge scale of the first version
// did +1.3e-4 of it one way and -1.7e-4 the other (a source, cycle after cycle).
TEST(ContactKernel, OverlappedPairDoesNoNetWorkRoundAClosedPath) {
  Device device(select_device("cpu", "test"));
  if (!device.info().fp64) GTEST_SKIP() << "no fp64 on the CPU device";
  FeaturePlan plan;
  plan.contact = true;
  cl_program program = device.build({"contact.cl"}, build_options(plan, Precision::double_, true));
  for (int sense : {1, -1}) {
    const Cycle c = one_cycle(device, program, sense);
    ASSERT_GT(c.peak_force, 1e5) << "the path must load the contact";
    // the work done on the way in, as a scale: force times the 0.04 m the path goes deeper
    const double scale = c.peak_force * 0.04;
    EXPECT_NEAR(c.work, 0.0, 1e-6 * scale) << "sense " << sense;
  }
}

} // namespace
