// A run at exactly the Gershgorin step (dt_safety = 1) on an irregular mesh stays bounded for
// 10,000 steps: after a short pressure pulse the free body keeps its mechanical energy.
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace fdemcl;

TEST(BoundedRun, TenThousandStepsAtTheStableBound) {
  const auto file = fdemcl::testing::write_scene(
      "bounded",
      "[run]\nname = \"bounded\"\nend_time = 1.0\ndt_safety = 1.0\nstatus_interval = 200\n"
      "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/tests/data/square.geo\"\nsize = 0.08\n"
      "[[material]]\nregion = \"rock\"\ndensity = 2650.0\nyoung = 20.0e9\npoisson = 0.25\n"
      "[[boundary]]\ncurve = \"left\"\ntype = \"pressure\"\n"
      "pressure = { shape = \"half_sine\", frequency = 5000.0, amplitude = 1.0e6 }\n"
      "[output]\nhistory_interval = 1.0e-5\nframe_interval = 0.0\n");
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
  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const auto& t = h.at("time");
  const auto& ke = h.at("energy_kinetic");
  const auto& el = h.at("energy_elastic");
  const auto& work = h.at("energy_external_work");
  // the pulse ends at 1e-4 s; from then on the energy put in is fixed
  double input = 0, largest = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 1.2e-4) {
      input = std::max(input, work[i]);
      largest = std::max(largest, ke[i] + el[i]);
    }
  std::printf("work in %.6g J, largest mechanical energy after the pulse %.6g J\n", input, largest);
  ASSERT_GT(input, 0);
  EXPECT_LT(largest, 1.02 * input);
  EXPECT_GT(ke.back() + el.back(), 0.95 * input); // nothing dissipates: no artificial decay
}

// Geostatic initial stress (SPEC 6): a rock column under gravity whose triangles start with
// sigma_yy = rho g (y - y_surface), sigma_xx = k0 sigma_yy, and whose viscous sides and base
// carry that stress as a static traction, stays put: no sinking through the dashpots.
TEST(BoundedRun, GeostaticStressHoldsTheRockUnderGravity) {
  const auto file = fdemcl::testing::write_scene(
      "geostatic",
      "[run]\nname = \"geostatic\"\nend_time = 0.05\n"
      "[mesh]\nfile = \"" FDEMCL_SOURCE_DIR "/cases/bar_wave/bar.geo\"\nsize = 0.5\n"
      "parameters = { L = 10.0, W = 10.0 }\n"
      "[[material]]\nregion = \"rock\"\ndensity = 2700.0\nyoung = 50.0e9\npoisson = 0.25\n"
      "[[boundary]]\ncurve = \"left\"\ntype = \"viscous\"\n"
      "[[boundary]]\ncurve = \"right\"\ntype = \"viscous\"\n"
      "[[boundary]]\ncurve = \"bottom\"\ntype = \"viscous\"\n"
      "[initial_stress]\ntype = \"geostatic\"\nsurface_y = 10.0\nk0 = 0.5\n"
      "[gravity]\ng = [0.0, -9.81]\n"
      "[output]\nhistory_interval = 1.0e-4\nframe_interval = 0.0\n");
  const auto out = file.parent_path() / "out";
  const RunResult r = fdemcl::testing::run_quietly(load_scene(file), out);
  ASSERT_TRUE(r.completed) << r.message;
  const auto h = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const auto& speed = h.at("max_speed");
  const double largest = *std::max_element(speed.begin(), speed.end());
  // free fall would reach g t = 0.49 m/s; the column must stay within a hundredth of that
  std::printf("largest speed %.3g m/s over %.3g s\n", largest, h.at("time").back());
  EXPECT_LT(largest, 0.01 * 9.81 * 0.05);
}
