// Node splitting and joint insertion (SPEC 1): joint curves (through-going, with a tip,
// crossing), fracture regions, the two together, curves rewritten, and the invariants every
// joint element must satisfy (coincident ends, triangle A on the left).
#include "mesh.hpp"
#include "model.hpp"
#include "scene.hpp"
#include "test_support.hpp"
#include "topology.hpp"
#include "union_find.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

using namespace fdemcl;
using fdemcl::testing::grid_mesh;

namespace {

const std::string data_dir = FDEMCL_SOURCE_DIR "/tests/data/";

Material rock(const std::string& region) {
  Material m;
  m.region = region;
  m.density = 2650.0;
  m.young = 20.0e9;
  m.poisson = 0.25;
  return m;
}

Material fractured(const std::string& region) {
  Material m = rock(region);
  m.fracture = FractureModel::linear;
  m.joint.model = FractureModel::linear;
  m.joint.kn = 6.0e9;
  m.joint.ks = 3.0e9;
  return m;
}

Joint joint_on(const std::string& curve) {
  Joint j;
  j.curve = curve;
  j.params.kn = 1.0e10;
  j.params.ks = 5.0e9;
  return j;
}

Scene scene_for(const std::string& geo, double size = 0.1) {
  Scene s;
  s.file = "topology.toml";
  s.mesh.file = data_dir + geo;
  s.mesh.size = size;
  s.materials.push_back(rock("rock"));
  return s;
}

using Edge = std::pair<int, int>;
Edge key(int a, int b) {
  return {std::min(a, b), std::max(a, b)};
}

// Mesh edge -> triangles beside it.
std::map<Edge, std::vector<int>> edge_triangles(const Mesh& mesh) {
  std::map<Edge, std::vector<int>> e;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      e[key(mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3])].push_back(static_cast<int>(t));
  return e;
}

std::set<int> curve_nodes(const Mesh& mesh, const std::string& curve) {
  std::set<int> nodes;
  for (const auto& e : mesh.curves.at(curve))
    nodes.insert(e.begin(), e.end());
  return nodes;
}

double cross(const std::array<double, 2>& o, const std::array<double, 2>& a,
             const std::array<double, 2>& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

std::array<double, 2> centroid(const Mesh& mesh, int t) {
  std::array<double, 2> c{};
  for (int n : mesh.triangles[t])
    for (int d = 0; d < 2; ++d)
      c[d] += mesh.nodes[n][d] / 3.0;
  return c;
}

double total_area(const Mesh& mesh) {
  double a = 0;
  for (const auto& t : mesh.triangles)
    a += 0.5 * cross(mesh.nodes[t[0]], mesh.nodes[t[1]], mesh.nodes[t[2]]);
  return a;
}

// Pieces of the mesh held together by shared nodes.
int components(const Mesh& mesh) {
  UnionFind pieces(mesh.nodes.size());
  for (const auto& t : mesh.triangles)
    for (int k = 1; k < 3; ++k)
      pieces.unite(t[k], t[0]);
  std::set<int> roots;
  for (const auto& t : mesh.triangles)
    roots.insert(pieces.find(t[0]));
  return static_cast<int>(roots.size());
}

// True when triangle t runs a -> b counter-clockwise.
bool runs(const Mesh& mesh, int t, int a, int b) {
  const auto& n = mesh.triangles[t];
  for (int k = 0; k < 3; ++k)
    if (n[k] == a && n[(k + 1) % 3] == b) return true;
  return false;
}

int copies_of(const Topology& topo, int node) {
  return static_cast<int>(std::count(topo.node_origin.begin(), topo.node_origin.end(), node));
}

int node_at(const Mesh& mesh, double x, double y) {
  for (std::size_t i = 0; i < mesh.nodes.size(); ++i)
    if (std::hypot(mesh.nodes[i][0] - x, mesh.nodes[i][1] - y) < 1e-9) return static_cast<int>(i);
  return -1;
}

// The adjacency a split keeps: the twins of the input mesh (each interior edge twinned once,
// twin of twin is self, none on the outer boundary), on the node copies; a joint's faces are
// each other's twins, and only there do twins stop sharing nodes.
void expect_adjacency(const Mesh& in, const Topology& topo) {
  const MeshAdjacency& adj = topo.adjacency;
  const Mesh& out = topo.mesh;
  ASSERT_EQ(adj.n_halfedges(), 3 * in.triangles.size());
  const auto beside = edge_triangles(in);
  std::set<int> faces;
  for (const auto& j : topo.joints) {
    const auto [a0, a1, b0, b1] = j.nodes;
    EXPECT_EQ(MeshAdjacency::triangle(j.faces[0]), j.triangle_a);
    EXPECT_EQ(MeshAdjacency::triangle(j.faces[1]), j.triangle_b);
    EXPECT_EQ(adj.twin(j.faces[0]), j.faces[1]);
    EXPECT_EQ(adj.from(j.faces[0]), a0);
    EXPECT_EQ(adj.to(j.faces[0]), a1);
    EXPECT_EQ(adj.from(j.faces[1]), b1);
    EXPECT_EQ(adj.to(j.faces[1]), b0);
    EXPECT_TRUE(faces.insert(j.faces[0]).second); // a side is one joint's face at most
    EXPECT_TRUE(faces.insert(j.faces[1]).second);
  }
  for (int h = 0; h < static_cast<int>(adj.n_halfedges()); ++h) {
    const int t = h / 3, k = h % 3;
    EXPECT_EQ(adj.from(h), out.triangles[t][k]);
    const int a = in.triangles[t][k], b = in.triangles[t][(k + 1) % 3];
    const std::size_t n = beside.at(key(a, b)).size();
    const int g = adj.twin(h);
    EXPECT_EQ(g == MeshAdjacency::none, n == 1) << "half-edge " << h;
    if (g == MeshAdjacency::none) continue;
    EXPECT_EQ(adj.twin(g), h);
    EXPECT_EQ(topo.node_origin[adj.from(g)], b);
    EXPECT_EQ(topo.node_origin[adj.to(g)], a);
    if (!faces.count(h)) { // uncut: the two sides share their node copies
      EXPECT_EQ(adj.from(g), adj.to(h));
      EXPECT_EQ(adj.to(g), adj.from(h));
    }
  }
  for (std::size_t v = 0; v < out.nodes.size(); ++v)
    for (int c : adj.corners(static_cast<int>(v)))
      EXPECT_EQ(out.triangles[c / 3][c % 3], static_cast<int>(v));
}

// What every split must satisfy: copies where their origins are, triangles on the copies of
// their own nodes (so still counter-clockwise), every copy used, and joint elements whose ends
// coincide, with A on the left of a0 -> a1 and B on the right.
void expect_consistent(const Mesh& in, const Topology& topo) {
  const Mesh& out = topo.mesh;
  ASSERT_EQ(topo.node_origin.size(), out.nodes.size());
  EXPECT_TRUE(std::is_sorted(topo.node_origin.begin(), topo.node_origin.end()));
  for (std::size_t i = 0; i < out.nodes.size(); ++i)
    EXPECT_EQ(out.nodes[i], in.nodes[topo.node_origin[i]]);
  ASSERT_EQ(out.triangles.size(), in.triangles.size());
  EXPECT_EQ(out.triangle_region, in.triangle_region);
  EXPECT_EQ(out.regions, in.regions);
  std::vector<int> used(out.nodes.size(), 0);
  for (std::size_t t = 0; t < in.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(topo.node_origin[out.triangles[t][k]], in.triangles[t][k]);
      ++used[out.triangles[t][k]];
    }
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0);
  EXPECT_NEAR(total_area(out), total_area(in), 1e-12);
  for (const auto& j : topo.joints) {
    const auto [a0, a1, b0, b1] = j.nodes;
    EXPECT_EQ(out.nodes[a0], out.nodes[b0]);
    EXPECT_EQ(out.nodes[a1], out.nodes[b1]);
    EXPECT_NE(out.nodes[a0], out.nodes[a1]);
    EXPECT_NE(j.triangle_a, j.triangle_b);
    EXPECT_TRUE(runs(out, j.triangle_a, a0, a1));
    EXPECT_TRUE(runs(out, j.triangle_b, b1, b0));
    EXPECT_GT(cross(out.nodes[a0], out.nodes[a1], centroid(out, j.triangle_a)), 0);
    EXPECT_LT(cross(out.nodes[a0], out.nodes[a1], centroid(out, j.triangle_b)), 0);
  }
  expect_adjacency(in, topo);
}

} // namespace

TEST(Topology, WithoutJointsOrFractureRegionsTheMeshIsUnchanged) {
  const Scene scene = scene_for("square.geo");
  const Mesh mesh = load_mesh(scene);
  const Topology topo = split_mesh(scene, mesh);
  EXPECT_EQ(topo.mesh.nodes, mesh.nodes);
  EXPECT_EQ(topo.mesh.triangles, mesh.triangles);
  EXPECT_EQ(topo.mesh.curves, mesh.curves);
  EXPECT_TRUE(topo.joints.empty());
  std::vector<int> identity(mesh.nodes.size());
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(topo.node_origin, identity);
  expect_adjacency(mesh, topo);
}

// gmsh keeps its parser's numbers between sessions in one process: a scene's mesh.parameters
// must reach its own .geo and no later one (blast_small.geo takes W and H only if they do not
// exist yet, 3 m by default).
TEST(Topology, MeshParametersReachTheirOwnSceneOnly) {
  const double hole = 3.14159265358979 * 0.05 * 0.05;
  Scene small = scene_for("blast_small.geo", 0.3);
  small.mesh.parameters = {{"W", 1.0}, {"H", 2.0}};
  EXPECT_NEAR(total_area(load_mesh(small)), 1.0 * 2.0 - hole, 0.01); // the wall is a polygon
  const Scene plain = scene_for("blast_small.geo", 0.3);
  EXPECT_NEAR(total_area(load_mesh(plain)), 3.0 * 3.0 - hole, 0.01);
}

TEST(Topology, ThroughGoingJointSplitsEveryNodeOnItAndCutsTheBodyInTwo) {
  Scene scene = scene_for("topo_joint_square.geo");
  scene.joints.push_back(joint_on("joint"));
  const Mesh mesh = load_mesh(scene);
  const Topology topo = split_mesh(scene, mesh);
  expect_consistent(mesh, topo);
  const auto& line = mesh.curves.at("joint");
  const auto line_nodes = curve_nodes(mesh, "joint");
  ASSERT_GE(line.size(), 8u);
  EXPECT_EQ(line_nodes.size(), line.size() + 1); // an open line
  // every node of the line, its two ends on the outer boundary included, gets a second copy
  EXPECT_EQ(topo.mesh.nodes.size(), mesh.nodes.size() + line_nodes.size());
  for (int n : line_nodes)
    EXPECT_EQ(copies_of(topo, n), 2);
  ASSERT_EQ(topo.joints.size(), line.size());
  std::set<Edge> joint_edges, line_edges;
  for (const auto& e : line)
    line_edges.insert(key(e[0], e[1]));
  for (const auto& j : topo.joints) {
    EXPECT_EQ(j.source, 0);
    joint_edges.insert(key(topo.node_origin[j.nodes[0]], topo.node_origin[j.nodes[1]]));
    // A is on one side of the line all along: the curve runs from y = 0 to y = 1 (Line(7)),
    // so A, on its left, is the half x < 0.5
    EXPECT_LT(centroid(topo.mesh, j.triangle_a)[0], 0.5);
    EXPECT_GT(centroid(topo.mesh, j.triangle_b)[0], 0.5);
    for (int k : {0, 2})
      EXPECT_LT(topo.mesh.nodes[j.nodes[k]][1], topo.mesh.nodes[j.nodes[k + 1]][1]);
  }
  EXPECT_EQ(joint_edges, line_edges);
  EXPECT_EQ(components(mesh), 1);
  EXPECT_EQ(components(topo.mesh), 2); // only the joints hold the halves together
  // lumped mass is conserved: rho times the square's area
  const Model model = build_model(scene, topo);
  const double mass = std::accumulate(model.mass.begin(), model.mass.end(), 0.0);
  EXPECT_NEAR(mass, 2650.0 * 1.0, 1e-9 * 2650.0);
}

TEST(Topology, JointTipInsideTheRockIsNotSplit) {
  Scene scene = scene_for("topo_edge_crack.geo");
  scene.joints.push_back(joint_on("crack"));
  const Mesh mesh = load_mesh(scene);
  const Topology topo = split_mesh(scene, mesh);
  expect_consistent(mesh, topo);
  const auto& crack = mesh.curves.at("crack");
  ASSERT_GE(crack.size(), 5u);
  const int tip = node_at(mesh, 0.6, 0.5), mouth = node_at(mesh, 0.0, 0.5);
  ASSERT_GE(tip, 0);
  ASSERT_GE(mouth, 0);
  EXPECT_EQ(copies_of(topo, tip), 1);
  EXPECT_EQ(copies_of(topo, mouth), 2); // opens at the free surface
  for (int n : curve_nodes(mesh, "crack"))
    EXPECT_EQ(copies_of(topo, n), n == tip ? 1 : 2);
  EXPECT_EQ(topo.mesh.nodes.size(), mesh.nodes.size() + crack.size());
  ASSERT_EQ(topo.joints.size(), crack.size());
  int at_tip = 0;
  for (const auto& j : topo.joints) {
    const auto [a0, a1, b0, b1] = j.nodes;
    const bool tip_joint = topo.node_origin[a0] == tip || topo.node_origin[a1] == tip;
    EXPECT_EQ(a0 == b0 || a1 == b1, tip_joint);
    if (tip_joint) {
      ++at_tip;
      EXPECT_EQ(topo.node_origin[a0] == tip ? a0 == b0 : a1 == b1, true);
    }
  }
  EXPECT_EQ(at_tip, 1);
  EXPECT_EQ(components(topo.mesh), 1); // the rock beyond the tip holds together
}

TEST(Topology, CrossingJointsGiveTheCrossingNodeFourCopies) {
  Scene scene = scene_for("topo_cross.geo");
  scene.joints.push_back(joint_on("joint1"));
  scene.joints.push_back(joint_on("joint2"));
  const Mesh mesh = load_mesh(scene);
  const Topology topo = split_mesh(scene, mesh);
  expect_consistent(mesh, topo);
  const std::size_t e1 = mesh.curves.at("joint1").size(), e2 = mesh.curves.at("joint2").size();
  ASSERT_GE(e1, 4u);
  ASSERT_GE(e2, 4u);
  const int crossing = node_at(mesh, 0.5, 0.5);
  ASSERT_GE(crossing, 0);
  EXPECT_EQ(copies_of(topo, crossing), 4);
  for (auto [x, y] : {std::pair{0.2, 0.2}, {0.8, 0.8}, {0.8, 0.2}, {0.2, 0.8}})
    EXPECT_EQ(copies_of(topo, node_at(mesh, x, y)), 1) << x << ", " << y;
  // crossing +3, four tips +0, every other node of the lines +1
  EXPECT_EQ(topo.mesh.nodes.size(), mesh.nodes.size() + e1 + e2 - 1);
  ASSERT_EQ(topo.joints.size(), e1 + e2);
  for (std::size_t i = 0; i < topo.joints.size(); ++i)
    EXPECT_EQ(topo.joints[i].source, i < e1 ? 0 : 1); // in scene order
  // the four joints at the crossing use four different copies on each side
  std::set<int> at_crossing;
  for (const auto& j : topo.joints)
    for (int n : j.nodes)
      if (topo.node_origin[n] == crossing) at_crossing.insert(n);
  EXPECT_EQ(at_crossing.size(), 4u);
  EXPECT_EQ(components(topo.mesh), 1);
}

TEST(Topology, FractureRegionGivesEveryTriangleItsOwnNodes) {
  Scene scene = scene_for("square.geo");
  scene.materials[0] = fractured("rock");
  const Mesh mesh = load_mesh(scene);
  const Topology topo = split_mesh(scene, mesh);
  expect_consistent(mesh, topo);
  const std::size_t n_tri = mesh.triangles.size();
  std::size_t boundary = 0;
  for (const char* c : {"bottom", "right", "top", "left"})
    boundary += mesh.curves.at(c).size();
  EXPECT_EQ(topo.mesh.nodes.size(), 3 * n_tri);
  EXPECT_EQ(topo.joints.size(), (3 * n_tri - boundary) / 2);
  EXPECT_EQ(static_cast<int>(n_tri), components(topo.mesh));
  for (const auto& j : topo.joints) {
    EXPECT_EQ(j.source, -1); // -1 - material index 0
    EXPECT_LT(j.triangle_a, j.triangle_b);
  }
}

TEST(Topology, FractureRegionNextToContinuumCutsTheirInterface) {
  // columns 0-3 continuum rock, 4-7 a fracture region
  const Mesh mesh = grid_mesh(8, 6, 0.1, {"rock", "frac"}, [](int i) { return i < 4 ? 0 : 1; });
  Scene scene;
  scene.file = "topology.toml";
  scene.materials = {rock("rock"), fractured("frac")};
  const Topology topo = split_mesh(scene, mesh);
  expect_consistent(mesh, topo);
  // the continuum keeps its 5 x 7 shared nodes; each of the 48 fracture triangles has its own
  EXPECT_EQ(topo.mesh.nodes.size(), 5u * 7u + 3u * 48u);
  std::size_t expected = 0; // interior edges beside at least one fracture triangle
  for (const auto& [e, t] : edge_triangles(mesh))
    if (t.size() == 2 && (mesh.triangle_region[t[0]] == 1 || mesh.triangle_region[t[1]] == 1))
      ++expected;
  EXPECT_EQ(topo.joints.size(), expected);
  EXPECT_EQ(components(topo.mesh), 1 + 48);
  for (const auto& j : topo.joints)
    EXPECT_EQ(j.source, -2); // -1 - material index 1
}

TEST(Topology, JointCurveWinsOverTheFractureRegionOnItsEdges) {
  const Mesh mesh = grid_mesh(8, 6, 0.1, {"rock", "frac"}, [](int i) { return i < 4 ? 0 : 1; });
  Scene scene;
  scene.file = "topology.toml";
  scene.materials = {rock("rock"), fractured("frac")};
  scene.joints.push_back(joint_on("row3")); // y = 0.3, across both regions
  const Topology topo = split_mesh(scene, mesh);
  expect_consistent(mesh, topo);
  std::set<Edge> row;
  for (const auto& e : mesh.curves.at("row3"))
    row.insert(key(e[0], e[1]));
  std::size_t fracture_edges = 0; // interior edges beside a fracture triangle, off the curve
  for (const auto& [e, t] : edge_triangles(mesh))
    if (t.size() == 2 && !row.count(e) &&
        (mesh.triangle_region[t[0]] == 1 || mesh.triangle_region[t[1]] == 1))
      ++fracture_edges;
  std::set<Edge> joint_edges;
  std::size_t from_region = 0;
  for (const auto& j : topo.joints) {
    const Edge e = key(topo.node_origin[j.nodes[0]], topo.node_origin[j.nodes[1]]);
    EXPECT_EQ(j.source, row.count(e) ? 0 : -2);
    if (j.source == 0) joint_edges.insert(e);
    if (j.source == -2) ++from_region;
  }
  EXPECT_EQ(joint_edges, row);
  EXPECT_EQ(from_region, fracture_edges);
  EXPECT_EQ(topo.joints.size(), row.size() + fracture_edges);
  // the continuum's 35 nodes, the 5 nodes of y = 0.3 in it split once more (x = 0 opens at the
  // boundary, x = 0.4 is also on the interface), and 3 nodes for each fracture triangle
  EXPECT_EQ(topo.mesh.nodes.size(), 35u + 5u + 3u * 48u);
  EXPECT_EQ(components(topo.mesh), 2 + 48); // the continuum is cut in two
}

TEST(Topology, CurvesAreRewrittenOntoTheCopies) {
  Scene scene = scene_for("topo_joint_square.geo");
  scene.joints.push_back(joint_on("joint"));
  const Mesh mesh = load_mesh(scene);
  const Topology topo = split_mesh(scene, mesh);
  const Mesh& out = topo.mesh;
  const auto sides = edge_triangles(out);
  // outer boundary curves: one edge each, still on the boundary, the outward normal (right of
  // a -> b once a -> b runs the way its triangle does, as model.cpp orients them) pointing out
  const std::map<std::string, std::array<double, 2>> outward = {
      {"bottom", {0, -1}}, {"right", {1, 0}}, {"top", {0, 1}}, {"left", {-1, 0}}};
  for (const auto& [name, n] : outward) {
    const auto& edges = out.curves.at(name);
    EXPECT_EQ(edges.size(), mesh.curves.at(name).size()) << name;
    double length = 0;
    for (const auto& e : edges) {
      const auto it = sides.find(key(e[0], e[1]));
      ASSERT_NE(it, sides.end());
      ASSERT_EQ(it->second.size(), 1u) << name;
      const int t = it->second[0];
      const int a = runs(out, t, e[0], e[1]) ? e[0] : e[1], b = a == e[0] ? e[1] : e[0];
      const auto& xa = out.nodes[a];
      const auto& xb = out.nodes[b];
      const double len = std::hypot(xb[0] - xa[0], xb[1] - xa[1]);
      EXPECT_NEAR(((xb[1] - xa[1]) * n[0] - (xb[0] - xa[0]) * n[1]) / len, 1.0, 1e-12) << name;
      length += len;
    }
    EXPECT_NEAR(length, 1.0, 1e-12) << name;
  }
  // the joint curve now has both faces, each a free surface of the split mesh
  const auto& faces = out.curves.at("joint");
  EXPECT_EQ(faces.size(), 2 * mesh.curves.at("joint").size());
  int left = 0, right = 0;
  for (const auto& e : faces) {
    const auto it = sides.find(key(e[0], e[1]));
    ASSERT_NE(it, sides.end());
    ASSERT_EQ(it->second.size(), 1u);
    (centroid(out, it->second[0])[0] < 0.5 ? left : right)++;
  }
  EXPECT_EQ(left, right);
}

TEST(Topology, JointCurveMustExistAndCrossTheRock) {
  Scene scene = scene_for("topo_joint_square.geo");
  const Mesh mesh = load_mesh(scene);
  scene.joints.push_back(joint_on("fault"));
  try {
    split_mesh(scene, mesh);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("topology.toml"), std::string::npos) << what;
    EXPECT_NE(what.find("joint.0.curve"), std::string::npos) << what;
    EXPECT_NE(what.find("\"fault\""), std::string::npos) << what;
    EXPECT_NE(what.find("\"bottom\""), std::string::npos) << what; // lists the mesh's curves
  }
  scene.joints[0] = joint_on("joint");
  scene.joints.push_back(joint_on("bottom")); // only on the outer boundary
  try {
    split_mesh(scene, mesh);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("joint.1.curve"), std::string::npos) << what;
    EXPECT_NE(what.find("no interior edge"), std::string::npos) << what;
  }
}

// The model keeps topology's adjacency: contact and chambers find a joint's triangles and the
// outer boundary there, not in maps of their own.
TEST(Topology, ModelKeepsTheAdjacencyAndEachJointsFaces) {
  Scene scene = scene_for("topo_cross.geo");
  scene.joints.push_back(joint_on("joint1"));
  scene.joints.push_back(joint_on("joint2"));
  const Mesh mesh = load_mesh(scene);
  const Topology topo = split_mesh(scene, mesh);
  const Model model = build_model(scene, topo);
  ASSERT_EQ(model.adjacency.n_halfedges(), 3 * model.n_triangles());
  ASSERT_EQ(model.halfedge_joint.size(), 3 * model.n_triangles());
  ASSERT_EQ(model.joints.size(), topo.joints.size());
  int joint_faces = 0;
  for (int h = 0; h < static_cast<int>(model.adjacency.n_halfedges()); ++h) {
    EXPECT_EQ(model.adjacency.twin(h), topo.adjacency.twin(h));
    const int j = model.halfedge_joint[h];
    if (j < 0) continue;
    ++joint_faces;
    const auto& f = model.joints[j].faces;
    EXPECT_TRUE(f[0] == h || f[1] == h);
  }
  EXPECT_EQ(joint_faces, 2 * static_cast<int>(model.joints.size()));
  for (std::size_t j = 0; j < model.joints.size(); ++j) {
    EXPECT_EQ(model.joints[j].faces, topo.joints[j].faces);
    for (int h : model.joints[j].faces)
      EXPECT_EQ(model.halfedge_joint[h], static_cast<int>(j));
  }
}

TEST(Topology, OverlappingSurfacesAreAnInputError) {
  Scene scene;
  scene.file = "topology.toml";
  scene.materials = {rock("rock")};
  Mesh mesh;
  mesh.nodes = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  mesh.triangles = {{0, 1, 2}, {0, 1, 3}}; // both to the left of 0 -> 1
  mesh.triangle_region = {0, 0};
  mesh.regions = {"rock"};
  for (bool fracture : {false, true}) {
    scene.materials[0] = fracture ? fractured("rock") : rock("rock");
    try {
      split_mesh(scene, mesh);
      FAIL() << "expected InputError";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("mesh.file"), std::string::npos) << what;
      EXPECT_NE(what.find("same side of their shared edge 0-1"), std::string::npos) << what;
    }
  }
}

// Timing on 10^6 triangles, all in a fracture region: run with --gtest_also_run_disabled_tests.
TEST(Topology, DISABLED_MillionTriangleFractureRegion) {
  const int nx = 1000, ny = 500;
  const Mesh mesh = grid_mesh(nx, ny, 0.01, {"rock"}, [](int) { return 0; });
  Scene scene;
  scene.materials = {fractured("rock")};
  const auto start = std::chrono::steady_clock::now();
  const Topology topo = split_mesh(scene, mesh);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("split_mesh: %zu triangles, %zu node copies, %zu joints in %.3f s\n",
              mesh.triangles.size(), topo.mesh.nodes.size(), topo.joints.size(), s);
  EXPECT_EQ(topo.mesh.nodes.size(), 3 * mesh.triangles.size());
  EXPECT_EQ(topo.joints.size(), (3 * mesh.triangles.size() - 2 * (nx + ny)) / 2);
}
