// Diagnostics (SPEC 5 energy balance, DESIGN.md "Outputs"): history samples of the monitors,
// the energies and their balance, fracture counts, borehole pressures, largest speed and
// momentum, taken on the device into rows of ring buffers and read at status reads; and the
// status check that stops a run that went unstable, saying when, where and what to change.
#pragma once

#include "boundary_loads.hpp"
#include "contact_phase.hpp"
#include "device_model.hpp"
#include "element_update.hpp"
#include "gas_phase.hpp"
#include "joint_phase.hpp"
#include "output.hpp"
#include "overlap_check.hpp"
#include "phase.hpp"

namespace fdemcl {

// The rows of the sampling rings (every phase's and Diagnostics'): the most history samples that
// can fall between two status reads (run.status_interval steps apart; a sample every step when
// output.history_interval <= dt), one for the last step, one for rounding of the sample times,
// and the status row. Sized by the samples rather than the steps, so that a run sampling every
// few hundred steps keeps a few rows of per-group sums on the device, not hundreds.
int sample_ring_rows(const Scene& scene, double dt);

// The optional phases whose sums a sample includes (null when the plan leaves them out).
template <class Real, class Acc> struct SampledPhases {
  JointPhase<Real, Acc>* joints = nullptr;
  ContactPhase<Real, Acc>* contact = nullptr;
  GasPhase<Real, Acc>* gas = nullptr;
  BoundaryLoads<Real, Acc>* loads = nullptr;
  OverlapCheck<Real, Acc>* overlap = nullptr;
};

template <class Real, class Acc> class Diagnostics {
public:
  using Real2 = std::array<Real, 2>;

  // The step kernels of `elements` and of the joints add their sums of a sample to the rings
  // (their *_sampled twins), bound here.
  Diagnostics(Device& device, cl_program program, const Scene& scene, const Model& model,
              const FeaturePlan& plan, DeviceModel<Real, Acc>& dm,
              ElementUpdate<Real, Acc>& elements, SampledPhases<Real, Acc> phases, double dt);

  // Whether state k at time t is sampled (every history_interval, and the last step); with it
  // the whole-model sums (every output.energy_interval) and the overlap diagnostic (every
  // output.overlap_interval) when they are due too, and both at the last step.
  bool sample_due(double t, bool last);
  // After sample_due said yes: the ring row the step kernels add the sample's sums to, or -1
  // when the sums are not due at this sample.
  int sums_row() const { return energy_due_ ? static_cast<int>(pending_times_.size()) : -1; }
  // A sample of state k in two parts around the node update, besides the sums the step kernels
  // add (sums_row): before it, monitors, fracture counts, chambers, the overlap diagnostic when
  // due and, with the sums, the contact's and loads' work through f_k; after it, on a fused
  // plan with the sums, the nodes' sums, which need v_{k+1/2} for leapfrog's kinetic energy.
  void sample_before_update(PhaseTimer& timer, double t);
  void sample_after_update(PhaseTimer& timer, Real2 gravity);
  // Whether the rows are full, so the samples must be read before the next.
  bool rows_full() const { return static_cast<int>(pending_times_.size()) >= status_row_; }

  // At a status read: the node sums into the status row, the pending samples appended to the
  // histories, then the status block checked. Returns why the run must stop, or empty.
  std::string read_and_check(PhaseTimer& timer, long step, double t, Real2 gravity);

  const Histories& histories() const { return histories_; }
  double max_speed() const { return max_speed_; }            // m/s, at the latest status read
  int fractures() const { return fractures_; }               // at the latest sample
  int status_fractures() const { return status_fractures_; } // at the latest status read
  double energy_in() const { return last_input_; }           // put in up to the latest sample
  double balance_error() const;                              // at the latest sample
  const std::vector<double>& peak_speeds() const { return peak_speed_; } // per monitor
  Json fracture_summary() const;
  // The overlap diagnostic over the run: its largest values and when; {active: false} without.
  Json overlap_summary() const;
  // Whether a triangle was ever overlapped by another over more than half its area.
  bool overlap_above_half() const { return largest_overlap_ > 0.5; }
  // Saves or restores the histories so far and the sampling state, at a status read (no rows
  // pending).
  void checkpoint(CheckpointIO& io);

  static constexpr const char* phase = PhaseTimer::sample_phase;

private:
  bool own_interval_due(double every, double& next, double t, bool last) const;
  void read_samples();
  // Appends sample row r's whole-model sums (per-group partial sums, added in double) to their
  // series, and keeps the energies the runaway check compares.
  void append_sums(int r, const Acc* nodes, const Acc* tris,
                   const typename JointPhase<Real, Acc>::Sums& joint, double contact_work,
                   double gas_work, const typename BoundaryLoads<Real, Acc>::Energies& edges);
  std::string check_status(long step, double t);

  Device& device_;
  const Scene& scene_;
  const Model& model_;
  DeviceModel<Real, Acc>& dm_;
  SampledPhases<Real, Acc> phases_;
  double dt_;
  std::size_t node_groups_ = 0, tri_groups_ = 0;
  int status_row_ = 0; // the rings' last row: node sums for the status check
  DeviceArray<int> monitor_triangle_;
  DeviceArray<std::array<Real, 4>> monitor_weights_;
  DeviceArray<Real> monitor_ring_;
  DeviceArray<Acc> node_ring_, triangle_ring_;
  DeviceArray<StatusBlock> status_ring_;
  Kernel monitors_, reduce_nodes_;
  bool discrete_ = false; // the fused update: the nodes' sums by reduce_nodes

  Histories histories_;
  std::vector<double> pending_times_;
  double next_sample_ = 0;
  // the overlap diagnostic every output.overlap_interval (at every sample when 0): whether it
  // is due at the sample being taken, which pending rows have it, and when it is next due
  bool overlap_due_ = false;
  std::vector<char> pending_overlap_;
  double next_overlap_ = 0;
  // the same for the whole-model sums (output.energy_interval); the columns they give, which
  // hold their last values at the samples without them
  bool energy_due_ = false;
  std::vector<char> pending_energy_;
  double next_energy_ = 0;
  std::vector<std::size_t> sum_columns_;
  std::size_t col_monitor_ = 0, col_energy_ = 0, col_fracture_ = 0, col_max_speed_ = 0;
  std::size_t col_contact_ = 0, col_borehole_ = 0, col_momentum_ = 0, col_overlap_ = 0;
  std::size_t col_initial_stress_ = 0;
  bool initial_stress_ = false; // energy/initial_stress sampled, and part of energy/elastic
  double largest_overlap_ = 0, largest_overlap_time_ = 0, overlap_area_ = 0, overlap_area_time_ = 0;
  // kinetic and elastic energy at t = 0: initial velocities and the initial stress's stored
  // energy W0 (physics.md 2.4, 5.3)
  double energy_in0_ = 0;
  int fractures_ = 0, status_fractures_ = 0;
  double max_speed_ = 0;
  double last_mechanical_ = 0, last_input_ = 0;
  std::vector<double> peak_speed_;
};

} // namespace fdemcl
