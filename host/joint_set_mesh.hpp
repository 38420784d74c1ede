// Joint sets into the gmsh model (docs/scene.md [[joint_set]]): called between loading a .geo
// and meshing it, inside mesh.cpp's gmsh session.
#pragma once

#include "scene.hpp"

#include <string>

namespace fdemcl {

// The physical curve that holds the joints of [[joint_set]] `index`.
std::string joint_set_curve(std::size_t index);

// Generates the scene's joint sets in their regions (joint_sets.hpp) and puts the network into
// the current gmsh model: a point per vertex, a line per piece, embedded in its surface so the
// mesh conforms; where a joint ends on the region's boundary, the boundary line is split there
// and the surfaces bounded by it are rebuilt on the pieces (gmsh 4.8 cannot embed a point in a
// curve), keeping every physical group's tag and name. Each set's lines form the physical curve
// joint_set_curve(k). Throws InputError naming joint_set.N.KEY: a region that is no physical
// surface or not a plane surface, a set with no joint in its region, a joint ending on a curved
// boundary (only straight boundaries are split exactly).
void embed_joint_sets(const Scene& scene);

} // namespace fdemcl
