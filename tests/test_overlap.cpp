// The overlap diagnostic (SPEC 4). Its geometry (kernels/overlap_physics.h) against overlaps
// known in closed form: a triangle and itself, a triangle inside another, two right triangles
// that cross in a known square or triangle, corner and edge contact (no area), disjoint
// triangles, the result independent of the order and of a rigid motion, and inverted triangles
// ignored; and in a run, two blocks passing through each other.
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#define REAL double
#include "kernels/overlap_physics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace {

using Tri = std::array<Vec2, 3>;

Tri tri(double x0, double y0, double x1, double y1, double x2, double y2) {
  return {contact_vec2(x0, y0), contact_vec2(x1, y1), contact_vec2(x2, y2)};
}

double overlap(const Tri& a, const Tri& b) {
  return triangle_overlap_area(a.data(), b.data());
}

// A rigid motion: rotation by `angle` about the origin, then a shift.
Tri moved(const Tri& t, double angle, double dx, double dy) {
  Tri r;
  for (int k = 0; k < 3; ++k)
    r[k] = contact_vec2(std::cos(angle) * t[k].x - std::sin(angle) * t[k].y + dx,
                        std::sin(angle) * t[k].x + std::cos(angle) * t[k].y + dy);
  return r;
}

// tests/data/two_blocks.geo: two 1 m x 1 m rock blocks 0.01 m apart along x.
const std::string two_blocks = R"(
[mesh]
file = ")" FDEMCL_SOURCE_DIR R"(/tests/data/two_blocks.geo"
size = 0.25
[[material]]
region = "left_block"
density = 2650.0
young = 20.0e9
poisson = 0.25
[[material]]
region = "right_block"
density = 2650.0
young = 20.0e9
poisson = 0.25
)";

} // namespace

TEST(TriangleOverlap, ATriangleCoversItselfWhole) {
  const Tri t = tri(0, 0, 2, 0, 0, 1);
  EXPECT_NEAR(overlap(t, t), 1.0, 1e-15);
}

TEST(TriangleOverlap, ATriangleInsideAnotherIsCoveredWhole) {
  const Tri big = tri(0, 0, 4, 0, 0, 4), small = tri(0.5, 0.5, 1.5, 0.5, 0.5, 1.5);
  EXPECT_NEAR(overlap(big, small), 0.5, 1e-15);
  EXPECT_NEAR(overlap(small, big), 0.5, 1e-15);
}

// T1 = (0,0),(1,0),(0,1) and T1 shifted by (d, 0) overlap in a right triangle of legs 1 - d.
TEST(TriangleOverlap, ShiftedRightTrianglesOverlapInATriangleOfTheRemainingLegs) {
  const Tri t1 = tri(0, 0, 1, 0, 0, 1);
  for (double d : {0.1, 0.25, 0.5, 0.9}) {
    const Tri t2 = tri(d, 0, 1 + d, 0, d, 1);
    EXPECT_NEAR(overlap(t1, t2), 0.5 * (1 - d) * (1 - d), 1e-14) << "shift " << d;
  }
}

// The two halves of the square (0,0)-(2,2) share its diagonal only: no area. The upper half
// moved by (-1, -1) covers the square (0,0)-(1,1) of the lower half: area 1.
TEST(TriangleOverlap, OppositeHalvesOfASquareTouchAlongTheDiagonalOnly) {
  const Tri lower = tri(0, 0, 2, 0, 0, 2), upper = tri(2, 2, 0, 2, 2, 0);
  EXPECT_NEAR(overlap(lower, upper), 0.0, 1e-15);
  EXPECT_NEAR(overlap(lower, tri(1, 1, -1, 1, 1, -1)), 1.0, 1e-14);
}

TEST(TriangleOverlap, CornerContactAndDisjointTrianglesHaveNoArea) {
  const Tri t = tri(0, 0, 1, 0, 0, 1);
  EXPECT_EQ(overlap(t, tri(1, 0, 2, 0, 1, 1)), 0.0) << "a shared corner";
  EXPECT_EQ(overlap(t, tri(5, 5, 6, 5, 5, 6)), 0.0) << "apart";
}

// A triangle whose corners all lie strictly beyond the line of one of the other's sides cannot
// meet it (both are convex): the test that lets the diagnostic skip the clipping for near pairs
// must find that line when the bounding boxes overlap, and must not find one for a sliver of
// overlap.
TEST(TriangleOverlap, ASideLineThatPartsTwoTrianglesIsFoundAndASliverIsMeasured) {
  const Tri t = tri(0, 0, 1, 0, 0, 1);
  const Tri beyond = tri(0.6, 0.6, 1.6, 0.6, 0.6, 1.6); // past t's hypotenuse, boxes overlap
  EXPECT_TRUE(outside_a_side(beyond.data(), t.data()));
  EXPECT_EQ(overlap(t, beyond), 0.0);
  EXPECT_EQ(overlap(beyond, t), 0.0);
  // meets t in the triangle (0.4, 0.4), (0.6, 0.4), (0.4, 0.6): 0.2^2 / 2
  const Tri sliver = tri(0.4, 0.4, 1.4, 0.4, 0.4, 1.4);
  EXPECT_FALSE(outside_a_side(sliver.data(), t.data()));
  EXPECT_FALSE(outside_a_side(t.data(), sliver.data()));
  EXPECT_NEAR(overlap(t, sliver), 0.02, 1e-15);
  EXPECT_NEAR(overlap(sliver, t), 0.02, 1e-15);
  const Tri along = tri(1, 0, 1, 1, 0, 1); // the square's other half: on the line, not past it
  EXPECT_FALSE(outside_a_side(along.data(), t.data()));
  EXPECT_EQ(overlap(t, along), 0.0);
}

TEST(TriangleOverlap, IndependentOfOrderAndOfARigidMotion) {
  const Tri a = tri(0, 0, 3, 0.5, 1, 2), b = tri(0.5, -1, 2.5, 1.5, -0.5, 1);
  const double ab = overlap(a, b);
  EXPECT_GT(ab, 0.5);
  EXPECT_NEAR(overlap(b, a), ab, 1e-14);
  for (double angle : {0.3, 2.0, -1.2})
    EXPECT_NEAR(overlap(moved(a, angle, 100, -40), moved(b, angle, 100, -40)), ab, 1e-11);
}

TEST(TriangleOverlap, InvertedTrianglesAreIgnored) {
  const Tri ccw = tri(0, 0, 1, 0, 0, 1), cw = tri(0, 0, 0, 1, 1, 0);
  EXPECT_EQ(overlap(ccw, cw), 0.0);
  EXPECT_EQ(overlap(cw, ccw), 0.0);
}

// The scene of the run tests below: two_blocks, the left one thrown at 1 m/s into the right one
// with a contact too soft to matter, sampled every 5 ms, to `end_time` s.
static std::string passing_blocks(double end_time) {
  return R"(
[run]
name = "pass"
end_time = )" +
         std::to_string(end_time) +
         R"(
precision = "double"
)" + two_blocks +
         R"([contact]
penalty = 1.0e-6
friction = 0.0
[[initial_velocity]]
region = "left_block"
v = [1.0, 0.0]
[output]
history_interval = 0.005
frame_interval = 0.0
)";
}

// In a run: two 1 m blocks 0.01 m apart, the left one thrown at 1 m/s into the right one with a
// contact too soft to matter (penalty 1e-6 Pa), pass into each other as rigid bodies: the overlap
// is the strip of depth v t - gap and height 1 m, so overlap/area_fraction = (v t - gap) / 2 of
// the model's 2 m^2 at every sample (1e-6: the soft contact moves them by ~1e-13 m), zero before
// they meet; once the strip is deeper than a triangle, a triangle is more than half covered by
// one other and the run warns of rock passing through rock; the largest fraction of one triangle
// covered by one other is the one the rigid translation gives, every pair tried on the host.
TEST(OverlapDiagnostic, BlocksPassingThroughEachOtherOverlapByTheStripTheyShare) {
  const std::string scene_text = passing_blocks(0.3);
  const auto file = fdemcl::testing::write_scene("overlap_pass", scene_text);
  const fdemcl::Scene scene = fdemcl::load_scene(file);
  const auto out = file.parent_path() / "out";
  const fdemcl::RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  const auto c = fdemcl::testing::read_histories_csv(out / "histories.csv");
  const auto& t = c.at("time");
  const auto& area = c.at("overlap_area_fraction");
  const auto& largest = c.at("overlap_largest_fraction");
  ASSERT_GT(t.size(), 50u);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double depth = std::max(0.0, 1.0 * t[i] - 0.01);
    EXPECT_NEAR(area[i], depth / 2, 1e-6 * std::max(depth, 1e-3)) << "t = " << t[i];
    if (depth == 0) {
      EXPECT_EQ(largest[i], 0.0) << "t = " << t[i];
    }
  }
  // the largest fraction of one triangle covered by one other, from the rigid translation of
  // the left block's triangles, every pair tried on the host
  const auto setup = fdemcl::prepare_run(scene, false);
  const fdemcl::Model& m = setup->model;
  const double shift = 1.0 * t.back();
  double expected = 0;
  for (std::size_t i = 0; i < m.n_triangles(); ++i)
    for (std::size_t j = 0; j < m.n_triangles(); ++j) {
      if (m.material[i] != 0 || m.material[j] != 1) continue; // left against right
      Tri a, b;
      for (int k = 0; k < 3; ++k) {
        const auto& p = m.X[m.triangles[i][k]];
        const auto& q = m.X[m.triangles[j][k]];
        a[k] = contact_vec2(p[0] + shift, p[1]);
        b[k] = contact_vec2(q[0], q[1]);
      }
      const double o = overlap(a, b);
      expected = std::max({expected, o / (0.5 * doubled_area(a[0], a[1], a[2])),
                           o / (0.5 * doubled_area(b[0], b[1], b[2]))});
    }
  EXPECT_NEAR(largest.back(), expected, 1e-6);
  ASSERT_GT(expected, 0.5) << "the test needs a triangle more than half covered";
  const auto& warnings = r.summary.at("warnings");
  EXPECT_TRUE(std::any_of(warnings.begin(), warnings.end(), [](const auto& w) {
    return w.template get<std::string>().find("rock passing through rock") != std::string::npos;
  })) << warnings.dump();
}

// output.overlap = false leaves the diagnostic out: no kernel, no series, summary says so.
TEST(OverlapDiagnostic, LeftOutWhenTheSceneSwitchesItOff) {
  const std::string scene_text = R"(
[run]
name = "pass"
end_time = 0.01
)" + two_blocks + R"([output]
overlap = false
frame_interval = 0.0
)";
  const auto file = fdemcl::testing::write_scene("overlap_off", scene_text);
  const fdemcl::Scene scene = fdemcl::load_scene(file);
  const auto out = file.parent_path() / "out";
  const fdemcl::RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  EXPECT_FALSE(
      fdemcl::testing::read_histories_csv(out / "histories.csv").contains("overlap_area_fraction"));
  EXPECT_FALSE(r.summary.at("overlap").at("active").get<bool>());
  EXPECT_FALSE(fdemcl::plan_features(scene, fdemcl::prepare_run(scene, false)->model).overlap);
}

// output.overlap_interval measures the overlap less often and changes nothing else: the blocks
// of BlocksPassingThroughEachOtherOverlapByTheStripTheyShare sampled every 5 ms, the diagnostic
// every 20 ms. Every other series is bitwise that of the run with the diagnostic at every
// sample; the overlap series equal that run's at the samples where the diagnostic was due (the
// first at or after each 20 ms, and the last) and hold that value at the samples between.
TEST(OverlapDiagnostic, OwnIntervalMeasuresLessOftenAndChangesNothingElse) {
  const std::string scene_text = passing_blocks(0.1);
  const auto file = fdemcl::testing::write_scene("overlap_interval", scene_text);
  const auto every_sample = file.parent_path() / "every_sample";
  const auto every_20ms = file.parent_path() / "every_20ms";
  ASSERT_TRUE(fdemcl::testing::run_quietly(fdemcl::load_scene(file), every_sample).completed);
  const fdemcl::RunResult r = fdemcl::testing::run_quietly(
      fdemcl::load_scene(file, {"output.overlap_interval=0.02"}), every_20ms);
  ASSERT_TRUE(r.completed) << r.message;
  const auto a = fdemcl::testing::read_histories_csv(every_sample / "histories.csv");
  const auto b = fdemcl::testing::read_histories_csv(every_20ms / "histories.csv");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, values] : a)
    if (!name.starts_with("overlap_")) {
      EXPECT_EQ(values, b.at(name)) << name;
    }
  const auto& t = a.at("time");
  std::size_t measured = 0;
  double next = 0, held_area = 0, held_largest = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] >= next - 1e-12 || i + 1 == t.size()) {
      held_area = a.at("overlap_area_fraction")[i];
      held_largest = a.at("overlap_largest_fraction")[i];
      next = (std::floor(t[i] / 0.02 + 1e-9) + 1) * 0.02;
      ++measured;
    }
    EXPECT_EQ(b.at("overlap_area_fraction")[i], held_area) << "t = " << t[i];
    EXPECT_EQ(b.at("overlap_largest_fraction")[i], held_largest) << "t = " << t[i];
  }
  EXPECT_EQ(measured, 6u); // t = 0, 20, 40, 60, 80 and 100 ms of 21 samples
  EXPECT_GT(held_area, 0.0) << "the test needs the blocks to overlap by the end";
}
