// The overlap diagnostic (SPEC 4; docs/physics.md "Contact"): rock must not pass through rock.
// At each history sample the device measures, exactly (kernels/overlap.cl), the intersection of
// every pair of nearby triangles that share no node: broken rock against rock, and the faces of
// a joint, whose closure counts too. The pairs come from a host broad phase over all triangles,
// rebuilt when anything may have moved half the margin. On in every scene with joints or more
// than one body (a continuum cannot overlap without inverting, which stops the run).
#pragma once

#include "checkpoint.hpp"
#include "device_model.hpp"
#include "phase.hpp"

namespace fdemcl {

template <class Real, class Acc> class OverlapCheck {
public:
  // margin: how near two triangles' bounding boxes must be to be paired (m)
  OverlapCheck(Device& device, cl_program program, const Model& model, DeviceModel<Real, Acc>& dm,
               double margin, double dt, int ring_rows);

  // Pairs from current positions x.
  void rebuild(const std::vector<std::array<double, 2>>& x);
  // After a status read `steps` steps after the last: whether the pairs must be rebuilt.
  bool rebuild_due(double max_speed, int steps);

  void sample(PhaseTimer& timer, int row);
  struct Sample {
    double area_fraction = 0;    // total overlap area over the model's area
    double largest_fraction = 0; // the largest fraction of a triangle covered by another
  };
  std::vector<Sample> read_samples(int rows);

  std::size_t pairs() const { return n_; }
  std::size_t pairs_max() const { return max_pairs_; }
  int rebuilds() const { return rebuilds_; }
  // Saves or restores the pairs and the rebuild bookkeeping (at a status read: no pending rows).
  void checkpoint(CheckpointIO& io);

  static constexpr const char* phase = "overlap check";

private:
  Device& device_;
  const Model& model_;
  DeviceModel<Real, Acc>& dm_;
  double margin_, dt_, model_area_ = 0;
  int ring_rows_;
  std::vector<int> all_;
  std::size_t n_ = 0, groups_ = 0, max_pairs_ = 0;
  double travel_ = 0;
  int rebuilds_ = 0;
  DeviceArray<std::array<int, 2>> pairs_;
  DeviceArray<Acc> ring_;
  Kernel measure_;
  void use_pairs(const std::vector<std::array<int, 2>>& pairs);
};

} // namespace fdemcl
