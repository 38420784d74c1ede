#include "boundary_loads.hpp"

namespace fdemcl {

template <class Real, class Acc>
BoundaryLoads<Real, Acc>::BoundaryLoads(Device& device, cl_program program, const Model& m,
                                        DeviceModel<Real, Acc>& dm, double dt, int ring_rows)
    : n_(m.edges.size()), slot_base_(m.edge_slot_base) {
  std::vector<int> ei;
  std::vector<Real> er;
  for (const auto& e : m.edges) {
    const int type = e.type == BoundaryEdge::Type::viscous    ? EDGE_VISCOUS
                     : e.type == BoundaryEdge::Type::traction ? EDGE_TRACTION
                     : e.type == BoundaryEdge::Type::pressure ? EDGE_PRESSURE
                                                              : EDGE_WALL;
    // in the order of EDGE_NODE_A ... EDGE_HISTORY1 and EDGE_NORMAL_X ... EDGE_CAVITY_REACH
    ei.insert(ei.end(), {e.a, e.b, type, e.history0, e.history1});
    for (double x : {e.normal[0], e.normal[1], e.zp, e.zs, e.static_traction[0],
                     e.static_traction[1], e.to_center[0], e.to_center[1], e.reach})
      er.push_back(Real(x));
  }
  edge_int_ = {device, ei};
  edge_real_ = {device, er};
  energy_ = {device, n_ * EDGE_ENERGIES};
  ring_ = {device, ring_rows * n_ * EDGE_ENERGIES};
  apply_ = Kernel(program, "apply_boundary_loads");
  bind_loads(apply_, dm);
  apply_.set("u", dm.u)
      .set("v", dm.v)
      .set("t", Real(0))
      .set("dt", Real(dt))
      .set("slot_force", dm.slot_force);
}

template <class Real, class Acc>
void BoundaryLoads<Real, Acc>::bind_loads(Kernel& k, const DeviceModel<Real, Acc>& dm) const {
  k.set("n_edges", static_cast<int>(n_))
      .set("edge_slot_base", slot_base_)
      .set("edge_int", edge_int_)
      .set("edge_real", edge_real_)
      .set("hist_int", dm.hist_int)
      .set("hist_real", dm.hist_real)
      .set("hist_table", dm.hist_table)
      .set("edge_energy", energy_);
}

template <class Real, class Acc> void BoundaryLoads<Real, Acc>::apply(PhaseTimer& timer, double t) {
  apply_.set("t", Real(t));
  timer.launch(phase, apply_, n_);
}

template <class Real, class Acc> void BoundaryLoads<Real, Acc>::sample(int row) {
  energy_.copy_to(ring_, n_ * EDGE_ENERGIES, row * n_ * EDGE_ENERGIES);
}

template <class Real, class Acc>
std::vector<typename BoundaryLoads<Real, Acc>::Energies>
BoundaryLoads<Real, Acc>::read_samples(int rows) {
  const std::vector<Acc>& raw = ring_.read(0, rows * n_ * EDGE_ENERGIES);
  std::vector<Energies> out(rows);
  for (int r = 0; r < rows; ++r)
    for (std::size_t e = 0; e < n_; ++e) {
      out[r].work += double(raw[(r * n_ + e) * EDGE_ENERGIES + EDGE_ENERGY_WORK]);
      out[r].radiated += double(raw[(r * n_ + e) * EDGE_ENERGIES + EDGE_ENERGY_RADIATED]);
    }
  return out;
}

#define INSTANTIATE(R, A) template class BoundaryLoads<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
