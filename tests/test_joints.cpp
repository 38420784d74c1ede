// Joint elements (SPEC 3): the point laws of kernels/joint_physics.h on the host (linear joint
// 3.1 with Mohr-Coulomb failure and Coulomb slip, cohesive joint 3.2 with energy-consistent
// softening), and the kernel compute_joint_forces of kernels/joints.cl on the OpenCL CPU device
// for one hand-made element (Simpson node forces, failure of points, breaking, fracture counts).
#include "device.hpp"
#include "joint_preload.hpp"
#include "solver.hpp"

#define REAL double
#include "kernels/joint_physics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <type_traits>
#include <vector>

using namespace fdemcl;

namespace {

// ---------------------------------------------------------------------------------------------
// Host point laws

// Linear joint parameters: kn, ks (Pa/m), ft, c (Pa), phi, phi_r.
constexpr double kn = 1e10, ks = 4e9, ft = 1e6, cohesion = 2e6;
const double tan_phi = std::tan(30.0 * std::numbers::pi / 180);
const double tan_phi_r = std::tan(25.0 * std::numbers::pi / 180);

// One linear-joint integration point with its state.
struct LinearPoint {
  double vm = 0, k_max = 0; // the closure law: the seed's linear one unless vm > 0
  int failed = 0;
  double slip_p = 0;
  int mode = MODE_NONE; // the mode of the latest failure reported by the law
  Traction at(double o, double s) {
    int new_mode = MODE_NONE;
    const Traction q = linear_joint_point(o, s, closure_law(kn, vm, k_max), ks, ft, cohesion,
                                          tan_phi, tan_phi_r, &failed, &slip_p, &new_mode);
    if (new_mode != MODE_NONE) mode = new_mode;
    return q;
  }
};

// Cohesive joint parameters: element length h0, penalty p = 10 E (E = 20 GPa), ft, c, phi,
// GI, GII.
constexpr double h0 = 0.1, penalty = 2e11, c_ft = 5e6, c_c = 10e6, gi = 50, gii = 250;
const double o_peak = 2 * h0 * c_ft / penalty;    // o_p
const double o_soft = gi / (SOFTENING_IZ * c_ft); // o_t

struct CohesivePoint {
  double damage = 0;
  int mode = MODE_NONE;
  Traction at(double o, double s) {
    int new_mode = MODE_NONE;
    const Traction q =
        cohesive_joint_point(o, s, h0, penalty, c_ft, c_c, tan_phi, gi, gii, &damage, &new_mode);
    if (new_mode != MODE_NONE) mode = new_mode;
    return q;
  }
};

double rel(double a, double b) {
  return std::fabs(a - b) / std::max(std::fabs(b), 1e-300);
}

} // namespace

// 1. An intact linear point is elastic in tension and compression: sigma = kn o, tau = ks s.
TEST(LinearJointPoint, IntactIsElasticInOpeningAndSlip) {
  for (double o : {5e-5, -3e-4, 0.0}) {
    for (double s : {1e-4, -1e-4, 0.0}) {
      LinearPoint p;
      const Traction q = p.at(o, s);
      EXPECT_EQ(q.sigma, kn * o) << "o " << o << " s " << s;
      EXPECT_EQ(q.tau, ks * s) << "o " << o << " s " << s;
      EXPECT_EQ(p.failed, 0);
      EXPECT_EQ(p.mode, MODE_NONE);
      EXPECT_EQ(p.slip_p, 0.0);
    }
  }
}

// 2. The Mohr-Coulomb shear strength c + tan(phi) max(-sigma, 0) grows with compression: a slip
// that fails a point at zero normal stress leaves it intact at sigma = -1 MPa, and the point
// fails there exactly at the raised threshold (1e-9 relative either side).
TEST(LinearJointPoint, ShearStrengthGrowsWithCompression) {
  const double slip = 1.2 * cohesion / ks; // tau = 1.2 c
  LinearPoint free;
  free.at(0, slip);
  EXPECT_EQ(free.failed, 1) << "tau = 1.2 c fails a point at zero normal stress";
  EXPECT_EQ(free.mode, MODE_SHEAR);

  const double o = -1e-4; // sigma = -1 MPa
  const double sigma = kn * o;
  ASSERT_NEAR(sigma, -1e6, 1e-6);
  const double strength = cohesion + tan_phi * (-sigma);
  ASSERT_GT(strength, 1.2 * cohesion);
  LinearPoint pressed;
  const Traction q = pressed.at(o, slip);
  EXPECT_EQ(pressed.failed, 0) << "c + tan(phi) 1 MPa = " << strength << " > 1.2 c";
  EXPECT_EQ(q.tau, ks * slip);

  for (double sign : {1.0, -1.0}) {
    LinearPoint below, above;
    below.at(o, sign * strength / ks * (1 - 1e-9));
    above.at(o, sign * strength / ks * (1 + 1e-9));
    EXPECT_EQ(below.failed, 0) << "just below the Mohr-Coulomb limit, sign " << sign;
    EXPECT_EQ(above.failed, 1) << "just above the Mohr-Coulomb limit, sign " << sign;
    EXPECT_EQ(above.mode, MODE_SHEAR);
  }
}

// 3. A point fails in tension exactly when kn o > ft, and a failed point carries no tension but
// still carries compression kn o.
TEST(LinearJointPoint, FailsInTensionAtFtThenCarriesNoTension) {
  const double o_ft = ft / kn;
  const double o_below = o_ft * (1 - 1e-9), o_above = o_ft * (1 + 1e-9);
  LinearPoint below;
  const Traction qb = below.at(o_below, 0);
  EXPECT_EQ(below.failed, 0);
  EXPECT_EQ(qb.sigma, kn * o_below);

  LinearPoint p;
  const Traction q = p.at(o_above, 0);
  EXPECT_EQ(p.failed, 1);
  EXPECT_EQ(p.mode, MODE_TENSILE);
  EXPECT_EQ(q.sigma, 0.0) << "the failed point drops its tension at once";
  for (double o : {1e-6, o_ft, 10 * o_ft}) {
    EXPECT_EQ(p.at(o, 0).sigma, 0.0) << "no tension after failure, o = " << o;
  }
  for (double o : {-1e-6, -o_ft, -10 * o_ft}) {
    EXPECT_EQ(p.at(o, 0).sigma, kn * o) << "compression after failure, o = " << o;
  }
  EXPECT_EQ(p.failed, 1) << "failure is permanent";
}

// 4. A failed point slides with Coulomb friction tan(phi_r) |sigma| and remembers its plastic
// slip, so unloading is elastic and a closed slip cycle dissipates energy.
TEST(LinearJointPoint, FailedPointSlidesWithCoulombFrictionAndSlipMemory) {
  const double o = -1e-4; // compression, sigma = -1 MPa
  const double sigma = kn * o;
  const double limit = tan_phi_r * (-sigma);
  LinearPoint p;
  p.failed = 1;
  const double s1 = 2e-4; // ks s1 = 8e5 > limit = 4.66e5
  ASSERT_GT(ks * s1, limit);
  Traction q = p.at(o, s1);
  EXPECT_EQ(q.sigma, sigma);
  EXPECT_LT(rel(q.tau, limit), 1e-12) << "tau is returned to tan(phi_r) |sigma|";
  const double slip_p = s1 - limit / ks;
  EXPECT_LT(rel(p.slip_p, slip_p), 1e-12) << "plastic slip updated";
  // negative slip beyond the limit: the opposite sign
  LinearPoint m;
  m.failed = 1;
  EXPECT_LT(rel(m.at(o, -s1).tau, -limit), 1e-12);

  // unloading from s1 to 1.5e-4 is elastic about the plastic slip
  q = p.at(o, 1.5e-4);
  EXPECT_LT(rel(q.tau, ks * (1.5e-4 - slip_p)), 1e-12);
  EXPECT_LT(std::fabs(q.tau), limit);
  EXPECT_LT(rel(p.slip_p, slip_p), 1e-12) << "no plastic slip while unloading";

  // closed cycle 0 -> +2e-4 -> -2e-4 -> 0 under constant compression
  LinearPoint cyc;
  cyc.failed = 1;
  const double ds = 1e-8;
  const int n = static_cast<int>(std::lround(2e-4 / ds));
  std::vector<double> path;
  for (int i = 0; i <= n; ++i)
    path.push_back(i * ds);
  for (int i = n - 1; i >= -n; --i)
    path.push_back(i * ds);
  for (int i = -n + 1; i <= 0; ++i)
    path.push_back(i * ds);
  double work = 0, tau_prev = cyc.at(o, path[0]).tau;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double tau = cyc.at(o, path[i]).tau;
    work += 0.5 * (tau + tau_prev) * (path[i] - path[i - 1]);
    tau_prev = tau;
  }
  EXPECT_GT(work, 0) << "friction dissipates energy over a closed slip cycle";
  // plastic slip: (2e-4 - s_y) forward, (4e-4 - 2 s_y) back; the rest is stored elastically
  const double s_y = limit / ks;
  const double dissipated = limit * (6e-4 - 3 * s_y);
  const double stored = tau_prev * tau_prev / (2 * ks);
  EXPECT_LT(rel(tau_prev, ks * (2e-4 - s_y)), 1e-9) << "elastic return to s = 0";
  EXPECT_LT(rel(work, dissipated + stored), 1e-6);
}

// 5. Munjiza's softening curve: z(0) = 1, z(1) = 0, strictly decreasing, integral SOFTENING_IZ.
TEST(CohesiveJointPoint, SofteningCurveIsDecreasingWithIntegralIz) {
  EXPECT_DOUBLE_EQ(softening_z(0), 1.0);
  EXPECT_EQ(softening_z(1), 0.0);
  const int n = 100000; // even, for Simpson
  double prev = softening_z(0), integral = softening_z(0) + softening_z(1);
  for (int i = 1; i <= n; ++i) {
    const double z = softening_z(double(i) / n);
    EXPECT_LT(z, prev) << "z not strictly decreasing at D = " << double(i) / n;
    prev = z;
    if (i < n) integral += (i % 2 ? 4 : 2) * z;
  }
  integral /= 3.0 * n;
  EXPECT_LT(rel(integral, SOFTENING_IZ), 1e-3) << "integral of z = " << integral;
}

// 6a. The cohesive tensile traction peaks at ft exactly at o_p = 2 h ft / p.
TEST(CohesiveJointPoint, TensilePeakIsFtAtOp) {
  EXPECT_LT(rel(o_peak, 2 * h0 * c_ft / penalty), 1e-15);
  CohesivePoint at_peak;
  EXPECT_LT(rel(at_peak.at(o_peak, 0).sigma, c_ft), 1e-12);
  EXPECT_EQ(at_peak.damage, 0.0);
  CohesivePoint half;
  EXPECT_LT(rel(half.at(0.5 * o_peak, 0).sigma, 0.75 * c_ft), 1e-12) << "(2x - x^2) ft";
  // monotonic opening: the largest traction is ft, reached at o_p
  CohesivePoint p;
  double best = 0, best_o = 0;
  for (int i = 0; i <= 4000; ++i) {
    const double o = i * 2 * o_peak / 4000;
    const double sigma = p.at(o, 0).sigma;
    if (sigma > best) best = sigma, best_o = o;
  }
  EXPECT_LT(rel(best, c_ft), 1e-12);
  EXPECT_LT(rel(best_o, o_peak), 1e-12);
  // compression is the penalty (p / h) o, without strength limit
  CohesivePoint cmp;
  EXPECT_LT(rel(cmp.at(-o_peak, 0).sigma, -penalty / h0 * o_peak), 1e-12);
}

// 6b. Damage never decreases when the joint closes again, and z(D) scales the strength on
// reloading; compression is unaffected by damage.
TEST(CohesiveJointPoint, DamageIsIrreversibleAndScalesReloading) {
  CohesivePoint p;
  p.at(o_peak + 0.5 * o_soft, 0);
  const double d = p.damage;
  EXPECT_NEAR(d, 0.5, 1e-12);
  for (double o : {o_peak + 0.2 * o_soft, o_peak, 0.5 * o_peak, 0.0, -o_peak, 0.0}) {
    p.at(o, 0);
    EXPECT_EQ(p.damage, d) << "damage changed on unloading to o = " << o;
  }
  const double z = softening_z(d);
  ASSERT_LT(z, 0.9);
  EXPECT_LT(rel(p.at(o_peak + 0.1 * o_soft, 0).sigma, z * c_ft), 1e-12)
      << "strength on reloading is z(D) ft";
  EXPECT_LT(rel(p.at(0.5 * o_peak, 0).sigma, 0.75 * z * c_ft), 1e-12);
  EXPECT_LT(rel(p.at(-o_peak, 0).sigma, -penalty / h0 * o_peak), 1e-12);
  // shear strength is scaled too: tau beyond s_p is z(D) c at zero normal stress
  const double s_p = 2 * h0 * c_c / penalty;
  EXPECT_LT(rel(p.at(0, 1.0001 * s_p).tau, z * c_c), 1e-12);
  EXPECT_EQ(p.damage, d) << "a slip just past s_p adds less damage than D already has";
  EXPECT_EQ(p.mode, MODE_NONE);
}

namespace {

// Integrates the traction along a monotonic path from 0 to peak, then from peak to
// peak + 1.01 range, returning {work before the peak, work of the softening branch}.
template <class F> std::array<double, 2> path_work(double peak, double range, F traction) {
  const int n = 200000;
  std::array<double, 2> w{0, 0};
  double x_prev = 0, t_prev = traction(0.0);
  for (int i = 1; i <= 2 * n; ++i) {
    const double x = i <= n ? peak * i / n : peak + 1.01 * range * (i - n) / n;
    const double t = traction(x);
    w[i <= n ? 0 : 1] += 0.5 * (t + t_prev) * (x - x_prev);
    x_prev = x, t_prev = t;
  }
  return w;
}

} // namespace

// 6c. SPEC 3.2's energy consistency in mode I: the softening branch from o_p to o_p + o_t
// dissipates GI per unit area (1%). The pre-peak work (2/3) ft o_p, recoverable while D = 0, is
// lost too once D = 1 (stored energy scales with z(1) = 0): separation costs GI + (2/3) ft o_p.
TEST(CohesiveJointPoint, ModeISofteningDissipatesGI) {
  CohesivePoint p;
  const auto w = path_work(o_peak, o_soft, [&](double o) { return p.at(o, 0).sigma; });
  EXPECT_LT(rel(w[0], 2.0 / 3.0 * c_ft * o_peak), 1e-6) << "pre-peak work";
  EXPECT_LT(rel(w[1], gi), 1e-2) << "softening branch work " << w[1] << " vs GI " << gi;
  EXPECT_EQ(p.damage, 1.0);
  EXPECT_EQ(p.mode, MODE_TENSILE);
  EXPECT_EQ(p.at(o_peak + 1.01 * o_soft, 0).sigma, 0.0) << "no traction at D = 1";
}

// 6d. Mode II: the shear softening branch dissipates GII, at zero normal stress and under
// compression (where fs = c + tan(phi) |sigma| raises both s_p and the strength).
TEST(CohesiveJointPoint, ModeIISofteningDissipatesGII) {
  for (double o : {0.0, -1e-6}) {
    const double compression = o < 0 ? -penalty / h0 * o : 0;
    const double fs = c_c + tan_phi * compression;
    const double s_p = 2 * h0 * fs / penalty, s_t = gii / (SOFTENING_IZ * fs);
    CohesivePoint p;
    const auto w = path_work(s_p, s_t, [&](double s) { return p.at(o, s).tau; });
    EXPECT_LT(rel(w[0], 2.0 / 3.0 * fs * s_p), 1e-6) << "pre-peak work, o = " << o;
    EXPECT_LT(rel(w[1], gii), 1e-2) << "softening work " << w[1] << " vs GII, o = " << o;
    EXPECT_EQ(p.damage, 1.0);
    EXPECT_EQ(p.mode, MODE_SHEAR);
    CohesivePoint neg;
    EXPECT_LT(rel(neg.at(o, -s_p).tau, -fs), 1e-12) << "shear peak -fs at -s_p, o = " << o;
  }
}

// The bounded closure (docs/physics.md): with vm = 1 mm and k_max = 10 E / h0 = 500 GPa / 0.1 m.
constexpr double vm = 1e-3, k_max = 5e12;

// Below c* = vm (1 - sqrt(kn / k_max)) the normal traction is Bandis and Barton's hyperbola
// kn c / (1 - c / vm); tension is the seed's kn o.
TEST(ClosureLaw, HyperbolicBelowTheStiffnessCap) {
  const double c_star = vm * (1 - std::sqrt(kn / k_max));
  for (double c : {1e-7, 1e-5, 2e-4, 0.5 * c_star, c_star})
    EXPECT_LT(rel(-linear_normal_traction(-c, kn, vm, k_max), kn * c / (1 - c / vm)), 1e-14)
        << "closure " << c;
  EXPECT_EQ(linear_normal_traction(3e-5, kn, vm, k_max), kn * 3e-5);
  EXPECT_EQ(linear_normal_traction(-3e-5, kn, 0, k_max), kn * -3e-5) << "vm = 0: the seed's law";
}

// The tangent is continuous at c* (k_max from both sides) and the law goes on linearly with
// k_max, so the closure under a stress sigma is at most vm + sigma / k_max: the joint never
// closes by more than its maximum closure plus what a layer of rock h0 thick shortens.
TEST(ClosureLaw, StiffestTangentIsTheCapAndClosureIsBounded) {
  const double c_star = vm * (1 - std::sqrt(kn / k_max)), d = 1e-9;
  auto sigma = [](double c) { return -linear_normal_traction(-c, kn, vm, k_max); };
  EXPECT_LT(rel((sigma(c_star) - sigma(c_star - d)) / d, k_max), 1e-4) << "tangent below c*";
  EXPECT_LT(rel((sigma(c_star + d) - sigma(c_star)) / d, k_max), 1e-4) << "tangent above c*";
  for (double stress : {1e6, 2e8, 1e9}) {
    double lo = 0, hi = 1; // closure at `stress` by bisection: sigma is increasing
    for (int i = 0; i < 200; ++i)
      (sigma(0.5 * (lo + hi)) < stress ? lo : hi) = 0.5 * (lo + hi);
    EXPECT_LE(lo, vm + stress / k_max) << "closure under " << stress << " Pa";
    EXPECT_LT(lo, stress / kn) << "less than the linear law's closure under " << stress << " Pa";
  }
}

// The stored energy is the work of the traction over the closure (Simpson on a fine grid), on
// both sides of c*; a failed point stores none in tension.
TEST(ClosureLaw, StoredEnergyIsTheIntegralOfTheTraction) {
  const double c_star = vm * (1 - std::sqrt(kn / k_max));
  for (double c : {0.3 * c_star, c_star, c_star + 2e-4}) {
    const int n = 20000;
    double integral = 0;
    for (int i = 0; i < n; ++i) {
      const double a = c * i / n, b = c * (i + 1) / n;
      integral += (b - a) / 6 *
                  (-linear_normal_traction(-a, kn, vm, k_max) -
                   4 * linear_normal_traction(-0.5 * (a + b), kn, vm, k_max) -
                   linear_normal_traction(-b, kn, vm, k_max));
    }
    EXPECT_LT(rel(linear_point_energy(-c, 0, kn, ks, vm, k_max, 0, 0), integral), 1e-8)
        << "closure " << c;
  }
  EXPECT_EQ(linear_point_energy(1e-4, 0, kn, ks, vm, k_max, 1, 0), 0) << "failed, open";
}

// A failed point in compression keeps the closure law, and its friction follows that stress.
TEST(ClosureLaw, FailedPointSlidesOnTheBoundedClosure) {
  LinearPoint p;
  p.vm = vm;
  p.k_max = k_max;
  p.at(2 * ft / kn, 0); // fails in tension
  ASSERT_EQ(p.failed, 1);
  const double c = 2e-4, sigma = kn * c / (1 - c / vm);
  const Traction q = p.at(-c, 1.0); // a large slip: sliding
  EXPECT_LT(rel(q.sigma, -sigma), 1e-14);
  EXPECT_LT(rel(q.tau, tan_phi_r * sigma), 1e-14);
}

// The preload of a joint in a rock under initial stress (host/joint_preload.hpp, physics.md
// 3.4): the traction of sigma0 on the joint's plane is sigma0 n, and the preload is where each
// law carries it intact: the linear law with and without the bounded closure (on both sides of
// c*), the cohesive law in compression and in tension below its peak. A cohesive point loaded
// beyond its strength starts at its peak.
TEST(JointPreload, EachLawCarriesTheInitialStressTractionAtItsPreload) {
  // on a joint along x (n = y): sigma = syy, tau = sxy; a hydrostatic stress has no shear
  const auto q = joint_traction({-1e6, -3e6, 0.5e6}, {0.2, 0});
  EXPECT_DOUBLE_EQ(q[0], -3e6);
  EXPECT_DOUBLE_EQ(q[1], 0.5e6);
  for (double angle : {0.3, 1.2, 2.5}) {
    const auto p = joint_traction({-2e6, -2e6, 0}, {std::cos(angle), std::sin(angle)});
    EXPECT_NEAR(p[0], -2e6, 1e-9) << angle;
    EXPECT_NEAR(p[1], 0, 1e-9) << angle;
  }
  // the linear law, as the seed's (vm = 0) and bounded (vm > 0) on both sides of c*
  JointModel linear;
  linear.values = {kn, ks, ft, cohesion, tan_phi, tan_phi_r, 0, k_max * h0, 0};
  const double c_star = vm * (1 - std::sqrt(kn / k_max));
  const double sigma_star = kn * c_star / std::sqrt(kn / k_max);
  for (double closure_vm : {0.0, vm})
    for (double sigma : {-1e5, -0.5 * sigma_star, -2 * sigma_star, 0.5 * ft}) {
      linear.values[LINEAR_MAX_CLOSURE] = closure_vm;
      const double tau = 0.4 * (cohesion + tan_phi * std::max(-sigma, 0.0));
      const auto os = joint_preload(linear, h0, {sigma, tau});
      LinearPoint point;
      point.vm = closure_vm;
      point.k_max = k_max;
      const Traction t = point.at(os[0], os[1]);
      EXPECT_LT(rel(t.sigma, sigma), 1e-12) << "vm " << closure_vm << ", sigma " << sigma;
      EXPECT_LT(rel(t.tau, tau), 1e-12) << "vm " << closure_vm << ", sigma " << sigma;
      EXPECT_EQ(point.failed, 0) << "vm " << closure_vm << ", sigma " << sigma;
      EXPECT_LT(rel(joint_preload_energy(linear, h0, os, false),
                    linear_point_energy(os[0], os[1], kn, ks, closure_vm, k_max, 0, 0)),
                1e-15);
    }
  // the cohesive law in compression and in tension below its peak, and beyond its strength
  JointModel cohesive;
  cohesive.model = FractureModel::cohesive;
  cohesive.values = {penalty, c_ft, c_c, tan_phi, gi, gii, 0, 0, 0};
  for (double sigma : {-20e6, -1e5, 0.3 * c_ft, 0.9 * c_ft}) {
    const double fs = c_c + tan_phi * std::max(-sigma, 0.0);
    for (double tau : {0.2 * fs, -0.7 * fs}) {
      const auto os = joint_preload(cohesive, h0, {sigma, tau});
      CohesivePoint point;
      const Traction t = point.at(os[0], os[1]);
      EXPECT_LT(rel(t.sigma, sigma), 1e-9) << "sigma " << sigma << ", tau " << tau;
      EXPECT_LT(rel(t.tau, tau), 1e-9) << "sigma " << sigma << ", tau " << tau;
      EXPECT_EQ(point.damage, 0) << "sigma " << sigma << ", tau " << tau;
    }
  }
  const auto peak = joint_preload(cohesive, h0, {2 * c_ft, 3 * c_c});
  EXPECT_DOUBLE_EQ(peak[0], o_peak);
  EXPECT_DOUBLE_EQ(peak[1], 2 * h0 * c_c / penalty);
}

// ---------------------------------------------------------------------------------------------
// Kernel compute_joint_forces on the CPU device

namespace {

// One joint element of length h at angle `angle`, nodes a0 = 0, a1 = 1, b0 = 2, b1 = 3; face A
// on the +n side (n = (-t_y, t_x)). Runs compute_joint_forces and reads everything back.
template <class Real> struct JointRig {
  using Real2 = std::array<Real, 2>;
  using Real4 = std::array<Real, 4>;
  std::unique_ptr<Device> device;
  cl_program program = nullptr;
  double h, angle;
  Buffer nodes, ref, preload, param, params, flags, state, work, u, v, slots, status;

  // `preload`: the joint's opening and slip under an initial stress (host/joint_preload.hpp),
  // compiled in only when not zero, as in a scene with [initial_stress]
  JointRig(bool cohesive, const std::array<double, JOINT_PARAMS>& table, double length,
           int initial_flags = 0, double angle_rad = 0, bool fracture = true,
           std::array<double, 2> preload_os = {0, 0})
      : h(length), angle(angle_rad) {
    device = std::make_unique<Device>(select_device("cpu", "test"));
    FeaturePlan plan;
    plan.joints = true;
    plan.fracture = fracture;
    plan.cohesive = cohesive;
    plan.initial_stress = preload_os != std::array<double, 2>{0, 0};
    const bool dbl = std::is_same_v<Real, double>;
    program = device->build(
        {"joints.cl"},
        build_options(plan, dbl ? Precision::double_ : Precision::single, device->info().fp64));
    const std::array<int, 4> n4{0, 1, 2, 3};
    nodes = device->buffer(sizeof n4, n4.data());
    const Real2 r{Real(h * std::cos(angle)), Real(h * std::sin(angle))};
    ref = device->buffer(sizeof r, r.data());
    const Real2 p0{Real(preload_os[0]), Real(preload_os[1])};
    preload = device->buffer(sizeof p0, p0.data());
    const int model = 0;
    param = device->buffer(sizeof model, &model);
    std::vector<Real> p(table.begin(), table.end());
    params = device->buffer(p);
    flags = device->buffer(sizeof initial_flags, &initial_flags);
    const Real4 s0{0, 0, 0, 0};
    state = device->buffer(sizeof s0, s0.data());
    const double w0 = 0; // ACC is double (fp64) or float; 8 zero bytes cover both
    work = device->buffer(sizeof w0, &w0);
    const std::vector<Real2> zero(4, Real2{0, 0});
    u = device->buffer(zero);
    v = device->buffer(zero);
    slots = device->buffer(zero);
    const StatusBlock clean{FDEM_NONE, FDEM_NONE, 0, 0, 0, 0, 0, {0}};
    status = device->buffer(sizeof clean, &clean);
  }

  std::array<double, 2> tangent() const { return {std::cos(angle), std::sin(angle)}; }
  std::array<double, 2> normal() const { return {-std::sin(angle), std::cos(angle)}; }

  // Displacements of a0, a1, b0, b1, given as (opening, slip) pairs in the joint's frame.
  void set_local(const std::array<std::array<double, 2>, 4>& os) {
    std::vector<Real2> uu;
    const auto t = tangent(), n = normal();
    for (const auto& d : os)
      uu.push_back({Real(d[0] * n[0] + d[1] * t[0]), Real(d[0] * n[1] + d[1] * t[1])});
    device->write(u, uu.data(), uu.size() * sizeof(Real2));
  }
  // Opening o0, o1 and slip s0, s1 at the ends, split evenly between the faces so that the
  // mean tangent (and with it n and h) stays the reference one.
  void set_ends(double o0, double o1, double s0 = 0, double s1 = 0) {
    set_local({{{o0 / 2, s0 / 2}, {o1 / 2, s1 / 2}, {-o0 / 2, -s0 / 2}, {-o1 / 2, -s1 / 2}}});
  }

  // Runs the kernel; returns the four node forces (a0, a1, b0, b1).
  std::array<std::array<double, 2>, 4> run() {
    Kernel k(program, "compute_joint_forces");
    k.args(1, 0, nodes, ref, preload, param, params, flags, state, work, u, v, Real(0), slots,
           status);
    device->launch(k, 1);
    std::array<Real2, 2> f{}; // the a face's; the b face's are their negatives (model.hpp)
    device->read(slots, f.data(), sizeof f);
    std::array<std::array<double, 2>, 4> out{};
    for (int i = 0; i < 2; ++i) {
      out[i] = {double(f[i][0]), double(f[i][1])};
      out[i + 2] = {-double(f[i][0]), -double(f[i][1])};
    }
    return out;
  }
  int read_flags() {
    int f = 0;
    device->read(flags, &f, sizeof f);
    return f;
  }
  Real4 read_state() {
    Real4 s{};
    device->read(state, s.data(), sizeof s);
    return s;
  }
  StatusBlock read_status() {
    StatusBlock s{};
    device->read(status, &s, sizeof s);
    return s;
  }
};

const std::array<double, JOINT_PARAMS> linear_table{kn, ks, ft, cohesion, tan_phi, tan_phi_r};
const std::array<double, JOINT_PARAMS> cohesive_table{penalty, c_ft, c_c, tan_phi, gi, gii};

bool has_fp64() {
  return select_device("cpu", "test").fp64;
}

// Expects force f to equal e within tol relative to |e| (or to scale where e is zero).
void expect_force(const std::array<double, 2>& f, const std::array<double, 2>& e, double tol,
                  double scale, const char* what) {
  const double s = std::max(std::hypot(e[0], e[1]), scale);
  EXPECT_NEAR(f[0], e[0], tol * s) << what << " x";
  EXPECT_NEAR(f[1], e[1], tol * s) << what << " y";
}

// Case 7: a uniform opening o (u_a = o n, u_b = 0) gives f_a0 = f_a1 = -(kn o h / 2) n.
template <class Real> void check_uniform_opening(double tol) {
  const double h = 0.5;
  JointRig<Real> rig(false, linear_table, h);
  for (double o : {2e-5, -3e-5}) { // tension below ft / kn = 1e-4, and compression
    rig.set_local({{{o, 0}, {o, 0}, {0, 0}, {0, 0}}});
    const auto f = rig.run();
    const double mag = -kn * o * h / 2;
    const std::array<double, 2> fa{0, mag}, fb{0, -mag};
    expect_force(f[0], fa, tol, 0, "f_a0");
    expect_force(f[1], fa, tol, 0, "f_a1");
    expect_force(f[2], fb, tol, 0, "f_b0");
    expect_force(f[3], fb, tol, 0, "f_b1");
    EXPECT_EQ(rig.read_flags(), 0) << "no point fails below ft, o = " << o;
  }
}

} // namespace

// 7. Simpson over a uniform opening: each node gets (h/6 + h/3) kn o, pulling the faces together
// in tension and pushing them apart in compression.
TEST(JointKernel, UniformOpeningGivesHalfOfKnOhPerNodeDouble) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  check_uniform_opening<double>(1e-12);
}

// 13. The same in single precision.
TEST(JointKernel, UniformOpeningGivesHalfOfKnOhPerNodeFloat) {
  check_uniform_opening<float>(1e-5);
}

// A uniform closure c on an element with the bounded closure: f_a0 = f_a1 = (h/2) sigma(c) n,
// with 10 E of the rock in the table and k_max = 10 E / h0, whether or not the joint can break.
TEST(JointKernel, UniformClosureFollowsTheBoundedClosureLaw) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.1, modulus = k_max * h, inf = std::numeric_limits<double>::infinity();
  for (bool breakable : {true, false}) {
    std::array<double, JOINT_PARAMS> table{kn, ks, ft, cohesion, tan_phi, tan_phi_r, vm, modulus};
    if (!breakable) table[LINEAR_FT] = table[LINEAR_COHESION] = inf;
    JointRig<double> rig(false, table, h, 0, 0, breakable);
    for (double c : {1e-5, 8e-4, 1.5e-3}) {
      rig.set_local({{{-c, 0}, {-c, 0}, {0, 0}, {0, 0}}});
      const auto f = rig.run();
      const double mag = -linear_normal_traction(-c, kn, vm, k_max) * h / 2;
      expect_force(f[0], {0, mag}, 1e-12, 0, "f_a0");
      expect_force(f[1], {0, mag}, 1e-12, 0, "f_a1");
    }
  }
}

// The maximum closure as a strain of the joint's length (max_closure_strain): elements of
// lengths 0.05, 0.1 and 0.4 m given vm / 0.1 m close by the law with vm scaled by their length,
// so an element h long and closed by c h carries the same stress at every length.
TEST(JointKernel, ClosureStrainScalesTheMaximumClosureWithTheElement) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double strain = vm / 0.1, modulus = k_max * 0.1;
  std::array<double, JOINT_PARAMS> table{kn, ks, ft, cohesion, tan_phi, tan_phi_r, 0, modulus};
  table[LINEAR_MAX_CLOSURE_STRAIN] = strain;
  for (double h : {0.05, 0.1, 0.4}) {
    JointRig<double> rig(false, table, h, 0, 0, true);
    for (double closure_strain : {1e-4, 8e-3, 1.5e-2}) {
      const double c = closure_strain * h;
      rig.set_local({{{-c, 0}, {-c, 0}, {0, 0}, {0, 0}}});
      const auto f = rig.run();
      const double mag = -linear_normal_traction(-c, kn, strain * h, modulus / h) * h / 2;
      ASSERT_GT(mag, 0);
      expect_force(f[0], {0, mag}, 1e-12, 0, "f_a0");
      expect_force(f[1], {0, mag}, 1e-12, 0, "f_a1");
    }
  }
}

// A rotated element works in its own frame: opening along n and slip along t give
// f_a = -(h/2)(kn o n + ks s t) at both ends.
TEST(JointKernel, RotatedElementUsesItsOwnNormalAndTangent) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.3, angle = 0.7, o = 3e-5, s = -2e-5;
  JointRig<double> rig(false, linear_table, h, 0, angle);
  rig.set_local({{{o, s}, {o, s}, {0, 0}, {0, 0}}});
  const auto f = rig.run();
  const auto n = rig.normal(), t = rig.tangent();
  const std::array<double, 2> fa{-h / 2 * (kn * o * n[0] + ks * s * t[0]),
                                 -h / 2 * (kn * o * n[1] + ks * s * t[1])};
  for (int i = 0; i < 2; ++i) {
    expect_force(f[i], fa, 1e-12, 0, "f_a");
    expect_force(f[2 + i], {-fa[0], -fa[1]}, 1e-12, 0, "f_b");
  }
  EXPECT_EQ(rig.read_flags(), 0);
}

// A preloaded joint (a scene with [initial_stress]) carries its traction with its faces at rest:
// with the preload (o0, s0) and no displacement, f_a = -(h/2)(sigma(o0) n + ks s0 t) at both
// ends, for the bounded closure, breakable or not, and no point fails.
TEST(JointKernel, PreloadedJointCarriesItsTractionAtRest) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.1, angle = 0.7, modulus = k_max * h,
               inf = std::numeric_limits<double>::infinity();
  const double o0 = -2e-4, s0 = 1e-4; // 0.4 MPa of shear under 2.5 MPa of compression
  for (bool breakable : {true, false}) {
    std::array<double, JOINT_PARAMS> table{kn, ks, ft, cohesion, tan_phi, tan_phi_r, vm, modulus};
    if (!breakable) table[LINEAR_FT] = table[LINEAR_COHESION] = inf;
    JointRig<double> rig(false, table, h, 0, angle, breakable, {o0, s0});
    const auto f = rig.run();
    const auto n = rig.normal(), t = rig.tangent();
    const double sigma = linear_normal_traction(o0, kn, vm, k_max), tau = ks * s0;
    const std::array<double, 2> fa{-h / 2 * (sigma * n[0] + tau * t[0]),
                                   -h / 2 * (sigma * n[1] + tau * t[1])};
    expect_force(f[0], fa, 1e-12, 0, "f_a0");
    expect_force(f[1], fa, 1e-12, 0, "f_a1");
    EXPECT_EQ(rig.read_flags(), 0) << "breakable " << breakable;
  }
}

// 8. A linearly varying opening gives the consistent nodal forces of linear shape functions:
// f_a0 = -h kn (o0/3 + o1/6) n, f_a1 = -h kn (o0/6 + o1/3) n, f_b = -f_a.
TEST(JointKernel, LinearOpeningGivesConsistentNodeForces) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.5, o0 = 1e-5, o1 = 4e-5;
  JointRig<double> rig(false, linear_table, h);
  rig.set_ends(o0, o1);
  const auto f = rig.run();
  const double m0 = -h * kn * (o0 / 3 + o1 / 6), m1 = -h * kn * (o0 / 6 + o1 / 3);
  expect_force(f[0], {0, m0}, 1e-12, 0, "f_a0");
  expect_force(f[1], {0, m1}, 1e-12, 0, "f_a1");
  expect_force(f[2], {0, -m0}, 1e-12, 0, "f_b0");
  expect_force(f[3], {0, -m1}, 1e-12, 0, "f_b1");
}

// 9. An element breaks when 2 of its 3 points have failed, in the mode that failed the second
// point, and is counted once.
TEST(JointKernel, BreaksInTensionAtTwoOfThreePointsCountedOnce) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.5, o_ft = ft / kn; // 1e-4
  JointRig<double> rig(false, linear_table, h);

  rig.set_ends(0, 1.5 * o_ft); // midpoint 0.75 o_ft: only end 1 fails
  auto f = rig.run();
  EXPECT_EQ(rig.read_flags(), JOINT_POINT1);
  StatusBlock st = rig.read_status();
  EXPECT_EQ(st.fractures_total, 0);
  EXPECT_EQ(st.fractures_tensile, 0);
  EXPECT_EQ(st.fractures_shear, 0);
  EXPECT_EQ(st.inverted_triangle, FDEM_NONE);
  EXPECT_EQ(st.nonfinite_node, FDEM_NONE);
  // end 1 carries no tension: only the midpoint's kn (0.75 o_ft) acts on it
  expect_force(f[1], {0, -h / 3 * kn * 0.75 * o_ft}, 1e-12, 0, "f_a1 with end 1 failed");
  expect_force(f[0], {0, -h / 3 * kn * 0.75 * o_ft}, 1e-12, 0, "f_a0 (end 0 closed)");

  rig.set_ends(0, 2.5 * o_ft); // midpoint 1.25 o_ft fails too
  f = rig.run();
  const int broken =
      JOINT_POINT_MID | JOINT_POINT1 | JOINT_BROKEN | (MODE_TENSILE << JOINT_MODE_SHIFT);
  EXPECT_EQ(rig.read_flags(), broken);
  st = rig.read_status();
  EXPECT_EQ(st.fractures_total, 1);
  EXPECT_EQ(st.fractures_tensile, 1);
  EXPECT_EQ(st.fractures_shear, 0);
  for (const auto& fi : f)
    expect_force(fi, {0, 0}, 1e-12, 1.0, "no tension left at any point");

  rig.run(); // again
  EXPECT_EQ(rig.read_flags(), broken);
  rig.set_ends(1.5 * o_ft, 2.5 * o_ft); // and the third point fails as well
  rig.run();
  EXPECT_EQ(rig.read_flags(), broken | JOINT_POINT0);
  st = rig.read_status();
  EXPECT_EQ(st.fractures_total, 1) << "a broken element is counted once";
  EXPECT_EQ(st.fractures_tensile, 1);
  EXPECT_EQ(st.fractures_shear, 0);
}

// 10. Slip beyond the cohesion at zero normal stress breaks the element in shear; with no
// compression the failed points then carry no friction and remember the slip as plastic.
TEST(JointKernel, BreaksInShearBeyondCohesion) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.5, s = 1.5 * cohesion / ks;
  JointRig<double> rig(false, linear_table, h);
  rig.set_local({{{0, s}, {0, s}, {0, 0}, {0, 0}}});
  const auto f = rig.run();
  EXPECT_EQ(rig.read_flags(), 7 | JOINT_BROKEN | (MODE_SHEAR << JOINT_MODE_SHIFT));
  const StatusBlock st = rig.read_status();
  EXPECT_EQ(st.fractures_total, 1);
  EXPECT_EQ(st.fractures_shear, 1);
  EXPECT_EQ(st.fractures_tensile, 0);
  for (const auto& fi : f)
    expect_force(fi, {0, 0}, 1e-12, 1.0, "friction limit tan(phi_r) * 0");
  const auto state = rig.read_state();
  for (int k = 0; k < 3; ++k)
    EXPECT_LT(rel(state[k], s), 1e-12) << "plastic slip of point " << k;
}

// 11. A joint that starts failed (state = "failed") carries compression but no tension and is
// never counted as a fracture.
TEST(JointKernel, InitiallyFailedJointCarriesNoTensionAndIsNotCounted) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.5;
  const int failed = 7 | JOINT_BROKEN | (MODE_INITIAL << JOINT_MODE_SHIFT);
  JointRig<double> rig(false, linear_table, h, failed);
  rig.set_local({{{3e-4, 0}, {3e-4, 0}, {0, 0}, {0, 0}}}); // 3 ft / kn
  auto f = rig.run();
  for (const auto& fi : f)
    expect_force(fi, {0, 0}, 1e-12, 1.0, "no tension");
  const double o = -2e-5;
  rig.set_local({{{o, 0}, {o, 0}, {0, 0}, {0, 0}}});
  f = rig.run();
  expect_force(f[0], {0, -kn * o * h / 2}, 1e-12, 0, "compression on f_a0");
  expect_force(f[3], {0, kn * o * h / 2}, 1e-12, 0, "compression on f_b1");
  EXPECT_EQ(rig.read_flags(), failed);
  const StatusBlock st = rig.read_status();
  EXPECT_EQ(st.fractures_total, 0);
  EXPECT_EQ(st.fractures_tensile, 0);
  EXPECT_EQ(st.fractures_shear, 0);
}

// 12. A cohesive element through the kernel: the damage stored in joint_state never decreases
// over an opening-closing sequence, the node forces follow the host point law, and the element
// breaks in tension (counted once) when D reaches 1.
TEST(JointKernel, CohesiveDamageNeverDecreasesAndFollowsThePointLaw) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  JointRig<double> rig(true, cohesive_table, h0, JOINT_COHESIVE);
  CohesivePoint host; // the same law for the uniform opening at all three points
  std::array<double, 3> prev{0, 0, 0};
  const std::vector<double> openings{0.5,
                                     1.0,
                                     1.0 + 0.2 * o_soft / o_peak,
                                     1.0 + 0.4 * o_soft / o_peak,
                                     1.0,
                                     0.0,
                                     -1.0,
                                     1.0 + 0.3 * o_soft / o_peak,
                                     1.0 + 0.6 * o_soft / o_peak,
                                     0.5,
                                     -0.5,
                                     1.0 + 1.1 * o_soft / o_peak,
                                     0.0};
  for (double x : openings) {
    const double o = x * o_peak;
    rig.set_local({{{o, 0}, {o, 0}, {0, 0}, {0, 0}}});
    const auto f = rig.run();
    const double sigma = host.at(o, 0).sigma;
    const auto state = rig.read_state();
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(state[k], prev[k]) << "damage decreased at point " << k << ", o = " << o;
      EXPECT_NEAR(state[k], host.damage, 1e-12) << "point " << k << ", o = " << o;
      prev[k] = state[k];
    }
    expect_force(f[0], {0, -sigma * h0 / 2}, 1e-12, 1.0, "cohesive f_a0");
    expect_force(f[1], {0, -sigma * h0 / 2}, 1e-12, 1.0, "cohesive f_a1");
    expect_force(f[2], {0, sigma * h0 / 2}, 1e-12, 1.0, "cohesive f_b0");
  }
  EXPECT_EQ(prev[0], 1.0);
  EXPECT_EQ(rig.read_flags(),
            JOINT_COHESIVE | 7 | JOINT_BROKEN | (MODE_TENSILE << JOINT_MODE_SHIFT));
  const StatusBlock st = rig.read_status();
  EXPECT_EQ(st.fractures_total, 1);
  EXPECT_EQ(st.fractures_tensile, 1);
  EXPECT_EQ(st.fractures_shear, 0);
}

// Issue 13: a break is a failure of a pre-existing joint when the element carries
// JOINT_PRE_EXISTING (a [[joint]] or [[joint_set]] curve's), a new crack through rock otherwise;
// the status block counts the old joints' breaks by mode beside the totals, so the rock's are
// the totals less the joints'. A pre-existing linear joint opened past ft / kn breaks in tension,
// one slid past c / ks in shear, and a cohesive rock element opened past its softening range
// breaks in tension without touching the joint counters.
TEST(JointKernel, PreExistingJointBreaksAreCountedApartFromNewRockCracks) {
  if (!has_fp64()) GTEST_SKIP() << "no fp64 on the CPU device";
  const double h = 0.5, o_ft = ft / kn;
  {
    JointRig<double> rig(false, linear_table, h, JOINT_PRE_EXISTING);
    rig.set_ends(2.5 * o_ft, 2.5 * o_ft);
    rig.run();
    EXPECT_EQ(rig.read_flags(),
              JOINT_PRE_EXISTING | 7 | JOINT_BROKEN | (MODE_TENSILE << JOINT_MODE_SHIFT));
    const StatusBlock st = rig.read_status();
    EXPECT_EQ(st.fractures_total, 1);
    EXPECT_EQ(st.fractures_tensile, 1);
    EXPECT_EQ(st.fractures_joint_tensile, 1);
    EXPECT_EQ(st.fractures_joint_shear, 0);
  }
  {
    JointRig<double> rig(false, linear_table, h, JOINT_PRE_EXISTING);
    const double s = 1.5 * cohesion / ks;
    rig.set_local({{{0, s}, {0, s}, {0, 0}, {0, 0}}});
    rig.run();
    const StatusBlock st = rig.read_status();
    EXPECT_EQ(st.fractures_total, 1);
    EXPECT_EQ(st.fractures_shear, 1);
    EXPECT_EQ(st.fractures_joint_tensile, 0);
    EXPECT_EQ(st.fractures_joint_shear, 1);
  }
  {
    JointRig<double> rig(true, cohesive_table, h0, JOINT_COHESIVE);
    const double o = (1.0 + 1.1 * o_soft / o_peak) * o_peak;
    rig.set_local({{{o, 0}, {o, 0}, {0, 0}, {0, 0}}});
    rig.run();
    const StatusBlock st = rig.read_status();
    EXPECT_EQ(st.fractures_total, 1);
    EXPECT_EQ(st.fractures_tensile, 1);
    EXPECT_EQ(st.fractures_joint_tensile, 0);
    EXPECT_EQ(st.fractures_joint_shear, 0);
  }
}
