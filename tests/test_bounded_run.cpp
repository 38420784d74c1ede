// A run at exactly the Gershgorin step (dt_safety = 1) on an irregular mesh stays bounded for
// 10,000 steps: after a short pressure pulse the free body keeps its mechanical energy.
#include "joint_preload.hpp"
#include "model.hpp"
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

using namespace fdemcl;

namespace {

// The body of the runs at the stable step: a free square of irregular triangles, a short
// pressure pulse on its left side (over by 1e-4 s), and `run_extra` in [run].
std::filesystem::path pulsed_square(const std::string& name, const std::string& run_extra) {
  return fdemcl::testing::write_scene(
      name, "[run]\nname = \"" + name + "\"\nend_time = 1.0\nstatus_interval = 200\n" + run_extra +
                "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/tests/data/square.geo\"\nsize = 0.08\n"
                "[[material]]\nregion = \"rock\"\ndensity = 2650.0\nyoung = 20.0e9\n"
                "poisson = 0.25\n"
                "[[boundary]]\ncurve = \"left\"\ntype = \"pressure\"\n"
                "pressure = { shape = \"half_sine\", frequency = 5000.0, amplitude = 1.0e6 }\n"
                "[output]\nhistory_interval = 1.0e-5\nframe_interval = 0.0\n");
}

// The work the pulse put in and the largest mechanical energy (kinetic + elastic) after it,
// from a run's histories.csv.
struct AfterThePulse {
  double input = 0, largest = 0, last = 0; // last: the mechanical energy at the end
};

AfterThePulse after_the_pulse(const std::filesystem::path& histories) {
  const auto h = fdemcl::testing::read_histories_csv(histories);
  const auto& t = h.at("time");
  const auto& ke = h.at("energy_kinetic");
  const auto& el = h.at("energy_elastic");
  const auto& work = h.at("energy_external_work");
  AfterThePulse e;
  // the pulse ends at 1e-4 s; from then on the energy put in is fixed
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 1.2e-4) {
      e.input = std::max(e.input, work[i]);
      e.largest = std::max(e.largest, ke[i] + el[i]);
    }
  e.last = ke.back() + el.back();
  return e;
}

} // namespace

TEST(BoundedRun, TenThousandStepsAtTheStableBound) {
  const auto file = pulsed_square("bounded", "dt_safety = 1.0\n");
  // end_time is replaced by exactly 10,000 steps of the bound
  Scene scene = load_scene(file);
  const auto out = file.parent_path() / "out";
  {
    const Model model = build_model(scene);
    const double dt = stable_step(model, 1.0, std::nullopt, false, scene.file).dt;
    scene.run.end_time = 10000 * dt;
  }
  const RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  EXPECT_EQ(r.steps, 10000);
  const AfterThePulse e = after_the_pulse(out / "histories.csv");
  std::printf("work in %.6g J, largest mechanical energy after the pulse %.6g J\n", e.input,
              e.largest);
  ASSERT_GT(e.input, 0);
  EXPECT_LT(e.largest, 1.02 * e.input);
  EXPECT_GT(e.last, 0.95 * e.input); // nothing dissipates: no artificial decay
}

// The eigenvalue's step (run.stable_step = "eigenvalue") is the true critical step, not a bound
// below it: the same body runs 10,000 steps bounded at 0.95 of it, and at 1.05 of it the highest
// mode grows until the run stops as unstable.
TEST(BoundedRun, TheEigenvalueStepSeparatesStableFromUnstable) {
  const auto file = pulsed_square("eigen_bounded", "stable_step = \"eigenvalue\"\n");
  const Scene scene = load_scene(file);
  const double dt_critical = stable_step(build_model(scene), 1.0, std::nullopt, false, scene.file,
                                         {}, StepBound::eigenvalue)
                                 .dt_critical;
  auto run_at = [&](double fraction, const char* name) {
    Scene at = scene;
    at.run.dt = fraction * dt_critical;
    at.run.end_time = 10000 * *at.run.dt;
    RunOptions options;
    options.out_dir = file.parent_path() / name;
    options.quiet = true;
    options.force_dt = fraction > 1;
    return run_scene(at, options);
  };
  const RunResult below = run_at(0.95, "below");
  ASSERT_TRUE(below.completed) << below.message;
  const AfterThePulse e = after_the_pulse(file.parent_path() / "below" / "histories.csv");
  ASSERT_GT(e.input, 0);
  EXPECT_LT(e.largest, 1.02 * e.input);
  const RunResult above = run_at(1.05, "above");
  std::printf("at 1.05 of the eigenvalue step: %s after %lld steps: %s\n",
              above.completed ? "completed" : "stopped", static_cast<long long>(above.steps),
              above.message.c_str());
  EXPECT_FALSE(above.completed);
  EXPECT_LT(above.steps, 10000);
}

namespace {

// A 10 m x 10 m rock column of 0.5 m structured triangles under gravity and the geostatic stress
// of its top surface (k0 = 0.5), viscous at its sides and base, to `end_time`, with `tables`
// (more scene tables) added.
std::string geostatic_column_scene(const std::string& name, double end_time,
                                   const std::string& tables) {
  return "[run]\nname = \"" + name + "\"\nend_time = " + std::to_string(end_time) +
         "\n"
         "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/cases/bar_wave/bar.geo\"\nsize = 0.5\n"
         "parameters = { L = 10.0, W = 10.0 }\n"
         "[[material]]\nregion = \"rock\"\ndensity = 2700.0\nyoung = 50.0e9\npoisson = 0.25\n" +
         tables +
         "[[boundary]]\ncurve = \"left\"\ntype = \"viscous\"\n"
         "[[boundary]]\ncurve = \"right\"\ntype = \"viscous\"\n"
         "[[boundary]]\ncurve = \"bottom\"\ntype = \"viscous\"\n"
         "[initial_stress]\ntype = \"geostatic\"\nsurface_y = 10.0\nk0 = 0.5\n"
         "[gravity]\ng = [0.0, -9.81]\n"
         "[output]\nhistory_interval = 1.0e-4\nframe_interval = 0.0\n";
}

} // namespace

// Geostatic initial stress (SPEC 6): a rock column under gravity whose triangles start with
// sigma_yy = rho g (y - y_surface), sigma_xx = k0 sigma_yy, and whose viscous sides and base
// carry that stress as a static traction, stays put: no sinking through the dashpots. It keeps
// the strain energy the stress stores (physics.md 2.4), the integral over the column of
// sigma0 : C^-1 : sigma0 / 2 = (sigma0:sigma0 - lambda / (2 (lambda + mu)) tr(sigma0)^2) / (4 mu),
// = (1 + k0^2 - (1 + k0)^2 / 4) (rho g)^2 H^3 W / (12 mu) for lambda = mu, in its elastic energy
// from the start, and its energy balance closes.
TEST(BoundedRun, GeostaticStressHoldsTheRockUnderGravity) {
  const auto file =
      fdemcl::testing::write_scene("geostatic", geostatic_column_scene("geostatic", 0.05, ""));
  const auto out = file.parent_path() / "out";
  const RunResult r = fdemcl::testing::run_quietly(load_scene(file), out);
  ASSERT_TRUE(r.completed) << r.message;
  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const auto& speed = h.at("max_speed");
  const double largest = *std::max_element(speed.begin(), speed.end());
  // free fall would reach g t = 0.49 m/s; the column must stay within a hundredth of that
  std::printf("largest speed %.3g m/s over %.3g s\n", largest, h.at("time").back());
  EXPECT_LT(largest, 0.01 * 9.81 * 0.05);
  // nu = 0.25: lambda = mu = young / 2.5; H = W = 10 m, k0 = 0.5
  const double rho_g = 2700.0 * 9.81, mu = 50.0e9 / 2.5, k0 = 0.5;
  const double w0 = (1 + k0 * k0 - (1 + k0) * (1 + k0) / 4) * rho_g * rho_g * 1e4 / (12 * mu);
  const auto& elastic = h.at("energy_elastic");
  const double balance = h.at("energy_balance_error").back();
  std::printf("stored energy %.6g J/m at t = 0, %.6g at the end, analytic %.6g; balance error "
              "%.3g J/m\n",
              elastic.front(), elastic.back(), w0, balance);
  EXPECT_NEAR(elastic.front(), w0, 1e-3 * w0); // stresses at the centroids: O(h^2)
  EXPECT_NEAR(elastic.back(), elastic.front(), 1e-3 * w0);
  EXPECT_LT(std::abs(balance), 1e-6 * w0);
}

// The same column cut by two joints that carry no tension (tensile_strength = 0, bench_blast's
// joint sets' law), inclined at 31 and 59 degrees so that the geostatic stress loads them in
// shear as well as in compression (docs/physics.md 3.4). Each joint starts at the opening and
// slip at which it carries the initial stress's traction, so the jointed column too stays put,
// stores the preload's energy from the start, and no joint fails. A joint that started at zero
// traction let its faces spring apart under the triangles' push: before the preload, bench_blast's
// coarse mesh lost 914 joint elements in 2 ms with no hole fired.
TEST(BoundedRun, GeostaticStressHoldsAJointedRockMass) {
  const auto file = fdemcl::testing::write_scene(
      "jointed_geostatic",
      geostatic_column_scene(
          "jointed_geostatic", 0.02,
          "[[joint_set]]\nregion = \"rock\"\n"
          "segments = [[0.0, 1.0, 10.0, 7.0], [1.0, 0.0, 7.0, 10.0]]\n"
          "kn = 3.0e10\nks = 3.0e9\nmax_closure_strain = 2.5e-5\ntensile_strength = 0.0\n"
          "cohesion = 0.5e6\nfriction_angle = 35.0\nresidual_friction_angle = 30.0\n"));
  const Scene scene = load_scene(file);
  EXPECT_EQ(joint_preload_notes(build_model(scene, true)).size(), 1u)
      << "no warning: the joints hold the in-situ stress";
  const auto out = file.parent_path() / "out";
  const RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const auto& speed = h.at("max_speed");
  const double largest = *std::max_element(speed.begin(), speed.end());
  const auto& elastic = h.at("energy_elastic");
  // at t = 0 the triangles store W0 (energy/initial_stress), the joints their preload's energy
  const double joints = elastic.front() - h.at("energy_initial_stress").front();
  std::printf("largest speed %.3g m/s; joints' stored energy at t = 0 %.6g J/m; elastic %.6g -> "
              "%.6g J/m; broken joint elements %g; balance error %.3g J/m\n",
              largest, joints, elastic.front(), elastic.back(), h.at("fracture_total").back(),
              h.at("energy_balance_error").back());
  EXPECT_EQ(h.at("fracture_total").back(), 0) << "a joint failed under the in-situ stress alone";
  EXPECT_LT(largest, 0.01 * 9.81 * 0.02); // as the column without joints
  EXPECT_GT(joints, 1e-4 * elastic.front()) << "the preloaded joints store their closure's energy";
  EXPECT_NEAR(elastic.back(), elastic.front(), 1e-3 * elastic.front());
  EXPECT_LT(std::abs(h.at("energy_balance_error").back()), 1e-6 * elastic.front());
}

// A joint that cannot hold the in-situ stress: a uniform sxx = -2 MPa, syy = -1 MPa puts
// 0.5 MPa of shear on a 45 degree joint under 1.5 MPa of compression, above its strength of
// tan(10 deg) 1.5 = 0.26 MPa. `fdemcl info` warns of every such element, and each fails in
// shear in the first step (the preload does not hide a stress the joint cannot carry).
TEST(BoundedRun, JointWeakerThanTheInSituStressFailsAtOnce) {
  const auto file = fdemcl::testing::write_scene(
      "weak_joint",
      "[run]\nname = \"weak_joint\"\nend_time = 1.0e-5\n"
      "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/tests/data/square.geo\"\nsize = 0.1\n"
      "[[material]]\nregion = \"rock\"\ndensity = 2700.0\nyoung = 50.0e9\npoisson = 0.25\n"
      "[[joint_set]]\nregion = \"rock\"\nsegments = [[0.1, 0.1, 0.9, 0.9]]\n"
      "kn = 3.0e10\nks = 3.0e9\ncohesion = 0.0\nfriction_angle = 10.0\n"
      "[[boundary]]\ncurve = \"left\"\ntype = \"viscous\"\n"
      "[[boundary]]\ncurve = \"right\"\ntype = \"viscous\"\n"
      "[[boundary]]\ncurve = \"bottom\"\ntype = \"viscous\"\n"
      "[[boundary]]\ncurve = \"top\"\ntype = \"viscous\"\n"
      "[initial_stress]\ntype = \"uniform\"\nsxx = -2.0e6\nsyy = -1.0e6\n"
      "[output]\nhistory_interval = 1.0e-9\nframe_interval = 0.0\n");
  const Scene scene = load_scene(file);
  const Model model = build_model(scene, true);
  const auto notes = joint_preload_notes(model);
  ASSERT_EQ(notes.size(), 2u);
  const std::string expected = fmt::format("WARNING: {} joint elements", model.joints.size());
  EXPECT_EQ(notes[1].rfind(expected, 0), 0u) << notes[1];
  const auto out = file.parent_path() / "out";
  const RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  // a sample every step: the one after the first step (t = dt) already counts them all
  EXPECT_DOUBLE_EQ(h.at("time").at(2), 2 * h.at("time").at(1)) << "a sample every step";
  EXPECT_EQ(h.at("fracture_joint_shear").at(1), double(model.joints.size()));
}

// A uniformly prestressed body released at its free faces (physics.md 2.4): the 1 m square held
// at its base with sigma0 = (sxx, 0, 0) stores the linear-elastic energy of the prestress,
// W0 = A sigma0 : C^-1 : sigma0 / 2 = A sxx^2 (1 - nu^2) / (2 E) in plane strain, before anything
// moves; released at the left and right faces, that energy turns into motion and strain, and
// with nothing dissipating and no work in (the fixed base does none) kinetic + elastic stays W0.
TEST(BoundedRun, ReleasedPrestressKeepsItsStoredEnergy) {
  constexpr double young = 50.0e9, poisson = 0.25, sxx = -1.0e6, area = 1.0;
  const auto file = fdemcl::testing::write_scene(
      "prestress",
      "[run]\nname = \"prestress\"\nend_time = 2.0e-3\n"
      "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/tests/data/square.geo\"\nsize = 0.1\n"
      "[[material]]\nregion = \"rock\"\ndensity = 2700.0\nyoung = 50.0e9\npoisson = 0.25\n"
      "[[boundary]]\ncurve = \"bottom\"\ntype = \"fixed\"\n"
      "[initial_stress]\ntype = \"uniform\"\nsxx = -1.0e6\n"
      "[output]\nhistory_interval = 1.0e-5\nframe_interval = 0.0\n");
  const auto out = file.parent_path() / "out";
  const RunResult r = fdemcl::testing::run_quietly(load_scene(file), out);
  ASSERT_TRUE(r.completed) << r.message; // it stopped with "the energy ran away"
  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const auto& ke = h.at("energy_kinetic");
  const auto& el = h.at("energy_elastic");
  const double w0 = area * sxx * sxx * (1 - poisson * poisson) / (2 * young);
  const double largest_ke = *std::max_element(ke.begin(), ke.end());
  std::printf("W0 analytic %.6g J/m, at t = 0: elastic %.6g, initial_stress %.6g; at the end "
              "kinetic + elastic %.6g (%.3g of W0 off); largest kinetic %.4g of W0; balance "
              "error %.3g J/m\n",
              w0, el.front(), h.at("energy_initial_stress").front(), ke.back() + el.back(),
              (ke.back() + el.back()) / w0 - 1, largest_ke / w0,
              h.at("energy_balance_error").back());
  EXPECT_NEAR(el.front(), w0, 1e-6 * w0); // the mesh covers the square exactly
  EXPECT_NEAR(h.at("energy_initial_stress").front(), w0, 1e-6 * w0);
  EXPECT_NEAR(ke.back() + el.back(), w0, 0.01 * w0);
  EXPECT_GT(largest_ke, 0.25 * w0); // the release is no small perturbation: W0 becomes motion
}
