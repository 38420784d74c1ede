#include "contact_phase.hpp"

#include <map>

namespace fdemcl {

template <class Real, class Acc>
ContactPhase<Real, Acc>::ContactPhase(Device& device, cl_program program, const Model& model,
                                      DeviceModel<Real, Acc>& dm,
                                      const DeviceArray<int>& joint_flags, const BroadPhase& broad,
                                      const ContactParameters& parameters, double dt, int ring_rows)
    : device_(device), model_(model), dm_(dm), joint_flags_(joint_flags), broad_(broad),
      parameters_(parameters), dt_(dt), ring_rows_(ring_rows) {
  forces_ = Kernel(program, "compute_contact_forces");
  reduce_ = Kernel(program, "reduce_sum");
  forces_.set("joint_flags", joint_flags_)
      .set("u", dm.u)
      .set("v", dm.v)
      .set("pc", Real(parameters.penalty))
      .set("pt", Real(parameters.tangential_penalty))
      .set("mu", Real(parameters.friction))
      .set("dt", Real(dt));
  reduce_.set("scratch", Kernel::Local{device.work_group_size() * sizeof(Acc)}).set("row", 0);
}

template <class Real, class Acc> void ContactPhase<Real, Acc>::compute_forces(PhaseTimer& timer) {
  timer.launch(phase, forces_, pairs_.pairs.size());
}

template <class Real, class Acc>
void ContactPhase<Real, Acc>::rebuild(const std::vector<std::array<double, 2>>& x,
                                      const std::vector<int>& joint_flags, int fractures) {
  const std::size_t old_n = pairs_.pairs.size();
  ContactPairs next = broad_.find(x, joint_flags);
  fractures_at_build_ = fractures;
  const std::size_t n = next.pairs.size();

  std::vector<Real> old_springs;
  std::vector<Real2> old_force;
  std::vector<Acc> old_work;
  if (old_n) {
    old_springs = springs_.read();
    old_force = force_.read();
    old_work = work_.read();
  }
  std::map<std::array<int, 2>, std::size_t> old_index;
  for (std::size_t p = 0; p < old_n; ++p)
    old_index[pairs_.pairs[p]] = p;
  // new pairs: springs relaxed, the overlaps to ignore taken when they first meet
  std::vector<Real> springs(CONTACT_STATE * n, Real(0));
  for (std::size_t p = 0; p < n; ++p)
    std::fill_n(&springs[CONTACT_STATE * p + CONTACT_SPRINGS], CONTACT_IGNORED,
                Real(CONTACT_UNSET));
  std::vector<Real2> force(CONTACT_SLOTS * n, Real2{0, 0});
  std::vector<Acc> work(n, Acc(0));
  std::vector<bool> carried(old_n, false);
  for (std::size_t p = 0; p < n; ++p) {
    const auto it = old_index.find(next.pairs[p]);
    if (it == old_index.end()) continue;
    const std::size_t q = it->second;
    carried[q] = true;
    std::copy_n(&old_springs[CONTACT_STATE * q], CONTACT_STATE, &springs[CONTACT_STATE * p]);
    std::copy_n(&old_force[CONTACT_SLOTS * q], CONTACT_SLOTS, &force[CONTACT_SLOTS * p]);
    work[p] = old_work[q];
  }
  for (std::size_t q = 0; q < old_n; ++q)
    if (!carried[q]) work_dropped_ += double(old_work[q]);
  install(std::move(next), springs, force, work);
  max_pairs_ = std::max(max_pairs_, n);
  travel_ = 0;
  ++rebuilds_;
}

// The pairs with their springs, last forces and work onto the device, and the gather's lists.
template <class Real, class Acc>
void ContactPhase<Real, Acc>::install(ContactPairs next, const std::vector<Real>& springs,
                                      const std::vector<Real2>& force,
                                      const std::vector<Acc>& work) {
  const std::size_t nn = model_.n_nodes(), n = next.pairs.size();
  // each pair's entry (six nodes and joint, CONTACT_PAIR_INTS), the reference offsets of its
  // nodes (CONTACT_PAIR_REFS: in REAL, as the device would subtract its own copy of X, so the
  // same bits) and whether its slots hold a force; node -> contact slots: pair p writes
  // CONTACT_SLOTS p + k for the nodes of its first triangle and CONTACT_SLOTS p + 3 + k for
  // those of its second
  const auto& X = model_.X;
  std::vector<std::array<int, CONTACT_PAIR_INTS>> entries(n);
  std::vector<Real2> refs(CONTACT_PAIR_REFS * n);
  std::vector<int> loaded(n, 0);
  std::vector<std::vector<int>> slots(nn);
  for (std::size_t p = 0; p < n; ++p) {
    auto& entry = entries[p];
    entry.fill(0);
    entry[CONTACT_PAIR_JOINT] = next.joint[p];
    for (int side = 0; side < 2; ++side)
      for (int k = 0; k < 3; ++k) {
        const int node = model_.triangles[next.pairs[p][side]][k];
        entry[3 * side + k] = node;
        slots[node].push_back(static_cast<int>(CONTACT_SLOTS * p + 3 * side + k));
      }
    for (int k = 1; k < 6; ++k)
      for (int c = 0; c < 2; ++c)
        refs[CONTACT_PAIR_REFS * p + k - 1][c] =
            static_cast<Real>(X[entry[k]][c]) - static_cast<Real>(X[entry[0]][c]);
    for (int k = 0; k < CONTACT_SLOTS; ++k)
      loaded[p] |= force[CONTACT_SLOTS * p + k][0] != 0 || force[CONTACT_SLOTS * p + k][1] != 0;
  }
  std::vector<int> offset{0}, index;
  for (const auto& sl : slots) {
    index.insert(index.end(), sl.begin(), sl.end());
    offset.push_back(static_cast<int>(index.size()));
  }
  pair_nodes_ = {device_, entries};
  pair_ref_ = {device_, refs};
  loaded_ = {device_, loaded};
  springs_ = {device_, springs};
  force_ = {device_, force};
  work_ = {device_, work};
  offset_ = {device_, offset};
  index_ = {device_, index};
  const std::size_t wg = device_.work_group_size();
  groups_ = (n + wg - 1) / wg;
  ring_ = {device_, ring_rows_ * groups_};
  forces_.set("n_pairs", static_cast<int>(n))
      .set("pair_nodes", pair_nodes_)
      .set("pair_ref", pair_ref_)
      .set("friction", springs_)
      .set("contact_force", force_)
      .set("contact_loaded", loaded_)
      .set("contact_work", work_);
  reduce_.set("n", static_cast<int>(n)).set("values", work_).set("partial", ring_);
  pairs_ = std::move(next);
}

template <class Real, class Acc> void ContactPhase<Real, Acc>::checkpoint(CheckpointIO& io) {
  ContactPairs pairs = pairs_;
  std::vector<Real> springs;
  std::vector<Real2> force;
  std::vector<Acc> work;
  if (!io.loading()) {
    springs = springs_.read();
    force = force_.read();
    work = work_.read();
  }
  io.values("pairs", pairs.pairs);
  io.values("pair_joint", pairs.joint);
  io.values("springs", springs);
  io.values("force", force);
  io.values("work", work);
  io.value("work_dropped", work_dropped_);
  io.value("travel", travel_);
  io.value("rebuilds", rebuilds_);
  io.value("fractures_at_build", fractures_at_build_);
  io.value("pairs_max", max_pairs_);
  if (!io.loading()) return;
  const std::size_t n = pairs.pairs.size();
  if (pairs.joint.size() != n || springs.size() != CONTACT_STATE * n ||
      force.size() != CONTACT_SLOTS * n || work.size() != n)
    io.mismatch("pairs", "the pair list and its springs, forces and work disagree in size");
  install(std::move(pairs), springs, force, work);
}

template <class Real, class Acc>
bool ContactPhase<Real, Acc>::rebuild_due(double max_speed, int steps, int fractures) {
  travel_ += max_speed * dt_ * steps;
  return travel_ > 0.5 * parameters_.buffer || fractures != fractures_at_build_;
}

template <class Real, class Acc> void ContactPhase<Real, Acc>::sample(PhaseTimer& timer, int row) {
  if (pairs_.pairs.empty()) return;
  reduce_.set("row", row);
  timer.launch_sample(PhaseTimer::sample_phase, reduce_, pairs_.pairs.size());
}

template <class Real, class Acc>
std::vector<double> ContactPhase<Real, Acc>::read_samples(int rows) {
  const std::vector<Acc>& raw = ring_.read(0, rows * groups_);
  std::vector<double> out(rows);
  for (int r = 0; r < rows; ++r) {
    double w = work_dropped_;
    for (std::size_t g = 0; g < groups_; ++g)
      w += double(raw[r * groups_ + g]);
    out[r] = w;
  }
  return out;
}

template <class Real, class Acc>
Json ContactPhase<Real, Acc>::summary(double share_of_step_time, double broad_phase_seconds) const {
  return {
      {"active", true},
      {"candidate_triangles", static_cast<std::int64_t>(broad_.n_candidate_triangles())},
      {"candidate_pairs", static_cast<std::int64_t>(pairs_.pairs.size())},
      {"candidate_pairs_max", static_cast<std::int64_t>(max_pairs_)},
      {"rebuilds", rebuilds_},
      {"broad_phase_seconds", broad_phase_seconds},
      {"broad_phase_seconds_per_rebuild", rebuilds_ > 0 ? broad_phase_seconds / rebuilds_ : 0.0},
      {"share_of_step_time", share_of_step_time},
      {"penalty", parameters_.penalty},
      {"tangential_penalty", parameters_.tangential_penalty},
      {"friction", parameters_.friction},
      {"buffer", parameters_.buffer}};
}

#define INSTANTIATE(R, A) template class ContactPhase<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
