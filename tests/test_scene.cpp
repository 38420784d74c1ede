// Scene parsing and validation (host/scene.cpp, DESIGN.md "Scene file"): a full scene reads back
// exactly, defaults follow the contract, histories evaluate as SPEC 6 says, --set overrides
// edit the tree, and each kind of bad input is an InputError naming the file and the key.
#include "scene.hpp"
#include "temp_folder.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

namespace fs = std::filesystem;
using namespace fdemcl;

namespace {

class SceneTest : public fdemcl::testing::TempFolderTest {
protected:
  fs::path write(const std::string& text, const std::string& name = "scene.toml") {
    fs::path p = dir / name;
    std::ofstream(p) << text;
    return p;
  }
};

// The smallest valid scene: the three required sections.
const std::string minimal = R"(
[run]
name = "mini"
end_time = 0.01

[mesh]
file = "bar.geo"

[[material]]
region = "rock"
density = 2650
young = 20.0e9
poisson = 0.25
)";

// Returns the InputError message load_scene throws, or fails the test when it does not throw.
std::string error_of(const fs::path& file, const std::vector<std::string>& overrides = {}) {
  try {
    load_scene(file, overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << file;
  return {};
}

using fdemcl::testing::edit;

} // namespace

// ---------------------------------------------------------------------------------------------
// A scene using every section reads back with every value where it belongs.
TEST_F(SceneTest, FullSceneRoundTrip) {
  const std::string text = R"(
[run]
name = "full"
end_time = 0.15
dt = 1.0e-6
dt_safety = 0.5
status_interval = 20
precision = "float"
device = "gpu"

[mesh]
file = "geo/../bar.geo"
size = 0.5
parameters = { L = 300.0, n = 4 }

[[material]]
region = "rock"
density = 2650.0
young = 20.008e9
poisson = 0.25
damping = 0.1
fracture = "cohesive"
tensile_strength = 5.0e6
cohesion = 10.0e6
friction_angle = 35.0
GI = 50.0
GII = 250.0
penalty = 2.0e11

[[material]]
region = "weak"
density = 2000
young = 5e9
poisson = -0.2
fracture = "linear"
kn = 1.0e9
ks = 2.0e9
tensile_strength = 1.0e5
cohesion = 2.0e5
friction_angle = 30
residual_friction_angle = 20

[[joint]]
curve = "joint"
model = "linear"
kn = 5.0e8
ks = 4.0e8
tensile_strength = 0.0
cohesion = 1.0e6
friction_angle = 30.0
state = "failed"

[[joint]]
curve = "seam"
model = "cohesive"
tensile_strength = 1.0e6
cohesion = 2.0e6
GI = 10.0
GII = 20.0
penalty = "auto"

[contact]
penalty = 1.0e12
tangential_penalty = "auto"
friction = 0.4
buffer = 0.01

[[boundary]]
curve = "left"
type = "viscous"
wave = { kind = "S", shape = "half_sine", frequency = 20.0, amplitude = 1.5, start = 0.001 }

[[boundary]]
curve = "right"
type = "viscous"

[[boundary]]
curve = "base"
type = "fixed"
fix = "y"

[[boundary]]
curve = "top"
type = "velocity"
vx = 0.5
vy = { shape = "ramp", value = -1.0, duration = 1.0e-3, start = 2.0e-3 }

[[boundary]]
curve = "side"
type = "traction"
ty = { table = [[0.0, 0.0], [1.0e-3, 1.0e6], [2.0e-3, 0]] }

[[boundary]]
curve = "cap"
type = "pressure"
pressure = 3.0e6

[[constraint]]
where = "all"
fix = "x"

[initial_stress]
type = "geostatic"
surface_y = 2.0
k0 = 0.5

[[borehole]]
curve = "hole"
center = [0.0, 1]
radius = 0.05
detonation_time = 0.002
explosive = { density = 1150.0, detonation_velocity = 5000.0, gamma = 3.0, charge_diameter = 0.032 }
rise_time = 1.0e-5
decay_time = 2.0e-3
gamma = 1.3
gas = false
gas_velocity = 150.0
chamber_area = "approx"
refresh_interval = 5
vent = true
vent_time = 5.0e-4

[[borehole]]
curve = "hole2"
center = [1.0, 1.0]
radius = 0.04
peak_pressure = 0.2e9

[[monitor]]
name = "A"
point = [75.0, 0.5]

[[monitor]]
name = "B_2"
point = [80, -0.5]

[[initial_velocity]]
region = "weak"
v = [1.0, -2.0]

[gravity]
g = [0.0, -9.81]
ramp = 0.1

[output]
dir = "out/full"
history_interval = 2.0e-5
frame_interval = 0.0
checkpoint_interval = 0.01
checkpoint_every_s = 600.0
oversize = 0.8
)";
  const fs::path file = write(text);
  const Scene s = load_scene(file);

  EXPECT_EQ(s.file, file);
  EXPECT_EQ(s.dir, fs::absolute(dir).lexically_normal());
  EXPECT_EQ(s.run.name, "full");
  EXPECT_DOUBLE_EQ(s.run.end_time, 0.15);
  ASSERT_TRUE(s.run.dt);
  EXPECT_DOUBLE_EQ(*s.run.dt, 1.0e-6);
  EXPECT_DOUBLE_EQ(s.run.dt_safety, 0.5);
  EXPECT_EQ(s.run.status_interval, 20);
  EXPECT_EQ(s.run.precision, Precision::single);
  EXPECT_EQ(s.run.device, "gpu");

  // mesh.file is resolved against the scene's folder and normalised.
  EXPECT_EQ(s.mesh.file, (fs::absolute(dir) / "bar.geo").lexically_normal());
  EXPECT_TRUE(s.mesh.file.is_absolute());
  ASSERT_TRUE(s.mesh.size);
  EXPECT_DOUBLE_EQ(*s.mesh.size, 0.5);
  ASSERT_EQ(s.mesh.parameters.size(), 2u);
  EXPECT_DOUBLE_EQ(s.mesh.parameters.at("L"), 300.0);
  EXPECT_DOUBLE_EQ(s.mesh.parameters.at("n"), 4.0);

  ASSERT_EQ(s.materials.size(), 2u);
  const Material& rock = s.materials[0];
  EXPECT_EQ(rock.region, "rock");
  EXPECT_DOUBLE_EQ(rock.density, 2650.0);
  EXPECT_DOUBLE_EQ(rock.young, 20.008e9);
  EXPECT_DOUBLE_EQ(rock.poisson, 0.25);
  EXPECT_DOUBLE_EQ(rock.damping, 0.1);
  EXPECT_EQ(rock.fracture, FractureModel::cohesive);
  EXPECT_EQ(rock.joint.model, FractureModel::cohesive);
  EXPECT_DOUBLE_EQ(rock.joint.tensile_strength, 5.0e6);
  EXPECT_DOUBLE_EQ(rock.joint.cohesion, 10.0e6);
  EXPECT_DOUBLE_EQ(rock.joint.friction_angle, 35.0);
  EXPECT_DOUBLE_EQ(rock.joint.residual_friction_angle, 35.0);
  EXPECT_DOUBLE_EQ(rock.joint.GI, 50.0);
  EXPECT_DOUBLE_EQ(rock.joint.GII, 250.0);
  ASSERT_TRUE(rock.joint.penalty);
  EXPECT_DOUBLE_EQ(*rock.joint.penalty, 2.0e11);
  const Material& weak = s.materials[1];
  EXPECT_DOUBLE_EQ(weak.poisson, -0.2);
  EXPECT_EQ(weak.fracture, FractureModel::linear);
  EXPECT_EQ(weak.joint.model, FractureModel::linear);
  EXPECT_DOUBLE_EQ(weak.joint.kn, 1.0e9);
  EXPECT_DOUBLE_EQ(weak.joint.ks, 2.0e9);
  EXPECT_DOUBLE_EQ(weak.joint.tensile_strength, 1.0e5);
  EXPECT_DOUBLE_EQ(weak.joint.cohesion, 2.0e5);
  EXPECT_DOUBLE_EQ(weak.joint.friction_angle, 30.0);
  EXPECT_DOUBLE_EQ(weak.joint.residual_friction_angle, 20.0);

  ASSERT_EQ(s.joints.size(), 2u);
  EXPECT_EQ(s.joints[0].curve, "joint");
  EXPECT_EQ(s.joints[0].params.model, FractureModel::linear);
  EXPECT_DOUBLE_EQ(s.joints[0].params.kn, 5.0e8);
  EXPECT_DOUBLE_EQ(s.joints[0].params.ks, 4.0e8);
  EXPECT_DOUBLE_EQ(s.joints[0].params.cohesion, 1.0e6);
  EXPECT_DOUBLE_EQ(s.joints[0].params.residual_friction_angle, 30.0); // = friction_angle
  EXPECT_TRUE(s.joints[0].failed);
  EXPECT_EQ(s.joints[1].params.model, FractureModel::cohesive);
  EXPECT_DOUBLE_EQ(s.joints[1].params.GI, 10.0);
  EXPECT_DOUBLE_EQ(s.joints[1].params.GII, 20.0);
  EXPECT_FALSE(s.joints[1].params.penalty); // "auto"
  EXPECT_FALSE(s.joints[1].failed);

  ASSERT_TRUE(s.contact);
  ASSERT_TRUE(s.contact->penalty);
  EXPECT_DOUBLE_EQ(*s.contact->penalty, 1.0e12);
  EXPECT_FALSE(s.contact->tangential_penalty);
  ASSERT_TRUE(s.contact->buffer);
  EXPECT_DOUBLE_EQ(*s.contact->buffer, 0.01);
  EXPECT_DOUBLE_EQ(s.contact->friction, 0.4);

  ASSERT_EQ(s.boundaries.size(), 6u);
  const Boundary& left = s.boundaries[0];
  EXPECT_EQ(left.curve, "left");
  EXPECT_EQ(left.type, BoundaryType::viscous);
  ASSERT_TRUE(left.wave);
  EXPECT_EQ(left.wave->kind, WaveKind::S);
  EXPECT_EQ(left.wave->velocity.shape, History::Shape::half_sine);
  EXPECT_DOUBLE_EQ(left.wave->velocity.frequency, 20.0);
  EXPECT_DOUBLE_EQ(left.wave->velocity.amplitude, 1.5);
  EXPECT_DOUBLE_EQ(left.wave->velocity.start, 0.001);
  EXPECT_FALSE(s.boundaries[1].wave);
  EXPECT_EQ(s.boundaries[2].type, BoundaryType::fixed);
  EXPECT_EQ(s.boundaries[2].fix, fix_y);
  const Boundary& top = s.boundaries[3];
  EXPECT_EQ(top.type, BoundaryType::velocity);
  ASSERT_TRUE(top.vx && top.vy);
  EXPECT_EQ(top.vx->shape, History::Shape::constant);
  EXPECT_DOUBLE_EQ((*top.vx)(1.0), 0.5);
  EXPECT_EQ(top.vy->shape, History::Shape::ramp);
  EXPECT_DOUBLE_EQ(top.vy->value, -1.0);
  EXPECT_DOUBLE_EQ(top.vy->duration, 1.0e-3);
  EXPECT_DOUBLE_EQ(top.vy->start, 2.0e-3);
  const Boundary& side = s.boundaries[4];
  EXPECT_FALSE(side.tx);
  ASSERT_TRUE(side.ty);
  EXPECT_EQ(side.ty->shape, History::Shape::table);
  ASSERT_EQ(side.ty->table.size(), 3u);
  EXPECT_DOUBLE_EQ(side.ty->table[1][0], 1.0e-3);
  EXPECT_DOUBLE_EQ(side.ty->table[1][1], 1.0e6);
  ASSERT_TRUE(s.boundaries[5].pressure);
  EXPECT_DOUBLE_EQ((*s.boundaries[5].pressure)(0.0), 3.0e6);

  ASSERT_EQ(s.constraints.size(), 1u);
  EXPECT_EQ(s.constraints[0].where, "all");
  EXPECT_EQ(s.constraints[0].fix, fix_x);

  ASSERT_TRUE(s.initial_stress);
  EXPECT_EQ(s.initial_stress->type, InitialStress::Type::geostatic);
  EXPECT_DOUBLE_EQ(s.initial_stress->surface_y, 2.0);
  EXPECT_DOUBLE_EQ(s.initial_stress->k0, 0.5);

  ASSERT_EQ(s.boreholes.size(), 2u);
  const Borehole& h = s.boreholes[0];
  EXPECT_EQ(h.curve, "hole");
  EXPECT_DOUBLE_EQ(h.center[0], 0.0);
  EXPECT_DOUBLE_EQ(h.center[1], 1.0);
  EXPECT_DOUBLE_EQ(h.radius, 0.05);
  EXPECT_DOUBLE_EQ(h.detonation_time, 0.002);
  EXPECT_FALSE(h.peak_pressure);
  ASSERT_TRUE(h.explosive);
  EXPECT_DOUBLE_EQ(h.explosive->density, 1150.0);
  EXPECT_DOUBLE_EQ(h.explosive->detonation_velocity, 5000.0);
  EXPECT_DOUBLE_EQ(h.explosive->gamma, 3.0);
  ASSERT_TRUE(h.explosive->charge_diameter);
  EXPECT_DOUBLE_EQ(*h.explosive->charge_diameter, 0.032);
  EXPECT_DOUBLE_EQ(h.rise_time, 1.0e-5);
  EXPECT_DOUBLE_EQ(h.decay_time, 2.0e-3);
  EXPECT_DOUBLE_EQ(h.gamma, 1.3);
  EXPECT_FALSE(h.gas);
  EXPECT_DOUBLE_EQ(h.gas_velocity, 150.0);
  EXPECT_EQ(h.chamber_area, Borehole::AreaMethod::approx);
  EXPECT_EQ(h.refresh_interval, 5);
  EXPECT_TRUE(h.vent);
  EXPECT_DOUBLE_EQ(h.vent_time, 5.0e-4);
  ASSERT_TRUE(s.boreholes[1].peak_pressure);
  EXPECT_DOUBLE_EQ(*s.boreholes[1].peak_pressure, 0.2e9);
  EXPECT_FALSE(s.boreholes[1].explosive);

  ASSERT_EQ(s.monitors.size(), 2u);
  EXPECT_EQ(s.monitors[0].name, "A");
  EXPECT_DOUBLE_EQ(s.monitors[0].point[0], 75.0);
  EXPECT_DOUBLE_EQ(s.monitors[0].point[1], 0.5);
  EXPECT_EQ(s.monitors[1].name, "B_2");

  ASSERT_EQ(s.initial_velocities.size(), 1u);
  EXPECT_EQ(s.initial_velocities[0].region, "weak");
  EXPECT_DOUBLE_EQ(s.initial_velocities[0].v[1], -2.0);

  ASSERT_TRUE(s.gravity);
  EXPECT_DOUBLE_EQ(s.gravity->g[1], -9.81);
  EXPECT_DOUBLE_EQ(s.gravity->ramp, 0.1);

  EXPECT_EQ(s.output.dir, fs::path("out/full")); // kept relative, as given
  EXPECT_DOUBLE_EQ(s.output.history_interval, 2.0e-5);
  EXPECT_DOUBLE_EQ(s.output.frame_interval, 0.0);
  EXPECT_DOUBLE_EQ(s.output.checkpoint_interval, 0.01);
  EXPECT_DOUBLE_EQ(s.output.checkpoint_every_s, 600.0);
  EXPECT_DOUBLE_EQ(s.output.oversize, 0.8);
}

// Everything left out takes the DESIGN.md default; optional sections stay empty.
TEST_F(SceneTest, DefaultsFollowTheDesign) {
  const Scene s = load_scene(write(minimal));
  EXPECT_FALSE(s.run.dt); // "auto"
  EXPECT_DOUBLE_EQ(s.run.dt_safety, 0.8);
  EXPECT_EQ(s.run.status_interval, 50);
  EXPECT_EQ(s.run.precision, Precision::double_);
  EXPECT_EQ(s.run.device, "auto");
  EXPECT_FALSE(s.mesh.size);
  EXPECT_TRUE(s.mesh.parameters.empty());
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(s.materials[0].damping, 0.0);
  EXPECT_EQ(s.materials[0].fracture, FractureModel::none);
  EXPECT_EQ(s.materials[0].joint.model, FractureModel::none);
  EXPECT_TRUE(s.joints.empty());
  EXPECT_FALSE(s.contact);
  EXPECT_TRUE(s.boundaries.empty());
  EXPECT_FALSE(s.initial_stress);
  EXPECT_TRUE(s.boreholes.empty());
  EXPECT_TRUE(s.monitors.empty());
  EXPECT_FALSE(s.gravity);
  EXPECT_EQ(s.output.dir, fs::path("results") / "mini"); // relative to the working directory
  EXPECT_DOUBLE_EQ(s.output.history_interval, 1.0e-5);
  EXPECT_DOUBLE_EQ(s.output.frame_interval, 5.0e-3);
  EXPECT_DOUBLE_EQ(s.output.checkpoint_interval, 0.0);
  EXPECT_DOUBLE_EQ(s.output.checkpoint_every_s, 0.0);
}

// Defaults inside sections: joints, contact, boreholes, boundaries, explosives, initial stress.
TEST_F(SceneTest, SectionDefaults) {
  const Scene s = load_scene(write(minimal + R"(
[[joint]]
curve = "j"
kn = 1e9
ks = 1e9
friction_angle = 25

[contact]

[[boundary]]
curve = "b"
type = "fixed"

[[constraint]]
where = "all"

[initial_stress]
sxx = -1e6

[[borehole]]
curve = "hole"
center = [0, 0]
radius = 0.05
explosive = { density = 1150, detonation_velocity = 5000 }
)"));
  ASSERT_EQ(s.joints.size(), 1u);
  EXPECT_EQ(s.joints[0].params.model, FractureModel::linear);
  EXPECT_DOUBLE_EQ(s.joints[0].params.tensile_strength, 0.0);
  EXPECT_DOUBLE_EQ(s.joints[0].params.residual_friction_angle, 25.0);
  EXPECT_DOUBLE_EQ(s.joints[0].params.max_closure, 0.0) << "the seed's linear closure by default";
  EXPECT_FALSE(s.joints[0].failed);
  ASSERT_TRUE(s.contact);
  EXPECT_FALSE(s.contact->penalty);
  EXPECT_FALSE(s.contact->tangential_penalty);
  EXPECT_FALSE(s.contact->buffer);
  EXPECT_DOUBLE_EQ(s.contact->friction, 0.6);
  EXPECT_EQ(s.boundaries[0].fix, fix_xy);
  EXPECT_EQ(s.constraints[0].fix, fix_xy);
  ASSERT_TRUE(s.initial_stress);
  EXPECT_EQ(s.initial_stress->type, InitialStress::Type::uniform);
  EXPECT_DOUBLE_EQ(s.initial_stress->sxx, -1e6);
  EXPECT_DOUBLE_EQ(s.initial_stress->syy, 0.0);
  const Borehole& h = s.boreholes[0];
  EXPECT_DOUBLE_EQ(h.detonation_time, 0.0);
  EXPECT_DOUBLE_EQ(h.explosive->gamma, 3.0);
  EXPECT_FALSE(h.explosive->charge_diameter);
  EXPECT_DOUBLE_EQ(h.rise_time, 0.0);
  EXPECT_DOUBLE_EQ(h.decay_time, 1.0e-3);
  EXPECT_DOUBLE_EQ(h.gamma, 1.4);
  EXPECT_TRUE(h.gas);
  EXPECT_DOUBLE_EQ(h.gas_velocity, 200.0);
  EXPECT_EQ(h.chamber_area, Borehole::AreaMethod::exact);
  EXPECT_EQ(h.refresh_interval, 10);
  EXPECT_FALSE(h.vent);
  EXPECT_DOUBLE_EQ(h.vent_time, 1.0e-3);
}

// A scene given by a relative path still resolves mesh.file against its own folder.
TEST_F(SceneTest, MeshPathIsResolvedAgainstTheSceneFolder) {
  fs::create_directories(dir / "case");
  write(minimal, "case/scene.toml");
  const fs::path old = fs::current_path();
  fs::current_path(dir);
  Scene s = load_scene("case/scene.toml");
  fs::current_path(old);
  EXPECT_EQ(s.mesh.file, (fs::absolute(dir) / "case" / "bar.geo").lexically_normal());
  EXPECT_EQ(s.output.dir, fs::path("results/mini"));
}

// ---------------------------------------------------------------------------------------------
// History evaluation (SPEC 6).

TEST(History, ConstantIsTheSameAtAllTimes) {
  History h;
  h.value = 2.5;
  EXPECT_DOUBLE_EQ(h(-1.0), 2.5);
  EXPECT_DOUBLE_EQ(h(0.0), 2.5);
  EXPECT_DOUBLE_EQ(h(1.0e3), 2.5);
}

TEST(History, HalfSineIsOnePulseAfterStart) {
  History h;
  h.shape = History::Shape::half_sine;
  h.frequency = 20.0; // the pulse lasts 1/(2f) = 0.025 s
  h.amplitude = 3.0;
  h.start = 0.01;
  EXPECT_DOUBLE_EQ(h(0.0), 0.0);             // before the start
  EXPECT_NEAR(h(0.01), 0.0, 1e-12);          // begins at zero
  EXPECT_NEAR(h(0.01 + 0.0125), 3.0, 1e-12); // peak at a quarter period
  EXPECT_NEAR(h(0.01 + 0.005), 3.0 * std::sin(2.0 * std::numbers::pi * 20.0 * 0.005), 1e-12);
  EXPECT_DOUBLE_EQ(h(0.01 + 0.0251), 0.0); // over: no negative half
  EXPECT_DOUBLE_EQ(h(1.0), 0.0);
}

TEST(History, RampRisesLinearlyThenHolds) {
  History h;
  h.shape = History::Shape::ramp;
  h.value = 1.0e6;
  h.duration = 2.0e-3;
  h.start = 1.0e-3;
  EXPECT_DOUBLE_EQ(h(0.0), 0.0);
  EXPECT_DOUBLE_EQ(h(1.0e-3), 0.0);
  EXPECT_NEAR(h(2.0e-3), 0.5e6, 1e-6);
  EXPECT_DOUBLE_EQ(h(3.0e-3), 1.0e6);
  EXPECT_DOUBLE_EQ(h(1.0), 1.0e6);
  h.duration = 0.0; // a step at start
  EXPECT_DOUBLE_EQ(h(0.999e-3), 0.0);
  EXPECT_DOUBLE_EQ(h(1.0e-3), 1.0e6);
}

TEST(History, TableIsPiecewiseLinearAndClamped) {
  History h;
  h.shape = History::Shape::table;
  h.table = {{0.0, 1.0}, {1.0, 3.0}, {3.0, -1.0}};
  EXPECT_DOUBLE_EQ(h(-5.0), 1.0); // before the first time: first value
  EXPECT_DOUBLE_EQ(h(0.0), 1.0);
  EXPECT_DOUBLE_EQ(h(0.5), 2.0);
  EXPECT_DOUBLE_EQ(h(1.0), 3.0);
  EXPECT_DOUBLE_EQ(h(2.0), 1.0);
  EXPECT_DOUBLE_EQ(h(3.0), -1.0);
  EXPECT_DOUBLE_EQ(h(10.0), -1.0); // after the last time: last value
}

// Histories read from a scene evaluate like the ones built by hand.
TEST_F(SceneTest, HistoriesFromTheSceneEvaluate) {
  const Scene s = load_scene(write(minimal + R"(
[[boundary]]
curve = "a"
type = "pressure"
pressure = { shape = "half_sine", frequency = 10, amplitude = 2e6 }
[[boundary]]
curve = "b"
type = "traction"
tx = { table = [[0, 0], [1, 10]] }
)"));
  EXPECT_NEAR((*s.boundaries[0].pressure)(0.025), 2e6, 1e-6);
  EXPECT_DOUBLE_EQ(s.boundaries[0].pressure->start, 0.0);
  EXPECT_DOUBLE_EQ((*s.boundaries[1].tx)(0.25), 2.5);
}

// ---------------------------------------------------------------------------------------------
// --set overrides.

// A scalar replaces the file's value; TOML numbers keep their type.
TEST_F(SceneTest, OverrideScalar) {
  const Scene s = load_scene(write(minimal), {"run.end_time=0.5", "run.status_interval = 7"});
  EXPECT_DOUBLE_EQ(s.run.end_time, 0.5);
  EXPECT_EQ(s.run.status_interval, 7);
}

// A numeric component indexes an array of tables.
TEST_F(SceneTest, OverrideArrayItem) {
  const Scene s = load_scene(write(minimal + R"(
[[material]]
region = "other"
density = 1000
young = 1e9
poisson = 0.3
)"),
                             {"material.1.density=3000", "material.0.young=5e8"});
  EXPECT_DOUBLE_EQ(s.materials[1].density, 3000.0);
  EXPECT_DOUBLE_EQ(s.materials[0].young, 5e8);
  EXPECT_DOUBLE_EQ(s.materials[0].density, 2650.0);
}

// A key absent from the file is added, creating missing tables on the way.
TEST_F(SceneTest, OverrideNewKeyAndTable) {
  const Scene s =
      load_scene(write(minimal), {"run.dt=1e-7", "gravity.g=[0, -9.81]", "mesh.parameters.L=12"});
  ASSERT_TRUE(s.run.dt);
  EXPECT_DOUBLE_EQ(*s.run.dt, 1e-7);
  ASSERT_TRUE(s.gravity);
  EXPECT_DOUBLE_EQ(s.gravity->g[1], -9.81);
  EXPECT_DOUBLE_EQ(s.mesh.parameters.at("L"), 12.0);
}

// A value that is not TOML is a plain string; a quoted one is the TOML string.
TEST_F(SceneTest, OverrideStringValue) {
  const Scene s = load_scene(write(minimal),
                             {"run.precision=float", "run.name=\"quoted name\"", "run.device=cpu"});
  EXPECT_EQ(s.run.precision, Precision::single);
  EXPECT_EQ(s.run.name, "quoted name");
  EXPECT_EQ(s.run.device, "cpu");
  EXPECT_EQ(s.output.dir, fs::path("results/quoted name"));
}

// An inline table value replaces a whole history.
TEST_F(SceneTest, OverrideInlineTable) {
  const Scene s = load_scene(
      write(minimal + "[[boundary]]\ncurve = \"c\"\ntype = \"pressure\"\npressure = 1.0\n"),
      {"boundary.0.pressure={ shape = \"ramp\", value = 5.0, duration = 1.0 }"});
  EXPECT_EQ(s.boundaries[0].pressure->shape, History::Shape::ramp);
  EXPECT_DOUBLE_EQ((*s.boundaries[0].pressure)(0.5), 2.5);
}

// Overridden values are validated like the file's own, under the scene file's name.
TEST_F(SceneTest, OverrideIsValidated) {
  const fs::path file = write(minimal);
  const std::string msg = error_of(file, {"material.0.poisson=0.7"});
  EXPECT_NE(
      msg.find(file.string() + ": material.0.poisson: expected a number in (-1, 0.5), got 0.7"),
      std::string::npos)
      << msg;
}

// Malformed overrides name "--set" and the key.
TEST_F(SceneTest, MalformedOverrides) {
  const fs::path file = write(minimal);
  struct Case {
    std::string set, expect;
  };
  for (const Case& c : {
           Case{"material.3.density=1", "--set: material.3.density: index 3 is past the end"},
           Case{"run.end_time", "--set: run.end_time: expected KEY=VALUE"},
           Case{"=5", "--set: =5: expected KEY=VALUE with a non-empty KEY"},
           Case{"run..name=x", "--set: run..name: empty component"},
           Case{"run.name.first=x", "--set: run.name.first: run.name is a string"},
           Case{"material.first.density=1", "--set: material.first.density: material is an array"},
       }) {
    const std::string msg = error_of(file, {c.set});
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.set << " -> " << msg;
  }
}

// --unset removes a key (back to its default) or an array item (the later ones move up), after
// the --set edits: the same scene without a material, a section or a joint set.
TEST_F(SceneTest, UnsetRemovesAKeyOrAnArrayItem) {
  const fs::path file = write(minimal + R"(
[[material]]
region = "other"
density = 1000
young = 1e9
poisson = 0.3
[gravity]
g = [0.0, -9.81]
)");
  const Scene s = load_scene(file, {"material.1.density=3000"}, {"material.0", "gravity"});
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].region, "other");
  EXPECT_DOUBLE_EQ(s.materials[0].density, 3000.0);
  EXPECT_FALSE(s.gravity);
  const Scene d = load_scene(file, {"run.status_interval=7"}, {"run.status_interval"});
  EXPECT_EQ(d.run.status_interval, Scene{}.run.status_interval); // the --set, then the --unset
}

// A key that is not there names "--unset" and says what is missing.
TEST_F(SceneTest, MalformedUnsets) {
  const fs::path file = write(minimal);
  struct Case {
    std::string key, expect;
  };
  for (const Case& c : {
           Case{"material.3", "--unset: material.3: index 3 is past the end of material (1 item)"},
           Case{"run.nokey", "--unset: run.nokey: the scene has no \"nokey\" to remove"},
           Case{"nosection.key", "--unset: nosection.key: the scene has no \"nosection\""},
           Case{"run.name.first", "--unset: run.name.first: run.name is a string"},
           Case{"material.first", "--unset: material.first: material is an array"},
           Case{"", "--unset: : expected a non-empty KEY"},
       }) {
    std::string msg;
    try {
      load_scene(file, {}, {c.key});
    } catch (const InputError& e) {
      msg = e.what();
    }
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.key << " -> " << msg;
  }
}

// ---------------------------------------------------------------------------------------------
// Malformed scenes: each is an InputError "FILE: KEY: WHAT".

struct BadScene {
  std::string name;   // what is wrong (the test's name)
  std::string from;   // text of `minimal` to replace ("" = nothing)
  std::string to;     // its replacement
  std::string append; // text added at the end
  std::string key;    // the dotted key the message must name
  std::string what;   // a part of the explanation
};

class BadSceneTest : public SceneTest, public ::testing::WithParamInterface<BadScene> {};

TEST_P(BadSceneTest, NamesFileAndKey) {
  const BadScene& c = GetParam();
  std::string text = c.from.empty() ? minimal : edit(minimal, c.from, c.to);
  const fs::path file = write(text + c.append);
  const std::string msg = error_of(file);
  EXPECT_NE(msg.find(file.string() + ": " + c.key + ": "), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.what), std::string::npos) << msg;
}

const std::string pressure_boundary = "\n[[boundary]]\ncurve = \"p\"\ntype = \"pressure\"\n";
const std::string joint_set = "\n[[joint_set]]\nregion = \"rock\"\nkn = 1e9\nks = 1e9\n";
const std::string generated_set = joint_set + "angle = 30\nspacing = 0.5\n";
const std::string hole = "\n[[borehole]]\ncurve = \"h\"\ncenter = [0, 0]\nradius = 0.05\n";

INSTANTIATE_TEST_SUITE_P(
    Scene, BadSceneTest,
    ::testing::Values(
        BadScene{"UnknownTopLevelKey", "", "", "[outputs]\ndir = \"x\"\n", "outputs",
                 "unknown key (expected one of: run, mesh,"},
        BadScene{"UnknownMaterialKey", "young = 20.0e9", "youngs = 20.0e9", "", "material.0.youngs",
                 "unknown key"},
        BadScene{"UnknownWaveKey", "", "",
                 "[[boundary]]\ncurve = \"l\"\ntype = \"viscous\"\nwave = { shape = \"half_sine\", "
                 "frequency = 1, amplitude = 1, phase = 0 }\n",
                 "boundary.0.wave.phase", "unknown key"},
        BadScene{"WrongTypeString", "end_time = 0.01", "end_time = \"soon\"", "", "run.end_time",
                 "expected a number > 0, got a string (\"soon\")"},
        BadScene{"WrongTypeNumberForString", "name = \"mini\"", "name = 5", "", "run.name",
                 "expected a string, got an integer"},
        BadScene{"MissingRequiredKey", "young = 20.0e9", "", "", "material.0.young",
                 "required key is missing"},
        BadScene{"MissingRunName", "name = \"mini\"", "", "", "run.name",
                 "required key is missing"},
        BadScene{"MissingMeshTable", "[mesh]\nfile = \"bar.geo\"", "", "", "mesh",
                 "required key is missing"},
        BadScene{"MaterialNotArray", "[[material]]", "[material]", "", "material",
                 "expected an array of tables"},
        BadScene{"NegativeDensity", "density = 2650", "density = -2650", "", "material.0.density",
                 "expected a number > 0, got -2650"},
        BadScene{"PoissonOutOfRange", "poisson = 0.25", "poisson = 0.7", "", "material.0.poisson",
                 "expected a number in (-1, 0.5), got 0.7"},
        BadScene{"NotFinite", "end_time = 0.01", "end_time = inf", "", "run.end_time",
                 "expected a finite number"},
        BadScene{"NegativeCheckpointInterval", "", "", "[output]\ncheckpoint_interval = -0.1\n",
                 "output.checkpoint_interval", "expected a number"},
        BadScene{"CheckpointEveryNotANumber", "", "", "[output]\ncheckpoint_every_s = \"1 h\"\n",
                 "output.checkpoint_every_s", "expected a number"},
        BadScene{"BadEnumString", "end_time = 0.01", "end_time = 0.01\nprecision = \"single\"", "",
                 "run.precision", "expected one of \"float\", \"double\", got \"single\""},
        BadScene{"UnknownStableStep", "end_time = 0.01",
                 "end_time = 0.01\nstable_step = \"lanczos\"", "", "run.stable_step",
                 "expected one of \"gershgorin\", \"eigenvalue\", got \"lanczos\""},
        BadScene{"DtSafetyAboveOne", "end_time = 0.01", "end_time = 0.01\ndt_safety = 1.5", "",
                 "run.dt_safety", "in (0, 1]"},
        BadScene{"DtNotAutoOrNumber", "end_time = 0.01", "end_time = 0.01\ndt = \"fast\"", "",
                 "run.dt", "expected \"auto\" or a number > 0, got a string (\"fast\")"},
        BadScene{"NegativeDt", "end_time = 0.01", "end_time = 0.01\ndt = -1e-6", "", "run.dt",
                 "expected \"auto\" or a number > 0, got -1e-06"},
        BadScene{"StatusIntervalZero", "end_time = 0.01", "end_time = 0.01\nstatus_interval = 0",
                 "", "run.status_interval", "expected an integer >= 1, got 0"},
        BadScene{"MeshSizeZero", "file = \"bar.geo\"", "file = \"bar.geo\"\nsize = 0", "",
                 "mesh.size", "expected a number > 0"},
        BadScene{"MeshParameterNotNumber", "file = \"bar.geo\"",
                 "file = \"bar.geo\"\nparameters = { L = \"long\" }", "", "mesh.parameters.L",
                 "expected a number"},
        BadScene{"NegativeDamping", "poisson = 0.25", "poisson = 0.25\ndamping = -0.1", "",
                 "material.0.damping", "expected a number >= 0"},
        BadScene{"DampingAndViscosity", "poisson = 0.25",
                 "poisson = 0.25\ndamping = 0.1\nviscosity = 1e5", "", "material.0.viscosity",
                 "give damping (xi, relative to each element) or viscosity (Pa s), not both"},
        BadScene{"NegativeViscosity", "poisson = 0.25", "poisson = 0.25\nviscosity = -1", "",
                 "material.0.viscosity", "expected a number >= 0"},
        BadScene{"CohesiveNeedsGI", "poisson = 0.25",
                 "poisson = 0.25\nfracture = \"cohesive\"\ntensile_strength = 1e6\ncohesion = "
                 "1e6\nGII = 10",
                 "", "material.0.GI", "required key is missing"},
        BadScene{"CohesiveZeroGII", "poisson = 0.25",
                 "poisson = 0.25\nfracture = \"cohesive\"\ntensile_strength = 1e6\ncohesion = "
                 "1e6\nGI = 10\nGII = 0",
                 "", "material.0.GII", "expected a number > 0, got 0"},
        BadScene{"LinearKeyOnCohesiveMaterial", "poisson = 0.25",
                 "poisson = 0.25\nfracture = \"cohesive\"\nkn = 1e9", "", "material.0.kn",
                 "only used with fracture = \"linear\""},
        BadScene{"JointKeyWithoutFracture", "poisson = 0.25", "poisson = 0.25\ncohesion = 1e6", "",
                 "material.0.cohesion", "only used with fracture = \"cohesive\" or \"linear\""},
        BadScene{"JointMissingKn", "", "", "[[joint]]\ncurve = \"j\"\nks = 1e9\n", "joint.0.kn",
                 "required key is missing"},
        BadScene{"JointFrictionAngle90", "", "",
                 "[[joint]]\ncurve = \"j\"\nkn = 1e9\nks = 1e9\nfriction_angle = 90\n",
                 "joint.0.friction_angle", "expected a number in [0, 90), got 90"},
        BadScene{"JointNegativeStrength", "", "",
                 "[[joint]]\ncurve = \"j\"\nkn = 1e9\nks = 1e9\ntensile_strength = -1\n",
                 "joint.0.tensile_strength", "expected a number >= 0"},
        BadScene{"MaxClosureOnCohesiveMaterial", "poisson = 0.25",
                 "poisson = 0.25\nfracture = \"cohesive\"\nmax_closure = 1e-3", "",
                 "material.0.max_closure", "only used with fracture = \"linear\""},
        BadScene{"JointNegativeMaxClosure", "", "",
                 "[[joint]]\ncurve = \"j\"\nkn = 1e9\nks = 1e9\nmax_closure = -1e-3\n",
                 "joint.0.max_closure", "expected a number >= 0"},
        BadScene{"JointClosureStrainOfOne", "", "",
                 "[[joint]]\ncurve = \"j\"\nkn = 1e9\nks = 1e9\nmax_closure_strain = 1\n",
                 "joint.0.max_closure_strain", "expected a number in [0, 1)"},
        BadScene{"JointBothMaxClosures", "", "",
                 "[[joint]]\ncurve = \"j\"\nkn = 1e9\nks = 1e9\nmax_closure = 1e-4\n"
                 "max_closure_strain = 1e-4\n",
                 "joint.0.max_closure_strain", "expected one of max_closure (m) and"},
        BadScene{"JointBadState", "", "",
                 "[[joint]]\ncurve = \"j\"\nkn = 1e9\nks = 1e9\nstate = \"broken\"\n",
                 "joint.0.state", "expected one of \"intact\", \"failed\""},
        BadScene{"TableTimesNotIncreasing", "", "",
                 pressure_boundary + "pressure = { table = [[0, 0], [2e-3, 1], [1e-3, 2]] }\n",
                 "boundary.0.pressure.table.2", "times must be strictly increasing"},
        BadScene{"HistoryFrequencyZero", "", "",
                 pressure_boundary +
                     "pressure = { shape = \"half_sine\", frequency = 0, amplitude = 1 }\n",
                 "boundary.0.pressure.frequency", "expected a number > 0, got 0"},
        BadScene{"RampNegativeDuration", "", "",
                 pressure_boundary + "pressure = { shape = \"ramp\", value = 1, duration = -1 }\n",
                 "boundary.0.pressure.duration", "expected a number >= 0"},
        BadScene{"HistoryBadShape", "", "",
                 pressure_boundary +
                     "pressure = { shape = \"sine\", frequency = 1, amplitude = 1 }\n",
                 "boundary.0.pressure.shape", "expected one of \"half_sine\", \"ramp\""},
        BadScene{"BadFixValue", "", "",
                 "[[boundary]]\ncurve = \"b\"\ntype = \"fixed\"\nfix = \"z\"\n", "boundary.0.fix",
                 "expected one of \"x\", \"y\", \"xy\", got \"z\""},
        BadScene{"BadBoundaryType", "", "", "[[boundary]]\ncurve = \"b\"\ntype = \"free\"\n",
                 "boundary.0.type", "expected one of \"fixed\""},
        BadScene{"MissingBoundaryCurve", "", "", "[[boundary]]\ntype = \"fixed\"\n",
                 "boundary.0.curve", "required key is missing"},
        BadScene{"WaveOnNonViscousBoundary", "", "",
                 "[[boundary]]\ncurve = \"b\"\ntype = \"fixed\"\nwave = { kind = \"P\", shape = "
                 "\"half_sine\", frequency = 1, amplitude = 1 }\n",
                 "boundary.0.wave", "only allowed for type = \"viscous\""},
        BadScene{"FixOnVelocityBoundary", "", "",
                 "[[boundary]]\ncurve = \"b\"\ntype = \"velocity\"\nvx = 1\nfix = \"x\"\n",
                 "boundary.0.fix", "only allowed for type = \"fixed\""},
        BadScene{"VelocityBoundaryWithoutVelocity", "", "",
                 "[[boundary]]\ncurve = \"b\"\ntype = \"velocity\"\n", "boundary.0.vx",
                 "required key is missing"},
        BadScene{"MissingPressure", "", "", pressure_boundary, "boundary.0.pressure",
                 "required key is missing"},
        BadScene{
            "BadWaveKind", "", "",
            "[[boundary]]\ncurve = \"l\"\ntype = \"viscous\"\n[[boundary]]\ncurve = \"r\"\ntype = "
            "\"viscous\"\n[[boundary]]\ncurve = \"q\"\ntype = \"viscous\"\nwave = { kind = \"SH\", "
            "shape = \"half_sine\", frequency = 1, amplitude = 1 }\n",
            "boundary.2.wave.kind", "expected one of \"P\", \"S\""},
        BadScene{
            "WaveFrequencyNegative", "", "",
            "[[boundary]]\ncurve = \"l\"\ntype = \"viscous\"\n[[boundary]]\ncurve = \"r\"\ntype = "
            "\"viscous\"\n[[boundary]]\ncurve = \"q\"\ntype = \"viscous\"\nwave = { kind = \"P\", "
            "shape = \"half_sine\", frequency = -5, amplitude = 1 }\n",
            "boundary.2.wave.frequency", "expected a number > 0, got -5"},
        BadScene{
            "PeakPressureAndExplosive", "", "",
            hole +
                "peak_pressure = 1e8\nexplosive = { density = 1000, detonation_velocity = 4000 }\n",
            "borehole.0.peak_pressure", "not both"},
        BadScene{"NoPeakPressureNorExplosive", "", "", hole, "borehole.0.peak_pressure",
                 "required key is missing"},
        BadScene{"BoreholeRadiusZero", "", "",
                 "[[borehole]]\ncurve = \"h\"\ncenter = [0, 0]\nradius = 0\npeak_pressure = 1e8\n",
                 "borehole.0.radius", "expected a number > 0"},
        BadScene{"BoreholeGammaOne", "", "", hole + "peak_pressure = 1e8\ngamma = 1.0\n",
                 "borehole.0.gamma", "expected a number > 1, got 1.0"},
        BadScene{"GasInCracksWithoutGas", "", "",
                 hole + "peak_pressure = 1e8\ngas = false\ngas_in_cracks = false\n",
                 "borehole.0.gas_in_cracks", "only used with gas = true"},
        BadScene{"GasInHoleWithApproxArea", "", "",
                 hole + "peak_pressure = 1e8\ngas_in_cracks = false\nchamber_area = \"approx\"\n",
                 "borehole.0.chamber_area", "expected \"exact\" with gas_in_cracks = false"},
        BadScene{"ExplosiveGammaBelowOne", "", "",
                 hole + "explosive = { density = 1000, detonation_velocity = 4000, gamma = 0.5 }\n",
                 "borehole.0.explosive.gamma", "expected a number > 1"},
        BadScene{"ChargeWiderThanHole", "", "",
                 hole + "explosive = { density = 1000, detonation_velocity = 4000, charge_diameter "
                        "= 0.2 }\n",
                 "borehole.0.explosive.charge_diameter", "in (0, 0.1]"},
        BadScene{"BadChamberArea", "", "", hole + "peak_pressure = 1e8\nchamber_area = \"rough\"\n",
                 "borehole.0.chamber_area", "expected one of \"exact\", \"approx\""},
        BadScene{
            "BoreholeCenterNotPair", "", "",
            "[[borehole]]\ncurve = \"h\"\ncenter = [0, 0, 0]\nradius = 0.05\npeak_pressure = 1e8\n",
            "borehole.0.center", "expected an array of 2 numbers"},
        BadScene{"DuplicateMonitorNames", "", "",
                 "[[monitor]]\nname = \"A\"\npoint = [0, 0]\n[[monitor]]\nname = \"A\"\npoint = "
                 "[1, 0]\n",
                 "monitor.1.name", "\"A\" is already used by monitor.0.name"},
        BadScene{"MonitorPointElementNotNumber", "", "",
                 "[[monitor]]\nname = \"A\"\npoint = [0, \"x\"]\n", "monitor.0.point.1",
                 "expected a number"},
        BadScene{"NegativeOutputInterval", "", "", "[output]\nframe_interval = -1\n",
                 "output.frame_interval", "expected a number >= 0"},
        BadScene{"InitialStressKeyOfOtherType", "", "",
                 "[initial_stress]\ntype = \"uniform\"\nk0 = 0.5\n", "initial_stress.k0",
                 "only allowed for type = \"geostatic\""},
        BadScene{"GasNotBoolean", "", "", hole + "peak_pressure = 1e8\ngas = \"yes\"\n",
                 "borehole.0.gas", "expected a boolean"},
        BadScene{"JointSetWithoutTraces", "", "", joint_set, "joint_set.0.angle",
                 "required key is missing (give angle and spacing"},
        BadScene{"JointSetTwoSources", "", "", generated_set + "segments = [[0, 0, 1, 1]]\n",
                 "joint_set.0.segments",
                 "give one of angle, segments and file, not angle and "
                 "segments"},
        BadScene{"JointSetUnknownKey", "", "", generated_set + "spacings = 1\n",
                 "joint_set.0.spacings", "unknown key"},
        BadScene{"JointSetMissingSpacing", "", "", joint_set + "angle = 30\n",
                 "joint_set.0.spacing", "required key is missing"},
        BadScene{"JointSetSpacingZero", "", "", joint_set + "angle = 30\nspacing = 0\n",
                 "joint_set.0.spacing", "expected a number > 0, got 0"},
        BadScene{"JointSetScatterWithoutDistribution", "", "",
                 generated_set + "angle_scatter = 5\n", "joint_set.0.angle_scatter",
                 "not used with angle_distribution = \"fixed\""},
        BadScene{"JointSetFisherWithoutScatter", "", "",
                 generated_set + "angle_distribution = \"fisher\"\n", "joint_set.0.angle_scatter",
                 "required key is missing"},
        BadScene{"JointSetBadSpacingDistribution", "", "",
                 generated_set + "spacing_distribution = \"normal\"\n",
                 "joint_set.0.spacing_distribution",
                 "expected one of \"fixed\", \"exponential\", \"lognormal\""},
        BadScene{"JointSetSpreadWithExponential", "", "",
                 generated_set + "spacing_distribution = \"exponential\"\nspacing_spread = 1\n",
                 "joint_set.0.spacing_spread",
                 "not used with spacing_distribution = "
                 "\"exponential\""},
        BadScene{"JointSetLognormalTraceWithoutSpread", "", "",
                 generated_set + "trace_length = 2\ntrace_distribution = \"lognormal\"\n"
                                 "persistence = 0.5\n",
                 "joint_set.0.trace_spread", "required key is missing"},
        BadScene{"JointSetTraceLengthWord", "", "", generated_set + "trace_length = \"long\"\n",
                 "joint_set.0.trace_length",
                 "expected \"persistent\" or a number > 0, got a string (\"long\")"},
        BadScene{"JointSetTraceLengthNegative", "", "", generated_set + "trace_length = -2\n",
                 "joint_set.0.trace_length", "expected a number > 0, got -2"},
        BadScene{"JointSetPersistenceOne", "", "",
                 generated_set + "trace_length = 2\npersistence = 1\n", "joint_set.0.persistence",
                 "expected a number in (0, 1), got 1"},
        BadScene{"JointSetFiniteTracesWithoutPersistence", "", "",
                 generated_set + "trace_length = 2\n", "joint_set.0.persistence",
                 "required key is missing"},
        BadScene{"JointSetPersistenceOfPersistentSet", "", "",
                 generated_set + "persistence = 0.5\n", "joint_set.0.persistence",
                 "only used with a finite trace_length"},
        BadScene{"JointSetNegativeSeed", "", "", generated_set + "seed = -1\n", "joint_set.0.seed",
                 "expected an integer >= 0"},
        BadScene{"JointSetOriginNotPair", "", "", generated_set + "origin = [0]\n",
                 "joint_set.0.origin", "expected an array of 2 numbers"},
        BadScene{"JointSetGeneratedKeyWithSegments", "", "",
                 joint_set + "segments = [[0, 0, 1, 1]]\nspacing = 1\n", "joint_set.0.spacing",
                 "only used by a generated set (with angle), this one gives segments"},
        BadScene{"JointSetSegmentOfThree", "", "", joint_set + "segments = [[0, 0, 1]]\n",
                 "joint_set.0.segments.0", "expected [x0, y0, x1, y1], got an array of 3"},
        BadScene{"JointSetSegmentNotNumber", "", "", joint_set + "segments = [[0, 0, 1, \"a\"]]\n",
                 "joint_set.0.segments.0.3", "expected a number"},
        BadScene{"JointSetZeroLengthSegment", "", "", joint_set + "segments = [[1, 2, 1, 2]]\n",
                 "joint_set.0.segments.0", "a joint of zero length"},
        BadScene{"JointSetEmptySegments", "", "", joint_set + "segments = []\n",
                 "joint_set.0.segments", "expected a non-empty array"},
        BadScene{"JointSetFileSetWithoutFile", "", "", generated_set + "file_set = 1\n",
                 "joint_set.0.file_set", "only used with file"},
        BadScene{"JointSetMissingFile", "", "", joint_set + "file = \"nowhere.csv\"\n",
                 "joint_set.0.file", "cannot read the joint file"},
        BadScene{"JointSetNegativeMinLength", "", "", generated_set + "min_length = -1\n",
                 "joint_set.0.min_length", "expected a number >= 0"},
        BadScene{"JointSetNegativeMergeTolerance", "", "", generated_set + "merge_tolerance = -1\n",
                 "joint_set.0.merge_tolerance", "expected a number >= 0"},
        BadScene{"JointSetSteepMinCrossingAngle", "", "",
                 generated_set + "min_crossing_angle = 60\n", "joint_set.0.min_crossing_angle",
                 "expected a number in [0, 45], got 60"},
        BadScene{"JointSetCohesiveKeyOnLinear", "", "", generated_set + "GI = 10\n",
                 "joint_set.0.GI", "only used with model = \"cohesive\""},
        BadScene{"JointSetMissingKs", "", "",
                 "[[joint_set]]\nregion = \"rock\"\nangle = 0\nspacing = 1\nkn = 1e9\n",
                 "joint_set.0.ks", "required key is missing"},
        BadScene{"JointSetMissingRegion", "", "", "[[joint_set]]\nangle = 0\nspacing = 1\n",
                 "joint_set.0.region", "required key is missing"}),
    [](const ::testing::TestParamInfo<BadScene>& info) { return info.param.name; });

// The integer-typed run.status_interval refuses a float (it counts steps).
TEST_F(SceneTest, StatusIntervalMustBeAnInteger) {
  const fs::path file =
      write(edit(minimal, "end_time = 0.01", "end_time = 0.01\nstatus_interval = 50.0"));
  const std::string msg = error_of(file);
  EXPECT_NE(msg.find(file.string() +
                     ": run.status_interval: expected an integer >= 1, got a float (50.0)"),
            std::string::npos)
      << msg;
}

// A TOML syntax error gives the file, line and column and toml++'s description.
TEST_F(SceneTest, TomlSyntaxError) {
  const fs::path file = write("[run]\nname = \"x\"\nend_time = = 3\n");
  const std::string msg = error_of(file);
  EXPECT_EQ(msg.rfind(file.string() + ": line 3, column ", 0), 0u) << msg;
}

// A missing scene file, and a folder given as the scene, cannot be read.
TEST_F(SceneTest, MissingSceneFile) {
  const fs::path file = dir / "nowhere.toml";
  EXPECT_EQ(error_of(file), file.string() + ": cannot read the scene file");
  EXPECT_EQ(error_of(dir), dir.string() + ": cannot read the scene file");
}

// A scene needs at least one [[material]].
TEST_F(SceneTest, NoMaterial) {
  const fs::path file = write(minimal.substr(0, minimal.find("[[material]]")));
  const std::string msg = error_of(file);
  EXPECT_NE(msg.find(file.string() + ": material: required key is missing"), std::string::npos)
      << msg;
}

// Names that must be unique: material regions.
TEST_F(SceneTest, DuplicateMaterialRegion) {
  const fs::path file = write(minimal + minimal.substr(minimal.find("[[material]]")));
  const std::string msg = error_of(file);
  EXPECT_NE(msg.find(file.string() +
                     ": material.1.region: \"rock\" is already used by material.0.region"),
            std::string::npos)
      << msg;
}

// ---------------------------------------------------------------------------------------------
// [[joint_set]]: a generated set's keys read back; explicit segments; a DFN file and its rows.

TEST_F(SceneTest, JointSetsReadBack) {
  std::ofstream(dir / "dfn.csv") << "x0,y0,x1,y1,set\n0,0,1,1,1\n 2 , 3 , 4 , 5 , 2\n\n"
                                    "-1.5,0.25,1e-3,7,2\n";
  const fs::path file = write(minimal + R"(
[[joint_set]]
region = "rock"
angle = 30
angle_distribution = "fisher"
angle_scatter = 5.0
spacing = 0.5
spacing_distribution = "lognormal"
spacing_spread = 0.2
origin = [1.0, 2.0]
trace_length = 2.0
trace_distribution = "exponential"
persistence = 0.6
seed = 7
min_length = 0.05
merge_tolerance = 1e-3
kn = 5e9
ks = 2e9
max_closure = 1e-4
state = "failed"

[[joint_set]]
region = "rock"
segments = [[0, 0, 1, 0], [0.5, -1, 0.5, 1]]
model = "cohesive"
tensile_strength = 1e6
cohesion = 2e6
GI = 10
GII = 50

[[joint_set]]
region = "rock"
file = "dfn.csv"
file_set = 2
kn = 1e9
ks = 1e9

[[joint_set]]
region = "rock"
angle = 0
spacing = 1
trace_length = "persistent"
kn = 1e9
ks = 1e9
)");
  const Scene s = load_scene(file);
  ASSERT_EQ(s.joint_sets.size(), 4u);
  const JointSet& g = s.joint_sets[0];
  EXPECT_TRUE(g.generated);
  EXPECT_EQ(g.region, "rock");
  EXPECT_EQ(g.angle, 30.0);
  EXPECT_EQ(g.angle_distribution, Scatter::fisher);
  EXPECT_EQ(g.angle_scatter, 5.0);
  EXPECT_EQ(g.spacing, 0.5);
  EXPECT_EQ(g.spacing_distribution, Scatter::lognormal);
  EXPECT_EQ(g.spacing_spread, 0.2);
  ASSERT_TRUE(g.origin);
  EXPECT_EQ(*g.origin, (std::array<double, 2>{1.0, 2.0}));
  ASSERT_TRUE(g.trace_length);
  EXPECT_EQ(*g.trace_length, 2.0);
  EXPECT_EQ(g.trace_distribution, Scatter::exponential);
  EXPECT_EQ(g.persistence, 0.6);
  EXPECT_EQ(g.seed, 7u);
  EXPECT_EQ(g.min_length, 0.05);
  EXPECT_EQ(g.merge_tolerance, 1e-3);
  EXPECT_EQ(g.params.model, FractureModel::linear);
  EXPECT_EQ(g.params.kn, 5e9);
  EXPECT_EQ(g.params.max_closure, 1e-4);
  EXPECT_TRUE(g.failed);

  const JointSet& e = s.joint_sets[1];
  EXPECT_FALSE(e.generated);
  ASSERT_EQ(e.segments.size(), 2u);
  EXPECT_EQ(e.segments[1].a, (std::array<double, 2>{0.5, -1.0}));
  EXPECT_EQ(e.segments[1].b, (std::array<double, 2>{0.5, 1.0}));
  EXPECT_EQ(e.params.model, FractureModel::cohesive);
  EXPECT_EQ(e.params.GII, 50.0);

  const JointSet& f = s.joint_sets[2];
  ASSERT_EQ(f.segments.size(), 2u); // the rows of set 2 only, spaces and blank lines allowed
  EXPECT_EQ(f.segments[0].a, (std::array<double, 2>{2.0, 3.0}));
  EXPECT_EQ(f.segments[1].a, (std::array<double, 2>{-1.5, 0.25}));
  EXPECT_EQ(f.segments[1].b, (std::array<double, 2>{1e-3, 7.0}));

  EXPECT_FALSE(s.joint_sets[3].trace_length); // persistent, the default spelt out
  EXPECT_EQ(s.joint_sets[3].seed, 0u);
}

// A DFN file's mistakes name the key, the file and the line.
TEST_F(SceneTest, BadDfnFiles) {
  const std::string set = "\n[[joint_set]]\nregion = \"rock\"\nkn = 1e9\nks = 1e9\nfile = "
                          "\"dfn.csv\"\n";
  const struct {
    std::string csv, extra, what;
  } cases[] = {
      {"x0,y0,x1,y1,id\n0,0,1,1,1\n", "",
       "line 1: expected the header x0,y0,x1,y1,set (or x0,y0,x1,y1), got \"x0,y0,x1,y1,id\""},
      {"x0,y0,x1,y1\n0,0,1,1\n0,0,x,1\n", "", "line 3: x1: expected a finite number, got \"x\""},
      {"x0,y0,x1,y1\n0,0,1\n", "", "line 2: expected 4 comma-separated values, got 3"},
      {"x0,y0,x1,y1\n0,0,0,0\n", "", "line 2: a joint of zero length"},
      {"x0,y0,x1,y1\n0,0,1,1\n", "file_set = 1\n",
       "file_set is given, but the file has no "
       "set column"},
      {"x0,y0,x1,y1,set\n0,0,1,1,1\n", "file_set = \"b\"\n", "no row has set = b"},
      {"x0,y0,x1,y1,set\n", "", "no joints after the header"},
      {"", "", "no header, the file is empty"},
  };
  for (const auto& c : cases) {
    std::ofstream(dir / "dfn.csv") << c.csv;
    const fs::path file = write(minimal + set + c.extra);
    const std::string msg = error_of(file);
    EXPECT_NE(msg.find(file.string() + ": joint_set.0.file"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.what), std::string::npos) << msg;
  }
}
