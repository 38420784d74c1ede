#include "device_model.hpp"

#include "phase.hpp"

namespace fdemcl {

namespace {

template <class Real, std::size_t N>
std::vector<std::array<Real, N>> to_real(const std::vector<std::array<double, N>>& v) {
  std::vector<std::array<Real, N>> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t k = 0; k < N; ++k)
      out[i][k] = static_cast<Real>(v[i][k]);
  return out;
}

template <class Real> std::vector<Real> to_real(const std::vector<double>& v) {
  return std::vector<Real>(v.begin(), v.end());
}

// The history tables of fdem_shared.h (HIST_INTS ints and HIST_REALS reals per history, table
// pairs after one another).
struct HistoryTables {
  std::vector<int> ints;
  std::vector<double> reals, table;
};

HistoryTables history_tables(const std::vector<History>& histories) {
  HistoryTables h;
  for (const auto& x : histories) {
    // in the order of HIST_INT_SHAPE ... HIST_INT_TABLE_LENGTH (History::Shape holds HIST_*)
    h.ints.insert(h.ints.end(), {static_cast<int>(x.shape), static_cast<int>(h.table.size() / 2),
                                 static_cast<int>(x.table.size())});
    h.reals.insert(h.reals.end(),
                   {x.value, x.frequency, x.amplitude, x.start, x.duration, x.decay});
    for (const auto& row : x.table)
      h.table.insert(h.table.end(), {row[0], row[1]});
  }
  return h;
}

} // namespace

template <class Real, class Acc>
DeviceModel<Real, Acc>::DeviceModel(Device& device, const Model& m, const FeaturePlan& plan) {
  const std::size_t nn = m.n_nodes(), nt = m.n_triangles();
  std::vector<std::array<int, 4>> nodes(nt);
  for (std::size_t t = 0; t < nt; ++t)
    nodes[t] = {m.triangles[t][0], m.triangles[t][1], m.triangles[t][2], m.material[t]};
  tri_nodes = {device, nodes};
  tri_f0inv = {device, to_real<Real>(m.f0inv)};
  tri_area = {device, to_real<Real>(m.area)};
  std::vector<Real2> lame;
  for (int mat : m.material)
    lame.push_back({Real(m.materials[mat].lambda), Real(m.materials[mat].mu)});
  tri_lame = {device, lame};
  tri_eta = {device, to_real<Real>(m.eta)};
  std::vector<Real4> sigma0;
  for (const auto& s : m.sigma0)
    sigma0.push_back({Real(s[0]), Real(s[1]), Real(s[2]), Real(0)});
  tri_sigma0 = {device, sigma0};
  tri_damping_work = {device, plan.damping ? nt : 0};
  tri_initial_stress_work = {device, plan.initial_stress ? nt : 0};

  u = {device, nn};
  v = {device, to_real<Real>(m.initial_velocity)};
  v_prev = DeviceArray<Real2>(device, nn);
  std::vector<Real> inverse;
  for (double mass : m.mass)
    inverse.push_back(Real(1.0 / mass));
  inv_mass = {device, inverse};
  node_fix = {device, m.fix};
  std::vector<int> vhist;
  if (plan.prescribed_velocity)
    for (const auto& h : m.velocity_history)
      vhist.insert(vhist.end(), {h[0], h[1]});
  node_velocity_history = {device, vhist};
  reaction_work = {device, nn};
  if (plan.gas || plan.overlap) X = {device, to_real<Real>(m.X)};

  // the model's slot numbering; with plan.discrete the triangles' 3 nt slots stay unused (zero)
  slot_force = {device, static_cast<std::size_t>(m.n_slots)};
  if (plan.discrete) { // per triangle corner, without the triangle's own slot
    const CornerGather g = corner_gather(m);
    slot_offset = {device, g.offset};
    slot_index = {device, g.index};
  } else {
    slot_offset = {device, m.slot_offset};
    slot_index = {device, m.slot_index};
  }

  const HistoryTables h = history_tables(m.histories);
  hist_int = {device, h.ints};
  hist_real = {device, to_real<Real>(h.reals)};
  hist_table = {device, to_real<Real>(h.table)};

  const StatusBlock clean{FDEM_NONE, FDEM_NONE, 0, 0, 0, 0, 0, {0}};
  status = {device, std::vector<StatusBlock>{clean}};
}

template <class Real, class Acc>
void DeviceModel<Real, Acc>::set_triangle_state_args(Kernel& k) const {
  k.set("tri_nodes", tri_nodes)
      .set("tri_f0inv", tri_f0inv)
      .set("tri_lame", tri_lame)
      .set("tri_eta", tri_eta)
      .set("tri_sigma0", tri_sigma0)
      .set("u", u)
      .set("v", v);
}

#define INSTANTIATE(R, A) template struct DeviceModel<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
