// The mesh as gmsh gives it: nodes, counter-clockwise triangles with their region, and the
// edges of every physical curve. Topology changes (node splitting, joints) come later.
#pragma once

#include "scene.hpp"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace fdemcl {

struct Mesh {
  std::vector<std::array<double, 2>> nodes;
  std::vector<std::array<int, 3>> triangles;                     // counter-clockwise
  std::vector<int> triangle_region;                              // index into regions
  std::vector<std::string> regions;                              // names of physical surfaces
  std::map<std::string, std::vector<std::array<int, 2>>> curves; // physical curve -> edges

  int region_index(const std::string& name) const; // -1 when absent
};

// Meshes the scene's .geo (setting `size` and the scene's parameters as gmsh numbers first) or
// reads its .msh, then orders triangles and nodes for locality (along a Z-order curve; nodes
// in no triangle dropped). Throws InputError naming the scene file and mesh.file when the file is
// missing or unreadable, or yields no triangles in named physical surfaces, and naming
// mesh.size or mesh.max_triangles when the mesh would have, or has, more triangles than
// max_triangles(scene). Unless `quiet`, a line on stderr every few seconds while gmsh meshes.
Mesh load_mesh(const Scene& scene, bool quiet = false);

// mesh.max_triangles, or by default the triangles this machine's memory holds.
long max_triangles(const Scene& scene);

} // namespace fdemcl
