// Fractures by origin (issue 13 item 2): in a cohesive fracture region (the intact rock, SPEC
// 3.2) crossed by one [[joint_set]] joint of the linear law (SPEC 3.1) at y = 0.5, a unit
// square held at its base is pulled at its top. A weak joint under the tensile wave of
// rho Cp v = 0.8 MPa fails in tension along its whole length, and one weak in cohesion under the
// shear wave of rho Cs v = 0.46 MPa fails in shear, while the rock (20 MPa in tension) stays
// whole: every break is a failure of the old joint, in that mode. A strong joint in weak rock
// (0.2 MPa, GI = 1 J/m^2, so it softens within 13 um of opening) leaves the breaks to the rock:
// new cracks only. The histories, summary.json and the
// joint frames say which.
#include "scene.hpp"
#include "solver.hpp"
#include "test_support.hpp"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>

using namespace fdemcl;

namespace {

struct Case {
  std::string name;
  std::string load;                // the top's velocity: vx or vy
  double rock_ft, rock_c, rock_gi; // cohesive rock strengths (Pa), mode I energy (J/m^2)
  std::string joint_ft, joint_c;   // the joint's (Pa or inf)
};

std::string scene_text(const Case& c) {
  return fmt::format(R"(
[run]
name = "{0}"
end_time = 1.0e-3
precision = "double"

[mesh]
file = "{1}/tests/data/square.geo"
size = 0.1

[[material]]
region = "rock"
density = 2650.0
young = 20.0e9
poisson = 0.25
fracture = "cohesive"
tensile_strength = {2}
cohesion = {3}
friction_angle = 30.0
GI = {7}
GII = {8}

[[joint_set]]
region = "rock"
segments = [[0.0, 0.5, 1.0, 0.5]]
kn = 1.0e11
ks = 1.0e11
tensile_strength = {4}
cohesion = {5}
friction_angle = 30.0

[[boundary]]
curve = "bottom"
type = "fixed"

[[boundary]]
curve = "top"
type = "velocity"
{6} = {{ shape = "ramp", value = 0.1, duration = 1.0e-4 }}

[output]
history_interval = 1.0e-5
frame_interval = 1.0e-3
)",
                     c.name, FDEMCL_SOURCE_DIR, c.rock_ft, c.rock_c, c.joint_ft, c.joint_c, c.load,
                     c.rock_gi, 5 * c.rock_gi);
}

struct Outcome {
  std::map<std::string, double> last; // each fracture series at the end
  Json fractures;                     // summary.json's
  int set_elements = 0;               // joint elements of the set
  std::filesystem::path out;
};

Outcome run_case(const Case& c) {
  const Scene scene = load_scene(fdemcl::testing::write_scene(c.name, scene_text(c)));
  Outcome o;
  o.out = fdemcl::testing::test_folder(c.name + "_out");
  const RunResult r = fdemcl::testing::run_quietly(scene, o.out);
  EXPECT_TRUE(r.completed) << r.message;
  const auto h = fdemcl::testing::read_histories_csv(o.out / "histories.csv");
  for (const char* origin : {"", "rock_", "joint_"})
    for (const char* q : {"total", "tensile", "shear", "length"}) {
      const std::string name = fmt::format("fracture_{}{}", origin, q);
      EXPECT_TRUE(h.count(name)) << name;
      if (h.count(name)) o.last[name] = h.at(name).back();
    }
  o.fractures = r.summary.at("fractures");
  o.set_elements = r.summary.at("joint_sets").at(0).at("elements").get<int>();
  std::printf("%s: %s\n", c.name.c_str(), o.fractures.dump().c_str());
  return o;
}

// The counts by origin add up to the totals, in the histories and in summary.json alike.
void expect_consistent(const Outcome& o) {
  for (const char* q : {"total", "tensile", "shear"}) {
    EXPECT_EQ(o.last.at(fmt::format("fracture_rock_{}", q)) +
                  o.last.at(fmt::format("fracture_joint_{}", q)),
              o.last.at(fmt::format("fracture_{}", q)))
        << q;
    EXPECT_EQ(o.fractures.at("rock").at(q).get<double>(),
              o.last.at(fmt::format("fracture_rock_{}", q)));
    EXPECT_EQ(o.fractures.at("joint").at(q).get<double>(),
              o.last.at(fmt::format("fracture_joint_{}", q)));
  }
  EXPECT_NEAR(o.last.at("fracture_rock_length") + o.last.at("fracture_joint_length"),
              o.last.at("fracture_length"), 1e-12);
}

// The last joints frame's cell array `name`.
std::vector<int> last_joint_frame(const std::filesystem::path& out, const char* name) {
  std::filesystem::path last;
  for (const auto& e : std::filesystem::directory_iterator(out / "frames"))
    if (e.path().filename().string().starts_with("joints_") && e.path() > last) last = e.path();
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  reader->SetFileName(last.c_str());
  reader->Update();
  vtkDataArray* a = reader->GetOutput()->GetCellData()->GetArray(name);
  std::vector<int> v;
  if (!a) return v;
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
    v.push_back(static_cast<int>(a->GetComponent(i, 0)));
  return v;
}

} // namespace

TEST(FractureOrigin, WeakJointFailsInTensionAndOnlyTheJointIsCounted) {
  const Outcome o = run_case({"joint_tension", "vy", 2e7, 4e7, 100.0, "1.0e5", "1.0e7"});
  expect_consistent(o);
  ASSERT_GT(o.set_elements, 5);
  EXPECT_EQ(o.last.at("fracture_joint_tensile"), o.set_elements);
  EXPECT_EQ(o.last.at("fracture_joint_shear"), 0);
  EXPECT_EQ(o.last.at("fracture_rock_total"), 0);
  EXPECT_NEAR(o.last.at("fracture_joint_length"), 1.0, 1e-9); // the whole joint
  // frames: the set's joints are old joints of set 0 that failed, the rock's are intact
  const auto origin = last_joint_frame(o.out, "origin");
  const auto set = last_joint_frame(o.out, "joint_set");
  const auto fracture = last_joint_frame(o.out, "fracture");
  ASSERT_FALSE(origin.empty());
  ASSERT_EQ(set.size(), origin.size());
  ASSERT_EQ(fracture.size(), origin.size());
  int of_set = 0;
  for (std::size_t j = 0; j < origin.size(); ++j) {
    if (set[j] == 0) {
      ++of_set;
      EXPECT_EQ(origin[j], 1) << j;
      EXPECT_EQ(fracture[j], 2) << j;
    } else {
      EXPECT_EQ(set[j], -1) << j;
      EXPECT_EQ(origin[j], 0) << j;
      EXPECT_EQ(fracture[j], 0) << j;
    }
  }
  EXPECT_EQ(of_set, o.set_elements);
}

TEST(FractureOrigin, JointWeakInCohesionFailsInShear) {
  const Outcome o = run_case({"joint_shear", "vx", 2e7, 4e7, 100.0, "1.0e7", "1.0e5"});
  expect_consistent(o);
  EXPECT_EQ(o.last.at("fracture_joint_shear"), o.set_elements);
  EXPECT_EQ(o.last.at("fracture_joint_tensile"), 0);
  EXPECT_EQ(o.last.at("fracture_rock_total"), 0);
}

TEST(FractureOrigin, StrongJointInWeakRockLeavesNewCracksOnly) {
  const Outcome o = run_case({"rock_cracks", "vy", 2e5, 1e6, 1.0, "inf", "inf"});
  expect_consistent(o);
  EXPECT_GT(o.last.at("fracture_rock_tensile"), 0);
  EXPECT_EQ(o.last.at("fracture_joint_total"), 0);
  EXPECT_EQ(o.last.at("fracture_joint_length"), 0);
  EXPECT_GT(o.last.at("fracture_rock_length"), 0);
  EXPECT_EQ(o.last.at("fracture_rock_total"), o.last.at("fracture_total"));
}
