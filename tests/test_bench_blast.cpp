// cases/bench_blast (issue 15), downsized to mesh.size = 1 m (about 18,000 triangles): the
// scene meshes into the bench it describes (its regions, boundary curves and five round holes
// at the burden and spacing of the README, the face at 75 degrees), its holes fire face first
// 17-42 ms apart, and in 0.1 ms the first hole cracks the rock while the other four are
// still unfired.
#include "mesh.hpp"
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace fdemcl;

namespace {

const std::filesystem::path case_file = FDEMCL_SOURCE_DIR "/cases/bench_blast/scene.toml";
constexpr double pi = 3.14159265358979323846;
constexpr double face_angle = 75.0, H = 12.0, hole_y = 4.0, burden = 3.5, spacing = 4.0;
constexpr double R0 = 0.05;

Scene coarse_case(std::vector<std::string> more = {}) {
  std::vector<std::string> o{"mesh.size=1.0"};
  o.insert(o.end(), more.begin(), more.end());
  return load_scene(case_file, o);
}

// x of the face at height y: it rises from the toe (0, 0) leaning back at face_angle
double face_x(double y) {
  return -y / std::tan(face_angle * pi / 180.0);
}

} // namespace

// The geometry of the bench: the curves and the region the scene names, the face's nodes on the
// 75 degree line from the toe, each hole wall a closed ring on its circle of R0 = 0.05 m (the
// 0.1 m hole), hole0 `burden` behind the face at its height and the others `spacing` apart
// behind it, and the meshed area that of the section (40 m x 6 m below the floor, the
// 30 m x 12 m bench less the wedge in front of the face) less the five holes' polygons.
TEST(BenchBlast, CoarseCaseMeshesIntoTheBenchItDescribes) {
  const Scene scene = coarse_case();
  const Mesh mesh = load_mesh(scene, true);
  ASSERT_EQ(mesh.regions, std::vector<std::string>{"rock"});
  for (const char* c : {"bottom", "right", "floor", "face", "top", "left", "hole0", "hole1",
                        "hole2", "hole3", "hole4"})
    EXPECT_TRUE(mesh.curves.count(c) && !mesh.curves.at(c).empty()) << c;
  std::printf("coarse bench_blast: %zu triangles, %zu nodes\n", mesh.triangles.size(),
              mesh.nodes.size());

  for (const auto& e : mesh.curves.at("face"))
    for (int n : e) {
      const auto& x = mesh.nodes[n];
      EXPECT_NEAR(x[0], face_x(x[1]), 1e-9) << "face node at y " << x[1];
      EXPECT_GE(x[1], -1e-9);
      EXPECT_LE(x[1], H + 1e-9);
    }

  ASSERT_EQ(scene.boreholes.size(), 5u);
  double holes_area = 0;
  for (int h = 0; h < 5; ++h) {
    const Borehole& b = scene.boreholes[h];
    EXPECT_EQ(b.curve, "hole" + std::to_string(h));
    EXPECT_DOUBLE_EQ(b.radius, R0);
    EXPECT_NEAR(b.center[1], hole_y, 1e-12);
    EXPECT_NEAR(face_x(hole_y) - b.center[0], burden + h * spacing, 1e-4) << b.curve;
    // a closed ring: every wall node in exactly two wall edges, on the circle
    std::map<int, int> ends;
    for (const auto& e : mesh.curves.at(b.curve))
      for (int n : e) {
        ++ends[n];
        EXPECT_NEAR(std::hypot(mesh.nodes[n][0] - b.center[0], mesh.nodes[n][1] - b.center[1]), R0,
                    1e-6);
      }
    EXPECT_GE(ends.size(), 8u) << b.curve << ": at least 8 wall edges";
    for (const auto& [n, k] : ends)
      EXPECT_EQ(k, 2) << b.curve << " node " << n;
    const double n_edges = static_cast<double>(ends.size());
    holes_area += 0.5 * n_edges * R0 * R0 * std::sin(2.0 * pi / n_edges);
  }

  double area = 0;
  for (const auto& t : mesh.triangles) {
    const auto &a = mesh.nodes[t[0]], &b = mesh.nodes[t[1]], &c = mesh.nodes[t[2]];
    const double doubled = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    EXPECT_GT(doubled, 0) << "counter-clockwise";
    area += 0.5 * doubled;
  }
  const double section = 40.0 * 6.0 + 30.0 * H - 0.5 * H * -face_x(H);
  EXPECT_NEAR(area, section - holes_area, 1e-6 * section);
}

// The delay plan: the holes fire face first (hole0 nearest the face at t = 0), each later one
// 17-42 ms after the one in front of it, so each hole breaks towards the free face its
// predecessor opened.
TEST(BenchBlast, HolesFireFaceFirstAtDelaysOf17To42Ms) {
  const Scene scene = load_scene(case_file);
  ASSERT_EQ(scene.boreholes.size(), 5u);
  EXPECT_EQ(scene.boreholes[0].detonation_time, 0.0);
  for (int h = 1; h < 5; ++h) {
    const Borehole &front = scene.boreholes[h - 1], &back = scene.boreholes[h];
    EXPECT_LT(back.center[0], front.center[0]) << "hole" << h << " behind hole" << h - 1;
    const double delay = back.detonation_time - front.detonation_time;
    EXPECT_GE(delay, 0.017) << "hole" << h;
    EXPECT_LE(delay, 0.042) << "hole" << h;
  }
  EXPECT_EQ(scene.run.end_time, 0.3);
}

// 0.1 ms of the coarse case: the first hole's 0.2 GPa, 25 times the granite's 8 MPa tensile
// strength, cracks the rock at its wall (new cracks through intact rock, rock_total > 0) and its
// gas, expanding into the hole's cracks, is below P0 but still pressing, while holes 1-4, due at
// 25 ms and later, stay at zero pressure at every sample.
TEST(BenchBlast, FirstHoleCracksTheRockBeforeTheSecondFires) {
  const Scene scene = coarse_case({"run.end_time=1.0e-4", "output.frame_interval=0",
                                   "output.history_interval=1.0e-5", "run.status_interval=50"});
  const auto out = fdemcl::testing::test_folder("run") / "out";
  const RunResult r = fdemcl::testing::run_quietly(scene, out);
  ASSERT_TRUE(r.completed) << r.message;
  const auto c = fdemcl::testing::read_histories_csv(r.out_dir / "histories.csv");
  const auto& p0 = c.at("borehole_0_pressure");
  EXPECT_GT(p0.back(), 0.0);
  for (int h = 1; h < 5; ++h)
    for (double p : c.at("borehole_" + std::to_string(h) + "_pressure"))
      ASSERT_EQ(p, 0.0) << "hole" << h << " pressurised before its detonation";
  const double rock_cracks = c.at("fracture_rock_total").back();
  std::printf("coarse bench_blast at 0.1 ms: %g cracks through rock, P0 now %g Pa\n", rock_cracks,
              p0.back());
  EXPECT_GT(rock_cracks, 0.0);
  EXPECT_LT(p0.back(), 0.2e9);
}
