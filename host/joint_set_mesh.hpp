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
// mesh conforms. Where a joint ends on the region's boundary, the boundary is split there: with
// the built-in kernel the line is split and the surfaces bounded by it are rebuilt on the
// pieces (gmsh 4.8 cannot embed a point in a curve); with OpenCASCADE its fragment does it,
// curved curves too. Every physical group keeps its tag and name, every size field's curve and
// surface lists follow the split entities. Each set's lines form the physical curve
// joint_set_curve(k). Throws InputError naming joint_set.N.KEY: a region that is no physical
// surface or not a plane surface, a set with no joint in its region, a joint ending on a curved
// boundary of the built-in kernel.
void embed_joint_sets(const Scene& scene);

} // namespace fdemcl
