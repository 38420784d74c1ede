// Validation on cases/pwave_joint (issue 3, SPEC 9): a 20 Hz half-sine P wave across a linear
// joint. T is checked against the exact time-domain solution. R is checked against an
// independent 1D lumped-mass chain with the same h and dt: for Kn >= 0.5 the exact reflected
// extreme sits at the corner where the half sine ends, which any lumped-mass grid rounds off
// (2.4% to 4.5% low at h = 0.5 m, converging as h^0.67: cases/pwave_joint/README.md), so the
// chain, not the continuum, is the reference that shows the 2D code adds no error of its own.
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace fdemcl;

namespace {

constexpr double rho = 2650, cp = 3010, frequency = 20, pi = 3.14159265358979323846;
constexpr double z = rho * cp, omega = 2 * pi * frequency, half_period = 0.5 / frequency;

struct Ratios {
  double t, r, energy; // T, R, (E_t + E_r) / E_i
};

// T and R as SPEC 9 measures them from monitor velocities at A (75 m) and B (225 m)
Ratios measure(const std::vector<double>& t, const std::vector<double>& va,
               const std::vector<double>& vb) {
  const double split =
      0.5 * (75 / cp + half_period + 225 / cp); // end of incident, start of reflected
  double inc = 0, ref = 0, tr = 0, ei = 0, er = 0, et = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double dt = t[i] - t[i - 1];
    if (t[i] < split) {
      inc = std::max(inc, va[i]);
      ei += va[i] * va[i] * dt;
    } else {
      ref = std::max(ref, std::abs(va[i]));
      er += va[i] * va[i] * dt;
    }
    tr = std::max(tr, vb[i]);
    et += vb[i] * vb[i] * dt;
  }
  return {tr / inc, ref / inc, (et + er) / ei};
}

// Exact time-domain T (SPEC 9): tau dv_t/dt + v_t = v_i, tau = Z / (2 kn), half-sine v_i.
double exact_t(double kn) {
  const double tau = z / (2 * kn), a = 1 / (1 + omega * omega * tau * tau);
  double best = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double s = 0.4 * i / 200000;
    const double end =
        a * (std::sin(omega * half_period) - omega * tau * std::cos(omega * half_period) +
             omega * tau * std::exp(-half_period / tau));
    const double v = s <= half_period
                         ? a * (std::sin(omega * s) - omega * tau * std::cos(omega * s) +
                                omega * tau * std::exp(-s / tau))
                         : end * std::exp(-(s - half_period) / tau);
    best = std::max(best, v);
  }
  return best;
}

// The same bar as a 1D chain: nodes every h, lumped masses rho h (half at the ends and at the two
// joint nodes), springs rho Cp^2 / h, the joint spring kn, central differences with dt, viscous
// ends with the incident input 2 Z v_in (Lysmer-Kuhlemeyer, SPEC 6).
Ratios chain(double kn, double h, double dt) {
  const int n1 = static_cast<int>(std::lround(150 / h)) + 1, n = 2 * n1;
  std::vector<double> m(n, rho * h), u(n, 0), v(n, 0), f(n);
  m[0] = m[n1 - 1] = m[n1] = m[n - 1] = rho * h / 2;
  const double k = rho * cp * cp / h;
  const int ia = static_cast<int>(std::lround(75 / h)), ib = n1 + ia;
  std::vector<double> ts, va, vb;
  for (double t = 0; t < 0.3; t += dt) {
    std::fill(f.begin(), f.end(), 0.0);
    for (int i = 0; i + 1 < n; ++i) {
      const double s = i + 1 == n1 ? kn * (u[i + 1] - u[i]) : k * (u[i + 1] - u[i]);
      f[i] += s;
      f[i + 1] -= s;
    }
    const double vin = t <= half_period ? std::sin(omega * t) : 0.0;
    f[0] += -z * v[0] + 2 * z * vin;
    f[n - 1] += -z * v[n - 1];
    for (int i = 0; i < n; ++i) {
      v[i] += f[i] / m[i] * dt;
      u[i] += v[i] * dt;
    }
    ts.push_back(t + dt);
    va.push_back(v[ia]);
    vb.push_back(v[ib]);
  }
  return measure(ts, va, vb);
}

} // namespace

class PWaveJoint : public ::testing::TestWithParam<double> {};

TEST_P(PWaveJoint, TransmissionMatchesTheoryAndReflectionMatchesTheLumpedGrid) {
  const double kn = GetParam();
  const auto out = std::filesystem::temp_directory_path() /
                   ("fdemcl_pwave_joint_" + std::to_string(static_cast<long long>(kn)));
  const Scene scene =
      load_scene(FDEMCL_SOURCE_DIR "/cases/pwave_joint/scene.toml",
                 {"joint.0.kn=" + std::to_string(kn), "joint.0.ks=" + std::to_string(kn)});
  const RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const Ratios num = measure(h.at("time"), h.at("monitor_A_vx"), h.at("monitor_B_vx"));
  const double dt = h.at("time")[1] - h.at("time")[0];
  const Ratios ref = chain(kn, 0.5, dt);
  const double t_exact = exact_t(kn);
  std::printf("kn %.3g: T %.4f (exact %.4f), R %.4f (1D chain %.4f), energy %.5f\n", kn, num.t,
              t_exact, num.r, ref.r, num.energy);
  EXPECT_NEAR(num.t, t_exact, 0.01 * t_exact);
  EXPECT_NEAR(num.r, ref.r, 0.005 * ref.r);
  EXPECT_NEAR(num.energy, 1.0, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Sweep, PWaveJoint, ::testing::Values(5e7, 5e8, 2e9));
