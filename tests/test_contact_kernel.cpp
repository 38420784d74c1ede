// The contact kernel (kernels/contact.cl) on one pair of triangles: moved along prescribed closed
// paths, the force's work over a cycle against the potential it is the gradient of; meeting
// overlapped, the overlap it ignores; sliding, the tangential spring that holds its slip.
#include "device.hpp"
#include "kernels/fdem_shared.h"
#include "solver.hpp"

#define REAL double
#include "kernels/overlap_physics.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

using namespace fdemcl;

namespace {

using Real2 = std::array<double, 2>;

// The contact kernel's program in double, as a run with contact builds it.
cl_program contact_program(Device& device) {
  FeaturePlan plan;
  plan.contact = true;
  return device.build({"contact.cl"}, build_options(plan, Precision::double_, true));
}

// A pair's reference offsets X_k - X_0, k = 1..5 (CONTACT_PAIR_REFS), as the host builds them.
std::vector<Real2> pair_ref(const std::vector<Real2>& X) {
  std::vector<Real2> ref;
  for (int k = 1; k < 6; ++k)
    ref.push_back({X[k][0] - X[0][0], X[k][1] - X[0][1]});
  return ref;
}

// One pair with its buffers, as the kernel takes it: A (nodes 0-2) and B (nodes 3-5) at X, no
// joint between them, the given state (CONTACT_STATE reals), u and v, no force last step.
struct OnePair {
  Buffer pairs, joint_flags, ref, u, v, state, force, loaded, work;
  Kernel kernel;
};

OnePair one_pair(Device& device, cl_program program, const std::vector<Real2>& X,
                 const std::vector<double>& state, const std::vector<Real2>& u,
                 const std::vector<Real2>& v, double pc, double pt, double mu, double dt) {
  const std::vector<cl_int8> pair_nodes{{{0, 1, 2, 3, 4, 5, -1, 0}}}; // CONTACT_PAIR_JOINT: none
  OnePair o{device.buffer(pair_nodes),
            device.buffer(std::vector<fdem_int>{0}),
            device.buffer(pair_ref(X)),
            device.buffer(u),
            device.buffer(v),
            device.buffer(state),
            device.buffer(std::vector<Real2>(CONTACT_SLOTS, Real2{0, 0})),
            device.buffer(std::vector<cl_int>(1, 0)),
            device.buffer(std::vector<double>(1, 0.0)),
            Kernel(program, "compute_contact_forces")};
  o.kernel.set("n_pairs", cl_int(1)).set("pair_nodes", o.pairs).set("joint_flags", o.joint_flags);
  o.kernel.set("pair_ref", o.ref).set("u", o.u).set("v", o.v).set("pc", pc).set("pt", pt);
  o.kernel.set("mu", mu).set("dt", dt).set("friction", o.state).set("contact_force", o.force);
  o.kernel.set("contact_loaded", o.loaded).set("contact_work", o.work);
  return o;
}

// The state of a pair that has not met yet: springs relaxed, the overlaps to ignore unset.
std::vector<double> unmet_state() {
  std::vector<double> state(CONTACT_STATE, 0.0);
  for (int k = 0; k < CONTACT_IGNORED; ++k)
    state[CONTACT_SPRINGS + k] = CONTACT_UNSET;
  return state;
}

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
  const std::vector<Real2> zero(6, Real2{0, 0});
  OnePair pair = one_pair(device, program, X, unmet_state(), zero, zero, pc, 0, 0, dt);
  Cycle c;
  std::vector<Real2> previous = displacement(0), force(CONTACT_SLOTS);
  for (int n = 0; n <= steps; ++n) {
    const std::vector<Real2> u = displacement(n);
    std::vector<Real2> v(6);
    for (int i = 0; i < 6; ++i)
      v[i] = {(u[i][0] - previous[i][0]) / dt, (u[i][1] - previous[i][1]) / dt};
    device.write(pair.u, u.data(), u.size() * sizeof(Real2));
    device.write(pair.v, v.data(), v.size() * sizeof(Real2));
    device.launch(pair.kernel, 1);
    device.read(pair.force, force);
    for (const auto& f : force)
      c.peak_force = std::max(c.peak_force, std::hypot(f[0], f[1]));
    previous = u;
  }
  std::vector<double> work(1);
  device.read(pair.work, work);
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
  cl_program program = contact_program(device);
  for (int sense : {1, -1}) {
    const Cycle c = one_cycle(device, program, sense);
    ASSERT_GT(c.peak_force, 1e5) << "the path must load the contact";
    // the work done on the way in, as a scale: force times the 0.04 m the path goes deeper
    const double scale = c.peak_force * 0.04;
    EXPECT_NEAR(c.work, 0.0, 1e-6 * scale) << "sense " << sense;
  }
}

// The state a new pair keeps after its first step: A = (0, 0), (0, 0.1), (-0.1, 0.05) and B with
// its left side on x = -depth, overlapping A by a sliver that deep. At rest, no friction.
struct FirstMeet {
  std::array<double, CONTACT_IGNORED> ignored{};
  double largest_force = 0;
  double potential = 0; // A's potential in B (the first direction), computed here
};

FirstMeet first_meet(Device& device, cl_program program, double depth) {
  const std::vector<Real2> X{{0, 0},        {0, 0.1},    {-0.1, 0.05},
                             {-depth, 0.1}, {-depth, 0}, {0.1, 0.05}};
  const std::vector<Real2> zero(6, Real2{0, 0});
  std::vector<double> state = unmet_state();
  OnePair pair = one_pair(device, program, X, state, zero, zero, 1e10, 1e9, 0.5, 1e-6);
  device.launch(pair.kernel, 1);
  FirstMeet m;
  device.read(pair.state, state);
  for (int k2 = 0; k2 < CONTACT_IGNORED; ++k2)
    m.ignored[k2] = state[CONTACT_SPRINGS + k2];
  std::vector<Real2> force(CONTACT_SLOTS);
  device.read(pair.force, force);
  for (const auto& f : force)
    m.largest_force = std::max(m.largest_force, std::hypot(f[0], f[1]));
  Vec2 a[3], b[3];
  for (int i = 0; i < 3; ++i) {
    a[i] = contact_vec2(X[i][0], X[i][1]);
    b[i] = contact_vec2(X[3 + i][0], X[3 + i][1]);
  }
  m.potential = triangle_contact_potential(a, b);
  return m;
}

// Fact: faces that meet exactly (blocks side by side, a closed joint's) overlap by nothing but
// rounding, and such a pair counts as met from outside: it keeps no overlap to ignore (and so
// computes no potential at later steps), while a pair that meets 1e-12 m deep, a real overlap,
// keeps it and pushes nothing at first (docs/physics.md 4).
TEST(ContactKernel, RoundingSizeOverlapIsNoneAndARealOneIsIgnored) {
  Device device(select_device("cpu", "test"));
  if (!device.info().fp64) GTEST_SKIP() << "no fp64 on the CPU device";
  cl_program program = contact_program(device);
  const FirstMeet rounding = first_meet(device, program, 1e-20);
  ASSERT_GT(rounding.potential, 0)
      << "the sliver must have a potential for the test to mean anything";
  ASSERT_LT(rounding.potential, 4.93e-32 * 0.005) << "below the rounding of the 0.005 m^2 target";
  EXPECT_EQ(rounding.ignored[0], 0.0);
  EXPECT_EQ(rounding.ignored[1], 0.0);
  // it pushes as a pair met from outside, against a 1e-20 m sliver: pc 3 depth / height of A
  // over its 0.1 m side, 3e-10 N
  EXPECT_LT(rounding.largest_force, 1e-9);
  const FirstMeet real = first_meet(device, program, 1e-12);
  EXPECT_GT(real.ignored[0], 4.93e-32 * 0.005);
  EXPECT_NEAR(real.ignored[0], real.potential, 1e-12 * real.potential)
      << "the overlap it met with, to ignore";
  EXPECT_EQ(real.largest_force, 0.0);
}

// Fact: the tangential spring of a contact (SPEC 4) holds the slip of every step since the
// faces met, so under a steady slip below the Coulomb cap its force grows by the same amount
// each step: after two steps it is twice that after one. The pair's state must carry the spring
// from step to step (a spring read as zero would give the same force twice). B (first_meet's
// geometry, 1 mm deep into A, met from outside: nothing ignored) slides along the shared face
// at 0.01 m/s.
TEST(ContactKernel, FrictionSpringAddsTheSlipOfEachStep) {
  Device device(select_device("cpu", "test"));
  if (!device.info().fp64) GTEST_SKIP() << "no fp64 on the CPU device";
  cl_program program = contact_program(device);
  const double depth = 1e-3, dt = 1e-6;
  const std::vector<Real2> X{{0, 0},        {0, 0.1},    {-0.1, 0.05},
                             {-depth, 0.1}, {-depth, 0}, {0.1, 0.05}};
  std::vector<Real2> v(6, Real2{0, 0});
  for (int i = 3; i < 6; ++i)
    v[i] = {0, 0.01};
  const std::vector<double> met_from_outside(CONTACT_STATE, 0.0);
  OnePair pair = one_pair(device, program, X, met_from_outside, std::vector<Real2>(6, Real2{0, 0}),
                          v, 1e10, 1e9, 0.5, dt);
  std::array<std::vector<double>, 2> springs;
  std::array<double, 2> along{}; // the y force on B's nodes: the friction, against the slip
  for (int step = 0; step < 2; ++step) {
    device.launch(pair.kernel, 1);
    springs[step].resize(CONTACT_STATE);
    device.read(pair.state, springs[step]);
    std::vector<Real2> force(CONTACT_SLOTS);
    device.read(pair.force, force);
    for (int i = 3; i < 6; ++i)
      along[step] += force[i][1];
  }
  int held = 0;
  for (int e = 0; e < CONTACT_SPRINGS; ++e) {
    if (springs[0][e] == 0) continue;
    ++held;
    EXPECT_NEAR(springs[1][e], 2 * springs[0][e], 1e-12 * std::fabs(springs[0][e]))
        << "spring " << e;
  }
  ASSERT_GT(held, 0) << "the slip must load a spring for the test to mean anything";
  ASSERT_LT(along[0], 0) << "friction on B against its slip";
  EXPECT_NEAR(along[1], 2 * along[0], 1e-9 * std::fabs(along[0]));
}

} // namespace
