// The one union-find (components of known graphs) and the one mesh adjacency (twins of a small
// known mesh, boundary sides, every interior edge twinned once, twin of twin is self, node
// copies keeping the twins, meshes with overlapping surfaces refused) that topology, the model,
// contact, chambers and fragments share (SPEC 1).
#include "mesh_adjacency.hpp"
#include "union_find.hpp"

#include <gtest/gtest.h>

#include <map>
#include <random>
#include <set>
#include <stdexcept>

using namespace fdemcl;

namespace {

// Component labels by breadth-first search, numbered by smallest element: the reference.
std::vector<int> bfs_components(int n, const std::vector<std::pair<int, int>>& edges) {
  std::vector<std::vector<int>> next(n);
  for (auto [a, b] : edges) {
    next[a].push_back(b);
    next[b].push_back(a);
  }
  std::vector<int> label(n, -1);
  int count = 0;
  for (int s = 0; s < n; ++s) {
    if (label[s] >= 0) continue;
    std::vector<int> queue{s};
    label[s] = count;
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (int w : next[queue[q]])
        if (label[w] < 0) {
          label[w] = count;
          queue.push_back(w);
        }
    ++count;
  }
  return label;
}

// A square of nx x ny cells of two counter-clockwise triangles each.
std::vector<std::array<int, 3>> grid(int nx, int ny) {
  std::vector<std::array<int, 3>> t;
  const auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      t.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return t;
}

// The unit square cut into four triangles about its centre (node 4):
//   t0 = 0 1 4, t1 = 1 2 4, t2 = 2 3 4, t3 = 3 0 4.
const std::vector<std::array<int, 3>> fan = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};

} // namespace

TEST(UnionFind, ComponentsOfAKnownGraph) {
  // {0, 1, 2} a path, {3, 4}, {5, 6, 7} a cycle, {8} alone
  UnionFind sets(9);
  EXPECT_EQ(sets.size(), 9u);
  EXPECT_TRUE(sets.unite(0, 1));
  EXPECT_TRUE(sets.unite(2, 1));
  EXPECT_TRUE(sets.unite(3, 4));
  EXPECT_TRUE(sets.unite(5, 6));
  EXPECT_TRUE(sets.unite(6, 7));
  EXPECT_FALSE(sets.unite(7, 5)); // closes the cycle: one set already
  EXPECT_FALSE(sets.unite(2, 0));
  const std::vector<int> expected = {0, 0, 0, 1, 1, 2, 2, 2, 3};
  for (int a = 0; a < 9; ++a)
    for (int b = 0; b < 9; ++b)
      EXPECT_EQ(sets.same(a, b), expected[a] == expected[b]) << a << " " << b;
  std::set<int> roots;
  for (int a = 0; a < 9; ++a) {
    const int r = sets.find(a);
    EXPECT_EQ(sets.find(r), r); // a root is its own root
    roots.insert(r);
  }
  EXPECT_EQ(roots.size(), 4u);
}

TEST(UnionFind, AgreesWithBreadthFirstSearchOnARandomGraph) {
  const int n = 2000;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> node(0, n - 1);
  std::vector<std::pair<int, int>> edges;
  for (int e = 0; e < 1500; ++e)
    edges.emplace_back(node(rng), node(rng));
  UnionFind sets(n);
  for (auto [a, b] : edges)
    sets.unite(a, b);
  const auto label = bfs_components(n, edges);
  // same set exactly when same component: compare each element with its component's first
  std::map<int, int> first;
  for (int i = 0; i < n; ++i) {
    const auto [it, fresh] = first.emplace(label[i], i);
    EXPECT_TRUE(sets.same(i, it->second));
  }
  std::set<int> roots;
  for (int i = 0; i < n; ++i)
    roots.insert(sets.find(i));
  EXPECT_EQ(roots.size(), first.size());
}

TEST(MeshAdjacency, TwinsOfAKnownMesh) {
  const MeshAdjacency adj(fan, 5);
  ASSERT_EQ(adj.n_halfedges(), 12u);
  // half-edge 3 t + k runs from corner k to corner k + 1
  EXPECT_EQ(adj.from(1), 1);
  EXPECT_EQ(adj.to(1), 4);
  EXPECT_EQ(adj.from(2), 4);
  EXPECT_EQ(adj.to(2), 0);
  // the spokes: 1 -> 4 (t0) and 4 -> 1 (t1), 4 -> 0 (t0) and 0 -> 4 (t3), ...
  const std::vector<int> twin = {-1, 5, 10, -1, 8, 1, -1, 11, 4, -1, 2, 7};
  for (int h = 0; h < 12; ++h)
    EXPECT_EQ(adj.twin(h), twin[h]) << "half-edge " << h;
  // the square's sides are the boundary
  for (int h : {0, 3, 6, 9})
    EXPECT_EQ(adj.twin(h), MeshAdjacency::none);
  EXPECT_EQ(MeshAdjacency::triangle(11), 3);
  EXPECT_EQ(MeshAdjacency::next(5), 3);
  EXPECT_EQ(MeshAdjacency::next(4), 5);
}

TEST(MeshAdjacency, CornersAndHalfEdgeLookup) {
  const MeshAdjacency adj(fan, 5);
  const auto centre = adj.corners(4);
  EXPECT_EQ(std::vector<int>(centre.begin(), centre.end()), (std::vector<int>{2, 5, 8, 11}));
  const auto corner = adj.corners(0);
  EXPECT_EQ(std::vector<int>(corner.begin(), corner.end()), (std::vector<int>{0, 10}));
  EXPECT_EQ(adj.halfedge(1, 4), 1);
  EXPECT_EQ(adj.halfedge(4, 1), 5);
  EXPECT_EQ(adj.halfedge(1, 0), MeshAdjacency::none); // only 0 -> 1 exists
  EXPECT_EQ(adj.halfedge(0, 2), MeshAdjacency::none); // no such edge
  // either way, the half-edge in the triangle of smaller index
  EXPECT_EQ(adj.edge(4, 1), 1);
  EXPECT_EQ(adj.edge(1, 4), 1);
  EXPECT_EQ(adj.edge(0, 3), 9);
  EXPECT_EQ(adj.edge(0, 2), MeshAdjacency::none);
}

TEST(MeshAdjacency, EveryInteriorEdgeIsTwinnedOnceAndTwinOfTwinIsSelf) {
  const int nx = 7, ny = 5;
  const auto tri = grid(nx, ny);
  const MeshAdjacency adj(tri, (nx + 1) * (ny + 1));
  // the reference: mesh edge -> half-edges beside it
  std::map<std::pair<int, int>, std::vector<int>> beside;
  for (std::size_t t = 0; t < tri.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = tri[t][k], b = tri[t][(k + 1) % 3];
      beside[{std::min(a, b), std::max(a, b)}].push_back(3 * static_cast<int>(t) + k);
    }
  int boundary = 0, interior = 0;
  for (const auto& [edge, hs] : beside) {
    ASSERT_LE(hs.size(), 2u);
    if (hs.size() == 1) {
      ++boundary;
      EXPECT_EQ(adj.twin(hs[0]), MeshAdjacency::none);
    } else {
      ++interior;
      EXPECT_EQ(adj.twin(hs[0]), hs[1]);
      EXPECT_EQ(adj.twin(hs[1]), hs[0]);
    }
  }
  EXPECT_EQ(boundary, 2 * (nx + ny));
  int twinned = 0;
  for (int h = 0; h < static_cast<int>(adj.n_halfedges()); ++h) {
    const int g = adj.twin(h);
    if (g == MeshAdjacency::none) continue;
    ++twinned;
    EXPECT_EQ(adj.twin(g), h);
    EXPECT_NE(MeshAdjacency::triangle(g), MeshAdjacency::triangle(h));
    EXPECT_EQ(adj.from(g), adj.to(h)); // the same edge, the other way
    EXPECT_EQ(adj.to(g), adj.from(h));
  }
  EXPECT_EQ(twinned, 2 * interior);
}

TEST(MeshAdjacency, RenumberedKeepsTheTwins) {
  const MeshAdjacency adj(fan, 5);
  // every triangle on its own copies, as in a fracture region: no node shared any more
  std::vector<std::array<int, 3>> split;
  for (int t = 0; t < 4; ++t)
    split.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  const MeshAdjacency copies = adj.renumbered(split, 12);
  for (int h = 0; h < 12; ++h) {
    EXPECT_EQ(copies.twin(h), adj.twin(h));
    EXPECT_EQ(copies.from(h), h);
    const auto c = copies.corners(h);
    EXPECT_EQ(std::vector<int>(c.begin(), c.end()), std::vector<int>{h});
  }
  EXPECT_EQ(copies.halfedge(3, 4), 3);
  EXPECT_EQ(copies.halfedge(1, 3), MeshAdjacency::none);
  EXPECT_THROW(adj.renumbered({{0, 1, 2}}, 3), std::invalid_argument);
}

TEST(MeshAdjacency, OverlappingSurfacesAreRefused) {
  // two triangles on the same side of 0 -> 1
  EXPECT_THROW(MeshAdjacency({{0, 1, 2}, {0, 1, 3}}, 4), std::invalid_argument);
  // three triangles beside 0 - 1
  EXPECT_THROW(MeshAdjacency({{0, 1, 2}, {1, 0, 3}, {1, 0, 4}}, 5), std::invalid_argument);
  try {
    MeshAdjacency({{0, 1, 2}, {1, 0, 3}, {1, 0, 4}}, 5);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("edge 0-1 has 3 triangles beside it"), std::string::npos)
        << e.what();
  }
}
