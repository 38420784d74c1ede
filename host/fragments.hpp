// Fragments (SPEC 8): connected sets of triangles through intact joints and shared nodes, their
// sizes as equivalent diameters 2 sqrt(A / pi), the passing curve by area (mass in 2D) with X50,
// X80, the largest fragment and the oversize fraction, and each fragment's throw velocity.
// Reads plain arrays (current positions, velocities, triangles, joint nodes and states), so it
// runs on whatever the solver last read back from the device; writes fragments.csv.
#pragma once

#include "json.hpp"

#include <array>
#include <filesystem>
#include <vector>

namespace fdemcl {

struct Fragment {
  int id = 0;
  double area = 0.0;                // current area (m^2)
  double equivalent_diameter = 0.0; // 2 sqrt(area / pi) (m)
  std::array<double, 2> centroid{}; // area-weighted mean of the triangle centroids (m)
  std::array<double, 2> velocity{}; // area-weighted mean of the triangle-centroid velocities
  int triangles = 0;                // number of triangles
};

// Sizes as equivalent diameters (m), fractions by area. With no fragments the sizes are NaN
// (null in summary.json) and the fraction 0.
struct FragmentStats {
  int count = 0;
  double x50 = 0.0, x80 = 0.0; // sizes at 50 % and 80 % passing
  double largest = 0.0;        // equivalent diameter of the largest fragment
  double oversize_fraction = 0.0;
  double oversize = 0.0; // the threshold size it was computed for
};

// Connected sets of triangles. Two triangles are connected when they share a node, or when a
// joint that still holds (joint_intact[j]) joins them. A joint is given by its nodes a0, a1, b0,
// b1 (Joint4::nodes, JointElement::nodes): a0 lies on triangle A and b0 on triangle B
// (topology.hpp), so the joint is followed from node a0 to node b0 and no triangle indices are
// needed. Areas and centroids come from the current positions x = X + u (|signed area|, so an
// inverted triangle still counts); velocities v are per node and a triangle's velocity is the
// mean of its 3 nodes'. Nodes used by no triangle are ignored.
// Fragments are sorted by area, largest first (ties: lowest first triangle), ids 0.. in that
// order. When fragment_of_triangle is given it receives each triangle's fragment id.
// Union-find over the nodes: O(n) in practice, ~0.1 s for 10^6 triangles.
// Throws std::invalid_argument on mismatched sizes or out-of-range node indices.
std::vector<Fragment> find_fragments(const std::vector<std::array<double, 2>>& x,
                                     const std::vector<std::array<double, 2>>& v,
                                     const std::vector<std::array<int, 3>>& triangles,
                                     const std::vector<std::array<int, 4>>& joint_nodes,
                                     const std::vector<bool>& joint_intact,
                                     std::vector<int>* fragment_of_triangle = nullptr);

// Passing curve by area: the points (d_i, F_i) with sizes d_i ascending and F_i the area fraction
// of fragments of size <= d_i. X_p is interpolated linearly between these points; for p at or
// below the first point's fraction it is the smallest size (the curve steps up from 0 there).
// oversize_fraction is the area fraction of fragments with equivalent diameter > oversize (m).
FragmentStats fragment_stats(const std::vector<Fragment>& fragments, double oversize);

// The size at passing fraction p (0 < p <= 1) of the passing curve above; NaN with no fragments.
double passing_size(const std::vector<Fragment>& fragments, double p);

// summary.json entries: count, x50, x80, largest, oversize, oversize_fraction (sizes in m).
Json fragment_summary(const FragmentStats& stats);

// Writes `file` (fragments.csv) with the header
// id,area,equivalent_diameter,centroid_x,centroid_y,velocity_x,velocity_y,triangles
// and one row per fragment in the given order; numbers in the shortest text that reads back
// exactly. Atomic (write_text_atomically).
void write_fragments_csv(const std::filesystem::path& file, const std::vector<Fragment>& fragments);

} // namespace fdemcl
