// The keys each scene table accepts (DESIGN.md "Scene file"). scene.cpp checks every table
// against these lists and scene_keys() (scene.hpp) lists them, so the documentation is tested
// against exactly what the parser accepts. The order of each list is the order of the "expected
// one of" messages.
#pragma once

#include <string_view>
#include <vector>

namespace fdemcl::scene_tables {

using Keys = std::vector<std::string_view>;

inline const Keys root_keys = {
    "run",      "mesh",       "material",       "joint",    "joint_set", "contact",
    "boundary", "constraint", "initial_stress", "borehole", "monitor",   "initial_velocity",
    "gravity",  "output"};
inline const Keys run_keys = {"name",        "end_time",        "dt",        "dt_safety",
                              "stable_step", "status_interval", "precision", "device"};
inline const Keys mesh_keys = {"file", "size", "parameters", "max_triangles"};
// The joint law's parameters, shared by [[material]] (fracture regions) and [[joint]].
inline const Keys joint_law_keys = {"kn",
                                    "ks",
                                    "tensile_strength",
                                    "cohesion",
                                    "friction_angle",
                                    "residual_friction_angle",
                                    "max_closure",
                                    "max_closure_strain",
                                    "GI",
                                    "GII",
                                    "penalty"};

inline Keys with_joint_law_keys(Keys keys) {
  keys.insert(keys.end(), joint_law_keys.begin(), joint_law_keys.end());
  return keys;
}

inline const Keys material_keys = with_joint_law_keys(
    {"region", "density", "young", "poisson", "damping", "viscosity", "fracture"});
inline const Keys joint_keys = with_joint_law_keys({"curve", "model", "state"});
// A joint set is generated (angle, spacing, ...) or explicit (segments or file); its joints have
// one law, with the keys of [[joint]].
inline const Keys joint_set_keys = with_joint_law_keys({"region",
                                                        "angle",
                                                        "angle_distribution",
                                                        "angle_scatter",
                                                        "spacing",
                                                        "spacing_distribution",
                                                        "spacing_spread",
                                                        "origin",
                                                        "trace_length",
                                                        "trace_distribution",
                                                        "trace_spread",
                                                        "persistence",
                                                        "seed",
                                                        "segments",
                                                        "file",
                                                        "file_set",
                                                        "min_length",
                                                        "merge_tolerance",
                                                        "min_crossing_angle",
                                                        "model",
                                                        "state"});
inline const Keys contact_keys = {"penalty", "tangential_penalty", "friction", "buffer"};
inline const Keys boundary_keys = {"curve", "type", "fix",      "vx",  "vy",
                                   "tx",    "ty",   "pressure", "wave"};
// A wave is a history table with one more key.
inline constexpr std::string_view wave_kind_key = "kind";
// A history table is one of three kinds, each with its own keys.
inline const Keys table_history_keys = {"table"};
inline const Keys half_sine_keys = {"shape", "frequency", "amplitude", "start"};
inline const Keys ramp_keys = {"shape", "value", "duration", "start"};
inline const Keys constraint_keys = {"where", "fix"};
inline const Keys initial_stress_keys = {"type", "sxx", "syy", "sxy", "surface_y", "k0"};
inline const Keys borehole_keys = {"curve",           "center",
                                   "radius",          "detonation_time",
                                   "peak_pressure",   "explosive",
                                   "rise_time",       "decay_time",
                                   "gamma",           "gas",
                                   "gas_in_cracks",   "gas_velocity",
                                   "chamber_area",    "refresh_interval",
                                   "refresh_overlap", "vent",
                                   "vent_time"};
inline const Keys explosive_keys = {"density", "detonation_velocity", "gamma", "charge_diameter"};
inline const Keys monitor_keys = {"name", "point"};
inline const Keys initial_velocity_keys = {"region", "v"};
inline const Keys gravity_keys = {"g", "ramp"};
inline const Keys output_keys = {
    "dir",      "history_interval", "frame_interval",   "checkpoint_interval", "checkpoint_every_s",
    "oversize", "overlap",          "overlap_interval", "energy_interval"};

} // namespace fdemcl::scene_tables
