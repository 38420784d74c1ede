#include "overlap_check.hpp"

#include "contact.hpp"

#include <numeric>

namespace fdemcl {

template <class Real, class Acc>
OverlapCheck<Real, Acc>::OverlapCheck(Device& device, cl_program program, const Model& model,
                                      DeviceModel<Real, Acc>& dm, double margin, double dt,
                                      int ring_rows)
    : device_(device), model_(model), dm_(dm), margin_(margin), dt_(dt), ring_rows_(ring_rows),
      all_(model.n_triangles()) {
  std::iota(all_.begin(), all_.end(), 0);
  for (double a : model.area)
    model_area_ += a;
  measure_ = Kernel(program, "measure_overlaps");
  measure_.set("tri_nodes", dm.tri_nodes)
      .set("X", dm.X)
      .set("u", dm.u)
      .set("scratch", Kernel::Local{2 * device.work_group_size() * sizeof(Acc)})
      .set("row", 0);
}

template <class Real, class Acc>
void OverlapCheck<Real, Acc>::rebuild(const std::vector<std::array<double, 2>>& x) {
  std::vector<std::array<int, 2>> pairs;
  for (const auto& [c, d] : near_pairs(model_.triangles, all_, x, margin_)) {
    const auto &a = model_.triangles[c], &b = model_.triangles[d];
    bool share = false; // triangles of one continuum meet only along their shared nodes
    for (int i : a)
      for (int j : b)
        share |= i == j;
    if (!share) pairs.push_back({c, d});
  }
  use_pairs(pairs);
  max_pairs_ = std::max(max_pairs_, n_);
  travel_ = 0;
  ++rebuilds_;
}

template <class Real, class Acc>
void OverlapCheck<Real, Acc>::use_pairs(const std::vector<std::array<int, 2>>& pairs) {
  n_ = pairs.size();
  const std::size_t wg = device_.work_group_size();
  groups_ = (n_ + wg - 1) / wg;
  pairs_ = {device_, pairs};
  ring_ = {device_, ring_rows_ * groups_ * 2};
  measure_.set("n_pairs", static_cast<int>(n_)).set("pairs", pairs_).set("partial", ring_);
}

template <class Real, class Acc> void OverlapCheck<Real, Acc>::checkpoint(CheckpointIO& io) {
  std::vector<std::array<int, 2>> pairs;
  if (!io.loading()) pairs = pairs_.read();
  io.values("pairs", pairs);
  io.value("pairs_max", max_pairs_);
  io.value("travel", travel_);
  io.value("rebuilds", rebuilds_);
  if (io.loading()) use_pairs(pairs);
}

template <class Real, class Acc>
bool OverlapCheck<Real, Acc>::rebuild_due(double max_speed, int steps) {
  travel_ += max_speed * dt_ * steps;
  return travel_ > 0.5 * margin_;
}

template <class Real, class Acc> void OverlapCheck<Real, Acc>::sample(PhaseTimer& timer, int row) {
  measure_.set("row", row);
  timer.launch_timed(phase, measure_, n_);
}

template <class Real, class Acc>
std::vector<typename OverlapCheck<Real, Acc>::Sample>
OverlapCheck<Real, Acc>::read_samples(int rows) {
  const std::vector<Acc>& raw = ring_.read(0, rows * groups_ * 2);
  std::vector<Sample> out(rows);
  for (int r = 0; r < rows; ++r) {
    double area = 0;
    for (std::size_t g = 0; g < groups_; ++g) {
      area += double(raw[(r * groups_ + g) * 2]);
      out[r].largest_fraction =
          std::max(out[r].largest_fraction, double(raw[(r * groups_ + g) * 2 + 1]));
    }
    out[r].area_fraction = area / model_area_;
  }
  return out;
}

#define INSTANTIATE(R, A) template class OverlapCheck<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
