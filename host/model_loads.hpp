// The model's loads, supports and probes (SPEC 6), built from the scene onto the split mesh:
// boundary edges (viscous, traction, pressure), borehole walls and their blast pulses, fixed and
// prescribed-velocity nodes, initial velocities and monitors. Used by build_model (model.cpp).
#pragma once

#include "model.hpp"

#include <array>
#include <string>
#include <vector>

namespace fdemcl {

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
