// Validation on cases/jointed_bar (issue 13, must-show 2): a 20 Hz half-sine P wave of 1 m/s
// along a 400 m bar of intact cohesive rock (a cohesive joint on every interior edge) crossed by
// the three parallel joints of a [[joint_set]] (linear, kn = ks = 5e8 Pa/m). The intact rock
// carries the wave at the rock's own plane-strain Cp = sqrt((lambda + 2 mu) / rho) within 1 %,
// and each joint lowers the transmitted peak as the single-joint law predicts for that crossing:
// the peak past joint k is, within 2 %, that of the time-domain solution of SPEC 9
// (tau dv_t/dt + v_t = v_i, tau = Z / (2 kn)) applied joint after joint to the incident pulse,
// and that of a 1D lumped-mass chain with the same joints, element size and step.
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace fdemcl;

namespace {

constexpr double rho = 2650, young = 20.008e9, nu = 0.25, kn = 5e8, frequency = 20;
constexpr double pi = std::numbers::pi, omega = 2 * pi * frequency, half_period = 0.5 / frequency;
const double lambda = young * nu / ((1 + nu) * (1 - 2 * nu)), mu = young / (2 * (1 + nu));
const double cp = std::sqrt((lambda + 2 * mu) / rho), z = rho * cp;
constexpr double joints[] = {150, 225, 300};    // x of the joints (m)
constexpr double a1 = 20, a2 = 100, past = 10;  // monitors: A1, A2, and B_k at joint k + 10 m
constexpr double length = 400, end_time = 0.14; // the bar, the run

double incident(double t) {
  return t >= 0 && t <= half_period ? std::sin(omega * t) : 0.0;
}

// The peak of a sampled series, refined by the parabola through the largest sample and its
// neighbours: (value, time).
std::pair<double, double> peak(const std::vector<double>& t, const std::vector<double>& v,
                               double t_max = 1e300) {
  std::size_t i = 1;
  for (std::size_t k = 1; k + 1 < t.size() && t[k] < t_max; ++k)
    if (v[k] > v[i]) i = k;
  const double a = v[i - 1], b = v[i], c = v[i + 1], d = (a - c) / (2 * (a - 2 * b + c));
  return {b - 0.25 * (a - c) * d, t[i] + d * (t[i + 1] - t[i])};
}

// The time of a pulse's centroid, integral t v dt / integral v dt over [lo, hi]: where the pulse
// keeps its shape it travels at the wave speed, and unlike the peak it does not drift where the
// mesh's dispersion skews the pulse a little.
double centroid(const std::vector<double>& t, const std::vector<double>& v, double lo, double hi) {
  double num = 0, den = 0;
  for (std::size_t k = 0; k < t.size(); ++k)
    if (t[k] >= lo && t[k] <= hi) {
      num += t[k] * v[k];
      den += v[k];
    }
  return num / den;
}

// The time-domain law of one joint (SPEC 9), tau dv_t/dt + v_t = v_i, applied to each pulse in
// turn, exactly for input linear over each step: returns the peak after each joint.
std::vector<double> joint_after_joint(int n_joints) {
  const double tau = z / (2 * kn), h = 1e-6, e = std::exp(-h / tau);
  const int n = static_cast<int>(0.3 / h);
  std::vector<double> v(n);
  for (int k = 0; k < n; ++k)
    v[k] = incident(k * h);
  std::vector<double> peaks;
  for (int j = 0; j < n_joints; ++j) {
    std::vector<double> out(n, 0.0);
    for (int k = 1; k < n; ++k) {
      const double slope = (v[k] - v[k - 1]) / h; // v_i = v[k-1] + slope s over the step
      out[k] = out[k - 1] * e + (v[k - 1] - slope * tau) * (1 - e) + slope * h;
    }
    v = out;
    peaks.push_back(*std::max_element(v.begin(), v.end()));
  }
  return peaks;
}

// The same bar as a 1D chain: nodes every h in each block between joints, lumped masses rho h
// (half at a block's ends), springs rho Cp^2 / h, a spring kn across each joint, central
// differences with dt, viscous ends with the incident input 2 Z v_in (SPEC 6). Returns the peak
// velocity at each B_k.
std::vector<double> chain(double h, double dt) {
  std::vector<double> x; // node positions; a joint is a pair of nodes at one place
  std::vector<int> joint_after;
  double start = 0;
  for (double end : {joints[0], joints[1], joints[2], length}) {
    const int cells = static_cast<int>(std::lround((end - start) / h));
    for (int i = 0; i <= cells; ++i)
      x.push_back(start + (end - start) * i / cells);
    if (end < length) joint_after.push_back(static_cast<int>(x.size()) - 1);
    start = end;
  }
  const int n = static_cast<int>(x.size());
  std::vector<double> m(n, 0), u(n, 0), v(n, 0), f(n), k(n - 1);
  for (int i = 0; i + 1 < n; ++i) {
    const bool joint = std::find(joint_after.begin(), joint_after.end(), i) != joint_after.end();
    const double l = x[i + 1] - x[i];
    k[i] = joint ? kn : rho * cp * cp / l;
    if (!joint) {
      m[i] += rho * l / 2;
      m[i + 1] += rho * l / 2;
    }
  }
  std::vector<int> monitor;
  for (double xj : joints)
    monitor.push_back(static_cast<int>(std::min_element(x.begin(), x.end(),
                                                        [&](double p, double q) {
                                                          return std::abs(p - xj - past) <
                                                                 std::abs(q - xj - past);
                                                        }) -
                                       x.begin()));
  std::vector<double> peaks(3, 0.0);
  for (double t = 0; t < end_time; t += dt) {
    std::fill(f.begin(), f.end(), 0.0);
    for (int i = 0; i + 1 < n; ++i) {
      const double s = k[i] * (u[i + 1] - u[i]);
      f[i] += s;
      f[i + 1] -= s;
    }
    f[0] += -z * v[0] + 2 * z * incident(t);
    f[n - 1] += -z * v[n - 1];
    for (int i = 0; i < n; ++i) {
      v[i] += f[i] / m[i] * dt;
      u[i] += v[i] * dt;
    }
    for (int j = 0; j < 3; ++j)
      peaks[j] = std::max(peaks[j], v[monitor[j]]);
  }
  return peaks;
}

} // namespace

TEST(JointedBar, IntactRockCarriesCpAndEachJointTransmitsAsTheSingleJointLaw) {
  const auto out = fdemcl::testing::test_folder("jointed_bar");
  const Scene scene = load_scene(FDEMCL_SOURCE_DIR "/cases/jointed_bar/scene.toml");
  const RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  // the set as meshed: three joints of the bar's width, 75 m apart; four in-situ blocks
  const auto& set = r.summary.at("joint_sets").at(0);
  EXPECT_EQ(set.at("joints").get<int>(), 3);
  EXPECT_NEAR(set.at("spacing").get<double>(), 75.0, 1e-9);
  EXPECT_EQ(r.summary.at("insitu_blocks").at("count").get<int>(), 4);
  EXPECT_EQ(r.summary.at("fractures").at("total").get<int>(), 0);

  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const auto& t = h.at("time");
  // Cp from the pulse's travel from A1 to A2, before the first joint's reflection reaches A2:
  // its centroid's (each window a pulse length and 5 ms either side of the arrival) and its
  // peak's
  const auto& va1 = h.at("monitor_A1_vx");
  const auto& va2 = h.at("monitor_A2_vx");
  const double reflected = (2 * joints[0] - a2) / cp; // the reflection reaches A2
  const double c1 = centroid(t, va1, a1 / cp - 0.005, a1 / cp + half_period + 0.005);
  const double c2 =
      centroid(t, va2, a2 / cp - 0.005, std::min(a2 / cp + half_period + 0.005, reflected));
  const double c_centroid = (a2 - a1) / (c2 - c1);
  const auto p1 = peak(t, va1), p2 = peak(t, va2, reflected);
  const double c_peak = (a2 - a1) / (p2.second - p1.second);
  std::printf("Cp: rock %.2f m/s; the pulse's centroid %.2f m/s (%+.3f %%), its peak %.2f m/s "
              "(%+.3f %%); incident peaks %.5f, %.5f\n",
              cp, c_centroid, 100 * (c_centroid / cp - 1), c_peak, 100 * (c_peak / cp - 1),
              p1.first, p2.first);
  EXPECT_NEAR(c_centroid, cp, 0.01 * cp);
  EXPECT_NEAR(c_peak, cp, 0.01 * cp);

  // transmitted peaks against the single-joint law joint after joint and against the chain
  const auto exact = joint_after_joint(3);
  const auto grid = chain(1.0, r.summary.at("dt").get<double>());
  for (int k = 0; k < 3; ++k) {
    const std::string name = "monitor_B" + std::to_string(k + 1) + "_vx";
    const double got = peak(t, h.at(name)).first;
    std::printf("B%d (after %d joints): peak %.5f; joint after joint %.5f (%+.2f %%), 1D chain "
                "%.5f (%+.2f %%)\n",
                k + 1, k + 1, got, exact[k], 100 * (got / exact[k] - 1), grid[k],
                100 * (got / grid[k] - 1));
    EXPECT_NEAR(got, exact[k], 0.02 * exact[k]) << name;
    EXPECT_NEAR(got, grid[k], 0.02 * grid[k]) << name;
  }
}
