// The device layer on the OpenCL CPU device: kernels take their arguments by the names they have
// in the .cl source, an unknown name or a launch with an argument never set fails with a message
// naming the kernel and the argument, and typed device arrays read, write and copy whole
// elements at element offsets.
#include "device.hpp"
#include "solver.hpp"

#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <memory>
#include <string>

using namespace fdemcl;

namespace {

struct CpuDevice : ::testing::Test {
  std::unique_ptr<Device> device;
  cl_program program = nullptr;
  void SetUp() override {
    device = std::make_unique<Device>(select_device("cpu", "test"));
    program = device->build({"nodes.cl"},
                            build_options(FeaturePlan{}, Precision::single, device->info().fp64));
  }
  using Acc = double;
};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const DeviceError& e) {
    return e.what();
  }
  return {};
}

} // namespace

// reduce_sum(n, values, scratch, row, partial) summed by name gives the sum of its values.
TEST_F(CpuDevice, KernelArgumentsSetByNameReachTheirPositions) {
  if (!device->info().fp64) GTEST_SKIP() << "the test sums in double";
  const std::size_t wg = device->work_group_size();
  DeviceArray<double> values(*device, std::vector<double>(wg, 0.5));
  DeviceArray<double> partial(*device, 3);
  Kernel k(program, "reduce_sum");
  // deliberately not in the kernel's order
  k.set("partial", partial)
      .set("row", 2)
      .set("values", values)
      .set("n", static_cast<int>(wg))
      .set("scratch", Kernel::Local{wg * sizeof(double)});
  device->launch(k, wg);
  const std::vector<double>& out = partial.read();
  EXPECT_EQ(out[2], 0.5 * double(wg)) << "the sum lands in row 2";
  EXPECT_EQ(out[0], 0.0);
}

TEST_F(CpuDevice, UnknownArgumentNameIsRefusedWithTheKernelsArguments) {
  Kernel k(program, "reduce_sum");
  const std::string m = message_of([&] { k.set("vals", 1); });
  EXPECT_NE(m.find("kernel reduce_sum has no argument named vals"), std::string::npos) << m;
  EXPECT_NE(m.find("n, values, scratch, row, partial"), std::string::npos) << m;
}

TEST_F(CpuDevice, LaunchWithAnArgumentNeverSetIsRefused) {
  DeviceArray<double> values(*device, 4), partial(*device, 4);
  Kernel k(program, "reduce_sum");
  k.set("n", 4).set("values", values).set("scratch", Kernel::Local{64}).set("partial", partial);
  const std::string m = message_of([&] { device->launch(k, 4); });
  EXPECT_NE(m.find("kernel reduce_sum launched with its argument row never set"), std::string::npos)
      << m;
}

TEST_F(CpuDevice, DeviceArrayReadsWritesAndCopiesElements) {
  using Pair = std::array<float, 2>;
  DeviceArray<Pair> a(*device, std::vector<Pair>{{1, 2}, {3, 4}, {5, 6}});
  DeviceArray<Pair> b(*device, 5);
  EXPECT_EQ(b.size(), 5u);
  EXPECT_EQ(b.read(), std::vector<Pair>(5, Pair{0, 0})) << "a counted array starts at zero";
  a.copy_to(b, 2, 3); // elements 0, 1 of a into 3, 4 of b
  b.write({{7, 8}}, 1);
  const std::vector<Pair> expected{{0, 0}, {7, 8}, {0, 0}, {1, 2}, {3, 4}};
  EXPECT_EQ(b.read(), expected);
  EXPECT_EQ(b.read(3, 2), (std::vector<Pair>{{1, 2}, {3, 4}}));
}
