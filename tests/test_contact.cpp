// Validation of contact and fracture (issue 4, SPEC 3.2, 4): elastic blocks colliding head on,
// a block on a 30-degree incline with Coulomb friction, and a cohesive bar pulled apart.
#include "json.hpp"
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

using namespace fdemcl;

namespace {

using Columns = std::map<std::string, std::vector<double>>;

Columns run_scene_text(const std::string& name, const std::string& toml,
                       const std::vector<std::string>& overrides = {}) {
  const auto file = fdemcl::testing::write_scene("contact_" + name, toml);
  const auto out = file.parent_path() / "out";
  const RunResult r = fdemcl::testing::run_quietly(load_scene(file, overrides), out);
  EXPECT_TRUE(r.completed) << r.message;
  return fdemcl::testing::read_histories_csv(out / "histories.csv");
}

const std::string data = FDEMCL_SOURCE_DIR "/tests/data/";

const std::string two_blocks = R"(
[run]
name = "collide"
end_time = 0.06
precision = "double"
status_interval = 20
[mesh]
file = ")" + data + R"(two_blocks.geo"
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
[contact]
friction = 0.0
[[initial_velocity]]
region = "left_block"
v = [1.0, 0.0]
[[initial_velocity]]
region = "right_block"
v = [-1.0, 0.0]
[[monitor]]
name = "L"
point = [0.5, 0.5]
[[monitor]]
name = "R"
point = [1.51, 0.5]
[output]
history_interval = 1.0e-5
frame_interval = 0.0
)";

std::string incline(double friction, double end_time) {
  return R"(
[run]
name = "incline"
end_time = )" +
         std::to_string(end_time) +
         R"(
precision = "double"
status_interval = 100
[mesh]
file = ")" +
         data + R"(incline.geo"
size = 0.25
parameters = { g = 0.0 }
[[material]]
region = "slope"
density = 2650.0
young = 1.0e9
poisson = 0.25
[[material]]
region = "block"
density = 2650.0
young = 1.0e9
poisson = 0.25
damping = 0.05
[[constraint]]
where = "slope"
fix = "xy"
[contact]
friction = )" +
         std::to_string(friction) +
         R"(
[gravity]
g = [0.0, -9.81]
ramp = 0.1
[[monitor]]
name = "C"
point = [1.2075, 1.9009]
[output]
history_interval = 1.0e-3
frame_interval = 0.0
)";
}

constexpr double pi = 3.14159265358979323846;

// displacement of the block's centre along the slope (downhill)
std::vector<double> along_slope(const Columns& c) {
  const double th = 30 * pi / 180;
  std::vector<double> s;
  for (std::size_t i = 0; i < c.at("time").size(); ++i)
    s.push_back(c.at("monitor_C_ux")[i] * std::cos(th) - c.at("monitor_C_uy")[i] * std::sin(th));
  return s;
}

// least-squares s = a0 + a1 t + a2 t^2 over t >= t0: returns the acceleration 2 a2
double fitted_acceleration(const std::vector<double>& t, const std::vector<double>& s, double t0) {
  double m[3][4] = {};
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < t0) continue;
    const double p[3] = {1, t[i], t[i] * t[i]};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        m[r][c] += p[r] * p[c];
      m[r][3] += p[r] * s[i];
    }
  }
  for (int k = 0; k < 3; ++k) // Gauss elimination, the system is small and well posed
    for (int r = k + 1; r < 3; ++r) {
      const double f = m[r][k] / m[k][k];
      for (int c = k; c < 4; ++c)
        m[r][c] -= f * m[k][c];
    }
  double a[3];
  for (int r = 2; r >= 0; --r) {
    a[r] = m[r][3];
    for (int c = r + 1; c < 3; ++c)
      a[r] -= m[r][c] * a[c];
    a[r] /= m[r][r];
  }
  return 2 * a[2];
}

} // namespace

// Head-on collision without friction: momentum is conserved to round-off (1e-10 of the sum of
// |m v|), the mechanical energy after the blocks separate is within 1% of before, and once
// apart no contact force acts (the contact work and the total energy stay constant).
TEST(Contact, HeadOnCollisionConservesMomentumAndEnergy) {
  const Columns c = run_scene_text("collide", two_blocks);
  const auto& t = c.at("time");
  const std::size_t n = t.size();
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_LT(std::abs(c.at("momentum_x")[i]), 1e-10 * c.at("momentum_magnitude_sum")[i]) << t[i];
    EXPECT_LT(std::abs(c.at("momentum_y")[i]), 1e-10 * c.at("momentum_magnitude_sum")[i]) << t[i];
  }
  const double before = c.at("energy_kinetic")[0] + c.at("energy_elastic")[0];
  const double after = c.at("energy_kinetic")[n - 1] + c.at("energy_elastic")[n - 1];
  std::printf("energy before %.6g J, after %.6g J (ratio %.5f)\n", before, after, after / before);
  EXPECT_NEAR(after, before, 0.01 * before);
  // the blocks bounced: each moves away from the other at the end
  EXPECT_LT(c.at("monitor_L_vx")[n - 1], -0.5);
  EXPECT_GT(c.at("monitor_R_vx")[n - 1], 0.5);
  // separated well before the last third of the run: no contact work there
  const std::size_t from = 2 * n / 3;
  EXPECT_DOUBLE_EQ(c.at("energy_contact")[from], c.at("energy_contact")[n - 1]);
}

// Sliding: with friction 0.3 (below tan 30) the block accelerates down the slope at
// g (sin 30 - 0.3 cos 30) (within 2%) once gravity is ramped in.
TEST(Contact, BlockSlidesDownTheInclineWithCoulombFriction) {
  const Columns c = run_scene_text("incline_slide", incline(0.3, 0.35));
  const double expected = 9.81 * (std::sin(30 * pi / 180) - 0.3 * std::cos(30 * pi / 180));
  const double a = fitted_acceleration(c.at("time"), along_slope(c), 0.15);
  std::printf("acceleration %.6f m/s2, expected %.6f\n", a, expected);
  EXPECT_NEAR(a, expected, 0.02 * expected);
}

// Sticking: with friction 0.7 (above tan 30) the block moves less than 1e-4 m along the slope in
// the second after the ramp.
TEST(Contact, BlockSticksOnTheInclineWithHighFriction) {
  const Columns c = run_scene_text("incline_stick", incline(0.7, 1.1));
  const auto& t = c.at("time");
  const auto s = along_slope(c);
  std::size_t i = 0;
  while (t[i] < 0.1)
    ++i;
  std::printf("moved %.3g m between t = %.3f s and %.3f s\n", s.back() - s[i], t[i], t.back());
  EXPECT_LT(std::abs(s.back() - s[i]), 1e-4);
  EXPECT_GT(t.back(), t[i] + 0.999);
}

// The head of a scene of soft blocks (E = 1 GPa, damped 5 %) on fixed ground of the same rock,
// meshed from tests/data/GEO at 0.125 m; the tests add their joints, loads and monitors.
std::string blocks_on_ground(const std::string& name, double end_time, const std::string& geo,
                             const std::string& ground, const std::string& blocks) {
  return fmt::format(R"(
[run]
name = "{}"
end_time = {}
precision = "double"
status_interval = 100
[mesh]
file = "{}{}"
size = 0.125
[[material]]
region = "{}"
density = 2650.0
young = 1.0e9
poisson = 0.25
[[material]]
region = "{}"
density = 2650.0
young = 1.0e9
poisson = 0.25
damping = 0.05
[[constraint]]
where = "{}"
fix = "xy"
)",
                     name, end_time, data, geo, ground, blocks, ground);
}

// A block pressed onto a fixed base (1 MPa) through a linear joint and pushed sideways (0.7 MPa
// on its left side) fails in shear and slides on the residual friction tan(20 deg), which the
// contact also has. The broken joint carries the part of its length still facing the base and
// hands over to contact once the block has slid one joint length (0.125 m): the friction force
// (the push minus the block's mass times its acceleration) and the normal force (from the
// vertical acceleration) are continuous across the hand-over, within 1% of the force, and the
// energy balance closes within 1e-3 of the load's work.
TEST(Contact, BrokenJointHandsOverToContactWithoutAJump) {
  const std::string toml =
      blocks_on_ground("handover", 0.12, "sliding_block.geo", "base", "block") + R"([[joint]]
curve = "j"
model = "linear"
kn = 1.0e10
ks = 1.0e10
cohesion = 1.0e5
friction_angle = 30.0
residual_friction_angle = 20.0
[contact]
friction = 0.36397023426620234
[[boundary]]
curve = "top"
type = "pressure"
pressure = { shape = "ramp", value = 1.0e6, duration = 0.01 }
[[boundary]]
curve = "push"
type = "traction"
tx = { shape = "ramp", value = 7.0e5, duration = 0.05, start = 0.01 }
[[monitor]]
name = "C"
point = [0.5, 0.25]
[output]
history_interval = 1.0e-3
frame_interval = 0.0
)";
  const Columns c = run_scene_text("handover", toml);
  const auto &t = c.at("time"), &ux = c.at("monitor_C_ux"), &uy = c.at("monitor_C_uy");
  const double side = 0.5, mass = 2650 * side * side, push = 7e5 * side, normal = 1e6 * side;
  const double joint_length = 0.125; // the mesh size along the joint: 4 elements
  ASSERT_EQ(c.at("fracture_total").back(), 4) << "every joint element fails";
  std::size_t i = 0;
  while (i < t.size() && ux[i] < joint_length)
    ++i;
  ASSERT_LT(i + 20, t.size()) << "the block slides past one joint length";
  const double handed = t[i];
  // quadratic fits of the block's displacement over 18 ms either side of the hand-over
  auto fit = [&](const std::vector<double>& u, double from, double to) {
    std::vector<double> tt, uu;
    for (std::size_t k = 0; k < t.size(); ++k)
      if (t[k] >= from && t[k] <= to) {
        tt.push_back(t[k]);
        uu.push_back(u[k]);
      }
    return fitted_acceleration(tt, uu, from);
  };
  const double friction_before = push - mass * fit(ux, handed - 0.02, handed - 0.002);
  const double friction_after = push - mass * fit(ux, handed + 0.002, handed + 0.02);
  EXPECT_NEAR(friction_before, std::tan(20 * pi / 180) * normal, 0.01 * normal * 0.364)
      << "sliding on the residual friction before the hand-over";
  EXPECT_LT(std::abs(friction_after - friction_before), 0.01 * friction_before)
      << "friction force before " << friction_before << " N/m, after " << friction_after;
  const double normal_jump =
      mass * (fit(uy, handed + 0.002, handed + 0.02) - fit(uy, handed - 0.02, handed - 0.002));
  EXPECT_LT(std::abs(normal_jump), 0.01 * normal) << "normal force jump " << normal_jump << " N/m";
  const double work = c.at("energy_external_work").back();
  EXPECT_LT(std::abs(c.at("energy_balance_error").back()), 1e-3 * work);
}

// Three 0.5 m blocks stacked on fixed ground, each resting on a broken (initially failed)
// joint, under gravity for 1 s: the interfaces hold the static load without creeping through:
// the overlap stays below 1e-3 of a block's area and the top block moves less than 1 mm.
TEST(Contact, StackOfBlocksOnBrokenJointsHoldsUnderGravity) {
  const std::string toml =
      blocks_on_ground("stack", 1.0, "block_stack.geo", "ground", "blocks") + R"([[joint]]
curve = "joints"
model = "linear"
kn = 1.0e10
ks = 1.0e10
friction_angle = 30.0
state = "failed"
[gravity]
g = [0.0, -9.81]
ramp = 0.1
[[monitor]]
name = "B3"
point = [1.0, 1.25]
[output]
history_interval = 1.0e-3
frame_interval = 0.0
)";
  const Columns c = run_scene_text("stack", toml);
  ASSERT_NEAR(c.at("time").back(), 1.0, 1e-5);
  const double model_area = 2 * 0.5 + 3 * 0.25, block_area = 0.25;
  for (std::size_t i = 0; i < c.at("time").size(); ++i)
    ASSERT_LT(c.at("overlap_area_fraction")[i] * model_area, 1e-3 * block_area)
        << "overlap at t = " << c.at("time")[i];
  for (std::size_t i = 0; i < c.at("time").size(); ++i)
    ASSERT_LT(std::hypot(c.at("monitor_B3_ux")[i], c.at("monitor_B3_uy")[i]), 1e-3)
        << "top block's drift at t = " << c.at("time")[i];
}

// A cohesive joint across a bar pulled apart slowly: the bar's stress peaks at the tensile
// strength (within 5%) and the dissipated energy is GI times the crack length (within 5%; the
// pre-peak part (4/3) h ft^2 / p per unit length, 1.7% here, is lost at the break as well).
TEST(Contact, CohesiveBarBreaksAtItsStrengthAndDissipatesGI) {
  const std::string toml = R"(
[run]
name = "cohesive_bar"
end_time = 0.1
precision = "double"
status_interval = 100
[mesh]
file = ")" + std::string(FDEMCL_SOURCE_DIR) +
                           R"(/cases/pwave_joint/bar_joint.geo"
size = 0.25
parameters = { L = 1.0, W = 0.5, X_joint = 0.5 }
[[material]]
region = "rock"
density = 2650.0
young = 20.0e9
poisson = 0.25
damping = 0.2
[[joint]]
curve = "joint"
model = "cohesive"
tensile_strength = 1.0e6
cohesion = 2.0e6
friction_angle = 30.0
GI = 100.0
GII = 200.0
[[boundary]]
curve = "left"
type = "fixed"
fix = "x"
[[boundary]]
curve = "right"
type = "velocity"
vx = { shape = "ramp", value = 0.005, duration = 0.005 }
[[constraint]]
where = "all"
fix = "y"
[[monitor]]
name = "M"
point = [0.25, 0.25]
[output]
history_interval = 1.0e-4
frame_interval = 0.0
)";
  const Columns c = run_scene_text("cohesive_bar", toml);
  const auto& sxx = c.at("monitor_M_sxx");
  const double peak = *std::max_element(sxx.begin(), sxx.end());
  const double width = 0.5, gi = 100.0;
  const double dissipated = c.at("energy_fracture").back();
  std::printf("peak stress %.6g Pa (ft 1e6), fracture energy %.6g J/m (GI W = %.6g)\n", peak,
              dissipated, gi * width);
  EXPECT_NEAR(peak, 1.0e6, 0.05e6);
  EXPECT_NEAR(dissipated, gi * width, 0.05 * gi * width);
  EXPECT_EQ(c.at("fracture_total").back(), 2);   // both joint elements across the bar
  EXPECT_EQ(c.at("fracture_tensile").back(), 2); // opened by tension
  EXPECT_NEAR(c.at("fracture_length").back(), width, 1e-12);
  EXPECT_LT(std::abs(sxx.back()), 0.01e6); // the broken bar carries nothing
}

namespace {

std::string read_text(const std::filesystem::path& f) {
  std::ifstream in(f);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

} // namespace

// A block cut into a 4 x 3 grid by joints that start failed (the seed's rigid structural
// planes), shaken at its base: exactly 12 fragments of 1 m^2 each; the contact pass reports its
// share of the step time, its candidate pairs and the broad phase's host time, which is the
// phase timer's "contact broad phase" (one clock), in total and per rebuild.
TEST(Fragments, GridOfFailedJointsGivesTwelveFragments) {
  const std::string toml = R"(
[run]
name = "grid"
end_time = 0.05
precision = "double"
[mesh]
file = ")" + data + R"(grid_blocks.geo"
size = 0.5
[[material]]
region = "rock"
density = 2650.0
young = 20.0e9
poisson = 0.25
[[joint]]
curve = "cuts"
model = "linear"
kn = 1.0e10
ks = 1.0e10
friction_angle = 30.0
state = "failed"
[[boundary]]
curve = "bottom"
type = "velocity"
vx = { shape = "half_sine", frequency = 20.0, amplitude = 0.5 }
vy = 0.0
[output]
history_interval = 1.0e-4
frame_interval = 0.0
)";
  const Columns c = run_scene_text("grid", toml);
  const auto out = fdemcl::testing::test_folder("contact_grid") / "out"; // run_scene_text's
  std::ifstream csv(out / "fragments.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "id,area,equivalent_diameter,centroid_x,centroid_y,velocity_x,velocity_y,triangles");
  int count = 0;
  while (std::getline(csv, line)) {
    const double area = std::strtod(line.substr(line.find(',') + 1).c_str(), nullptr);
    EXPECT_NEAR(area, 1.0, 1e-3) << line;
    ++count;
  }
  EXPECT_EQ(count, 12);
  EXPECT_EQ(c.at("fracture_total").back(), 0); // joints that start failed are not fractures
  const std::string summary = read_text(out / "summary.json");
  EXPECT_NE(summary.find("\"share_of_step_time\""), std::string::npos);
  EXPECT_NE(summary.find("\"candidate_pairs\""), std::string::npos);
  EXPECT_NE(summary.find("\"count\": 12"), std::string::npos);
  const Json parsed = Json::parse(summary);
  const Json& contact = parsed.at("contact");
  const double broad = contact.at("broad_phase_seconds").get<double>();
  EXPECT_GT(broad, 0.0);
  EXPECT_EQ(broad, parsed.at("phase_seconds").at("contact broad phase").at("host").get<double>());
  EXPECT_GE(contact.at("rebuilds").get<int>(), 1);
  EXPECT_DOUBLE_EQ(contact.at("broad_phase_seconds_per_rebuild").get<double>(),
                   broad / contact.at("rebuilds").get<int>());
}

// A scene whose only joint cannot break (infinite strengths) is one body: no contact lists.
TEST(Contact, UnbreakableJointsBuildNoContactLists) {
  const Scene scene = load_scene(FDEMCL_SOURCE_DIR "/cases/pwave_joint/scene.toml",
                                 {"run.end_time=1e-3", "mesh.size=2.0"});
  const auto setup = prepare_run(scene, false);
  EXPECT_FALSE(setup->plan.contact);
  EXPECT_FALSE(setup->plan.fracture);
  EXPECT_FALSE(setup->broad.has_value());
  EXPECT_EQ(setup->step.limit.find("contact"), std::string::npos);
}

// Two runs of the same scene on the same device give bitwise identical histories (DESIGN:
// atomic-free gather, fixed pair order): the collision of two blocks, compared column by column.
TEST(Reproducibility, TwoRunsGiveBitwiseIdenticalHistories) {
  const Columns a = run_scene_text("repeat_a", two_blocks);
  const Columns b = run_scene_text("repeat_b", two_blocks);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, values] : a) {
    ASSERT_EQ(values.size(), b.at(name).size()) << name;
    for (std::size_t i = 0; i < values.size(); ++i)
      ASSERT_EQ(std::memcmp(&values[i], &b.at(name)[i], sizeof(double)), 0) << name << " " << i;
  }
}
