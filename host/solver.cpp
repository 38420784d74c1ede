#include "solver.hpp"

#include "../kernels/fdem_shared.h"
#include "blast.hpp"
#include "contact.hpp"
#include "fragments.hpp"
#include "frame_writer.hpp"
#include "mesh.hpp"
#include "output.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <unistd.h>

namespace fdemcl {

static_assert(sizeof(StatusBlock) == 32, "StatusBlock layout shared with the kernels");

FeaturePlan plan_features(const Scene& scene, const Model& model, bool fuse) {
  FeaturePlan p;
  p.damping = !model.eta.empty();
  p.initial_stress = !model.sigma0.empty();
  p.prescribed_velocity = model.has_prescribed_velocity();
  p.boundary_loads = !model.edges.empty();
  p.gravity = model.gravity && (model.gravity->g[0] != 0 || model.gravity->g[1] != 0);
  auto note = [&](const char* what, bool on, const std::string& why) {
    p.notes.emplace_back(what, fmt::format("{}: {}", on ? "on" : "off", why));
  };
  note("damping", p.damping, p.damping ? "a material has damping > 0" : "no material has damping");
  note("initial stress", p.initial_stress,
       p.initial_stress ? "[initial_stress] is set" : "no [initial_stress]");
  note("boundary edge loads", p.boundary_loads,
       p.boundary_loads ? fmt::format("{} viscous, traction or pressure edges", model.edges.size())
                        : "no viscous, traction or pressure boundary");
  note("viscous dashpots", model.has_viscous_boundary(),
       model.has_viscous_boundary() ? "a viscous boundary" : "no viscous boundary");
  note("prescribed velocity", p.prescribed_velocity,
       p.prescribed_velocity ? "a velocity boundary" : "no velocity boundary");
  note("gravity", p.gravity, p.gravity ? "[gravity] is set" : "no [gravity]");
  p.joints = !model.joints.empty();
  p.fracture = model.joints_can_break();
  p.cohesive = model.has_cohesive_joints();
  note("joints", p.joints,
       p.joints ? fmt::format("{} joint elements", model.joints.size())
                : "no [[joint]] curve and no fracture region");
  note("fracture", p.fracture,
       p.fracture ? "joints can break (finite strengths, cohesive, or state = \"failed\")"
       : p.joints ? "no joint can break (infinite strengths) and no fracture region: no failure "
                    "checks, no fracture counters"
                  : "no joints");
  p.contact = contact_possible(model);
  note("contact", p.contact,
       p.contact ? (p.fracture ? "joints can break or start failed: broken faces go to contact"
                               : "the mesh has several bodies")
                 : "one continuous body and no joint can break: nothing can touch, no contact "
                   "lists are built");
  p.gas = !model.gas_faces.empty();
  note("gas / chambers", p.gas,
       p.gas ? fmt::format("{} borehole(s), gas on {} candidate faces", scene.boreholes.size(),
                           model.gas_faces.size())
       : scene.boreholes.empty() ? "no [[borehole]]: no gas or chamber machinery"
                                 : "boreholes without gas: the blast pulse on their walls only");
  // With damping the triangle kernel also adds the step's dissipated work, which a history
  // sample of step k reads before the node update: fused into the update it would lag a step.
  const bool discrete = model.every_node_in_one_triangle();
  p.discrete = discrete && fuse && !p.damping;
  note("fused update", p.discrete,
       p.discrete  ? "every node is a corner of one triangle (a joint on every edge): each "
                     "triangle advances its own nodes"
       : !discrete ? "triangles share nodes: corner forces go through slots to integrate_nodes"
       : p.damping ? "damping: its work of step k must be in the sample of step k, taken "
                     "before the node update"
                   : "--separate-kernels");
  if (!p.discrete) p.step_kernels.push_back("compute_triangle_forces");
  if (p.joints) p.step_kernels.push_back("compute_joint_forces");
  if (p.contact) p.step_kernels.push_back("compute_contact_forces");
  if (p.gas) p.step_kernels.push_back("apply_gas_pressure");
  if (p.boundary_loads) p.step_kernels.push_back("apply_boundary_loads");
  p.step_kernels.push_back(p.discrete ? "update_discrete_triangles" : "integrate_nodes");
  return p;
}

std::string build_options(const FeaturePlan& plan, Precision precision, bool fp64) {
  const bool dbl = precision == Precision::double_;
  const char* real = dbl ? "double" : "float";
  const char* acc = fp64 ? "double" : "float";
  // Denormal floats take microcode assists on CPUs (waves start from exact zeros); flush them.
  return fmt::format(
      "-cl-std=CL1.2 -cl-denorms-are-zero -DREAL={0} -DREAL2={0}2 -DREAL4={0}4 -DACC={1} "
      "-DWITH_DAMPING={2} -DWITH_INITIAL_STRESS={3} -DWITH_PRESCRIBED_VELOCITY={4} "
      "-DWITH_FRACTURE={5} -DWITH_COHESIVE={6} -DWITH_CONTACT={7}",
      real, acc, int(plan.damping), int(plan.initial_stress), int(plan.prescribed_velocity),
      int(plan.fracture), int(plan.cohesive), int(plan.contact));
}

namespace {

using Clock = std::chrono::steady_clock;

std::vector<int> flatten_ints(const std::vector<std::array<int, 3>>& tri,
                              const std::vector<int>& material) {
  std::vector<int> out;
  out.reserve(4 * tri.size());
  for (std::size_t t = 0; t < tri.size(); ++t)
    out.insert(out.end(), {tri[t][0], tri[t][1], tri[t][2], material[t]});
  return out;
}

template <class Real, std::size_t N>
std::vector<Real> to_real(const std::vector<std::array<double, N>>& v, std::size_t pad_to = N) {
  std::vector<Real> out;
  out.reserve(pad_to * v.size());
  for (const auto& a : v) {
    for (double x : a)
      out.push_back(static_cast<Real>(x));
    for (std::size_t k = N; k < pad_to; ++k)
      out.push_back(Real(0));
  }
  return out;
}

template <class Real> std::vector<Real> to_real(const std::vector<double>& v) {
  return std::vector<Real>(v.begin(), v.end());
}

// Device layout of the histories (fdem_shared.h).
struct HistoryTables {
  std::vector<int> ints;
  std::vector<double> reals, table;
};

HistoryTables history_tables(const std::vector<History>& histories) {
  HistoryTables h;
  for (const auto& x : histories) {
    const int shape = x.shape == History::Shape::constant    ? HIST_CONSTANT
                      : x.shape == History::Shape::half_sine ? HIST_HALF_SINE
                      : x.shape == History::Shape::ramp      ? HIST_RAMP
                      : x.shape == History::Shape::pulse     ? HIST_PULSE
                                                             : HIST_TABLE;
    h.ints.insert(h.ints.end(),
                  {shape, static_cast<int>(h.table.size() / 2), static_cast<int>(x.table.size())});
    h.reals.insert(h.reals.end(),
                   {x.value, x.frequency, x.amplitude, x.start, x.duration, x.decay});
    for (const auto& row : x.table)
      h.table.insert(h.table.end(), {row[0], row[1]});
  }
  return h;
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = std::lround(s);
  return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, t / 60 % 60)
                   : fmt::format("{}m{:02}s", t / 60, t % 60);
}

template <class Real> class Simulation {
public:
  using Real2 = std::array<Real, 2>;

  Simulation(const Scene& scene, const Model& model, const StableStep& step,
             const FeaturePlan& plan, Device& device, const BroadPhase* broad,
             const ContactParameters& contact)
      : scene_(scene), model_(model), step_(step), plan_(plan), dev_(device), broad_(broad),
        contact_(contact) {
    const bool dbl = std::is_same_v<Real, double>;
    const std::string options =
        build_options(plan, dbl ? Precision::double_ : Precision::single, device.info().fp64);
    std::vector<std::string> files{"triangles.cl", "nodes.cl"};
    if (plan.joints) files.push_back("joints.cl");
    if (plan.contact) files.push_back("contact.cl");
    if (plan.gas) files.push_back("gas.cl");
    if (plan.discrete) files.push_back("discrete.cl");
    cl_program program = dev_.build(files, options);
    acc_bytes_ = device.info().fp64 ? 8 : 4;
    upload();
    make_kernels(program);
    if (plan.contact) rebuild_contacts();
    if (plan.gas) blast_.emplace(scene, model);
  }

  RunResult run(const std::filesystem::path& out_dir, bool quiet);

private:
  void upload();
  void make_kernels(cl_program program);
  void read_positions(std::vector<std::array<double, 2>>& x, std::vector<int>& joint_flags);
  void rebuild_contacts();
  void refresh_gas(double t);
  void launch_step_kernel(const Kernel& k, std::size_t n, bool profile);
  void collect_profile();
  Real2 gravity_at(double t) const;
  void sample_before_update(int row, double t);
  void sample_after_update(int row, double t);
  void copy(const Buffer& from, const Buffer& to, std::size_t bytes, int row);
  void read_samples(int rows);
  struct Snapshot {
    std::vector<std::array<double, 2>> u, v, x;
    std::vector<int> joint_flags;
    std::vector<std::array<double, 3>> joint_state;
    std::vector<Fragment> fragments;
    std::vector<int> fragment_of;
  };
  Snapshot snapshot();
  void write_frame(const std::filesystem::path& dir, int index, double t);
  JointFrame joint_frame(const Snapshot& snap, double t) const;
  double acc_at(const std::vector<unsigned char>& raw, std::size_t i) const;
  std::string check_status(long step, double t);
  void progress(double t, long step, double wall, bool final, bool quiet);
  Json fracture_summary() const;
  Json kernel_shares() const;
  Json contact_summary() const;
  void write_results(const std::filesystem::path& dir, RunResult& r, long steps,
                     const std::vector<std::string>& warnings);

  const Scene& scene_;
  const Model& model_;
  const StableStep& step_;
  const FeaturePlan& plan_;
  Device& dev_;
  std::size_t acc_bytes_ = 8;

  Buffer tri_nodes_, tri_f0inv_, tri_area_, tri_lame_, tri_eta_, tri_sigma0_, tri_damping_work_;
  Buffer u_, v_, inv_mass_, node_fix_, node_vhist_, slot_force_, slot_offset_, slot_index_;
  Buffer edge_int_, edge_real_, edge_energy_, v_prev_, reaction_work_;
  Buffer hist_int_, hist_real_, hist_table_;
  Buffer status_, monitor_tri_, monitor_w_, monitor_ring_, node_ring_, tri_ring_, edge_ring_;
  Buffer stress_;
  Buffer joint_nodes_, joint_ref_, joint_param_, joint_params_, joint_flags_, joint_state_;
  Buffer joint_work_, joint_ring_, status_ring_;
  Kernel k_discrete_; // with plan_.discrete, in place of k_tri_ and k_nodes_
  Kernel k_tri_, k_edges_, k_nodes_, k_reduce_nodes_, k_reduce_tri_, k_monitors_, k_stress_;
  Kernel k_joints_, k_reduce_joints_;

  // contact (SPEC 4): candidate pairs from the host's broad phase, rebuilt as bodies move
  const BroadPhase* broad_;
  ContactParameters contact_;
  ContactPairs pairs_;
  Buffer X_, pairs_buf_, pair_joint_, friction_, contact_force_, contact_work_;
  Buffer contact_offset_, contact_index_, contact_ring_;
  Kernel k_contact_, k_reduce_contact_;
  std::size_t contact_groups_ = 0, max_pairs_ = 0;
  double contact_work_dropped_ = 0; // work of pairs that left the list at rebuilds
  double travel_since_build_ = 0;   // bound on the largest displacement since the last build
  int rebuilds_ = 0;
  int fractures_in_status_ = 0, fractures_at_build_ = 0; // fracture count: latest, at the build
  std::vector<std::pair<std::string, cl_event>> events_; // one profiled step per status read

  // detonation gas (SPEC 7): chambers on the host, pressures on the candidate faces on the device
  std::optional<Blast> blast_;
  Buffer gas_nodes_, gas_ref_, gas_chamber_, gas_pressure_, gas_work_, gas_ring_;
  Buffer chamber_area_, chamber_real_, segment_offset_, segments_, chamber_ring_;
  Kernel k_gas_, k_reduce_gas_, k_chambers_;
  std::size_t n_chambers_ = 0, segment_capacity_ = 0;
  std::vector<std::vector<HoleState>> pending_holes_; // the holes' state at each pending sample
  std::size_t gas_groups_ = 0, col_borehole_ = 0;
  std::map<std::string, double> kernel_seconds_;

  std::size_t node_groups_ = 0, tri_groups_ = 0, joint_groups_ = 0;
  int ring_rows_ = 0;  // history samples kept on the device between status reads, + the status row
  int status_row_ = 0; // the last row: node sums for the status check

  Histories histories_;
  std::vector<double> pending_times_;
  std::size_t col_monitor_ = 0, col_energy_ = 0, col_fracture_ = 0, col_max_speed_ = 0;
  std::size_t col_contact_ = 0, col_momentum_ = 0;
  double energy_in0_ = 0; // kinetic energy at t = 0 (initial velocities)
  int fractures_ = 0;     // at the latest sample
  double max_speed_ = 0;  // from the latest status read
  double last_mechanical_ = 0, last_input_ = 0;
  std::vector<double> peak_speed_;    // per monitor
  std::optional<FrameWriter> frames_; // when the scene writes frames
};

template <class Real> void Simulation<Real>::upload() {
  const auto& m = model_;
  const std::size_t nn = m.n_nodes(), nt = m.n_triangles(), ne = m.edges.size();
  tri_nodes_ = dev_.buffer(flatten_ints(m.triangles, m.material));
  tri_f0inv_ = dev_.buffer(to_real<Real>(m.f0inv));
  tri_area_ = dev_.buffer(to_real<Real>(m.area));
  std::vector<Real> lame;
  for (int mat : m.material)
    lame.insert(lame.end(), {Real(m.materials[mat].lambda), Real(m.materials[mat].mu)});
  tri_lame_ = dev_.buffer(lame);
  tri_eta_ = dev_.buffer(to_real<Real>(m.eta));
  tri_sigma0_ = dev_.buffer(to_real<Real>(m.sigma0, 4));
  tri_damping_work_ = dev_.buffer(plan_.damping ? nt * acc_bytes_ : 0);
  dev_.fill_zero(tri_damping_work_);

  u_ = dev_.buffer(nn * sizeof(Real2));
  dev_.fill_zero(u_);
  v_ = dev_.buffer(to_real<Real>(m.initial_velocity));
  std::vector<Real> inv_mass;
  for (double mass : m.mass)
    inv_mass.push_back(Real(1.0 / mass));
  inv_mass_ = dev_.buffer(inv_mass);
  node_fix_ = dev_.buffer(m.fix);
  std::vector<int> vhist;
  if (plan_.prescribed_velocity)
    for (const auto& h : m.velocity_history)
      vhist.insert(vhist.end(), {h[0], h[1]});
  node_vhist_ = dev_.buffer(vhist);
  // the model's slot numbering; with plan_.discrete the triangles' 3 nt slots stay unused (zero)
  slot_force_ = dev_.buffer(static_cast<std::size_t>(m.n_slots) * sizeof(Real2));
  dev_.fill_zero(slot_force_);
  if (plan_.discrete) { // per triangle corner, without the triangle's own slot
    const CornerGather g = corner_gather(m);
    slot_offset_ = dev_.buffer(g.offset);
    slot_index_ = dev_.buffer(g.index);
  } else {
    slot_offset_ = dev_.buffer(m.slot_offset);
    slot_index_ = dev_.buffer(m.slot_index);
  }

  std::vector<int> ei;
  std::vector<double> er;
  for (const auto& e : m.edges) {
    const int type = e.type == BoundaryEdge::Type::viscous    ? EDGE_VISCOUS
                     : e.type == BoundaryEdge::Type::traction ? EDGE_TRACTION
                                                              : EDGE_PRESSURE;
    ei.insert(ei.end(), {e.a, e.b, type, e.history0, e.history1});
    er.insert(er.end(),
              {e.normal[0], e.normal[1], e.zp, e.zs, e.static_traction[0], e.static_traction[1]});
  }
  edge_int_ = dev_.buffer(ei);
  edge_real_ = dev_.buffer(to_real<Real>(er));
  v_prev_ = dev_.buffer(nn * sizeof(Real2));
  reaction_work_ = dev_.buffer(nn * acc_bytes_);
  dev_.fill_zero(reaction_work_);
  edge_energy_ = dev_.buffer(ne * EDGE_ENERGIES * acc_bytes_);
  dev_.fill_zero(edge_energy_);

  const auto h = history_tables(m.histories);
  hist_int_ = dev_.buffer(h.ints);
  hist_real_ = dev_.buffer(to_real<Real>(h.reals));
  hist_table_ = dev_.buffer(to_real<Real>(h.table));

  std::vector<int> jn, jp, jf;
  std::vector<double> jr, params;
  for (const auto& j : m.joints) {
    jn.insert(jn.end(), j.nodes.begin(), j.nodes.end());
    jr.insert(jr.end(), j.ref.begin(), j.ref.end());
    jp.push_back(j.model);
    int flags = m.joint_models[j.model].model == FractureModel::cohesive ? JOINT_COHESIVE : 0;
    if (j.failed) flags |= 7 | JOINT_BROKEN | (MODE_INITIAL << JOINT_MODE_SHIFT);
    jf.push_back(flags);
  }
  for (const auto& jm : m.joint_models)
    params.insert(params.end(), jm.values.begin(), jm.values.end());
  const std::size_t nj = m.joints.size();
  joint_nodes_ = dev_.buffer(jn);
  joint_ref_ = dev_.buffer(to_real<Real>(jr));
  joint_param_ = dev_.buffer(jp);
  joint_params_ = dev_.buffer(to_real<Real>(params));
  joint_flags_ = dev_.buffer(jf);
  joint_state_ = dev_.buffer(plan_.fracture ? nj * 4 * sizeof(Real) : 0);
  dev_.fill_zero(joint_state_);
  joint_work_ = dev_.buffer(nj * acc_bytes_);
  dev_.fill_zero(joint_work_);

  if (plan_.contact || plan_.gas) X_ = dev_.buffer(to_real<Real>(m.X));
  std::vector<int> gas_nodes;
  std::vector<double> gas_ref;
  for (const auto& f : m.gas_faces) {
    gas_nodes.insert(gas_nodes.end(), {f[0], f[1]});
    gas_ref.insert(gas_ref.end(), {m.X[f[1]][0] - m.X[f[0]][0], m.X[f[1]][1] - m.X[f[0]][1]});
  }
  const std::size_t ng = m.gas_faces.size();
  gas_nodes_ = dev_.buffer(gas_nodes);
  gas_ref_ = dev_.buffer(to_real<Real>(gas_ref));
  gas_chamber_ = dev_.buffer(std::vector<int>(ng, -1));
  // at most one chamber per hole
  gas_pressure_ = dev_.buffer(std::max<std::size_t>(1, m.holes.size()) * sizeof(Real));
  chamber_area_ = dev_.buffer(std::max<std::size_t>(1, m.holes.size()) * sizeof(Real));
  chamber_real_ = dev_.buffer(std::max<std::size_t>(1, m.holes.size()) * 6 * sizeof(Real));
  segment_offset_ = dev_.buffer((m.holes.size() + 1) * sizeof(int));
  gas_work_ = dev_.buffer(ng * acc_bytes_);
  dev_.fill_zero(gas_work_);

  const StatusBlock clean{FDEM_NONE, FDEM_NONE, 0, 0, 0, {0, 0, 0}};
  status_ = dev_.buffer(sizeof(StatusBlock), &clean);

  std::vector<int> mt;
  std::vector<Real> mw;
  for (const auto& mon : m.monitors) {
    mt.push_back(mon.triangle);
    mw.insert(mw.end(),
              {Real(mon.weights[0]), Real(mon.weights[1]), Real(mon.weights[2]), Real(0)});
  }
  monitor_tri_ = dev_.buffer(mt);
  monitor_w_ = dev_.buffer(mw);

  const std::size_t wg = dev_.work_group_size();
  node_groups_ = (nn + wg - 1) / wg;
  tri_groups_ = (nt + wg - 1) / wg;
  joint_groups_ = (nj + wg - 1) / wg;
  ring_rows_ = scene_.run.status_interval + 2;
  status_row_ = ring_rows_ - 1;
  monitor_ring_ = dev_.buffer(ring_rows_ * m.monitors.size() * MONITOR_VALUES * sizeof(Real));
  node_ring_ = dev_.buffer(ring_rows_ * node_groups_ * NODE_SUMS * acc_bytes_);
  tri_ring_ = dev_.buffer(ring_rows_ * tri_groups_ * TRIANGLE_SUMS * acc_bytes_);
  edge_ring_ = dev_.buffer(ring_rows_ * ne * EDGE_ENERGIES * acc_bytes_);
  joint_ring_ = dev_.buffer(ring_rows_ * joint_groups_ * JOINT_SUMS * acc_bytes_);
  status_ring_ = dev_.buffer(ring_rows_ * sizeof(StatusBlock));
  gas_groups_ = (ng + wg - 1) / wg;
  gas_ring_ = dev_.buffer(ring_rows_ * gas_groups_ * acc_bytes_);
  chamber_ring_ =
      dev_.buffer(ring_rows_ * 2 * std::max<std::size_t>(1, m.holes.size()) * sizeof(Real));
  stress_ = dev_.buffer(nt * 4 * sizeof(Real));
}

template <class Real> void Simulation<Real>::make_kernels(cl_program program) {
  const int nt = static_cast<int>(model_.n_triangles());
  const int nn = static_cast<int>(model_.n_nodes());
  k_edges_ = Kernel(program, "apply_boundary_loads");
  k_edges_.args(static_cast<int>(model_.edges.size()), model_.edge_slot_base, edge_int_, edge_real_,
                hist_int_, hist_real_, hist_table_, u_, v_, Real(0), Real(step_.dt), edge_energy_,
                slot_force_);
  if (plan_.discrete) {
    k_discrete_ = Kernel(program, "update_discrete_triangles");
    k_discrete_.args(nt, tri_nodes_, tri_f0inv_, tri_area_, tri_lame_, tri_eta_, tri_sigma0_,
                     tri_damping_work_, status_, slot_offset_, slot_index_, slot_force_, inv_mass_,
                     node_fix_, Real2{0, 0}, Real(step_.dt), Real(0), node_vhist_, hist_int_,
                     hist_real_, hist_table_, u_, v_, contact_offset_, contact_index_,
                     contact_force_, reaction_work_);
  } else {
    k_tri_ = Kernel(program, "compute_triangle_forces");
    k_tri_.args(nt, tri_nodes_, tri_f0inv_, tri_area_, tri_lame_, tri_eta_, tri_sigma0_, u_, v_,
                Real(step_.dt), slot_force_, tri_damping_work_, status_);
    k_nodes_ = Kernel(program, "integrate_nodes");
    k_nodes_.args(nn, slot_offset_, slot_index_, slot_force_, inv_mass_, node_fix_, Real2{0, 0},
                  Real(step_.dt), Real(0), node_vhist_, hist_int_, hist_real_, hist_table_, u_, v_,
                  contact_offset_, contact_index_, contact_force_, reaction_work_);
  }
  const std::size_t wg = dev_.work_group_size();
  k_reduce_nodes_ = Kernel(program, "reduce_nodes");
  k_reduce_nodes_.args(nn, inv_mass_, u_, v_, v_prev_, reaction_work_, Real(step_.dt), Real2{0, 0},
                       Kernel::Local{NODE_SUMS * wg * acc_bytes_}, 0, node_ring_, status_);
  k_reduce_tri_ = Kernel(program, "reduce_triangles");
  k_reduce_tri_.args(nt, tri_nodes_, tri_f0inv_, tri_area_, tri_lame_, tri_damping_work_, u_,
                     Kernel::Local{TRIANGLE_SUMS * wg * acc_bytes_}, 0, tri_ring_);
  k_monitors_ = Kernel(program, "sample_monitors");
  k_monitors_.args(static_cast<int>(model_.monitors.size()), monitor_tri_, monitor_w_, tri_nodes_,
                   tri_f0inv_, tri_lame_, tri_eta_, tri_sigma0_, u_, v_, 0, monitor_ring_);
  if (plan_.joints) {
    const int nj = static_cast<int>(model_.joints.size());
    k_joints_ = Kernel(program, "compute_joint_forces");
    k_joints_.args(nj, model_.joint_slot_base, joint_nodes_, joint_ref_, joint_param_,
                   joint_params_, joint_flags_, joint_state_, joint_work_, u_, v_, Real(step_.dt),
                   slot_force_, status_);
    k_reduce_joints_ = Kernel(program, "reduce_joints");
    k_reduce_joints_.args(nj, joint_nodes_, joint_ref_, joint_param_, joint_params_, joint_flags_,
                          joint_state_, joint_work_, u_,
                          Kernel::Local{JOINT_SUMS * wg * acc_bytes_}, 0, joint_ring_);
  }
  if (plan_.gas) {
    const int ng = static_cast<int>(model_.gas_faces.size());
    k_gas_ = Kernel(program, "apply_gas_pressure");
    k_gas_.args(ng, model_.gas_slot_base, gas_nodes_, gas_ref_, gas_chamber_, gas_pressure_, u_, v_,
                Real(step_.dt), 1, gas_work_, slot_force_);
    k_reduce_gas_ = Kernel(program, "reduce_sum");
    k_reduce_gas_.args(ng, gas_work_, Kernel::Local{wg * acc_bytes_}, 0, gas_ring_);
    k_chambers_ = Kernel(program, "update_chambers");
    k_chambers_.args(segment_offset_, segments_, X_, u_, chamber_real_, Real(0),
                     Kernel::Local{wg * sizeof(Real)}, gas_pressure_, chamber_area_);
  }
  if (plan_.contact) {
    k_contact_ = Kernel(program, "compute_contact_forces");
    k_reduce_contact_ = Kernel(program, "reduce_sum");
  }
  k_stress_ = Kernel(program, "compute_triangle_stress");
  k_stress_.args(nt, tri_nodes_, tri_f0inv_, tri_lame_, tri_eta_, tri_sigma0_, u_, v_, stress_);
}

// Current positions x = X + u and joint flags, read back for the host's broad phase and chambers.
template <class Real>
void Simulation<Real>::read_positions(std::vector<std::array<double, 2>>& x,
                                      std::vector<int>& joint_flags) {
  const std::size_t nn = model_.n_nodes();
  std::vector<Real> u(2 * nn);
  dev_.read(u_, u);
  x.resize(nn);
  for (std::size_t i = 0; i < nn; ++i)
    x[i] = {model_.X[i][0] + u[2 * i], model_.X[i][1] + u[2 * i + 1]};
  joint_flags.resize(model_.joints.size());
  dev_.read(joint_flags_, joint_flags);
}

// Broad phase on the host from the current positions; the friction springs, last forces and
// accumulated work of pairs that stay in the list are carried over (so friction remembers and
// the energy bookkeeping stays continuous), the work of pairs that leave is kept on the host.
template <class Real> void Simulation<Real>::rebuild_contacts() {
  const std::size_t nn = model_.n_nodes(), old_n = pairs_.pairs.size();
  std::vector<std::array<double, 2>> x;
  std::vector<int> flags;
  read_positions(x, flags);
  ContactPairs next = broad_->find(x, flags);
  fractures_at_build_ = fractures_in_status_;
  const std::size_t n = next.pairs.size();

  std::vector<Real> old_friction(6 * old_n), old_force(12 * old_n);
  std::vector<unsigned char> old_work(old_n * acc_bytes_);
  if (old_n) {
    dev_.read(friction_, old_friction);
    dev_.read(contact_force_, old_force);
    dev_.read(contact_work_, old_work.data(), old_work.size());
  }
  std::map<std::array<int, 2>, std::size_t> old_index;
  for (std::size_t p = 0; p < old_n; ++p)
    old_index[pairs_.pairs[p]] = p;
  std::vector<Real> friction(6 * n, Real(0)), force(12 * n, Real(0));
  std::vector<unsigned char> work(n * acc_bytes_, 0);
  std::vector<bool> carried(old_n, false);
  for (std::size_t p = 0; p < n; ++p) {
    const auto it = old_index.find(next.pairs[p]);
    if (it == old_index.end()) continue;
    const std::size_t q = it->second;
    carried[q] = true;
    std::copy_n(&old_friction[6 * q], 6, &friction[6 * p]);
    std::copy_n(&old_force[12 * q], 12, &force[12 * p]);
    std::copy_n(&old_work[q * acc_bytes_], acc_bytes_, &work[p * acc_bytes_]);
  }
  for (std::size_t q = 0; q < old_n; ++q)
    if (!carried[q]) contact_work_dropped_ += acc_at(old_work, q);

  // node -> contact slots: pair p writes 6 p + k for the nodes of its first triangle and
  // 6 p + 3 + k for those of its second
  std::vector<std::vector<int>> slots(nn);
  std::vector<int> flat_pairs;
  for (std::size_t p = 0; p < n; ++p) {
    flat_pairs.insert(flat_pairs.end(), {next.pairs[p][0], next.pairs[p][1]});
    for (int side = 0; side < 2; ++side)
      for (int k = 0; k < 3; ++k)
        slots[model_.triangles[next.pairs[p][side]][k]].push_back(
            static_cast<int>(6 * p + 3 * side + k));
  }
  std::vector<int> offset{0}, index;
  for (const auto& sl : slots) {
    index.insert(index.end(), sl.begin(), sl.end());
    offset.push_back(static_cast<int>(index.size()));
  }
  pairs_buf_ = dev_.buffer(flat_pairs);
  pair_joint_ = dev_.buffer(next.joint);
  friction_ = dev_.buffer(friction);
  contact_force_ = dev_.buffer(force);
  contact_work_ = dev_.buffer(work.size(), work.empty() ? nullptr : work.data());
  contact_offset_ = dev_.buffer(offset);
  contact_index_ = dev_.buffer(index);
  const std::size_t wg = dev_.work_group_size();
  contact_groups_ = (n + wg - 1) / wg;
  contact_ring_ = dev_.buffer(ring_rows_ * contact_groups_ * acc_bytes_);
  k_contact_.args(static_cast<int>(n), pairs_buf_, pair_joint_, joint_flags_, tri_nodes_, X_, u_,
                  v_, Real(contact_.penalty), Real(contact_.tangential_penalty),
                  Real(contact_.friction), Real(step_.dt), friction_, contact_force_,
                  contact_work_);
  k_reduce_contact_.args(static_cast<int>(n), contact_work_, Kernel::Local{wg * acc_bytes_}, 0,
                         contact_ring_);
  if (plan_.discrete)
    k_discrete_.arg(23, contact_offset_).arg(24, contact_index_).arg(25, contact_force_);
  else
    k_nodes_.arg(15, contact_offset_).arg(16, contact_index_).arg(17, contact_force_);
  pairs_ = std::move(next);
  max_pairs_ = std::max(max_pairs_, n);
  travel_since_build_ = 0;
  ++rebuilds_;
}

// Launches a step kernel, with a profiling event on the step measured at each status read.
template <class Real>
void Simulation<Real>::launch_step_kernel(const Kernel& k, std::size_t n, bool profile) {
  if (!profile) return dev_.launch(k, n);
  cl_event e = nullptr;
  dev_.launch(k, n, &e);
  if (e) events_.emplace_back(k.name(), e);
}

// Crack coalescence (SPEC 7): the host pulls back positions and joint states, finds the
// chambers and their pressures, and uploads which chamber loads each gas face.
template <class Real> void Simulation<Real>::refresh_gas(double t) {
  std::vector<std::array<double, 2>> x;
  std::vector<int> flags;
  read_positions(x, flags);
  blast_->refresh(t, x, flags);
  const auto& chamber = blast_->face_chamber();
  dev_.write(gas_chamber_, chamber.data(), chamber.size() * sizeof(int));
  // the chambers' loops and constants, from which update_chambers recomputes area and pressure
  // every step until the next refresh
  std::vector<int> offset{0}, segments;
  std::vector<Real> constants;
  for (const auto& c : blast_->chambers()) {
    for (const auto& sg : c.segments)
      segments.insert(segments.end(), {sg[0], sg[1]});
    offset.push_back(static_cast<int>(segments.size() / 2));
    constants.insert(constants.end(), {Real(c.amount), Real(c.gamma), Real(c.vent_start),
                                       Real(c.vent_time), Real(c.area), Real(c.floor)});
  }
  n_chambers_ = blast_->chambers().size();
  if (segments.size() / 2 > segment_capacity_) { // grow, never shrink: chambers only grow
    segment_capacity_ = std::max(2 * segment_capacity_, segments.size() / 2);
    segments_ = dev_.buffer(segment_capacity_ * 2 * sizeof(int));
    k_chambers_.arg(1, segments_);
  }
  dev_.write(segment_offset_, offset.data(), offset.size() * sizeof(int));
  if (!segments.empty()) dev_.write(segments_, segments.data(), segments.size() * sizeof(int));
  if (!constants.empty())
    dev_.write(chamber_real_, constants.data(), constants.size() * sizeof(Real));
}

template <class Real> void Simulation<Real>::collect_profile() {
  for (auto& [name, e] : events_) {
    cl_ulong start = 0, end = 0;
    clGetEventProfilingInfo(e, CL_PROFILING_COMMAND_START, sizeof start, &start, nullptr);
    clGetEventProfilingInfo(e, CL_PROFILING_COMMAND_END, sizeof end, &end, nullptr);
    kernel_seconds_[name] += 1e-9 * double(end - start);
    clReleaseEvent(e);
  }
  events_.clear();
}

template <class Real>
typename Simulation<Real>::Real2 Simulation<Real>::gravity_at(double t) const {
  if (!plan_.gravity) return {0, 0};
  const auto& g = *model_.gravity;
  const double r = g.ramp > 0 ? std::min(1.0, t / g.ramp) : 1.0;
  return {Real(r * g.g[0]), Real(r * g.g[1])};
}

// History sample of state k into device row `row`, in two parts around integrate_nodes:
// before it, monitors, elastic energy of u_k, the edges' work through f_k and a copy of
// v_{k-1/2}; after it, the nodes' sums, which need v_{k+1/2} for leapfrog's kinetic energy.
template <class Real> void Simulation<Real>::sample_before_update(int row, double t) {
  if (!model_.monitors.empty()) {
    k_monitors_.arg(10, row);
    dev_.launch(k_monitors_, model_.monitors.size());
  }
  k_reduce_tri_.arg(8, row);
  dev_.launch(k_reduce_tri_, model_.n_triangles());
  if (plan_.joints) {
    k_reduce_joints_.arg(10, row);
    dev_.launch(k_reduce_joints_, model_.joints.size());
  }
  if (plan_.contact && !pairs_.pairs.empty()) {
    k_reduce_contact_.arg(3, row);
    dev_.launch(k_reduce_contact_, pairs_.pairs.size());
  }
  if (plan_.gas) {
    k_reduce_gas_.arg(3, row);
    dev_.launch(k_reduce_gas_, model_.gas_faces.size());
    // chamber pressures and areas of this step, and which chamber each hole is in now
    const std::size_t nh = model_.holes.size() * sizeof(Real);
    copy(gas_pressure_, chamber_ring_, nh, 2 * row);
    copy(chamber_area_, chamber_ring_, nh, 2 * row + 1);
    pending_holes_.push_back(blast_->holes());
  }
  copy(status_, status_ring_, sizeof(StatusBlock), row);
  copy(edge_energy_, edge_ring_, model_.edges.size() * EDGE_ENERGIES * acc_bytes_, row);
  copy(v_, v_prev_, model_.n_nodes() * sizeof(Real2), 0);
  pending_times_.push_back(t);
}

template <class Real> void Simulation<Real>::sample_after_update(int row, double t) {
  k_reduce_nodes_.arg(7, gravity_at(t)).arg(9, row);
  dev_.launch(k_reduce_nodes_, model_.n_nodes());
}

// Copies `bytes` from the start of `from` into row `row` of `to`.
template <class Real>
void Simulation<Real>::copy(const Buffer& from, const Buffer& to, std::size_t bytes, int row) {
  if (bytes == 0) return;
  check_cl(clEnqueueCopyBuffer(dev_.queue(), from.get(), to.get(), 0, row * bytes, bytes, 0,
                               nullptr, nullptr),
           "clEnqueueCopyBuffer");
}

template <class Real>
double Simulation<Real>::acc_at(const std::vector<unsigned char>& raw, std::size_t i) const {
  if (acc_bytes_ == 8) {
    double d;
    std::memcpy(&d, raw.data() + 8 * i, 8);
    return d;
  }
  float f;
  std::memcpy(&f, raw.data() + 4 * i, 4);
  return f;
}

// Reads the pending sample rows and appends them to the histories (sums in double).
template <class Real> void Simulation<Real>::read_samples(int rows) {
  if (rows == 0) return;
  const std::size_t nm = model_.monitors.size(), ne = model_.edges.size();
  std::vector<Real> mon(rows * nm * MONITOR_VALUES);
  std::vector<unsigned char> nodes(rows * node_groups_ * NODE_SUMS * acc_bytes_);
  std::vector<unsigned char> tris(rows * tri_groups_ * TRIANGLE_SUMS * acc_bytes_);
  std::vector<unsigned char> edges(rows * ne * EDGE_ENERGIES * acc_bytes_);
  std::vector<unsigned char> joints(rows * joint_groups_ * JOINT_SUMS * acc_bytes_);
  std::vector<StatusBlock> statuses(rows);
  std::vector<unsigned char> contact(rows * contact_groups_ * acc_bytes_);
  if (plan_.contact) dev_.read(contact_ring_, contact.data(), contact.size());
  std::vector<unsigned char> gas(rows * gas_groups_ * acc_bytes_);
  std::vector<Real> chambers(rows * 2 * model_.holes.size());
  if (plan_.gas) {
    dev_.read(gas_ring_, gas.data(), gas.size());
    dev_.read(chamber_ring_, chambers.data(), chambers.size() * sizeof(Real));
  }
  dev_.read(joint_ring_, joints.data(), joints.size());
  dev_.read(status_ring_, statuses.data(), rows * sizeof(StatusBlock));
  dev_.read(monitor_ring_, mon.data(), mon.size() * sizeof(Real));
  dev_.read(node_ring_, nodes.data(), nodes.size());
  dev_.read(tri_ring_, tris.data(), tris.size());
  dev_.read(edge_ring_, edges.data(), edges.size());
  for (int r = 0; r < rows; ++r) {
    histories_.time.push_back(pending_times_[r]);
    auto& s = histories_.series;
    for (std::size_t k = 0; k < nm * MONITOR_VALUES; ++k)
      s[col_monitor_ + k].second.push_back(double(mon[r * nm * MONITOR_VALUES + k]));
    for (std::size_t m = 0; m < nm; ++m) {
      const double vx = mon[(r * nm + m) * MONITOR_VALUES + 2];
      const double vy = mon[(r * nm + m) * MONITOR_VALUES + 3];
      peak_speed_[m] = std::max(peak_speed_[m], std::hypot(vx, vy));
    }
    double kinetic = 0, gravity_work = 0, elastic = 0, damping = 0, external = 0, radiated = 0;
    double speed2 = 0, momentum[3] = {0, 0, 0}, reaction_work = 0;
    for (std::size_t g = 0; g < node_groups_; ++g) {
      const std::size_t at = (r * node_groups_ + g) * NODE_SUMS;
      kinetic += acc_at(nodes, at);
      gravity_work += acc_at(nodes, at + 1);
      speed2 = std::max(speed2, acc_at(nodes, at + 2));
      for (int k = 0; k < 3; ++k)
        momentum[k] += acc_at(nodes, at + 3 + k);
      reaction_work += acc_at(nodes, at + 6);
    }
    s[col_max_speed_].second.push_back(std::sqrt(speed2));
    for (int k = 0; k < 3; ++k)
      s[col_momentum_ + k].second.push_back(momentum[k]);
    for (std::size_t g = 0; g < tri_groups_; ++g) {
      elastic += acc_at(tris, (r * tri_groups_ + g) * TRIANGLE_SUMS);
      damping += acc_at(tris, (r * tri_groups_ + g) * TRIANGLE_SUMS + 1);
    }
    for (std::size_t e = 0; e < ne; ++e) {
      external += acc_at(edges, (r * ne + e) * EDGE_ENERGIES);
      radiated += acc_at(edges, (r * ne + e) * EDGE_ENERGIES + 1);
    }
    double joint[JOINT_SUMS] = {};
    for (std::size_t g = 0; g < joint_groups_; ++g)
      for (int k = 0; k < JOINT_SUMS; ++k)
        joint[k] += acc_at(joints, (r * joint_groups_ + g) * JOINT_SUMS + k);
    // joints: stored energy is elastic; what they absorbed beyond it was dissipated, by
    // friction in linear joints and by softening in cohesive ones (SPEC 3, 8)
    elastic += joint[0] + joint[1];
    const double friction = joint[2] - joint[0];
    const double fracture = joint[3] - joint[1];
    double contact_work = contact_work_dropped_;
    for (std::size_t g = 0; g < contact_groups_; ++g)
      contact_work += acc_at(contact, r * contact_groups_ + g);
    s[col_contact_].second.push_back(contact_work);
    double gas_work = 0;
    for (std::size_t g = 0; g < gas_groups_; ++g)
      gas_work += acc_at(gas, r * gas_groups_ + g);
    if (blast_)
      for (std::size_t i = 0; i < model_.holes.size(); ++i) {
        const auto& h = pending_holes_[r][i];
        const std::size_t nh = model_.holes.size();
        const bool active = h.chamber >= 0;
        s[col_borehole_ + 3 * i].second.push_back(
            active ? double(chambers[(2 * r) * nh + h.chamber]) : 0.0);
        s[col_borehole_ + 3 * i + 1].second.push_back(
            active ? double(chambers[(2 * r + 1) * nh + h.chamber]) : 0.0);
        s[col_borehole_ + 3 * i + 2].second.push_back(h.front_radius);
      }
    if (histories_.time.size() == 1) energy_in0_ = kinetic + elastic;
    external += gravity_work + reaction_work;
    const double balance = energy_in0_ + external + gas_work - kinetic - elastic - damping -
                           friction - fracture - radiated - contact_work;
    const double values[] = {kinetic, elastic,  external, gas_work, radiated,
                             damping, friction, fracture, balance};
    for (std::size_t k = 0; k < std::size(values); ++k)
      s[col_energy_ + k].second.push_back(values[k]);
    const StatusBlock& st = statuses[r];
    const double counts[] = {double(st.fractures_total), double(st.fractures_tensile),
                             double(st.fractures_shear), joint[4]};
    for (std::size_t k = 0; k < std::size(counts); ++k)
      s[col_fracture_ + k].second.push_back(counts[k]);
    fractures_ = st.fractures_total;
    last_mechanical_ = kinetic + elastic;
    last_input_ = energy_in0_ + external + gas_work;
  }
  pending_times_.clear();
  pending_holes_.clear();
}

// Reads the status block and turns a failure into a message that says when, where and what to
// change (SPEC 5); empty when all is well.
template <class Real> std::string Simulation<Real>::check_status(long step, double t) {
  StatusBlock status{};
  dev_.read(status_, &status, sizeof status);
  fractures_in_status_ = status.fractures_total;
  std::vector<unsigned char> raw(node_groups_ * NODE_SUMS * acc_bytes_);
  dev_.read(node_ring_, raw.data(), raw.size(), status_row_ * raw.size());
  double s2 = 0;
  for (std::size_t g = 0; g < node_groups_; ++g)
    s2 = std::max(s2, acc_at(raw, g * NODE_SUMS + 2));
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

// What the host reads back for frames and fragments: positions, velocities and joint states.
template <class Real> typename Simulation<Real>::Snapshot Simulation<Real>::snapshot() {
  const std::size_t nn = model_.n_nodes(), nj = model_.joints.size();
  std::vector<Real> u(2 * nn), v(2 * nn);
  dev_.read(u_, u);
  dev_.read(v_, v);
  Snapshot s;
  for (std::size_t i = 0; i < nn; ++i) {
    s.u.push_back({double(u[2 * i]), double(u[2 * i + 1])});
    s.v.push_back({double(v[2 * i]), double(v[2 * i + 1])});
    s.x.push_back({model_.X[i][0] + s.u[i][0], model_.X[i][1] + s.u[i][1]});
  }
  s.joint_flags.resize(nj);
  dev_.read(joint_flags_, s.joint_flags);
  if (plan_.fracture) {
    std::vector<Real> st(4 * nj);
    dev_.read(joint_state_, st);
    for (std::size_t j = 0; j < nj; ++j)
      s.joint_state.push_back({double(st[4 * j]), double(st[4 * j + 1]), double(st[4 * j + 2])});
  } else {
    s.joint_state.assign(nj, {0, 0, 0});
  }
  std::vector<std::array<int, 4>> joint_nodes;
  std::vector<bool> intact;
  for (std::size_t j = 0; j < nj; ++j) {
    joint_nodes.push_back(model_.joints[j].nodes);
    intact.push_back(!(s.joint_flags[j] & JOINT_BROKEN));
  }
  s.fragments = find_fragments(s.x, s.v, model_.triangles, joint_nodes, intact, &s.fragment_of);
  return s;
}

template <class Real>
void Simulation<Real>::write_frame(const std::filesystem::path& dir, int index, double t) {
  const std::size_t nt = model_.n_triangles();
  dev_.launch(k_stress_, nt);
  std::vector<Real> stress(4 * nt);
  dev_.read(stress_, stress);
  const Snapshot snap = snapshot();
  Frame f;
  f.time = t;
  f.points = snap.x;
  f.displacement = snap.u;
  f.velocity = snap.v;
  for (std::size_t e = 0; e < nt; ++e) {
    f.triangles.push_back({model_.triangles[e][0], model_.triangles[e][1], model_.triangles[e][2]});
    f.stress.push_back(
        {double(stress[4 * e]), double(stress[4 * e + 1]), double(stress[4 * e + 2])});
    f.material.push_back(model_.material[e]);
  }
  f.fragment = snap.fragment_of;
  if (!frames_) frames_.emplace(dir);
  frames_->push(index, std::move(f),
                plan_.joints ? std::optional<JointFrame>(joint_frame(snap, t)) : std::nullopt);
}

// Joints for ParaView: each a quad a0, a1, b1, b0 at current positions, its state, largest
// damage (cohesive D; linear: failed points / 3), mean opening and slip, mode of its break.
template <class Real>
JointFrame Simulation<Real>::joint_frame(const Snapshot& snap, double t) const {
  JointFrame jf;
  jf.time = t;
  for (std::size_t j = 0; j < model_.joints.size(); ++j) {
    const auto& n = model_.joints[j].nodes;
    for (int k : {n[0], n[1], n[3], n[2]})
      jf.points.push_back(snap.x[k]);
    const int flags = snap.joint_flags[j];
    const int failed = (flags & 1) + ((flags >> 1) & 1) + ((flags >> 2) & 1);
    const auto& d = snap.joint_state[j];
    const double damage = (flags & JOINT_COHESIVE) ? std::max({d[0], d[1], d[2]}) : failed / 3.0;
    jf.state.push_back((flags & JOINT_BROKEN) ? 2 : damage > 0 ? 1 : 0);
    jf.damage.push_back(damage);
    // opening and slip at the midpoint, in the frame of the mean face (SPEC 3)
    const auto &a0 = snap.x[n[0]], &a1 = snap.x[n[1]], &b0 = snap.x[n[2]], &b1 = snap.x[n[3]];
    const double ex = 0.5 * (a1[0] + b1[0] - a0[0] - b0[0]),
                 ey = 0.5 * (a1[1] + b1[1] - a0[1] - b0[1]);
    const double h = std::hypot(ex, ey), tx = ex / h, ty = ey / h;
    const double dx = 0.5 * (a0[0] - b0[0] + a1[0] - b1[0]),
                 dy = 0.5 * (a0[1] - b0[1] + a1[1] - b1[1]);
    jf.opening.push_back({-ty * dx + tx * dy, tx * dx + ty * dy});
    jf.mode.push_back((flags >> JOINT_MODE_SHIFT) & 3);
  }
  return jf;
}

template <class Real>
void Simulation<Real>::progress(double t, long step, double wall, bool final, bool quiet) {
  if (quiet) return;
  const double end = scene_.run.end_time;
  const double frac = std::min(1.0, t / end);
  const double rate = wall > 0 ? step / wall : 0;
  const double eta = frac > 0 ? wall * (1 - frac) / frac : NAN;
  static thread_local int last_decile = -1;
  if (isatty(fileno(stderr))) {
    const int width = 30, filled = static_cast<int>(frac * width);
    std::fprintf(stderr, "\r[%s%s] t = %.4g / %.4g s  %.0f steps/s  ETA %s  fractures %d ",
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), t, end,
                 rate, format_duration(eta).c_str(), fractures_);
    if (final) std::fprintf(stderr, "\n");
  } else if (const int decile = static_cast<int>(frac * 10); decile != last_decile || final) {
    last_decile = decile;
    std::fprintf(stderr,
                 "t = %.4g / %.4g s (%3.0f%%), %ld steps, %.0f steps/s, max speed %.3g m/s\n", t,
                 end, 100 * frac, step, rate, max_speed_);
  }
}

template <class Real> Json Simulation<Real>::fracture_summary() const {
  const auto last = [&](std::size_t k) {
    const auto& v = histories_.series[col_fracture_ + k].second;
    return v.empty() ? 0.0 : v.back();
  };
  return {{"total", static_cast<std::int64_t>(last(0))},
          {"tensile", static_cast<std::int64_t>(last(1))},
          {"shear", static_cast<std::int64_t>(last(2))},
          {"length", last(3)}};
}

// Each step kernel's share of the step time, from the profiled steps.
template <class Real> Json Simulation<Real>::kernel_shares() const {
  double total = 0;
  for (const auto& [name, sec] : kernel_seconds_)
    total += sec;
  Json o = Json::object();
  for (const auto& [name, sec] : kernel_seconds_)
    o[name] = total > 0 ? sec / total : 0.0;
  return o;
}

template <class Real> Json Simulation<Real>::contact_summary() const {
  if (!plan_.contact) return {{"active", false}};
  double total = 0;
  for (const auto& [name, sec] : kernel_seconds_)
    total += sec;
  const auto it = kernel_seconds_.find("compute_contact_forces");
  const double share = it != kernel_seconds_.end() && total > 0 ? it->second / total : 0.0;
  return {{"active", true},
          {"candidate_triangles", static_cast<std::int64_t>(broad_->n_candidate_triangles())},
          {"candidate_pairs", static_cast<std::int64_t>(pairs_.pairs.size())},
          {"candidate_pairs_max", static_cast<std::int64_t>(max_pairs_)},
          {"rebuilds", rebuilds_},
          {"share_of_step_time", share},
          {"penalty", contact_.penalty},
          {"tangential_penalty", contact_.tangential_penalty},
          {"friction", contact_.friction},
          {"buffer", contact_.buffer}};
}

template <class Real>
void Simulation<Real>::write_results(const std::filesystem::path& dir, RunResult& r, long steps,
                                     const std::vector<std::string>& warnings) {
  const char* precision = std::is_same_v<Real, double> ? "double" : "float";
  const std::string device = dev_.info().describe();
  // fragments of the final state (SPEC 8)
  const Snapshot final_state = snapshot();
  write_fragments_csv(dir / "fragments.csv", final_state.fragments);
  FinalState state;
  state.time = steps * step_.dt;
  state.x = final_state.x;
  state.v = final_state.v;
  state.triangles.assign(model_.triangles.begin(), model_.triangles.end());
  for (const auto& j : model_.joints)
    state.joint_nodes.push_back(j.nodes);
  state.joint_flags = final_state.joint_flags;
  state.oversize = scene_.output.oversize;
  write_final_state(dir, state);
  Json fragments = fragment_summary(fragment_stats(final_state.fragments, scene_.output.oversize));
  write_histories(dir, histories_,
                  {{"scene", scene_.file.string()},
                   {"version", "0.1.0"},
                   {"device", device},
                   {"precision", precision},
                   {"dt", fmt::format("{:.17g}", step_.dt)},
                   {"steps", fmt::format("{}", steps)},
                   {"wall_time", fmt::format("{:.6g}", r.wall_seconds)}});
  Json monitors = Json::object();
  for (std::size_t m = 0; m < model_.monitors.size(); ++m)
    monitors[model_.monitors[m].name] = {
        {"point",
         fmt::format("({}, {})", model_.monitors[m].point[0], model_.monitors[m].point[1])},
        {"peak_particle_velocity", peak_speed_[m]}};
  const auto& energy_series = histories_.series;
  const double balance = energy_series[col_energy_ + 8].second.empty()
                             ? 0.0
                             : energy_series[col_energy_ + 8].second.back();
  Json summary = {
      {"scene", scene_.file.string()},
      {"status", r.completed ? "completed" : "unstable"},
      {"message", r.message},
      {"device", device},
      {"precision", precision},
      {"nodes", static_cast<std::int64_t>(model_.n_nodes())},
      {"triangles", static_cast<std::int64_t>(model_.n_triangles())},
      {"joints", static_cast<std::int64_t>(model_.joints.size())},
      {"dt", step_.dt},
      {"dt_critical", step_.dt_critical},
      {"dt_limit", step_.limit},
      {"steps", static_cast<std::int64_t>(steps)},
      {"simulated_time", steps * step_.dt},
      {"wall_time", r.wall_seconds},
      {"steps_per_second", r.wall_seconds > 0 ? steps / r.wall_seconds : 0.0},
      {"element_updates_per_second", r.element_updates_per_second},
      {"fractures", fracture_summary()},
      {"energy_balance_error", balance},
      {"energy_balance_error_relative", balance / std::max(std::abs(last_input_), 1e-300)},
      {"monitors", monitors},
      {"kernel_time_share", kernel_shares()},
      {"device_memory_bytes", static_cast<std::int64_t>(dev_.allocated_bytes())},
      {"contact", contact_summary()},
      {"fragments", fragments},
      {"warnings", warnings}};
  write_summary(dir, summary);
  r.summary = std::move(summary);
}

template <class Real>
RunResult Simulation<Real>::run(const std::filesystem::path& out_dir, bool quiet) {
  // history columns
  col_monitor_ = histories_.series.size();
  for (const auto& mon : model_.monitors)
    for (const char* q : {"ux", "uy", "vx", "vy", "sxx", "syy", "sxy"})
      histories_.add(fmt::format("monitor/{}/{}", mon.name, q));
  col_energy_ = histories_.series.size();
  for (const char* q : {"kinetic", "elastic", "external_work", "gas_work", "radiated", "damping",
                        "friction", "fracture", "balance_error"})
    histories_.add(fmt::format("energy/{}", q));
  col_fracture_ = histories_.series.size();
  for (const char* q : {"total", "tensile", "shear", "length"})
    histories_.add(fmt::format("fracture/{}", q));
  col_max_speed_ = histories_.add("max_speed"); // largest node speed anywhere (m/s)
  // work done on the contact penalties: stored while pressed, friction once released
  col_contact_ = histories_.add("energy/contact");
  col_borehole_ = histories_.series.size();
  if (blast_)
    for (std::size_t i = 0; i < blast_->holes().size(); ++i)
      for (const char* q : {"pressure", "area", "front_radius"})
        histories_.add(fmt::format("borehole/{}/{}", i, q));
  // total momentum (N s per m of thickness) and the sum of |m v| that scales its round-off
  col_momentum_ = histories_.add("momentum/x");
  histories_.add("momentum/y");
  histories_.add("momentum/magnitude_sum");
  peak_speed_.assign(model_.monitors.size(), 0.0);

  const double dt = step_.dt;
  const long n_steps = std::max(1L, static_cast<long>(std::ceil(scene_.run.end_time / dt - 1e-9)));
  const double hist_dt = scene_.output.history_interval;
  const double frame_dt = scene_.output.frame_interval;
  const int status_every = scene_.run.status_interval;
  double next_sample = 0, next_frame = 0;
  int frame_index = 0;
  RunResult result;
  result.out_dir = out_dir;
  std::vector<std::string> warnings;
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };

  // Step k: forces of state k, its history sample, the leapfrog update to k+1. The last pass
  // (k = n_steps) also updates once more, for the kinetic energy at end_time (SPEC 5 energy).
  long step = 0;
  long last_status_step = 0;
  double last_status_time = 0;
  for (; step <= n_steps; ++step) {
    const double t = step * dt;
    const bool last = step == n_steps;
    if (frame_dt > 0 && (t >= next_frame - 1e-9 * dt || last)) {
      write_frame(out_dir, frame_index++, t);
      next_frame = (std::floor(t / frame_dt + 1e-9) + 1) * frame_dt;
    }
    const bool profile = step % status_every == 0;
    if (!plan_.discrete) launch_step_kernel(k_tri_, model_.n_triangles(), profile);
    if (plan_.joints) launch_step_kernel(k_joints_, model_.joints.size(), profile);
    if (plan_.contact && !pairs_.pairs.empty())
      launch_step_kernel(k_contact_, pairs_.pairs.size(), profile);
    if (plan_.gas) {
      if (step % blast_->refresh_interval() == 0) refresh_gas(t);
      if (n_chambers_ > 0) {
        k_chambers_.arg(5, Real(t));
        launch_step_kernel(k_chambers_, n_chambers_ * dev_.work_group_size(), profile);
      }
      k_gas_.arg(9, int(step == 0));
      launch_step_kernel(k_gas_, model_.gas_faces.size(), profile);
    }
    if (plan_.boundary_loads) {
      k_edges_.arg(9, Real(t));
      launch_step_kernel(k_edges_, model_.edges.size(), profile);
    }
    const bool sample_due = hist_dt <= 0 || t >= next_sample - 1e-9 * dt || last;
    const int row = static_cast<int>(pending_times_.size());
    if (sample_due) {
      sample_before_update(row, t);
      next_sample = hist_dt > 0 ? (std::floor(t / hist_dt + 1e-9) + 1) * hist_dt : 0;
    }
    if (plan_.discrete) {
      k_discrete_.arg(14, gravity_at(t)).arg(16, Real(t + 0.5 * dt));
      launch_step_kernel(k_discrete_, model_.n_triangles(), profile);
    } else {
      k_nodes_.arg(6, gravity_at(t)).arg(8, Real(t + 0.5 * dt));
      launch_step_kernel(k_nodes_, model_.n_nodes(), profile);
    }
    if (sample_due) sample_after_update(row, t);
    const bool status_due =
        step % status_every == 0 || last || static_cast<int>(pending_times_.size()) >= status_row_;
    if (status_due) {
      k_reduce_nodes_.arg(7, gravity_at(t)).arg(9, status_row_);
      dev_.launch(k_reduce_nodes_, model_.n_nodes());
      read_samples(static_cast<int>(pending_times_.size()));
      const double now = elapsed();
      if (step % status_every == 0) {
        if (step > 0 && step - last_status_step == status_every)
          result.interval_seconds.push_back(now - last_status_time);
        last_status_step = step;
        last_status_time = now;
      }
      result.message = check_status(step, t);
      collect_profile();
      progress(t, step, elapsed(), last || !result.message.empty(), quiet);
      if (!result.message.empty()) break;
      if (plan_.contact) {
        // the largest speed bounds how far anything moved since the last read
        travel_since_build_ += max_speed_ * dt * status_every;
        // rebuild when bodies may have moved half the buffer, or new cracks freed faces
        if (travel_since_build_ > 0.5 * contact_.buffer ||
            fractures_in_status_ != fractures_at_build_)
          rebuild_contacts();
      }
    }
    if (last) break;
  }
  dev_.finish();
  if (frames_) frames_->finish();
  result.completed = result.message.empty();
  result.steps = step;
  result.wall_seconds = elapsed();
  result.element_updates_per_second =
      result.wall_seconds > 0
          ? double(model_.n_triangles() + model_.joints.size()) * step / result.wall_seconds
          : 0;
  if (std::abs(last_input_) > 0 &&
      std::abs(histories_.series[col_energy_ + 8].second.back()) > 0.05 * std::abs(last_input_))
    warnings.push_back("energy balance error above 5% of the energy put in");
  write_results(out_dir, result, step, warnings);
  return result;
}

} // namespace

std::unique_ptr<RunSetup> prepare_run(const Scene& scene, bool force_dt, bool fuse) {
  auto setup = std::make_unique<RunSetup>();
  setup->model = build_model(scene);
  const Model& model = setup->model;
  setup->plan = plan_features(scene, model, fuse);
  setup->contact = contact_parameters(scene, model);
  ContactStiffness contact;
  if (setup->plan.contact) {
    setup->broad.emplace(model, setup->contact.buffer);
    contact = contact_stiffness(model, setup->broad->triangles(), setup->contact.penalty);
  }
  setup->step =
      stable_step(model, scene.run.dt_safety, scene.run.dt, force_dt, scene.file, contact);
  return setup;
}

RunResult run_scene(const Scene& scene, const RunOptions& options) {
  const auto setup = prepare_run(scene, options.force_dt, !options.separate_kernels);
  const Model& model = setup->model;
  const StableStep& step = setup->step;
  const FeaturePlan& plan = setup->plan;
  const DeviceInfo info = select_device(scene.run.device, scene.file.string() + ": run.device");
  if (scene.run.precision == Precision::double_ && !info.fp64)
    throw InputError(fmt::format("{}: run.precision: \"double\" needs cl_khr_fp64, which {} lacks: "
                                 "use --precision float",
                                 scene.file.string(), info.name));
  Device device(info);
  const auto out_dir = options.out_dir.empty() ? scene.output.dir : options.out_dir;
  std::filesystem::create_directories(out_dir);
  if (!options.quiet)
    std::fprintf(stderr, "fdemcl: %s on %s, %s, %zu nodes, %zu triangles, dt = %.4g s (%s)\n",
                 scene.run.name.c_str(), info.describe().c_str(),
                 scene.run.precision == Precision::double_ ? "double" : "float", model.n_nodes(),
                 model.n_triangles(), step.dt, step.limit.c_str());
  const BroadPhase* broad = setup->broad ? &*setup->broad : nullptr;
  if (scene.run.precision == Precision::double_)
    return Simulation<double>(scene, model, step, plan, device, broad, setup->contact)
        .run(out_dir, options.quiet);
  return Simulation<float>(scene, model, step, plan, device, broad, setup->contact)
      .run(out_dir, options.quiet);
}

} // namespace fdemcl
