// `fdemcl bench` (host/bench.hpp): the byte accounting of the step kernels against the sums of
// their arguments written out here by hand from kernels/*.cl, the size and step rules, and a
// tiny bench (one kind, one precision, 1e3 triangles, a few steps) on the CPU device that must
// produce finite, positive figures and a readable JSON file.
#include "bench.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace {

using namespace fdemcl;

double kernel_bytes(const std::vector<KernelTraffic>& t, const std::string& name) {
  for (const auto& k : t)
    if (k.kernel == name) return k.bytes;
  return -1;
}

long per_item(const std::vector<TrafficTerm>& terms, const std::string& kernel,
              const std::string& per) {
  for (const auto& t : terms)
    if (t.kernel == kernel && t.per == per) return t.bytes;
  return -1;
}

TEST(BenchTraffic, TriangleKernelDouble) {
  // int4 nodes + REAL4 F0inv + REAL area + REAL2 lame + 3 REAL2 u read, 3 REAL2 slots written
  const long expected = 16 + 8 * (4 + 1 + 2 + 6) + 8 * 6;
  EXPECT_EQ(expected, 168);
  EXPECT_EQ(per_item(traffic_per_item(8, 8), "compute_triangle_forces", "triangle"), expected);
  StepCounts one;
  one.triangles = 1;
  EXPECT_DOUBLE_EQ(kernel_bytes(step_traffic(one, 8, 8), "compute_triangle_forces"), 168.0);
  StepCounts many;
  many.triangles = 1000;
  EXPECT_DOUBLE_EQ(kernel_bytes(step_traffic(many, 8, 8), "compute_triangle_forces"), 168000.0);
}

TEST(BenchTraffic, TriangleKernelFloat) {
  EXPECT_EQ(per_item(traffic_per_item(4, 4), "compute_triangle_forces", "triangle"), 16 + 4 * 19);
}

TEST(BenchTraffic, JointKernel) {
  // int4 nodes, REAL2 ref, int param; 4 REAL2 u gathered; 2 REAL2 slots written (the b face
  // gathers them negated). Joints that can break (fracture) also read + write int flags and
  // REAL4 state, and keep their work: 4 REAL2 v gathered, 2 REAL2 last forces, ACC read + write.
  const long intact = 16 + 8 * 2 + 4 + 8 * 8 + 8 * 4;
  const long fracture = 2 * 4 + 2 * 4 * 8 + 8 * 8 + 8 * 4 + 2 * 8;
  EXPECT_EQ(per_item(traffic_per_item(8, 8), "compute_joint_forces", "joint"), intact);
  EXPECT_EQ(per_item(traffic_per_item(8, 8), "compute_joint_forces", "joint (fracture)"), fracture);
  // float REAL with double ACC (a device with fp64)
  EXPECT_EQ(per_item(traffic_per_item(4, 8), "compute_joint_forces", "joint"), 20 + 14 * 4);
  EXPECT_EQ(per_item(traffic_per_item(4, 8), "compute_joint_forces", "joint (fracture)"),
            8 + 20 * 4 + 2 * 8);
  StepCounts c;
  c.joints = 10;
  c.fracture = true;
  EXPECT_DOUBLE_EQ(kernel_bytes(step_traffic(c, 8, 8), "compute_joint_forces"),
                   10.0 * (intact + fracture));
}

TEST(BenchTraffic, ContactAndNodes) {
  // a pair that pushes: its int8 entry (six nodes, joint) and 5 REAL2 reference offsets; 6
  // REAL2 each of u and v; the 8 REAL friction state (6 springs, 2 ignored potentials:
  // kernels/contact.cl) and 6 REAL2 forces read + written; the int loaded flag and ACC work
  // read + write
  EXPECT_EQ(per_item(traffic_per_item(8, 8), "compute_contact_forces", "pair"),
            32 + 8 * (10 + 12 + 12) + 8 * 16 + 8 * 24 + 8 + 16);
  StepCounts c;
  c.triangles = 2;
  c.nodes = 4;
  c.slots = 6;
  c.contact_pairs = 3;
  c.contact = true;
  // integrate_nodes: per node int offset, REAL inv_mass, int fix, REAL2 u and v read + write;
  // per slot int index + REAL2 force; with contact per node int offset and per contact slot
  // (6 per pair) int index + REAL2 force
  const double nodes = 4 * (4 + 8 + 4 + 32 + 32) + 6 * (4 + 16) + 4 * 4 + 18 * (4 + 16);
  const auto t = step_traffic(c, 8, 8);
  EXPECT_DOUBLE_EQ(kernel_bytes(t, "integrate_nodes"), nodes);
  EXPECT_GT(kernel_bytes(t, "compute_contact_forces"), 0);
  EXPECT_EQ(kernel_bytes(t, "compute_joint_forces"), -1); // no joints: not launched
  c.contact_pairs = 0; // an empty pair list launches no contact kernel
  EXPECT_EQ(kernel_bytes(step_traffic(c, 8, 8), "compute_contact_forces"), -1);
}

TEST(BenchTraffic, DiscreteUpdateReplacesTriangleAndNodeKernels) {
  // update_discrete_triangles, per triangle: int4 nodes, REAL4 F0inv, REAL area, REAL2 lame,
  // 3 int corner offsets, 3 REAL inverse masses, 3 int fixes, 3 REAL2 u and v read + written;
  // per gathered slot (a joint's, not the triangle's own) int index + REAL2 force
  EXPECT_EQ(per_item(traffic_per_item(8, 8), "update_discrete_triangles", "triangle"),
            16 + 8 * (4 + 1 + 2) + 12 + 8 * 3 + 12 + 8 * 24);
  StepCounts c;
  c.triangles = 2;
  c.joints = 1;
  c.nodes = 6;
  c.slots = 4; // the joint's a0, a1, b0, b1
  c.discrete = true;
  const auto t = step_traffic(c, 8, 8);
  EXPECT_EQ(kernel_bytes(t, "compute_triangle_forces"), -1); // not launched
  EXPECT_EQ(kernel_bytes(t, "integrate_nodes"), -1);
  EXPECT_DOUBLE_EQ(kernel_bytes(t, "update_discrete_triangles"),
                   2.0 * (16 + 56 + 12 + 24 + 12 + 192) + 4.0 * (4 + 16));
  EXPECT_GT(kernel_bytes(t, "compute_joint_forces"), 0);
}

TEST(BenchRules, SizesAndSteps) {
  EXPECT_EQ(bench_sizes(1000, 100000), (std::vector<long>{1000, 3162, 10000, 31623, 100000}));
  EXPECT_EQ(bench_sizes(1000, 1000000),
            (std::vector<long>{1000, 3162, 10000, 31623, 100000, 1000000}));
  EXPECT_EQ(bench_sizes(1000, 250000).back(), 250000);
  EXPECT_EQ(bench_steps(1000), 4000);
  EXPECT_EQ(bench_steps(250000), 500); // 10 status intervals of 50 steps for the median
  EXPECT_EQ(bench_steps(10000000), 500);
  EXPECT_EQ(bench_steps(100000), 1000);
}

TEST(BenchRun, TinyElasticRunGivesFinitePositiveFigures) {
  BenchOptions o;
  o.device = "cpu";
  o.sizes = {1000};
  o.kinds = {"elastic"};
  o.precisions = {"double"};
  o.steps = 20;
  o.copy_mib = 16;
  o.copy_repeats = 2;
  o.launch_repeats = 50;
  o.quiet = true;
  const BenchReport r = run_bench(o);
  auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  EXPECT_TRUE(positive(r.copy_gbps));
  EXPECT_TRUE(positive(r.launch_wall));
  EXPECT_TRUE(positive(r.launch_round_trip));
  ASSERT_EQ(r.cases.size(), 1u);
  const BenchCase& c = r.cases[0];
  EXPECT_EQ(c.status, "completed");
  EXPECT_EQ(c.kind, "elastic");
  EXPECT_EQ(c.triangles, 968); // 22 x 22 cells, two triangles each
  EXPECT_EQ(c.nodes, 23 * 23);
  EXPECT_EQ(c.joints, 0);
  EXPECT_EQ(c.steps, 20);
  EXPECT_TRUE(positive(c.wall_seconds));
  EXPECT_TRUE(positive(c.updates_per_second));
  EXPECT_TRUE(positive(c.bytes_per_element_step));
  EXPECT_TRUE(positive(c.gbps));
  EXPECT_TRUE(positive(c.copy_fraction));
  // bytes per element step: triangles (168 B) + nodes (80 B) + 3 slots (20 B each) per triangle
  EXPECT_NEAR(c.bytes_per_element_step, 168.0 + 80.0 * 529 / 968 + 60.0, 1e-9);
  ASSERT_EQ(c.kernels.size(), 2u);
  double share = 0;
  for (const auto& k : c.kernels) {
    EXPECT_TRUE(positive(k.seconds_per_step)) << k.name;
    share += k.share;
  }
  EXPECT_NEAR(share, 1.0, 1e-9);

  const std::string json = bench_json(r);
  for (const char* key : {"\"copy\"", "\"launch_overhead\"", "\"cases\"",
                          "\"element_updates_per_second\"", "\"compute_triangle_forces\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_EQ(json.find("null"), std::string::npos); // no non-finite figure
}

} // namespace
