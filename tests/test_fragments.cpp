// Fragments (SPEC 8): connectivity through shared nodes and intact joints on hand-built meshes,
// areas and centroids from current positions, the area-weighted throw velocity, the passing
// curve (X50, X80, largest, oversize) against a hand computation, fragments.csv read back, a
// random breakage against an independent flood fill, and 10^6 triangles in well under a second.
#include "fragments.hpp"

#include "temp_folder.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <queue>
#include <random>
#include <set>
#include <string>
#include <vector>

using namespace fdemcl;

namespace {

namespace fs = std::filesystem;

using Vec2 = std::array<double, 2>;

// A grid of rectangular blocks, widths[i] x heights[j], each with its own nodes and split into
// s x s squares of 2 triangles; a joint element on every sub-edge between neighbouring blocks
// (a0, a1 on the block left of / below the edge, b0, b1 on the other, a0/b0 coincident).
struct BlockMesh {
  std::vector<Vec2> x;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::array<int, 4>> joints;
  std::vector<int> block_of_triangle;
  std::vector<double> block_area;
  std::vector<Vec2> block_centre;
};

BlockMesh block_grid(const std::vector<double>& widths, const std::vector<double>& heights, int s) {
  BlockMesh m;
  const int nx = static_cast<int>(widths.size()), ny = static_cast<int>(heights.size());
  const int per_block = (s + 1) * (s + 1);
  auto node = [&](int i, int j, int a, int b) {
    return (j * nx + i) * per_block + b * (s + 1) + a;
  };
  double y0 = 0.0;
  for (int j = 0; j < ny; ++j) {
    double x0 = 0.0;
    for (int i = 0; i < nx; ++i) {
      const double w = widths[i], h = heights[j];
      for (int b = 0; b <= s; ++b)
        for (int a = 0; a <= s; ++a)
          m.x.push_back({x0 + w * a / s, y0 + h * b / s});
      const int block = j * nx + i;
      for (int b = 0; b < s; ++b)
        for (int a = 0; a < s; ++a) {
          const int n00 = node(i, j, a, b), n10 = node(i, j, a + 1, b);
          const int n01 = node(i, j, a, b + 1), n11 = node(i, j, a + 1, b + 1);
          m.triangles.push_back({n00, n10, n11});
          m.triangles.push_back({n00, n11, n01});
          m.block_of_triangle.push_back(block);
          m.block_of_triangle.push_back(block);
        }
      m.block_area.push_back(w * h);
      m.block_centre.push_back({x0 + 0.5 * w, y0 + 0.5 * h});
      x0 += w;
    }
    y0 += heights[j];
  }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      for (int k = 0; k < s; ++k) {
        if (i + 1 < nx)
          m.joints.push_back({node(i, j, s, k), node(i, j, s, k + 1), node(i + 1, j, 0, k),
                              node(i + 1, j, 0, k + 1)});
        if (j + 1 < ny)
          m.joints.push_back({node(i, j, k, s), node(i, j, k + 1, s), node(i, j + 1, k, 0),
                              node(i, j + 1, k + 1, 0)});
      }
  return m;
}

std::vector<Vec2> zeros(std::size_t n) {
  return std::vector<Vec2>(n, Vec2{0.0, 0.0});
}

double total_area(const std::vector<Fragment>& fragments) {
  double a = 0.0;
  for (const auto& f : fragments)
    a += f.area;
  return a;
}

// A fragment of equivalent diameter d, its area consistent with d.
Fragment sized(double d) {
  Fragment f;
  f.equivalent_diameter = d;
  f.area = std::numbers::pi * d * d / 4.0;
  return f;
}

TEST(Fragments, ContinuousMeshIsOneFragment) {
  BlockMesh m = block_grid({2.5}, {2.0}, 5);
  std::vector<int> of;
  auto f = find_fragments(m.x, zeros(m.x.size()), m.triangles, m.joints, {}, &of);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].id, 0);
  EXPECT_NEAR(f[0].area, 5.0, 1e-12);
  EXPECT_NEAR(f[0].equivalent_diameter, 2.0 * std::sqrt(5.0 / std::numbers::pi), 1e-12);
  EXPECT_NEAR(f[0].centroid[0], 1.25, 1e-12);
  EXPECT_NEAR(f[0].centroid[1], 1.0, 1e-12);
  EXPECT_EQ(f[0].triangles, 50);
  ASSERT_EQ(of.size(), m.triangles.size());
  EXPECT_TRUE(std::all_of(of.begin(), of.end(), [](int id) { return id == 0; }));

  // Current positions: x = X + u with u = (X, 0.1) doubles the width and shifts the centroid.
  std::vector<Vec2> x = m.x;
  for (auto& p : x)
    p = {2.0 * p[0], p[1] + 0.1};
  f = find_fragments(x, zeros(x.size()), m.triangles, m.joints, {});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0].area, 10.0, 1e-12);
  EXPECT_NEAR(f[0].centroid[0], 2.5, 1e-12);
  EXPECT_NEAR(f[0].centroid[1], 1.1, 1e-12);
}

TEST(Fragments, TwoSeparateSquaresAreTwoFragments) {
  // Square 1 x 1 at (5, 0) listed first, square 2 x 2 at the origin second: the larger gets id 0.
  const std::vector<Vec2> x = {{5, 0}, {6, 0}, {6, 1}, {5, 1}, {0, 0}, {2, 0}, {2, 2}, {0, 2}};
  const std::vector<std::array<int, 3>> tri = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  std::vector<int> of;
  const auto f = find_fragments(x, zeros(x.size()), tri, {}, {}, &of);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].id, 0);
  EXPECT_EQ(f[1].id, 1);
  EXPECT_NEAR(f[0].area, 4.0, 1e-12);
  EXPECT_NEAR(f[1].area, 1.0, 1e-12);
  EXPECT_NEAR(f[0].centroid[0], 1.0, 1e-12);
  EXPECT_NEAR(f[0].centroid[1], 1.0, 1e-12);
  EXPECT_NEAR(f[1].centroid[0], 5.5, 1e-12);
  EXPECT_NEAR(f[1].centroid[1], 0.5, 1e-12);
  EXPECT_EQ(f[0].triangles, 2);
  EXPECT_EQ(f[1].triangles, 2);
  EXPECT_EQ(of, (std::vector<int>{1, 1, 0, 0}));
}

TEST(Fragments, SharedNodeAloneConnects) {
  // Two triangles touching at one vertex (node 2), no joints.
  const std::vector<Vec2> x = {{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}};
  const std::vector<std::array<int, 3>> tri = {{0, 1, 2}, {2, 3, 4}};
  const auto f = find_fragments(x, zeros(x.size()), tri, {}, {});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0].area, 1.0, 1e-12);
}

TEST(Fragments, JointLineSplitsSquare) {
  // [0, 2] x [0, 1]: two blocks of 2 x 2 squares each, joined by 2 joint elements along x = 1.
  const BlockMesh m = block_grid({1.0, 1.0}, {1.0}, 2);
  ASSERT_EQ(m.joints.size(), 2u);
  const auto v = zeros(m.x.size());

  auto f = find_fragments(m.x, v, m.triangles, m.joints, {true, true});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0].area, 2.0, 1e-12);
  EXPECT_EQ(f[0].triangles, 16);

  // Half the line broken: the other joint still holds the two blocks together.
  f = find_fragments(m.x, v, m.triangles, m.joints, {false, true});
  EXPECT_EQ(f.size(), 1u);

  std::vector<int> of;
  f = find_fragments(m.x, v, m.triangles, m.joints, {false, false}, &of);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_NEAR(f[0].area, 1.0, 1e-12);
  EXPECT_NEAR(f[1].area, 1.0, 1e-12);
  // Equal areas: ids in order of the first triangle, the left block first.
  EXPECT_NEAR(f[0].centroid[0], 0.5, 1e-12);
  EXPECT_NEAR(f[1].centroid[0], 1.5, 1e-12);
  for (std::size_t t = 0; t < of.size(); ++t)
    EXPECT_EQ(of[t], m.block_of_triangle[t]);
}

TEST(Fragments, JointTipNodeKeepsBlocksTogether) {
  // At a joint's tip the node is not split (a0 == b0): the blocks share it and stay one piece
  // even with the joint broken.
  BlockMesh m = block_grid({1.0, 1.0}, {1.0}, 1);
  ASSERT_EQ(m.joints.size(), 1u);
  const int a0 = m.joints[0][0], b0 = m.joints[0][2];
  for (auto& t : m.triangles)
    for (int& n : t)
      if (n == b0) n = a0;
  m.joints[0][2] = a0;
  const auto f = find_fragments(m.x, zeros(m.x.size()), m.triangles, m.joints, {false});
  ASSERT_EQ(f.size(), 1u);
  EXPECT_NEAR(f[0].area, 2.0, 1e-12);
}

TEST(Fragments, GridOfBlocksWithBrokenJointsGivesTwelve) {
  // 4 x 3 blocks with distinct areas w_i h_j (1, 2, 4, 8 times 1, 3, 9).
  const BlockMesh m = block_grid({1.0, 2.0, 4.0, 8.0}, {1.0, 3.0, 9.0}, 2);
  const auto v = zeros(m.x.size());
  std::vector<int> of;
  const auto f =
      find_fragments(m.x, v, m.triangles, m.joints, std::vector<bool>(m.joints.size()), &of);
  ASSERT_EQ(f.size(), 12u);

  std::vector<double> expected = m.block_area;
  std::sort(expected.rbegin(), expected.rend());
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(f[i].id, static_cast<int>(i));
    EXPECT_NEAR(f[i].area, expected[i], 1e-12) << "fragment " << i;
    EXPECT_EQ(f[i].triangles, 8);
  }
  // Each triangle lies in its block's fragment, centred on the block.
  for (std::size_t t = 0; t < of.size(); ++t) {
    const int block = m.block_of_triangle[t];
    const Fragment& g = f.at(of[t]);
    EXPECT_NEAR(g.area, m.block_area[block], 1e-12);
    EXPECT_NEAR(g.centroid[0], m.block_centre[block][0], 1e-12);
    EXPECT_NEAR(g.centroid[1], m.block_centre[block][1], 1e-12);
  }

  const auto whole =
      find_fragments(m.x, v, m.triangles, m.joints, std::vector<bool>(m.joints.size(), true));
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_NEAR(whole[0].area, 15.0 * 13.0, 1e-9);
}

TEST(Fragments, VelocityIsAreaWeightedMean) {
  // Triangle 0 (nodes 0, 1, 2) of area 2 and triangle 1 (nodes 1, 3, 4) of area 0.5 share node 1.
  const std::vector<Vec2> x = {{0, 0}, {2, 0}, {0, 2}, {3, 0}, {2, 1}};
  const std::vector<Vec2> v = {{1, 0}, {4, 3}, {1, 0}, {7, 0}, {1, -3}};
  const std::vector<std::array<int, 3>> tri = {{0, 1, 2}, {1, 3, 4}};
  const auto f = find_fragments(x, v, tri, {}, {});
  ASSERT_EQ(f.size(), 1u);
  // Triangle-centroid velocities (2, 1) and (4, 0): (2 (2, 1) + 0.5 (4, 0)) / 2.5 = (2.4, 0.8).
  EXPECT_NEAR(f[0].area, 2.5, 1e-14);
  EXPECT_NEAR(f[0].velocity[0], 2.4, 1e-14);
  EXPECT_NEAR(f[0].velocity[1], 0.8, 1e-14);
  // Centroids (2/3, 2/3) and (7/3, 1/3): (2 c0 + 0.5 c1) / 2.5 = (1, 0.6).
  EXPECT_NEAR(f[0].centroid[0], 1.0, 1e-14);
  EXPECT_NEAR(f[0].centroid[1], 0.6, 1e-14);
}

TEST(Fragments, PassingCurveX50X80ByHand) {
  // Sizes 1, 2, 3, 4 (scrambled): areas pi/4 (1, 4, 9, 16), cumulative fractions 1/30, 5/30,
  // 14/30, 1. X50 between (3, 14/30) and (4, 1): 3 + (15 - 14) / 16 = 3.0625;
  // X80: 3 + (24 - 14) / 16 = 3.625.
  const std::vector<Fragment> f = {sized(3.0), sized(1.0), sized(4.0), sized(2.0)};
  const FragmentStats s = fragment_stats(f, 2.5);
  EXPECT_EQ(s.count, 4);
  EXPECT_NEAR(s.x50, 3.0625, 1e-12);
  EXPECT_NEAR(s.x80, 3.625, 1e-12);
  EXPECT_DOUBLE_EQ(s.largest, 4.0);
  EXPECT_DOUBLE_EQ(s.oversize, 2.5);
  EXPECT_NEAR(s.oversize_fraction, 25.0 / 30.0, 1e-12);
  EXPECT_NEAR(passing_size(f, 5.0 / 30.0), 2.0, 1e-12);
  EXPECT_NEAR(passing_size(f, 1.0), 4.0, 1e-12);
  // At or below the first point: the smallest size.
  EXPECT_NEAR(passing_size(f, 0.01), 1.0, 1e-12);

  // Ten equal pieces and one of ten times their area: F = 0.1 .. 0.5 at d, then 1 at sqrt(10) d.
  std::vector<Fragment> g(10, sized(1.0));
  g.push_back(sized(std::sqrt(10.0)));
  const FragmentStats t = fragment_stats(g, 10.0);
  EXPECT_NEAR(t.x50, 1.0, 1e-12);
  EXPECT_NEAR(t.x80, 1.0 + 0.6 * (std::sqrt(10.0) - 1.0), 1e-12);
  EXPECT_DOUBLE_EQ(t.oversize_fraction, 0.0);

  const FragmentStats one = fragment_stats({sized(0.3)}, 0.1);
  EXPECT_DOUBLE_EQ(one.x50, 0.3);
  EXPECT_DOUBLE_EQ(one.x80, 0.3);
  EXPECT_DOUBLE_EQ(one.oversize_fraction, 1.0);

  const FragmentStats none = fragment_stats({}, 0.1);
  EXPECT_EQ(none.count, 0);
  EXPECT_TRUE(std::isnan(none.x50));
  EXPECT_TRUE(std::isnan(none.x80));
  EXPECT_TRUE(std::isnan(none.largest));
  EXPECT_DOUBLE_EQ(none.oversize_fraction, 0.0);

  EXPECT_THROW(passing_size(f, 0.0), std::invalid_argument);
}

TEST(Fragments, OversizeFractionIsStrictlyAbove) {
  const std::vector<Fragment> f = {sized(1.0), sized(2.0), sized(3.0), sized(4.0)};
  EXPECT_NEAR(fragment_stats(f, 3.0).oversize_fraction, 16.0 / 30.0, 1e-12);
  EXPECT_NEAR(fragment_stats(f, 0.5).oversize_fraction, 1.0, 1e-12);
  EXPECT_NEAR(fragment_stats(f, 1.5).oversize_fraction, 29.0 / 30.0, 1e-12);
  EXPECT_DOUBLE_EQ(fragment_stats(f, 4.0).oversize_fraction, 0.0);

  const Json summary = fragment_summary(fragment_stats(f, 3.0));
  std::vector<std::string> keys;
  for (const auto& [key, value] : summary.items())
    keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"count", "x50", "x80", "largest", "oversize",
                                            "oversize_fraction"}));
  EXPECT_TRUE(summary.at("count").is_number_integer());
  EXPECT_EQ(summary.at("count").get<int>(), 4);
  EXPECT_NEAR(summary.at("oversize_fraction").get<double>(), 16.0 / 30.0, 1e-12);
}

// Fragments by an independent flood fill over triangle adjacency (shared node, intact joint).
std::vector<int> flood_fill(const BlockMesh& m, const std::vector<bool>& intact) {
  std::vector<std::vector<int>> at_node(m.x.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int n : m.triangles[t])
      at_node[n].push_back(static_cast<int>(t));
  std::vector<std::vector<int>> linked(m.x.size()); // node -> nodes across intact joints
  for (std::size_t j = 0; j < m.joints.size(); ++j)
    if (intact[j]) {
      linked[m.joints[j][0]].push_back(m.joints[j][2]);
      linked[m.joints[j][2]].push_back(m.joints[j][0]);
    }
  std::vector<int> label(m.triangles.size(), -1);
  int next = 0;
  for (std::size_t start = 0; start < m.triangles.size(); ++start) {
    if (label[start] >= 0) continue;
    std::queue<int> queue;
    queue.push(static_cast<int>(start));
    label[start] = next;
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop();
      for (int n : m.triangles[t]) {
        std::vector<int> nodes = {n};
        nodes.insert(nodes.end(), linked[n].begin(), linked[n].end());
        for (int k : nodes)
          for (int u : at_node[k])
            if (label[u] < 0) {
              label[u] = next;
              queue.push(u);
            }
      }
    }
    ++next;
  }
  return label;
}

std::vector<bool> random_intact(std::size_t n, double p_broken, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution broken(p_broken);
  std::vector<bool> intact(n);
  for (std::size_t j = 0; j < n; ++j)
    intact[j] = !broken(rng);
  return intact;
}

TEST(Fragments, RandomBreakageMatchesFloodFill) {
  const BlockMesh m = block_grid(std::vector<double>(30, 0.1), std::vector<double>(20, 0.1), 2);
  const auto intact = random_intact(m.joints.size(), 0.7, 7);
  std::vector<int> of;
  const auto f = find_fragments(m.x, zeros(m.x.size()), m.triangles, m.joints, intact, &of);
  const auto label = flood_fill(m, intact);

  // Same partition: label <-> fragment id one to one.
  std::map<int, int> id_of_label, label_of_id;
  for (std::size_t t = 0; t < of.size(); ++t) {
    EXPECT_EQ(id_of_label.emplace(label[t], of[t]).first->second, of[t]);
    EXPECT_EQ(label_of_id.emplace(of[t], label[t]).first->second, label[t]);
  }
  EXPECT_EQ(id_of_label.size(), f.size());
  EXPECT_GT(f.size(), 10u);
  EXPECT_NEAR(total_area(f), 3.0 * 2.0, 1e-9);
  for (std::size_t i = 1; i < f.size(); ++i)
    EXPECT_GE(f[i - 1].area, f[i].area);
}

using FragmentsCsv = fdemcl::testing::TempFolderTest;

TEST_F(FragmentsCsv, RoundTrip) {
  // A random breakage of a 40 x 40 block grid with moving nodes, so every column is non-trivial.
  const BlockMesh m = block_grid(std::vector<double>(40, 0.05), std::vector<double>(40, 0.05), 1);
  std::vector<Vec2> v(m.x.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = {0.1 + m.x[i][0], -0.3 * m.x[i][1] * m.x[i][1]};
  const auto f =
      find_fragments(m.x, v, m.triangles, m.joints, random_intact(m.joints.size(), 0.6, 3));
  ASSERT_GT(f.size(), 20u);
  const fs::path file = dir / "fragments.csv";
  write_fragments_csv(file, f);
  // Keep a copy for tools/plot_fragments.py when asked to.
  if (const char* keep = std::getenv("FDEMCL_KEEP_FRAGMENTS_CSV"))
    fs::copy_file(file, keep, fs::copy_options::overwrite_existing);

  std::ifstream in(file);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "id,area,equivalent_diameter,centroid_x,centroid_y,velocity_x,velocity_y,"
                    "triangles");
  auto columns = fdemcl::testing::read_histories_csv(file);
  ASSERT_EQ(columns.size(), 8u);
  for (const auto& [name, values] : columns)
    ASSERT_EQ(values.size(), f.size()) << name;
  for (std::size_t i = 0; i < f.size(); ++i) {
    // Shortest round-trip text: every value reads back exactly.
    EXPECT_EQ(columns["id"][i], f[i].id);
    EXPECT_EQ(columns["area"][i], f[i].area);
    EXPECT_EQ(columns["equivalent_diameter"][i], f[i].equivalent_diameter);
    EXPECT_EQ(columns["centroid_x"][i], f[i].centroid[0]);
    EXPECT_EQ(columns["centroid_y"][i], f[i].centroid[1]);
    EXPECT_EQ(columns["velocity_x"][i], f[i].velocity[0]);
    EXPECT_EQ(columns["velocity_y"][i], f[i].velocity[1]);
    EXPECT_EQ(columns["triangles"][i], f[i].triangles);
  }
  // Atomic: nothing but the file itself is left in the folder.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    names.push_back(entry.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"fragments.csv"});

  // An empty set is the header alone.
  write_fragments_csv(file, {});
  EXPECT_EQ(fs::file_size(file), header.size() + 1);
}

TEST(Fragments, BadInputThrows) {
  const std::vector<Vec2> x = {{0, 0}, {1, 0}, {0, 1}};
  const std::vector<std::array<int, 3>> tri = {{0, 1, 2}};
  EXPECT_THROW(find_fragments(x, zeros(2), tri, {}, {}), std::invalid_argument);
  EXPECT_THROW(find_fragments(x, zeros(3), {{0, 1, 3}}, {}, {}), std::invalid_argument);
  EXPECT_THROW(find_fragments(x, zeros(3), tri, {{0, 1, 2, 1}}, {}), std::invalid_argument);
  EXPECT_THROW(find_fragments(x, zeros(3), tri, {{0, 1, 2, 5}}, {true}), std::invalid_argument);
}

TEST(Fragments, MillionTrianglesWellUnderASecond) {
  // 1000 x 500 blocks of 2 triangles, each with its own nodes: 10^6 triangles, 2 10^6 nodes and
  // about 10^6 joints, 60 % of them broken.
  const BlockMesh m =
      block_grid(std::vector<double>(1000, 0.01), std::vector<double>(500, 0.01), 1);
  ASSERT_EQ(m.triangles.size(), 1000000u);
  const auto intact = random_intact(m.joints.size(), 0.6, 11);
  const auto v = zeros(m.x.size());
  std::vector<int> of;
  const auto start = std::chrono::steady_clock::now();
  const auto f = find_fragments(m.x, v, m.triangles, m.joints, intact, &of);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("find_fragments: %zu triangles, %zu joints -> %zu fragments in %.3f s\n",
              m.triangles.size(), m.joints.size(), f.size(), seconds);
  EXPECT_LT(seconds, 1.0);
  EXPECT_NEAR(total_area(f), 10.0 * 5.0, 1e-6);
  const FragmentStats s = fragment_stats(f, 0.05);
  EXPECT_LE(s.x50, s.x80);
  EXPECT_LE(s.x80, s.largest);
}

} // namespace
