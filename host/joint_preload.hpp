// The preload of joint elements in a rock under initial stress (docs/physics.md 3.4). A joint
// between prestressed triangles must carry the traction sigma0 n from the first step: each
// triangle pushes its face with sigma0, and a joint that starts at zero traction resists only
// once it has deformed, so the faces spring apart and along each other at the start. With
// tensile_strength = 0 that start alone broke 914 of the 2,447 joint-set elements of bench_blast's
// coarse mesh in 2 ms with no hole fired. Each joint therefore starts at the opening and slip
// at which its own law carries sigma0 n, which the kernels add to its faces' separation.
#pragma once

#include "model.hpp"

#include <array>
#include <string>
#include <vector>

namespace fdemcl {

// The traction sigma0 n on a joint whose face A runs a0 -> a1 along `ref` (n its normal towards
// A, SPEC 3): normal (tension > 0) and shear (along a0 -> a1) of the stress (sxx, syy, sxy).
std::array<double, 2> joint_traction(const std::array<double, 3>& sigma0,
                                     const std::array<double, 2>& ref);

// The in-situ traction on joint e of a model with an initial stress: joint_traction of the mean
// initial stress of the two triangles it joins.
std::array<double, 2> in_situ_traction(const Model& model, const Joint4& e);

// The opening and slip at which a point of joint model `m`, of reference length h0, carries
// the traction (sigma, tau) intact (a cohesive point beyond its strength: at its peak).
std::array<double, 2> joint_preload(const JointModel& m, double h0,
                                    const std::array<double, 2>& traction);

// The energy per unit length a point of that joint stores at the preload (opening, slip), intact
// or, for a joint that starts failed, failed: what the joints' sums count at the first sample.
double joint_preload_energy(const JointModel& m, double h0, const std::array<double, 2>& preload,
                            bool failed);

// What `fdemcl info` says of the preloads of a model with an initial stress (empty without): the
// largest closure and slip, and a warning counting the joints whose in-situ traction exceeds their
// strength (linear ones fail in the first step, cohesive ones start at their peak; the first such
// joint's position is given).
std::vector<std::string> joint_preload_notes(const Model& model);

} // namespace fdemcl
