// The model's loads, supports and probes (SPEC 6), built from the scene onto the split mesh:
// boundary edges (viscous, traction, pressure), borehole walls and their blast pulses, fixed and
// prescribed-velocity nodes, initial velocities and monitors. Used by build_model (model.cpp).
#pragma once

#include "model.hpp"

#include <array>
#include <string>
#include <vector>

namespace fdemcl {

// A hole wall's edge bounds the cavity while its midpoint lies within this many hole radii of
// the centre (docs/physics.md 7.2, 7.3): the blast pulse without gas, and the gas in the hole
// alone, act on it only then. The pulse stands for the explosive's gas in the hole, whose
// pressure would have fallen by 4^gamma (7 at gamma = 1.4) had the hole doubled its radius,
// while a wall that stays in the rock moves by a fraction of R0 (the joints' closure under P0,
// 3 cm at R0 = 5 cm in cases/throw_blast). Measured in R0, not in elements, so the work a loose
// wall triangle takes does not shrink with the mesh.
inline constexpr double cavity_reach = 2.0;

// "\"a\", \"b\"" or "none", for messages that list what the mesh has.
std::string list_names(const std::vector<std::string>& names);

// Initial stress (sxx, syy, sxy) at height y in rock of the given density (SPEC 6).
std::array<double, 3> initial_stress_at(const Scene& scene, double y, double density);

void add_boundaries(const Scene& scene, const Mesh& mesh, Model& model);
void add_boreholes(const Scene& scene, const Mesh& mesh, Model& model);
void add_constraints(const Scene& scene, const Mesh& mesh, Model& model);
void add_initial_velocities(const Scene& scene, const Mesh& mesh, Model& model);
void add_monitors(const Scene& scene, Model& model);

} // namespace fdemcl
