// Validation on cases/bar_wave (issue 2): a 20 Hz half-sine P wave of 1 m/s crosses a 300 m
// elastic bar between viscous ends. Analytic: the pulse keeps its peak of 1 m/s and reaches
// x at x / Cp, so its peak passes x at x / Cp + T/4; the viscous end absorbs it.
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

using namespace fdemcl;

namespace {

constexpr double cp = 3010.0, frequency = 20.0;

std::map<std::string, std::vector<double>> run_bar(const std::string& precision,
                                                   std::vector<std::string> sets = {}) {
  const auto out = fdemcl::testing::test_folder("bar_wave_" + precision);
  sets.insert(sets.end(), {"run.precision=\"" + precision + "\"", "mesh.size=0.5"});
  const Scene scene = load_scene(FDEMCL_SOURCE_DIR "/cases/bar_wave/scene.toml", sets);
  const RunResult r = fdemcl::testing::run_quietly(scene, out);
  EXPECT_TRUE(r.completed) << r.message;
  return fdemcl::testing::read_histories_csv(out / "histories.csv");
}

struct Peak {
  double value, time;
};
Peak peak(const std::vector<double>& t, const std::vector<double>& v) {
  const auto i = std::max_element(v.begin(), v.end()) - v.begin();
  return {v[i], t[i]};
}

} // namespace

TEST(BarWave, PeakVelocityAndArrivalTimeMatchTheAnalyticPulseAndTheEndAbsorbs) {
  const auto h = run_bar("double");
  const auto& t = h.at("time");
  for (const auto& [name, x] : {std::pair{"A", 75.0}, std::pair{"B", 225.0}}) {
    const Peak p = peak(t, h.at(std::string("monitor_") + name + "_vx"));
    const double t_analytic = x / cp + 0.25 / frequency;
    std::printf("%s: peak %.5f m/s at %.5f s (analytic 1 m/s at %.5f s)\n", name, p.value, p.time,
                t_analytic);
    EXPECT_NEAR(p.value, 1.0, 0.01) << name;
    EXPECT_NEAR(p.time, t_analytic, 0.01 * t_analytic) << name;
  }
  // the pulse's tail leaves the right end at 300 / Cp + 1 / (2 f) = 0.1247 s
  const double gone = 300.0 / cp + 0.5 / frequency + 0.005;
  double largest = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > gone) largest = std::max(largest, h.at("max_speed")[i]);
  std::printf("largest speed after %.4f s: %.3g m/s\n", gone, largest);
  EXPECT_GT(t.back(), gone + 0.02);
  EXPECT_LT(largest, 0.02 * 1.0);
}

TEST(BarWave, FloatAndDoubleAgreeOnThePeakVelocity) {
  const auto d = run_bar("double");
  const auto f = run_bar("float");
  for (const char* name : {"monitor_A_vx", "monitor_B_vx"}) {
    const double pd = peak(d.at("time"), d.at(name)).value;
    const double pf = peak(f.at("time"), f.at(name)).value;
    std::printf("%s: double %.8f, float %.8f\n", name, pd, pf);
    EXPECT_NEAR(pf, pd, 1e-4 * pd) << name;
  }
}

// With a viscosity eta the bar is a Kelvin-Voigt solid, sigma = M eps + eta deps/dt in its
// uniaxial strain (M = lambda + 2 mu = rho Cp^2): a harmonic wave of angular frequency w has the
// wavenumber k = w sqrt(rho / (M + i w eta)), so from A to B (150 m) each frequency's amplitude
// falls by exp(Im(k) 150), more at higher frequencies. The fact checked: the spectra of the
// pulse at A and at B (Fourier transforms of the monitors' vx over the pulse's passage) have
// that ratio at the frequencies that carry the pulse. eta gives Q = 20 at 20 Hz, a 15 % loss
// at 20 Hz over the 150 m.
TEST(BarWave, ViscosityAttenuatesEachFrequencyAsAKelvinVoigtSolid) {
  constexpr double rho = 2650.0, pi = 3.14159265358979323846;
  const double M = rho * cp * cp, eta = M / (20.0 * 2 * pi * frequency);
  const auto h = run_bar("double", {"material.0.viscosity=" + std::to_string(eta)});
  const auto& t = h.at("time");
  // A's pulse has passed by 0.07 s; B's arrives at 0.075 s and has passed by 0.12 s, before
  // anything the right end sends back could return (0.125 s)
  auto spectrum = [&](const char* name, double from, double to, double f) {
    const auto& v = h.at(name);
    std::complex<double> sum = 0;
    for (std::size_t i = 1; i < t.size(); ++i)
      if (t[i] >= from && t[i] < to)
        sum += v[i] * std::exp(std::complex<double>(0, -2 * pi * f * t[i])) * (t[i] - t[i - 1]);
    return std::abs(sum);
  };
  for (double f : {5.0, 10.0, 20.0, 30.0}) {
    const double w = 2 * pi * f;
    const std::complex<double> k = w * std::sqrt(rho / std::complex<double>(M, w * eta));
    const double analytic = std::exp(k.imag() * 150.0);
    const double measured =
        spectrum("monitor_B_vx", 0.05, 0.12, f) / spectrum("monitor_A_vx", 0.0, 0.07, f);
    std::printf("%4.0f Hz: |B| / |A| = %.5f, Kelvin-Voigt %.5f\n", f, measured, analytic);
    EXPECT_NEAR(measured, analytic, 0.01 * analytic) << f << " Hz";
  }
}
