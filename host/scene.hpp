// The scene: what the user asked for, parsed from TOML and fully validated (DESIGN.md "Scene
// file"). Nothing here knows about meshes or devices; names of physical groups are checked
// later, against the mesh, by the model.
#pragma once

#include "history.hpp"
#include "input_error.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fdemcl {

enum class Precision { single, double_ };
enum class FractureModel { none, cohesive, linear };
enum class BoundaryType { fixed, velocity, traction, pressure, viscous };
enum class WaveKind { P, S };

// Bit mask of fixed displacement components.
enum FixMask : int { fix_none = 0, fix_x = 1, fix_y = 2, fix_xy = 3 };

// How the stable step bounds the largest eigenvalue of M^-1 K (stable_step.hpp).
enum class StepBound { gershgorin, eigenvalue };

struct RunSettings {
  std::string name;
  double end_time = 0.0;
  std::optional<double> dt; // empty = "auto"
  double dt_safety = 0.8;
  StepBound stable_step = StepBound::gershgorin;
  int status_interval = 50;
  Precision precision = Precision::double_;
  std::string device = "auto";
};

struct MeshSettings {
  std::filesystem::path file; // absolute (resolved against the scene's folder)
  std::optional<double> size;
  std::map<std::string, double> parameters;
  std::optional<int> max_triangles; // none: what this machine's memory holds (mesh.cpp)
};

// Joint constitutive parameters (SPEC 3.1 linear, 3.2 cohesive). Angles in degrees as given.
struct JointParams {
  FractureModel model = FractureModel::linear;
  double kn = 0.0, ks = 0.0;            // linear: Pa/m
  double tensile_strength = 0.0;        // Pa
  double cohesion = 0.0;                // Pa
  double friction_angle = 0.0;          // degrees
  double residual_friction_angle = 0.0; // degrees; defaults to friction_angle
  double max_closure = 0.0;             // linear: m; 0 = the seed's linear law in compression
  double max_closure_strain = 0.0;      // linear: the same as a fraction of the joint's length
  double GI = 0.0, GII = 0.0;           // cohesive: J/m^2
  std::optional<double> penalty;        // cohesive: Pa; empty = "auto" (10 E)
};

struct Material {
  std::string region;
  double density = 0.0, young = 0.0, poisson = 0.0;
  double damping = 0.0;   // xi: about the damping ratio of each element's highest mode
  double viscosity = 0.0; // Pa s: a Kelvin-Voigt viscosity, the same in every element
  FractureModel fracture = FractureModel::none;
  JointParams joint; // the fracture model's parameters when fracture != none
};

struct Joint {
  std::string curve;
  JointParams params;
  bool failed = false; // state = "failed"
};

// A straight joint trace from a to b (m).
struct Segment {
  std::array<double, 2> a{}, b{};
};

// How a joint set's angles, spacings or trace lengths scatter about their mean.
enum class Scatter { fixed, normal, fisher, exponential, lognormal };

// A family of joints filling a region (docs/scene.md [[joint_set]]): generated from statistics,
// or given as explicit segments (`segments`, or the rows of a DFN file). Every joint of a set
// has the set's law.
struct JointSet {
  std::string region; // physical surface the joints are put in (and clipped to)
  // generated (empty `segments`): angle of the traces from +x, counter-clockwise (degrees)
  double angle = 0.0;
  Scatter angle_distribution = Scatter::fixed; // fixed, normal or fisher
  double angle_scatter = 0.0;                  // degrees: standard deviation (fisher: 1/sqrt kappa)
  double spacing = 0.0;                        // mean distance between lines (m)
  Scatter spacing_distribution = Scatter::fixed; // fixed, exponential or lognormal
  double spacing_spread = 0.0;                   // lognormal: standard deviation (m)
  std::optional<std::array<double, 2>> origin;   // a point the first line goes through
  std::optional<double> trace_length;            // mean (m); empty = persistent
  Scatter trace_distribution = Scatter::fixed;   // fixed, exponential or lognormal
  double trace_spread = 0.0;                     // lognormal: standard deviation (m)
  double persistence = 1.0; // finite traces: the fraction of each line that is joint
  std::uint64_t seed = 0;
  // explicit: the traces as given (from `segments` or `file`), clipped to the region like the
  // generated ones
  std::vector<Segment> segments;
  bool generated = true;
  double min_length = 0.0;         // m: shorter joints and dangling ends are dropped
  double merge_tolerance = 0.0;    // m: points closer than this are one point
  double min_crossing_angle = 0.0; // degrees: shallower crossings are joined (0: none)
  JointParams params;
  bool failed = false; // state = "failed"
};

struct ContactSettings {
  std::optional<double> penalty, tangential_penalty, buffer; // empty = "auto"
  double friction = 0.6;
};

struct Wave {
  WaveKind kind = WaveKind::P;
  History velocity; // incident particle velocity history
};

struct Boundary {
  std::string curve;
  BoundaryType type = BoundaryType::fixed;
  int fix = fix_xy;                // fixed
  std::optional<History> vx, vy;   // velocity
  std::optional<History> tx, ty;   // traction
  std::optional<History> pressure; // pressure
  std::optional<Wave> wave;        // viscous: incident wave input
};

struct Constraint {
  std::string where; // "all", a curve or a region name
  int fix = fix_xy;
};

struct InitialStress {
  enum class Type { uniform, geostatic };
  Type type = Type::uniform;
  double sxx = 0.0, syy = 0.0, sxy = 0.0; // uniform
  double surface_y = 0.0, k0 = 1.0;       // geostatic
};

struct Explosive {
  double density = 0.0, detonation_velocity = 0.0, gamma = 3.0;
  std::optional<double> charge_diameter;
};

struct Borehole {
  std::string curve;
  std::array<double, 2> center{};
  double radius = 0.0;
  double detonation_time = 0.0;
  std::optional<double> peak_pressure; // given P0, or
  std::optional<Explosive> explosive;  // computed P0 (SPEC 7); exactly one of the two
  double rise_time = 0.0, decay_time = 1.0e-3;
  double gamma = 1.4;
  bool gas = true;
  bool gas_in_cracks = true; // false: the gas's pressure acts on the borehole's wall alone
  double gas_velocity = 200.0;
  enum class AreaMethod { exact, approx } chamber_area = AreaMethod::exact;
  int refresh_interval = 10;
  bool refresh_overlap = false; // the chambers found on a host thread while the device runs on
  bool vent = false;
  double vent_time = 1.0e-3;
};

struct Monitor {
  std::string name;
  std::array<double, 2> point{};
};

struct InitialVelocity {
  std::string region;
  std::array<double, 2> v{};
};

struct Gravity {
  std::array<double, 2> g{};
  double ramp = 0.0;
};

struct OutputSettings {
  std::filesystem::path dir; // default results/<name>, relative to the working directory
  double history_interval = 1.0e-5;
  double frame_interval = 5.0e-3;
  double checkpoint_interval = 0.0; // s of simulated time between checkpoints; 0 = none
  double checkpoint_every_s = 0.0;  // s of wall-clock time between checkpoints; 0 = none
  double oversize = 0.5;            // m: fragments larger than this count as oversize (SPEC 8)
  bool overlap = true; // the overlap diagnostic at history samples (docs/physics.md 4.1)
  // s between overlap diagnostics; 0 = at every history sample (samples between hold the last)
  double overlap_interval = 0.0;
  // s between the whole-model sums of a sample (energies, momentum, largest speed, broken
  // lengths); 0 = at every history sample (samples between hold the last)
  double energy_interval = 0.0;
};

struct Scene {
  std::filesystem::path file; // the scene file as given (used in messages)
  std::filesystem::path dir;  // its folder; relative paths in the scene are resolved here
  RunSettings run;
  MeshSettings mesh;
  std::vector<Material> materials;
  std::vector<Joint> joints;
  std::vector<JointSet> joint_sets;
  std::optional<ContactSettings> contact;
  std::vector<Boundary> boundaries;
  std::vector<Constraint> constraints;
  std::optional<InitialStress> initial_stress;
  std::vector<Borehole> boreholes;
  std::vector<Monitor> monitors;
  std::vector<InitialVelocity> initial_velocities;
  std::optional<Gravity> gravity;
  OutputSettings output;
  // Every value of the scene as read, after the --set overrides: (dotted path, value as text),
  // sorted by path, array items by index ("joint.0.kn"). A checkpoint compares them.
  std::vector<std::pair<std::string, std::string>> settings;
};

// Reads and validates a scene. `overrides` are "dotted.key=value" strings from --set, applied
// to the TOML tree before validation (array items by index: "joint.0.kn=5e8"); `removals` are
// dotted keys from --unset, removed after them ("joint_set.1": the scene without that set).
// Throws InputError naming the file and the key.
Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides = {},
                 const std::vector<std::string>& removals = {});

// Every key load_scene accepts, as a dotted path without array indexes ("run.end_time",
// "material.young", "borehole.explosive.density", "mesh.parameters"), from the same lists the
// reader checks tables against. The keys of a history table (the value of boundary.vx, vy, tx,
// ty and pressure, and boundary.wave besides its kind) are listed once as "history.KEY".
std::vector<std::string> scene_keys();

} // namespace fdemcl
