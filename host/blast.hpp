// Detonation gas on the host (SPEC 7): each borehole's chamber (the hole and the broken joints
// its gas has reached), the chambers' areas and their pressures from the equation of state,
// merged where chambers connect, vented at the free surface if asked. The solver calls
// refresh() every refresh_interval steps with the positions and joint states it read back, and
// uploads which chamber loads each gas face and the chambers' pressures.
#pragma once

#include "chamber.hpp"
#include "checkpoint.hpp"
#include "model.hpp"
#include "scene.hpp"

#include <array>
#include <vector>

namespace fdemcl {

struct HoleState {
  bool detonated = false;
  double pressure = 0;     // Pa, of the chamber this hole belongs to
  double area = 0;         // m^2, of that chamber (merged chambers: the joint area)
  double front_radius = 0; // R(t) = R0 + vp (t - t_d)
  double initial_area = 0; // V0, the chamber area at detonation
  int chamber = -1;        // index into the chambers of the last refresh
  int cracks = 0;          // joints in its chamber
  double vent_start = -1;  // time the chamber reached the free surface (-1: not yet)
};

// What the device needs to recompute a chamber's area and pressure every step between refreshes
// (SPEC 7: the faces stay, V follows their current positions): P = (amount / V)^gamma, times
// exp(-(t - vent_start) / vent_time) once vented, with amount = sum (P0_i r_i)^(1/gamma) V0_i.
struct ChamberLoad {
  double amount = 0, gamma = 1.4;
  double vent_start = -1, vent_time = 0;    // vent_start < 0: not venting
  double area = 0;                          // at the refresh (used as is by the approx method)
  double floor = 0;                         // smallest area the pressure is computed for
  std::vector<std::array<int, 2>> segments; // exact method: the loop; empty for approx
  // the gas in the hole alone: the cavity's centre and reach (docs/physics.md 7.3), within
  // which the wall faces carry the pressure; 0 for a chamber of cracks
  std::array<double, 2> center{0, 0};
  double reach = 0;
};

class Blast {
public:
  Blast(const Scene& scene, const Model& model);

  void refresh(double t, const std::vector<std::array<double, 2>>& x,
               const std::vector<int>& joint_flags);

  const std::vector<int>& face_chamber() const { return state_.face_chamber; } // per gas face
  const std::vector<double>& chamber_pressure() const { return state_.chamber_pressure; }
  const std::vector<ChamberLoad>& chambers() const { return state_.chambers; }
  const std::vector<HoleState>& holes() const { return state_.holes; }
  int refresh_interval() const { return refresh_interval_; }
  bool refresh_overlapped() const { return refresh_overlapped_; } // any gas hole's refresh_overlap
  // Saves or restores the holes' states and the chambers of the last refresh.
  void checkpoint(CheckpointIO& io);

  // What a refresh changes, and what the next one starts from: an overlapped refresh
  // (GasPhase) runs on a second Blast that takes the state of the first and hands it back.
  struct State {
    std::vector<HoleState> holes;
    std::vector<int> face_chamber;
    std::vector<double> chamber_pressure;
    std::vector<ChamberLoad> chambers;
  };
  const State& state() const { return state_; }
  void set_state(const State& state) { state_ = state; }

private:
  int face_index(const GasFace& f) const;
  // A chamber's faces (their indices into model.gas_faces, which face_chamber follows) and
  // (exact method) loop segments, for its holes and joints.
  struct ChamberTopology {
    std::vector<int> members, joints;
    bool exact = false;
    std::vector<int> gas_faces;
    std::vector<std::array<int, 2>> segments;
  };
  ChamberTopology chamber_topology(const std::vector<int>& members,
                                   const std::vector<int>& chamber_joints, bool exact) const;

  const Scene& scene_;
  const Model& model_;
  ChamberGeometry geometry_;
  State state_;
  std::vector<ChamberTopology> last_topologies_; // of the last refresh's chambers
  std::vector<bool> on_free_surface_;            // per mesh vertex (node_origin), outer boundary
  int refresh_interval_ = 10;
  bool refresh_overlapped_ = false;
};

// The amount of an adiabatic gas, sum_i (P0_i r_i)^(1/gamma) V0_i, which merging keeps.
double gas_amount(const std::vector<double>& p0_r, const std::vector<double>& v0, double gamma);

// P = [sum_i (P0_i r_i)^(1/gamma) V0_i / V]^gamma (SPEC 7): each gas keeps its amount; for one
// hole this is P0 r (V0 / V)^gamma.
double chamber_pressure(const std::vector<double>& p0_r, const std::vector<double>& v0, double v,
                        double gamma);

} // namespace fdemcl
