// Boundary edge loads (SPEC 6): viscous (Lysmer-Kuhlemeyer) edges with wave input, traction and
// pressure histories, each edge's two node forces into its slots, and the work of the applied
// loads and the energy the dashpots radiate. Left out of a scene without such edges.
#pragma once

#include "checkpoint.hpp"
#include "device_model.hpp"
#include "phase.hpp"

namespace fdemcl {

template <class Real, class Acc> class BoundaryLoads {
public:
  BoundaryLoads(Device& device, cl_program program, const Model& model, DeviceModel<Real, Acc>& dm,
                double dt, int ring_rows);

  void apply(PhaseTimer& timer, double t);
  // Sets the edges' own arguments of a load kernel by name (apply_boundary_loads,
  // compute_forces_fused): their count, slots, arrays and the load histories (dm's); not the
  // time t.
  void bind_loads(Kernel& k, const DeviceModel<Real, Acc>& dm) const;
  // Enqueues a copy of the edges' energies into ring row `row`.
  void sample(int row);
  struct Energies {
    double work = 0, radiated = 0;
  };
  // The energies of rows [0, rows), summed over the edges.
  std::vector<Energies> read_samples(int rows);
  // Saves or restores the edges' energies (the last forces are in the slots).
  void checkpoint(CheckpointIO& io) { io.array("energy", energy_); }

  static constexpr const char* phase = "boundary loads";

private:
  std::size_t n_ = 0;
  int slot_base_ = 0;
  DeviceArray<int> edge_int_;
  DeviceArray<Real> edge_real_;
  DeviceArray<Acc> energy_, ring_; // EDGE_ENERGIES per edge
  Kernel apply_;
};

} // namespace fdemcl
