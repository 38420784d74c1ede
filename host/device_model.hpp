// The model's arrays on the device (DESIGN.md "Data layout"): what every phase reads or writes
// (triangles, nodes, the slot gather, the time histories, the status block), packed once from
// the host Model into the layouts of kernels/fdem_shared.h. Phase-specific arrays (joints,
// contact, gas, edges, monitors) belong to their phases.
#pragma once

#include "../kernels/fdem_shared.h"
#include "checkpoint.hpp"
#include "device.hpp"
#include "model.hpp"
#include "solver.hpp"

#include <array>

namespace fdemcl {

template <class Real, class Acc> struct DeviceModel {
  using Real2 = std::array<Real, 2>;
  using Real4 = std::array<Real, 4>;

  DeviceModel(Device& device, const Model& model, const FeaturePlan& plan);

  // triangles (SPEC 2): nodes and material, F0^-1, A0, Lame constants, viscosity, initial stress
  DeviceArray<std::array<int, 4>> tri_nodes;
  DeviceArray<Real4> tri_f0inv;
  DeviceArray<Real> tri_area;
  DeviceArray<Real2> tri_lame;
  DeviceArray<Real> tri_eta;
  DeviceArray<Real4> tri_sigma0;
  DeviceArray<Acc> tri_damping_work;        // empty without damping
  DeviceArray<Acc> tri_initial_stress_work; // work of sigma0, J A0 sigma0:D dt; empty without it

  // nodes (SPEC 5): displacement u_k, velocity v_{k-1/2} and its copy at the last sample, 1/m,
  // fixed components, prescribed velocity histories, work of the supports' reactions
  DeviceArray<Real2> u, v, v_prev;
  DeviceArray<Real> inv_mass;
  DeviceArray<int> node_fix, node_velocity_history;
  DeviceArray<Acc> reaction_work;
  DeviceArray<Real2> X; // reference positions: for the gas chambers and the overlap check

  // the gather (DESIGN.md): each element writes its node forces into slots, each node sums its
  // slots in a fixed order; on a fully discrete mesh, per triangle corner (corner_gather)
  DeviceArray<Real2> slot_force;
  DeviceArray<int> slot_offset, slot_index;

  // time histories (SPEC 6), evaluated on the device (kernels/history.h)
  DeviceArray<int> hist_int;
  DeviceArray<Real> hist_real, hist_table;

  DeviceArray<StatusBlock> status;

  // Sets the arguments of triangle_state() (kernels/triangle_element.h) that every triangle
  // kernel takes, by name: tri_nodes, tri_f0inv, tri_lame, tri_eta, tri_sigma0, u, v.
  void set_triangle_state_args(Kernel& kernel) const;

  // Saves or restores what changes as the run goes: the nodes' state and work, the triangles'
  // damping work and initial stress work, the slots (the loads' work is trapezoidal with last
  // step's forces) and the status block (fracture counts).
  void checkpoint(CheckpointIO& io) {
    io.array("u", u);
    io.array("v", v);
    io.array("v_prev", v_prev);
    io.array("reaction_work", reaction_work);
    io.array("damping_work", tri_damping_work);
    io.array("initial_stress_work", tri_initial_stress_work);
    io.array("slot_force", slot_force);
    io.array("status", status);
  }
};

// Current positions x = X + u, in double, from a host copy of the nodes' u (read back from the
// device), into x (resized): what the host's broad phases and gas chambers work on.
template <class Real2>
void current_positions(const Model& model, const std::vector<Real2>& u,
                       std::vector<std::array<double, 2>>& x) {
  x.resize(model.n_nodes());
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = {model.X[i][0] + u[i][0], model.X[i][1] + u[i][1]};
}

} // namespace fdemcl
