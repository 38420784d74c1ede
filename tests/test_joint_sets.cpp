// Joint sets without gmsh (host/joint_sets.cpp): the sampling is the standard engine with our
// own distributions; generated spacings, trace lengths and angles follow the distributions
// asked for (Kolmogorov-Smirnov at the 1 % level, and mean and spread within 5 %, over more
// than 1,000 joints); the same seed gives the same network and another seed another; clipped
// joints end on the region's boundary; the network splits, merges and trims as documented.
#include "joint_sets.hpp"
#include "union_find.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <set>
#include <stdexcept>

using namespace fdemcl;

namespace {

constexpr double pi = std::numbers::pi;

// The Kolmogorov-Smirnov statistic of a sample against a continuous distribution function.
double ks_statistic(std::vector<double> x, const std::function<double(double)>& cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, f - i / n, (i + 1) / n - f});
  }
  return d;
}

// The statistic a sample of n from the distribution exceeds with probability 1 %.
double ks_critical(std::size_t n) {
  return 1.628 / std::sqrt(static_cast<double>(n));
}

double mean_of(const std::vector<double>& x) {
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double sd_of(const std::vector<double>& x) {
  const double m = mean_of(x);
  double s = 0.0;
  for (double v : x)
    s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

double length(const Segment& s) {
  return std::hypot(s.b[0] - s.a[0], s.b[1] - s.a[1]);
}

JointSet generated_set() {
  JointSet j;
  j.region = "rock";
  j.angle = 0.0;
  j.spacing = 1.0;
  j.seed = 42;
  return j;
}

// A distribution of lengths with its function, for the spacing and trace tests.
struct LengthLaw {
  const char* name;
  Scatter scatter;
  double mean, spread;
  std::function<double(double)> cdf;
};

std::vector<LengthLaw> length_laws() {
  const double m = 1.0, s = 0.5;
  const double sigma = std::sqrt(std::log1p(s * s / (m * m)));
  const double mu = std::log(m) - sigma * sigma / 2;
  return {
      {"exponential", Scatter::exponential, m, m,
       [m](double x) { return x < 0 ? 0.0 : 1.0 - std::exp(-x / m); }},
      {"lognormal", Scatter::lognormal, m, s,
       [=](double x) { return x <= 0 ? 0.0 : normal_cdf((std::log(x) - mu) / sigma); }},
  };
}

void expect_follows(const std::vector<double>& x, const LengthLaw& law) {
  ASSERT_GT(x.size(), 1000u);
  EXPECT_LT(ks_statistic(x, law.cdf), ks_critical(x.size())) << law.name;
  EXPECT_NEAR(mean_of(x), law.mean, 0.05 * law.mean) << law.name;
  EXPECT_NEAR(sd_of(x), law.spread, 0.05 * law.spread) << law.name;
}

// The unit square, counter-clockwise.
std::vector<Segment> square(double x0, double y0, double side, bool clockwise = false) {
  std::vector<std::array<double, 2>> p = {
      {x0, y0}, {x0 + side, y0}, {x0 + side, y0 + side}, {x0, y0 + side}};
  if (clockwise) std::reverse(p.begin(), p.end());
  std::vector<Segment> b;
  for (std::size_t k = 0; k < 4; ++k)
    b.push_back({p[k], p[(k + 1) % 4]});
  return b;
}

double distance_to_boundary(const std::array<double, 2>& p, const std::vector<Segment>& b) {
  double d = 1e300;
  for (const auto& e : b)
    d = std::min(d, distance_to(p, e));
  return d;
}

} // namespace

// The engine is the standard's std::mt19937_64, whose sequence C++ fixes: its 10000th draw from
// the default seed 5489 is 9981545732273789042 ([rand.predef]); uniform() is its top 53 bits.
TEST(JointRng, IsTheStandardEngine) {
  JointRng rng(5489);
  for (int i = 1; i < 10000; ++i)
    rng.uniform();
  EXPECT_EQ(rng.uniform(), static_cast<double>(9981545732273789042ull >> 11) * 0x1.0p-53);
}

// Spacings of a persistent set at angle 0 are the distances between its lines' heights.
TEST(JointSets, SpacingsFollowTheirDistribution) {
  for (const LengthLaw& law : length_laws()) {
    JointSet j = generated_set();
    j.spacing_distribution = law.scatter;
    j.spacing_spread = law.spread;
    const auto traces = lay_out_joint_set(j, {0.0, 0.0, 10.0, 3000.0});
    std::vector<double> y;
    for (const auto& t : traces)
      y.push_back(t.a[1]);
    std::sort(y.begin(), y.end());
    std::vector<double> gaps;
    for (std::size_t i = 1; i < y.size(); ++i)
      gaps.push_back(y[i] - y[i - 1]);
    expect_follows(gaps, law);
  }
}

// A fixed spacing from an origin: lines exactly s apart, one through the origin.
TEST(JointSets, FixedSpacingFromOriginIsExact) {
  JointSet j = generated_set();
  j.spacing = 0.3;
  j.origin = {{0.0, 0.1}};
  const auto traces = lay_out_joint_set(j, {0.0, 0.0, 1.0, 1.0});
  std::vector<double> y;
  for (const auto& t : traces)
    y.push_back(t.a[1]);
  std::sort(y.begin(), y.end());
  ASSERT_EQ(y.size(), 4u); // 0.1, 0.4, 0.7, 1.0
  for (std::size_t i = 0; i < y.size(); ++i)
    EXPECT_NEAR(y[i], 0.1 + 0.3 * i, 1e-12);
}

// A spacing too small to lay out, from an origin inside the box, is refused once max_traces
// lines are kept. The lines in the box were not counted, only the traces after them: 1e-9 kept
// 1e9 lines (8 GB) in a 1 m box before that count, and 1e-320, which does not move the line's
// position at all, kept lines without end until memory ran out (found fuzzing scenes).
TEST(JointSets, TinySpacingFromOriginIsRefused) {
  for (double spacing : {1e-9, 1e-320}) {
    JointSet j = generated_set();
    j.spacing = spacing;
    j.origin = {{0.0, 0.5}};
    EXPECT_THROW(lay_out_joint_set(j, {0.0, 0.0, 1.0, 1.0}, 1000), std::invalid_argument)
        << "spacing " << spacing;
  }
}

// Trace lengths along the lines follow their distribution, and a fraction `persistence` of
// each line is joint.
TEST(JointSets, TraceLengthsFollowTheirDistribution) {
  for (const LengthLaw& law : length_laws()) {
    JointSet j = generated_set();
    j.origin = {{0.0, 0.5}};
    j.trace_length = law.mean;
    j.trace_distribution = law.scatter;
    j.trace_spread = law.spread;
    j.persistence = 0.4;
    const double span = 1000.0;
    const auto traces = lay_out_joint_set(j, {0.0, 0.0, span, 10.0}); // lines y = 0.5 ... 9.5
    std::vector<double> lengths;
    for (const auto& t : traces)
      lengths.push_back(length(t));
    expect_follows(lengths, law);
    double inside = 0.0; // joint length within the box along the 10 lines
    for (const auto& t : traces)
      inside += std::max(0.0, std::min(span, std::max(t.a[0], t.b[0])) -
                                  std::max(0.0, std::min(t.a[0], t.b[0])));
    EXPECT_NEAR(inside / (10 * span), 0.4, 0.05 * 0.4) << law.name;
  }
}

// Each trace's angle scatters about the mean: normal with the given standard deviation, or von
// Mises-Fisher with kappa = 1 / scatter^2 (its distribution function by quadrature).
TEST(JointSets, AnglesScatterAsRequested) {
  const double scatter = 10.0, sigma = scatter * pi / 180.0;
  const double kappa = 1.0 / (sigma * sigma);
  std::vector<double> grid(20001), cdf(20001);
  for (std::size_t i = 0; i < grid.size(); ++i)
    grid[i] = -pi + 2 * pi * i / (grid.size() - 1);
  cdf[0] = 0.0;
  for (std::size_t i = 1; i < grid.size(); ++i)
    cdf[i] = cdf[i - 1] + 0.5 *
                              (std::exp(kappa * (std::cos(grid[i - 1]) - 1)) +
                               std::exp(kappa * (std::cos(grid[i]) - 1))) *
                              (grid[i] - grid[i - 1]);
  for (double& c : cdf)
    c /= cdf.back();
  const auto von_mises_cdf = [&](double x) {
    const double f = (x + pi) / (2 * pi) * (grid.size() - 1);
    const std::size_t i = std::min(static_cast<std::size_t>(f), grid.size() - 2);
    return cdf[i] + (f - i) * (cdf[i + 1] - cdf[i]);
  };
  for (Scatter d : {Scatter::normal, Scatter::fisher}) {
    JointSet j = generated_set();
    j.angle = 30.0;
    j.angle_distribution = d;
    j.angle_scatter = scatter;
    j.spacing = 0.05;
    const auto traces = lay_out_joint_set(j, {0.0, 0.0, 100.0, 100.0});
    std::vector<double> delta;
    for (const auto& t : traces) {
      double a = std::atan2(t.b[1] - t.a[1], t.b[0] - t.a[0]) - pi / 6;
      a = std::remainder(a, pi); // a line's direction is defined modulo 180 degrees
      delta.push_back(a);
    }
    ASSERT_GT(delta.size(), 1000u);
    const double ks = d == Scatter::normal
                          ? ks_statistic(delta, [&](double x) { return normal_cdf(x / sigma); })
                          : ks_statistic(delta, von_mises_cdf);
    EXPECT_LT(ks, ks_critical(delta.size()));
    EXPECT_NEAR(mean_of(delta), 0.0, 3 * sigma / std::sqrt(delta.size()));
    // the von Mises spread is about 1/sqrt(kappa) = sigma, a little wider (0.8 % at 10 degrees)
    EXPECT_NEAR(sd_of(delta), sigma, 0.05 * sigma);
  }
}

// The same seed gives bitwise the same traces; another seed other traces.
TEST(JointSets, SameSeedSameNetwork) {
  JointSet j = generated_set();
  j.angle = 20.0;
  j.angle_distribution = Scatter::fisher;
  j.angle_scatter = 5.0;
  j.spacing_distribution = Scatter::exponential;
  j.trace_length = 2.0;
  j.trace_distribution = Scatter::lognormal;
  j.trace_spread = 1.0;
  j.persistence = 0.5;
  const std::array<double, 4> box{0.0, 0.0, 30.0, 30.0};
  const auto first = lay_out_joint_set(j, box);
  const auto again = lay_out_joint_set(j, box);
  ASSERT_GT(first.size(), 100u);
  ASSERT_EQ(first.size(), again.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].a, again[i].a);
    EXPECT_EQ(first[i].b, again[i].b);
  }
  // and so does the network built from them
  std::vector<Segment> clipped;
  for (const auto& t : first)
    for (const auto& p : clip_to_region(t, square(5.0, 5.0, 20.0), 1e-9))
      clipped.push_back(p);
  const auto n1 = build_network({{clipped, 0.1, 1e-3}}, square(5.0, 5.0, 20.0), 1e-9);
  const auto n2 = build_network({{clipped, 0.1, 1e-3}}, square(5.0, 5.0, 20.0), 1e-9);
  EXPECT_EQ(n1.vertices, n2.vertices);
  EXPECT_EQ(n1.pieces, n2.pieces);
  j.seed = 43;
  const auto other = lay_out_joint_set(j, box);
  bool differs = other.size() != first.size();
  for (std::size_t i = 0; !differs && i < first.size(); ++i)
    differs = first[i].a != other[i].a || first[i].b != other[i].b;
  EXPECT_TRUE(differs);
}

// Clipping to a square with a square hole (clockwise, as any loop may be): pieces end on the
// boundary or at the segment's own ends inside, lie inside, and a line across the hole gives
// two pieces; through a corner and along an edge are handled.
TEST(JointSets, ClippedJointsEndOnTheBoundary) {
  auto region = square(0.0, 0.0, 1.0);
  const auto hole = square(0.4, 0.4, 0.2, true);
  region.insert(region.end(), hole.begin(), hole.end());

  const auto across = clip_to_region({{-1.0, 0.5}, {2.0, 0.5}}, region, 1e-12);
  ASSERT_EQ(across.size(), 2u);
  EXPECT_NEAR(length(across[0]) + length(across[1]), 0.8, 1e-12);
  const auto diagonal = clip_to_region({{-1.0, -1.0}, {2.0, 2.0}}, square(0.0, 0.0, 1.0), 1e-12);
  ASSERT_EQ(diagonal.size(), 1u);
  EXPECT_NEAR(length(diagonal[0]), std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(clip_to_region({{-1.0, 0.0}, {2.0, 0.0}}, square(0.0, 0.0, 1.0), 1e-12).empty());
  const auto inner = clip_to_region({{0.1, 0.1}, {0.2, 0.3}}, region, 1e-12);
  ASSERT_EQ(inner.size(), 1u); // wholly inside: unchanged
  EXPECT_EQ(inner[0].a, (std::array<double, 2>{0.1, 0.1}));

  JointRng rng(7);
  int pieces = 0;
  for (int i = 0; i < 2000; ++i) {
    const Segment s{{3 * rng.uniform() - 1, 3 * rng.uniform() - 1},
                    {3 * rng.uniform() - 1, 3 * rng.uniform() - 1}};
    for (const auto& p : clip_to_region(s, region, 1e-12)) {
      ++pieces;
      for (const auto& end : {p.a, p.b}) {
        const bool own_end = end == s.a || end == s.b;
        EXPECT_TRUE(own_end || distance_to_boundary(end, region) < 1e-12);
        if (own_end) {
          EXPECT_TRUE(inside_region(end, region));
        }
      }
      EXPECT_TRUE(inside_region({(p.a[0] + p.b[0]) / 2, (p.a[1] + p.b[1]) / 2}, region));
    }
  }
  EXPECT_GT(pieces, 500);
}

// Two crossing joints are four pieces meeting at one vertex; a duplicate of one of them (from a
// later set) adds nothing; an end 5e-4 short of a joint, within merge_tolerance, joins it.
TEST(JointSets, NetworkSplitsAtCrossingsAndMergesNearJoints) {
  const auto box = square(0.0, 0.0, 1.0);
  const std::vector<Segment> cross = {{{0.0, 0.5}, {1.0, 0.5}}, {{0.5, 0.0}, {0.5, 1.0}}};
  auto net = build_network({{cross, 0.0, 0.0}, {{cross[0]}, 0.0, 0.0}}, box, 1e-12);
  EXPECT_EQ(net.pieces.size(), 4u);
  EXPECT_EQ(net.vertices.size(), 5u);
  EXPECT_TRUE(
      std::all_of(net.piece_source.begin(), net.piece_source.end(), [](int s) { return s == 0; }));

  const std::vector<Segment> t_joint = {{{0.0, 0.5}, {1.0, 0.5}}, {{0.3, 0.5005}, {0.3, 1.0}}};
  net = build_network({{t_joint, 0.0, 1e-3}}, box, 1e-12);
  EXPECT_EQ(net.pieces.size(), 3u); // the long joint split at x = 0.3, and the branch
  net = build_network({{t_joint, 0.0, 1e-4}}, box, 1e-12);
  EXPECT_EQ(net.pieces.size(), 2u); // too far apart: two joints that do not meet

  // two near-coincident overlapping joints 5e-4 apart are one within merge_tolerance 1e-3:
  // the pieces of [0.2, 0.8] along the first, split where the second's ends fall
  const std::vector<Segment> twins = {{{0.2, 0.5}, {0.8, 0.5}}, {{0.4, 0.5005}, {0.9, 0.5005}}};
  net = build_network({{twins, 0.0, 1e-3}}, box, 1e-12);
  double total = 0.0;
  for (const auto& p : net.pieces)
    total += length({net.vertices[p[0]], net.vertices[p[1]]});
  EXPECT_EQ(net.pieces.size(), 3u); // 0.2-0.4, 0.4-0.8 on the first, 0.8-0.9 of the second
  EXPECT_NEAR(total, 0.7, 1e-3);
}

// How many connected parts the network's pieces form.
std::size_t network_parts(const JointNetwork& net) {
  UnionFind parts(net.vertices.size());
  for (const auto& p : net.pieces)
    parts.unite(p[0], p[1]);
  std::set<int> roots;
  for (const auto& p : net.pieces)
    roots.insert(parts.find(p[0]));
  return roots.size();
}

// The smallest angle between two pieces that meet at a vertex of the network (degrees).
double smallest_angle_at_vertices(const JointNetwork& net) {
  std::vector<std::vector<double>> directions(net.vertices.size());
  for (const auto& p : net.pieces)
    for (int k = 0; k < 2; ++k) {
      const auto& from = net.vertices[p[k]];
      const auto& to = net.vertices[p[1 - k]];
      directions[p[k]].push_back(std::atan2(to[1] - from[1], to[0] - from[0]));
    }
  double smallest = 180.0;
  for (const auto& d : directions)
    for (std::size_t i = 0; i < d.size(); ++i)
      for (std::size_t j = i + 1; j < d.size(); ++j) {
        const double a = std::abs(std::remainder(d[i] - d[j], 2.0 * std::numbers::pi));
        smallest = std::min(smallest, a * 180.0 / std::numbers::pi);
      }
  return smallest;
}

// Two joints crossing at 3 degrees leave wedges a mesh can fill only with slivers (h sin 3 deg
// high at the first node h from the crossing). With min_crossing_angle = 10 the shorter follows
// the longer where they lie within 2 merge_tolerance of each other and meets it at right angles
// at the band's ends: no two pieces meet at less than 10 degrees, the joints stay connected,
// and nothing of the shorter joint outside the band comes nearer the longer than 2 tol; a joint
// that ends on another at 3 degrees ends at such a connector.
TEST(JointSets, ShallowCrossingsAreJoinedWithBluntCorners) {
  const auto box = square(0.0, 0.0, 1.0);
  const double a = 3.0 * std::numbers::pi / 180.0, tol = 0.005;
  const std::vector<Segment> joints = {{{0.1, 0.5}, {0.9, 0.5}},
                                       {{0.5 - 0.3 * std::cos(a), 0.5 - 0.3 * std::sin(a)},
                                        {0.5 + 0.3 * std::cos(a), 0.5 + 0.3 * std::sin(a)}}};
  const JointNetwork as_drawn = build_network({{joints, 0.0, tol, 0.0}}, box, 1e-12);
  EXPECT_EQ(as_drawn.pieces.size(), 4u);
  EXPECT_NEAR(smallest_angle_at_vertices(as_drawn), 3.0, 1e-9);

  const JointNetwork joined = build_network({{joints, 0.0, tol, 10.0}}, box, 1e-12);
  EXPECT_GE(smallest_angle_at_vertices(joined), 10.0);
  EXPECT_NEAR(smallest_angle_at_vertices(joined), 90.0, 1e-6); // the connectors meet A square
  // A split where the connectors land, and each half of B with its connector: 3 + 2 x 2
  EXPECT_EQ(joined.pieces.size(), 7u);
  EXPECT_EQ(network_parts(joined), 1u); // one connected network
  // B's vertices off A are 2 tol from it or farther
  for (const auto& v : joined.vertices)
    if (std::abs(v[1] - 0.5) > 1e-12) {
      EXPECT_GE(std::abs(v[1] - 0.5), 2.0 * tol - 1e-12);
    }

  // a joint that ends on A at 3 degrees (a T-junction) leaves one wedge: B ends at a connector
  const std::vector<Segment> t_junction = {
      joints[0], {{0.5 - 0.3 * std::cos(a), 0.5 - 0.3 * std::sin(a)}, {0.5, 0.5}}};
  const JointNetwork t_as_drawn = build_network({{t_junction, 0.0, tol, 0.0}}, box, 1e-12);
  EXPECT_NEAR(smallest_angle_at_vertices(t_as_drawn), 3.0, 1e-9);
  const JointNetwork t_joined = build_network({{t_junction, 0.0, tol, 10.0}}, box, 1e-12);
  EXPECT_NEAR(smallest_angle_at_vertices(t_joined), 90.0, 1e-6);
  EXPECT_EQ(t_joined.pieces.size(), 4u); // A in two, what is left of B, its connector
}

// Joining shallow junctions in dense random networks (docs/scene.md, "Shallow crossings": 60
// joints of two sets, 60 and 150 degrees +-5, in a unit square, tol 0.005, 20 seeds): it never
// makes the sharpest junction sharper, never splits the network into more pieces, and over the
// seeds lifts the median of the sharpest junction's angle (printed: the figures of the docs).
TEST(JointSets, JoiningShallowJunctionsNeverSharpensOrSplitsARandomNetwork) {
  const auto box = square(0.0, 0.0, 1.0);
  std::vector<double> drawn_angles, joined_angles;
  for (int seed = 0; seed < 20; ++seed) {
    JointRng rng(static_cast<std::uint64_t>(seed));
    std::vector<Segment> joints;
    for (int k = 0; k < 60; ++k) {
      const double angle =
          ((k % 2 ? 60.0 : 150.0) + 10.0 * (rng.uniform() - 0.5)) * std::numbers::pi / 180.0;
      const double half = 0.5 * (0.2 + 0.4 * rng.uniform()), cx = rng.uniform(), cy = rng.uniform();
      const Segment s{{cx - half * std::cos(angle), cy - half * std::sin(angle)},
                      {cx + half * std::cos(angle), cy + half * std::sin(angle)}};
      for (const auto& part : clip_to_region(s, box, 1e-12))
        joints.push_back(part);
    }
    const JointNetwork drawn = build_network({{joints, 0.0, 0.005, 0.0}}, box, 1e-12);
    const JointNetwork joined = build_network({{joints, 0.0, 0.005, 15.0}}, box, 1e-12);
    drawn_angles.push_back(smallest_angle_at_vertices(drawn));
    joined_angles.push_back(smallest_angle_at_vertices(joined));
    EXPECT_GE(joined_angles.back(), drawn_angles.back() - 1e-9) << "seed " << seed;
    EXPECT_LE(network_parts(joined), network_parts(drawn)) << "seed " << seed;
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  std::printf("sharpest junction: as drawn %.1f-%.1f deg (median %.1f), joined %.1f-%.1f deg "
              "(median %.1f)\n",
              *std::min_element(drawn_angles.begin(), drawn_angles.end()),
              *std::max_element(drawn_angles.begin(), drawn_angles.end()), median(drawn_angles),
              *std::min_element(joined_angles.begin(), joined_angles.end()),
              *std::max_element(joined_angles.begin(), joined_angles.end()), median(joined_angles));
  EXPECT_GT(median(joined_angles), median(drawn_angles));
}

// Dangling ends shorter than min_length go; long ones, and short pieces ending on the
// boundary, stay.
TEST(JointSets, ShortDanglingEndsAreDropped) {
  const auto box = square(0.0, 0.0, 1.0);
  const std::vector<Segment> joints = {{{0.0, 0.5}, {1.0, 0.5}},   // across
                                       {{0.5, 0.0}, {0.5, 0.52}},  // overshoots by 0.02
                                       {{0.8, 0.45}, {0.8, 1.0}},  // overshoots by 0.05 below
                                       {{0.2, 0.5}, {0.2, 0.51}}}; // shorter than min_length
  const auto net = build_network({{joints, 0.03, 0.0}}, box, 1e-12);
  double total = 0.0;
  for (const auto& p : net.pieces)
    total += length({net.vertices[p[0]], net.vertices[p[1]]});
  // kept: the line (1), x = 0.5 up to the crossing (0.5), x = 0.8 whole (0.55)
  EXPECT_NEAR(total, 1.0 + 0.5 + 0.55, 1e-12);
  // x = 0.99 cuts y = 0.5 0.01 from the boundary: that piece ends on the boundary and stays
  const auto edge = build_network(
      {{{{{0.0, 0.5}, {1.0, 0.5}}, {{0.99, 0.0}, {0.99, 1.0}}}, 0.03, 0.0}}, box, 1e-12);
  EXPECT_EQ(edge.pieces.size(), 4u);
}
