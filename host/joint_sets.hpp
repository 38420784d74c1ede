// Joint sets (docs/scene.md [[joint_set]]): the traces of a set generated from its statistics
// or given explicitly, clipped to a region's boundary, and the planar network of all sets
// (split at crossings, near points merged, short dangling ends dropped) that mesh.cpp puts into
// gmsh as curves embedded in the region's surfaces. Pure geometry: no gmsh, no mesh.
#pragma once

#include "scene.hpp"

#include <array>
#include <cstdint>
#include <random>
#include <vector>

namespace fdemcl {

// The sampling of a joint set, portable by construction: std::mt19937_64's output is fixed by
// the C++ standard, while the std:: distributions are not (each standard library draws its own
// way), so the distributions are written here. The results depend on nothing else but the
// last bits of libm's log, exp, sin, cos and sqrt.
class JointRng {
public:
  explicit JointRng(std::uint64_t seed) : engine_(seed) {}
  double uniform();                         // [0, 1), the top 53 bits of one draw
  double normal();                          // standard normal (Box-Muller, both halves used)
  double exponential(double mean);          // -mean ln(1 - U)
  double lognormal(double mean, double sd); // exp(mu + sigma Z) with the given mean and sd
  double von_mises(double kappa);           // angle in (-pi, pi], density ~ exp(kappa cos x)
  double draw(Scatter d, double mean, double spread); // a spacing or trace length

private:
  std::mt19937_64 engine_;
  double spare_ = 0.0; // the second normal of the last Box-Muller pair
  bool has_spare_ = false;
};

// The bounding box of a boundary: xmin, ymin, xmax, ymax.
std::array<double, 4> bounding_box(const std::vector<Segment>& boundary);

// A generated set's traces over the box (xmin, ymin, xmax, ymax), before clipping: lines along
// the set's mean direction at spacings drawn along its normal (from `origin` both ways, or from
// a uniform fraction of one spacing into the box), on each line either one trace across the box
// (persistent) or traces of drawn lengths separated by rock bridges of exponential length with
// mean L (1 - p) / p (so a fraction p of each line is joint), each trace turned about its centre
// by its own drawn angle. Throws std::invalid_argument above `max_traces`.
std::vector<Segment> lay_out_joint_set(const JointSet& set, const std::array<double, 4>& box,
                                       std::size_t max_traces = 1000000);

// The parts of `s` inside the region bounded by the closed loops `boundary` (even-odd rule, so
// holes and several surfaces work alike), exact for straight boundaries. Parts shorter than
// `eps` and parts running along the boundary (their midpoint within `eps` of it) are dropped.
std::vector<Segment> clip_to_region(const Segment& s, const std::vector<Segment>& boundary,
                                    double eps);

// One source of joints for the network: its traces (already clipped) and its tolerances.
struct JointSource {
  std::vector<Segment> traces;
  double min_length = 0.0, merge_tolerance = 0.0;
  double min_crossing_angle = 0.0; // degrees; 0: crossings stay as they are
};

// The planar network of several sets: vertices, and pieces between them that meet only at
// vertices. Every crossing, touching end (within the set's merge_tolerance) and overlap is a
// vertex; overlapping pieces are one piece, of the first set that has it.
struct JointNetwork {
  std::vector<std::array<double, 2>> vertices;
  std::vector<std::array<int, 2>> pieces; // vertex indices
  std::vector<int> piece_source;          // index into the sources
};

// Junctions at less than the larger min_crossing_angle of their two sources are joined first
// (the shorter joint runs along the other within 2 merge_tolerance and meets it at right
// angles: docs/scene.md, "Shallow crossings").
// `eps` is the geometric resolution (points closer are always one). Dangling ends (pieces
// ending at a vertex no other piece touches and not on `boundary`) shorter than their set's
// min_length are dropped, repeatedly, so overshoots past a crossing go; pieces between two
// junctions are kept whatever their length (dropping one would open a gap in its joint).
JointNetwork build_network(const std::vector<JointSource>& sources,
                           const std::vector<Segment>& boundary, double eps);

// Whether p lies inside the closed loops `boundary` (even-odd rule).
bool inside_region(const std::array<double, 2>& p, const std::vector<Segment>& boundary);

// Distance from p to segment s.
double distance_to(const std::array<double, 2>& p, const Segment& s);

} // namespace fdemcl
