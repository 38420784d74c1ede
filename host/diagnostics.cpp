#include "diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdemcl {

int sample_ring_rows(const Scene& scene, double dt) {
  const int steps = scene.run.status_interval;
  const double interval = scene.output.history_interval;
  // samples are at least interval - 1e-9 dt apart (sample_due)
  const double samples =
      interval > dt ? std::floor(steps * dt / (interval - 1e-9 * dt)) + 2 : double(steps);
  return static_cast<int>(std::min(double(steps), samples)) + 2;
}

template <class Real, class Acc>
Diagnostics<Real, Acc>::Diagnostics(Device& device, cl_program program, const Scene& scene,
                                    const Model& m, const FeaturePlan& plan,
                                    DeviceModel<Real, Acc>& dm, ElementUpdate<Real, Acc>& elements,
                                    SampledPhases<Real, Acc> phases, double dt)
    : device_(device), scene_(scene), model_(m), dm_(dm), phases_(phases), dt_(dt),
      discrete_(plan.discrete), initial_stress_(plan.initial_stress) {
  const std::size_t wg = device.work_group_size();
  node_groups_ = (m.n_nodes() + wg - 1) / wg;
  tri_groups_ = (m.n_triangles() + wg - 1) / wg;
  // history samples kept on the device between status reads, + the status row (sample_ring_rows)
  const int ring_rows = sample_ring_rows(scene, dt);
  status_row_ = ring_rows - 1;

  std::vector<int> triangle;
  std::vector<std::array<Real, 4>> weights;
  for (const auto& mon : m.monitors) {
    triangle.push_back(mon.triangle);
    weights.push_back({Real(mon.weights[0]), Real(mon.weights[1]), Real(mon.weights[2]), 0});
  }
  monitor_triangle_ = {device, triangle};
  monitor_weights_ = {device, weights};
  monitor_ring_ = {device, ring_rows * m.monitors.size() * MONITOR_VALUES};
  node_ring_ = {device, ring_rows * node_groups_ * NODE_SUMS};
  triangle_ring_ = {device, ring_rows * tri_groups_ * TRIANGLE_SUMS};
  status_ring_ = {device, static_cast<std::size_t>(ring_rows)};

  monitors_ = Kernel(program, "sample_monitors");
  monitors_.set("n_monitors", static_cast<int>(m.monitors.size()))
      .set("monitor_triangle", monitor_triangle_)
      .set("monitor_weights", monitor_weights_)
      .set("sample", 0)
      .set("out", monitor_ring_)
      .set("status", dm.status)
      .set("status_ring", status_ring_);
  dm.set_triangle_state_args(monitors_);
  reduce_nodes_ = Kernel(program, "reduce_nodes");
  reduce_nodes_.set("n_nodes", static_cast<int>(m.n_nodes()))
      .set("inv_mass", dm.inv_mass)
      .set("u", dm.u)
      .set("v", dm.v)
      .set("v_prev", dm.v_prev)
      .set("reaction_work", dm.reaction_work)
      .set("dt", Real(dt))
      .set("gravity", Real2{0, 0})
      .set("scratch", Kernel::Local{NODE_SUMS * wg * sizeof(Acc)})
      .set("row", 0)
      .set("partial", node_ring_)
      .set("status", dm.status);
  elements.sample_into(triangle_ring_, node_ring_, dm.v_prev, wg);

  // history columns (docs/outputs.md)
  col_monitor_ = histories_.series.size();
  for (const auto& mon : m.monitors)
    for (const char* q : {"ux", "uy", "vx", "vy", "sxx", "syy", "sxy"})
      histories_.add(fmt::format("monitor/{}/{}", mon.name, q));
  col_energy_ = histories_.series.size();
  for (const char* q : {"kinetic", "elastic", "external_work", "gas_work", "radiated", "damping",
                        "friction", "fracture", "balance_error"})
    histories_.add(fmt::format("energy/{}", q));
  col_fracture_ = histories_.series.size();
  // all fractures, then split by origin: new cracks through intact rock and failures of
  // pre-existing joints ([[joint]] and [[joint_set]] curves)
  for (const char* origin : {"", "rock_", "joint_"})
    for (const char* q : {"total", "tensile", "shear", "length"})
      histories_.add(fmt::format("fracture/{}{}", origin, q));
  col_max_speed_ = histories_.add("max_speed"); // largest node speed anywhere (m/s)
  // work done on the contact penalties: stored while pressed, friction once released
  col_contact_ = histories_.add("energy/contact");
  col_borehole_ = histories_.series.size();
  if (phases_.gas)
    for (std::size_t i = 0; i < m.holes.size(); ++i)
      for (const char* q : {"pressure", "area", "front_radius"})
        histories_.add(fmt::format("borehole/{}/{}", i, q));
  // total momentum (N s per m of thickness) and the sum of |m v| that scales its round-off
  col_momentum_ = histories_.add("momentum/x");
  histories_.add("momentum/y");
  histories_.add("momentum/magnitude_sum");
  // overlap diagnostic: total overlap area over the model area, largest covered fraction
  col_overlap_ = histories_.series.size();
  if (phases_.overlap) {
    histories_.add("overlap/area_fraction");
    histories_.add("overlap/largest_fraction");
  }
  // the initial stress's share of energy/elastic: W0 at t = 0 plus its work since (only with
  // [initial_stress], so the histories of other scenes keep their columns)
  if (initial_stress_) col_initial_stress_ = histories_.add("energy/initial_stress");
  peak_speed_.assign(m.monitors.size(), 0.0);
  // what the whole-model sums give (output.energy_interval)
  for (std::size_t k = 0; k < 9; ++k)
    sum_columns_.push_back(col_energy_ + k);
  for (std::size_t k : {3, 7, 11}) // fracture/length, rock_length, joint_length
    sum_columns_.push_back(col_fracture_ + k);
  sum_columns_.insert(sum_columns_.end(), {col_max_speed_, col_contact_, col_momentum_,
                                           col_momentum_ + 1, col_momentum_ + 2});
  if (initial_stress_) sum_columns_.push_back(col_initial_stress_);
}

// Whether a part of the sample measured every `every` s (at every sample when 0, and always at
// the last) is due at the sample at t; when it is, `next` moves to the next multiple after t.
template <class Real, class Acc>
bool Diagnostics<Real, Acc>::own_interval_due(double every, double& next, double t,
                                              bool last) const {
  if (!(every <= 0 || t >= next - 1e-9 * dt_ || last)) return false;
  if (every > 0) next = (std::floor(t / every + 1e-9) + 1) * every;
  return true;
}

template <class Real, class Acc> bool Diagnostics<Real, Acc>::sample_due(double t, bool last) {
  const double interval = scene_.output.history_interval;
  if (!(interval <= 0 || t >= next_sample_ - 1e-9 * dt_ || last)) return false;
  next_sample_ = interval > 0 ? (std::floor(t / interval + 1e-9) + 1) * interval : 0;
  const OutputSettings& o = scene_.output;
  overlap_due_ = phases_.overlap && own_interval_due(o.overlap_interval, next_overlap_, t, last);
  energy_due_ = own_interval_due(o.energy_interval, next_energy_, t, last);
  return true;
}

template <class Real, class Acc>
void Diagnostics<Real, Acc>::sample_before_update(PhaseTimer& timer, double t) {
  const int row = static_cast<int>(pending_times_.size());
  if (!model_.monitors.empty()) { // the monitors' kernel also copies the status block
    monitors_.set("sample", row);
    timer.launch_sample(phase, monitors_, model_.monitors.size());
  } else {
    dm_.status.copy_to(status_ring_, 1, row);
  }
  if (energy_due_ && phases_.contact) phases_.contact->sample(timer, row);
  if (phases_.gas) phases_.gas->sample(timer, row);
  if (energy_due_ && phases_.loads) phases_.loads->sample(row);
  if (overlap_due_) phases_.overlap->sample(timer, row);
  pending_times_.push_back(t);
  pending_overlap_.push_back(overlap_due_);
  pending_energy_.push_back(energy_due_);
}

template <class Real, class Acc>
void Diagnostics<Real, Acc>::sample_after_update(PhaseTimer& timer, Real2 gravity) {
  if (!energy_due_ || !discrete_) return; // integrate_nodes_sampled took the nodes' sums
  reduce_nodes_.set("gravity", gravity).set("row", static_cast<int>(pending_times_.size()) - 1);
  timer.launch_sample(phase, reduce_nodes_, model_.n_nodes());
}

template <class Real, class Acc>
std::string Diagnostics<Real, Acc>::read_and_check(PhaseTimer& timer, long step, double t,
                                                   Real2 gravity) {
  reduce_nodes_.set("gravity", gravity).set("row", status_row_);
  timer.launch_timed(phase, reduce_nodes_, model_.n_nodes());
  {
    const HostTime wait(timer, PhaseTimer::wait_phase);
    device_.finish();
  }
  const HostTime host(timer, phase);
  read_samples();
  return check_status(step, t);
}

// Appends the pending sample rows to the histories (sums in double).
template <class Real, class Acc> void Diagnostics<Real, Acc>::read_samples() {
  const int rows = static_cast<int>(pending_times_.size());
  if (rows == 0) return;
  const std::size_t nm = model_.monitors.size();
  const std::vector<Real>& mon = monitor_ring_.read(0, rows * nm * MONITOR_VALUES);
  const std::vector<Acc>& nodes = node_ring_.read(0, rows * node_groups_ * NODE_SUMS);
  const std::vector<Acc>& tris = triangle_ring_.read(0, rows * tri_groups_ * TRIANGLE_SUMS);
  const std::vector<StatusBlock>& statuses = status_ring_.read(0, rows);
  using JointSums = typename JointPhase<Real, Acc>::Sums;
  const auto joint_sums = phases_.joints ? phases_.joints->read_samples(rows)
                                         : std::vector<JointSums>(rows, JointSums{});
  const auto contact_work =
      phases_.contact ? phases_.contact->read_samples(rows) : std::vector<double>(rows, 0.0);
  using GasSample = typename GasPhase<Real, Acc>::Sample;
  const auto gas = phases_.gas ? phases_.gas->read_samples(rows) : std::vector<GasSample>(rows);
  using EdgeEnergies = typename BoundaryLoads<Real, Acc>::Energies;
  const auto edges =
      phases_.loads ? phases_.loads->read_samples(rows) : std::vector<EdgeEnergies>(rows);
  using Overlap = typename OverlapCheck<Real, Acc>::Sample;
  const auto overlap =
      phases_.overlap ? phases_.overlap->read_samples(rows) : std::vector<Overlap>(rows);
  auto& s = histories_.series;
  for (int r = 0; r < rows; ++r) {
    histories_.time.push_back(pending_times_[r]);
    for (std::size_t k = 0; k < nm * MONITOR_VALUES; ++k)
      s[col_monitor_ + k].second.push_back(double(mon[r * nm * MONITOR_VALUES + k]));
    for (std::size_t m = 0; m < nm; ++m) {
      const double vx = mon[(r * nm + m) * MONITOR_VALUES + MONITOR_VX];
      const double vy = mon[(r * nm + m) * MONITOR_VALUES + MONITOR_VY];
      peak_speed_[m] = std::max(peak_speed_[m], std::hypot(vx, vy));
    }
    // the whole-model sums, or where this sample has none, their series' last values (0 before
    // any; the first sample, at t = 0, always has them)
    if (pending_energy_[r]) {
      append_sums(r, nodes.data(), tris.data(), joint_sums[r], contact_work[r], gas[r].work,
                  edges[r]);
    } else {
      for (const std::size_t c : sum_columns_)
        s[c].second.push_back(s[c].second.empty() ? 0.0 : s[c].second.back());
    }
    for (std::size_t i = 0; i < gas[r].boreholes.size(); ++i)
      for (int k = 0; k < 3; ++k)
        s[col_borehole_ + 3 * i + k].second.push_back(gas[r].boreholes[i][k]);
    const StatusBlock& st = statuses[r];
    const int joint_tensile = st.fractures_joint_tensile, joint_shear = st.fractures_joint_shear;
    const int rock_tensile = st.fractures_tensile - joint_tensile;
    const int rock_shear = st.fractures_shear - joint_shear;
    // counts (all, rock, joint; each total, tensile, shear) from the status block, at every
    // sample; the length after each group's counts is a sum
    const int counts[3][3] = {{st.fractures_total, st.fractures_tensile, st.fractures_shear},
                              {rock_tensile + rock_shear, rock_tensile, rock_shear},
                              {joint_tensile + joint_shear, joint_tensile, joint_shear}};
    for (int o = 0; o < 3; ++o)
      for (int k = 0; k < 3; ++k)
        s[col_fracture_ + 4 * o + k].second.push_back(double(counts[o][k]));
    if (phases_.overlap && !pending_overlap_[r]) {
      // not due at this sample: the series hold the last diagnostic's values (0 before any)
      auto& area = s[col_overlap_].second;
      auto& largest = s[col_overlap_ + 1].second;
      area.push_back(area.empty() ? 0.0 : area.back());
      largest.push_back(largest.empty() ? 0.0 : largest.back());
    } else if (phases_.overlap) {
      s[col_overlap_].second.push_back(overlap[r].area_fraction);
      s[col_overlap_ + 1].second.push_back(overlap[r].largest_fraction);
      if (overlap[r].largest_fraction > largest_overlap_) {
        largest_overlap_ = overlap[r].largest_fraction;
        largest_overlap_time_ = pending_times_[r];
      }
      if (overlap[r].area_fraction > overlap_area_) {
        overlap_area_ = overlap[r].area_fraction;
        overlap_area_time_ = pending_times_[r];
      }
    }
    fractures_ = st.fractures_total;
  }
  pending_times_.clear();
  pending_overlap_.clear();
  pending_energy_.clear();
}

template <class Real, class Acc>
void Diagnostics<Real, Acc>::append_sums(int r, const Acc* nodes, const Acc* tris,
                                         const typename JointPhase<Real, Acc>::Sums& joint,
                                         double contact_work, double gas_work,
                                         const typename BoundaryLoads<Real, Acc>::Energies& edges) {
  auto& s = histories_.series;
  double kinetic = 0, gravity_work = 0, elastic = 0, damping = 0, initial_stress = 0;
  double speed2 = 0, momentum[3] = {0, 0, 0}, reaction_work = 0;
  for (std::size_t g = 0; g < node_groups_; ++g) {
    const Acc* q = &nodes[(r * node_groups_ + g) * NODE_SUMS];
    kinetic += double(q[NODE_SUM_KINETIC]);
    gravity_work += double(q[NODE_SUM_GRAVITY_WORK]);
    speed2 = std::max(speed2, double(q[NODE_SUM_SPEED2]));
    momentum[0] += double(q[NODE_SUM_MOMENTUM_X]);
    momentum[1] += double(q[NODE_SUM_MOMENTUM_Y]);
    momentum[2] += double(q[NODE_SUM_MOMENTUM_ABS]);
    reaction_work += double(q[NODE_SUM_REACTION_WORK]);
  }
  s[col_max_speed_].second.push_back(std::sqrt(speed2));
  for (int k = 0; k < 3; ++k)
    s[col_momentum_ + k].second.push_back(momentum[k]);
  for (std::size_t g = 0; g < tri_groups_; ++g) {
    elastic += double(tris[(r * tri_groups_ + g) * TRIANGLE_SUMS + TRIANGLE_SUM_ELASTIC]);
    damping += double(tris[(r * tri_groups_ + g) * TRIANGLE_SUMS + TRIANGLE_SUM_DAMPING]);
    initial_stress +=
        double(tris[(r * tri_groups_ + g) * TRIANGLE_SUMS + TRIANGLE_SUM_INITIAL_STRESS]);
  }
  // the stored energy of the total stress sigma0 + the SVK stress: W0 + the initial stress's
  // work + the SVK energy (physics.md 2.4); W0 enters energy_in0_ with the first sample
  if (initial_stress_) {
    elastic += initial_stress;
    s[col_initial_stress_].second.push_back(initial_stress);
  }
  double external = edges.work;
  const double radiated = edges.radiated;
  // joints: stored energy is elastic; what they absorbed beyond it was dissipated, by
  // friction in linear joints and by softening in cohesive ones (SPEC 3, 8)
  elastic += joint[JOINT_SUM_STORED_LINEAR] + joint[JOINT_SUM_STORED_COHESIVE];
  const double friction = joint[JOINT_SUM_ABSORBED_LINEAR] - joint[JOINT_SUM_STORED_LINEAR];
  const double fracture = joint[JOINT_SUM_ABSORBED_COHESIVE] - joint[JOINT_SUM_STORED_COHESIVE];
  s[col_contact_].second.push_back(contact_work);
  if (histories_.time.size() == 1) energy_in0_ = kinetic + elastic;
  external += gravity_work + reaction_work;
  const double balance = energy_in0_ + external + gas_work - kinetic - elastic - damping -
                         friction - fracture - radiated - contact_work;
  const double values[] = {kinetic, elastic,  external, gas_work, radiated,
                           damping, friction, fracture, balance};
  for (std::size_t k = 0; k < std::size(values); ++k)
    s[col_energy_ + k].second.push_back(values[k]);
  const double lengths[] = {joint[JOINT_SUM_BROKEN_LENGTH], joint[JOINT_SUM_BROKEN_LENGTH_ROCK],
                            joint[JOINT_SUM_BROKEN_LENGTH_JOINT]};
  for (std::size_t k = 0; k < 3; ++k)
    s[col_fracture_ + 4 * k + 3].second.push_back(lengths[k]);
  last_mechanical_ = kinetic + elastic;
  last_input_ = energy_in0_ + external + gas_work;
}

// Turns a failure in the status block into a message that says when, where and what to change
// (SPEC 5); empty when all is well.
template <class Real, class Acc>
std::string Diagnostics<Real, Acc>::check_status(long step, double t) {
  const StatusBlock status = dm_.status.read()[0];
  status_fractures_ = status.fractures_total;
  const std::vector<Acc>& row =
      node_ring_.read(status_row_ * node_groups_ * NODE_SUMS, node_groups_ * NODE_SUMS);
  double s2 = 0;
  for (std::size_t g = 0; g < node_groups_; ++g)
    s2 = std::max(s2, double(row[g * NODE_SUMS + NODE_SUM_SPEED2]));
  max_speed_ = std::sqrt(s2);
  const auto when = fmt::format("at step {} (t = {:.6g} s)", step, t);
  const std::string advice = "reduce run.dt_safety (now " +
                             fmt::format("{}", scene_.run.dt_safety) +
                             "), refine the mesh there, or check the loads and material constants";
  if (status.nonfinite_node != FDEM_NONE) {
    const auto& x = model_.X[status.nonfinite_node];
    return fmt::format("the solution became NaN or infinite {} at node {} ({:.6g}, {:.6g}): {}",
                       when, status.nonfinite_node, x[0], x[1], advice);
  }
  if (status.inverted_triangle != FDEM_NONE) {
    const auto& n = model_.triangles[status.inverted_triangle];
    const auto& x = model_.X[n[0]];
    return fmt::format("triangle {} near ({:.6g}, {:.6g}) inverted (J <= 0) {}: use a smaller dt "
                       "(run.dt_safety), a finer mesh there, or a stiffer contact",
                       status.inverted_triangle, x[0], x[1], when);
  }
  // Runaway energy: the mechanical energy far above everything put in (an unstable step grows
  // it exponentially, so the factor only sets how early it is caught).
  const double scale = std::max(std::abs(last_input_), 1e-30);
  if (last_mechanical_ > 10.0 * scale && last_mechanical_ > 1e-20)
    return fmt::format("the energy ran away {}: kinetic + elastic = {:.4g} J against {:.4g} J put "
                       "in; {}",
                       when, last_mechanical_, last_input_, advice);
  return {};
}

template <class Real, class Acc> double Diagnostics<Real, Acc>::balance_error() const {
  const auto& v = histories_.series[col_energy_ + 8].second;
  return v.empty() ? 0.0 : v.back();
}

template <class Real, class Acc> Json Diagnostics<Real, Acc>::fracture_summary() const {
  const auto last = [&](std::size_t k) {
    const auto& v = histories_.series[col_fracture_ + k].second;
    return v.empty() ? 0.0 : v.back();
  };
  const auto counts = [&](std::size_t k) {
    return Json{{"total", static_cast<std::int64_t>(last(k))},
                {"tensile", static_cast<std::int64_t>(last(k + 1))},
                {"shear", static_cast<std::int64_t>(last(k + 2))},
                {"length", last(k + 3)}};
  };
  Json all = counts(0);
  all["rock"] = counts(4);
  all["joint"] = counts(8);
  return all;
}

template <class Real, class Acc> Json Diagnostics<Real, Acc>::overlap_summary() const {
  if (!phases_.overlap) return {{"active", false}};
  return {{"active", true},
          {"largest_fraction", largest_overlap_},
          {"largest_fraction_time", largest_overlap_time_},
          {"area_fraction_max", overlap_area_},
          {"area_fraction_max_time", overlap_area_time_},
          {"pairs", static_cast<std::int64_t>(phases_.overlap->pairs())},
          {"pairs_max", static_cast<std::int64_t>(phases_.overlap->pairs_max())},
          {"rebuilds", phases_.overlap->rebuilds()}};
}

template <class Real, class Acc> void Diagnostics<Real, Acc>::checkpoint(CheckpointIO& io) {
  if (!pending_times_.empty())
    throw std::logic_error("Diagnostics::checkpoint with samples pending (not at a status read)");
  CheckpointIO h = io.group("histories");
  h.values("time", histories_.time);
  for (auto& [name, values] : histories_.series) {
    h.values(name, values);
    if (values.size() != histories_.time.size())
      h.mismatch(name,
                 fmt::format("{} values for {} times", values.size(), histories_.time.size()));
  }
  io.value("next_sample", next_sample_);
  io.value("next_overlap", next_overlap_);
  io.value("next_energy", next_energy_);
  io.value("largest_overlap", largest_overlap_);
  io.value("largest_overlap_time", largest_overlap_time_);
  io.value("overlap_area", overlap_area_);
  io.value("overlap_area_time", overlap_area_time_);
  io.value("energy_in0", energy_in0_);
  io.value("fractures", fractures_);
  io.value("status_fractures", status_fractures_);
  io.value("max_speed", max_speed_);
  io.value("last_mechanical", last_mechanical_);
  io.value("last_input", last_input_);
  io.values("peak_speed", peak_speed_);
  if (peak_speed_.size() != model_.monitors.size())
    io.mismatch("peak_speed", fmt::format("expected {} monitors", model_.monitors.size()));
}

#define INSTANTIATE(R, A) template class Diagnostics<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
