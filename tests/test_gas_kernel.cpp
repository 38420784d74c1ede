// The gas kernel (kernels/gas.cl) on hand-made faces: the pressure on a chamber's faces, and for
// the gas in the hole alone its cavity's reach (docs/physics.md 7.3), within which alone a wall
// face carries the pressure.
#include "device.hpp"
#include "kernels/fdem_shared.h"
#include "solver.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

using namespace fdemcl;

namespace {

using Real2 = std::array<double, 2>;

constexpr double r0 = 0.05, reach = 2 * r0; // a hole of radius R0 at the origin, reach 2 R0

cl_program gas_program(Device& device) {
  return device.build({"gas.cl"}, build_options(FeaturePlan{}, Precision::double_, true));
}

// Chamber 0 is the gas in the hole alone (centre at the origin, reach 2 R0); chamber 1 is a
// chamber of cracks (no reach).
std::vector<double> two_chambers() {
  std::vector<double> r(2 * CHAMBER_REALS, 0.0);
  for (int c = 0; c < 2; ++c) {
    double* k = r.data() + CHAMBER_REALS * c;
    k[CHAMBER_AMOUNT] = 1;
    k[CHAMBER_GAMMA] = 1.4;
    k[CHAMBER_VENT_START] = -1;
    k[CHAMBER_FLOOR] = 1e-12;
    k[CHAMBER_REACH] = c == 0 ? reach : 0;
  }
  return r;
}

} // namespace

// The bottom face of the hole's wall, stored with the rock on its left (a = (R0/2, -R0) to
// b = (-R0/2, -R0)), is pushed down by P times its length, half on each node. Moved 3 R0 further
// down (its midpoint beyond the reach) or turned round (its gas side away from the centre), a
// wall face of the gas in the hole alone carries nothing; a crack chamber's face carries the
// pressure wherever it is.
TEST(GasKernel, WallFacesCarryThePressureOnlyWhileTheyBoundTheCavity) {
  Device device(select_device("cpu", "test"));
  if (!device.info().fp64) GTEST_SKIP() << "the test runs the kernels in double";
  const cl_program program = gas_program(device);
  const Real2 a{0.5 * r0, -r0}, b{-0.5 * r0, -r0};
  // nodes 2k, 2k + 1 are face k's a and b
  const std::vector<Real2> X{a, b, a, b, b, a, a, b};
  const std::vector<Real2> u{{0, 0}, {0, 0}, {0, -3 * r0}, {0, -3 * r0},
                             {0, 0}, {0, 0}, {0, -3 * r0}, {0, -3 * r0}};
  const std::vector<cl_int2> nodes{{{0, 1}}, {{2, 3}}, {{4, 5}}, {{6, 7}}};
  std::vector<Real2> ref;
  for (const auto& n : nodes)
    ref.push_back({X[n.s[1]][0] - X[n.s[0]][0], X[n.s[1]][1] - X[n.s[0]][1]});
  const double p = 1.0e6;
  Buffer face_nodes = device.buffer(nodes), face_ref = device.buffer(ref);
  Buffer face_chamber = device.buffer(std::vector<fdem_int>{0, 0, 0, 1});
  Buffer pressure = device.buffer(std::vector<double>{p, p});
  Buffer chamber_real = device.buffer(two_chambers());
  Buffer bx = device.buffer(X), bu = device.buffer(u), bv = device.buffer(std::vector<Real2>(8));
  Buffer work = device.buffer(std::vector<double>(4, 0.0));
  Buffer slots = device.buffer(std::vector<Real2>(8, Real2{0, 0}));
  Kernel k(program, "apply_gas_pressure");
  k.set("n_faces", cl_int(4)).set("slot_base", cl_int(0)).set("face_nodes", face_nodes);
  k.set("face_ref", face_ref).set("face_chamber", face_chamber).set("chamber_pressure", pressure);
  k.set("chamber_real", chamber_real).set("X", bx).set("u", bu).set("v", bv).set("dt", 1e-6);
  k.set("first_step", cl_int(1)).set("face_work", work).set("slot_force", slots);
  device.launch(k, 4);
  std::vector<Real2> f(8);
  device.read(slots, f);
  const double down = -0.5 * p * r0; // -p n L / 2 with n L = (0, R0)
  for (int node = 0; node < 2; ++node) {
    EXPECT_EQ(f[node][0], 0.0);
    EXPECT_DOUBLE_EQ(f[node][1], down) << "the wall face at the wall, node " << node;
    EXPECT_EQ(f[2 + node][1], 0.0) << "the wall face 3 R0 from the wall";
    EXPECT_EQ(f[4 + node][1], 0.0) << "the wall face turned round";
    EXPECT_DOUBLE_EQ(f[6 + node][1], down) << "a crack chamber's face 3 R0 from the wall";
  }
}
