#include "output_estimate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace fdemcl {

namespace {

// Bytes in the files of cases/jointed_blast (32,484 nodes, 10,828 triangles, 16,106 joints):
// a fractured frame's triangles_NNNN.vtu 1.8 MB, joints_NNNN.vtu 1.0 MB (zlib-compressed), and
// throw_blast's checkpoint 7.1 MiB at 27,600 nodes.
constexpr double frame_bytes_per_node = 48, frame_bytes_per_triangle = 20;
constexpr double frame_bytes_per_joint = 64;
constexpr double checkpoint_bytes_per_node = 260;
constexpr double state_bytes_per_node = 48, fragment_bytes_per_triangle = 70;
// a history value: about 24 characters in CSV and 8 bytes in HDF5
constexpr double history_bytes_per_value = 32;

// Samples of a series taken every `interval` (at least once a step) to end_time, and at t = 0
// and at the end.
double samples(double end_time, double interval, double steps) {
  return std::min(interval > 0 ? std::floor(end_time / interval) : steps, steps) + 2;
}

} // namespace

std::string describe_bytes(double bytes) {
  if (bytes < 1e6) return fmt::format("{:.2g} kB", bytes / 1e3);
  if (bytes < 1e9) return fmt::format("{:.2g} MB", bytes / 1e6);
  return fmt::format("{:.3g} GB", bytes / 1e9);
}

OutputEstimate estimate_outputs(const Scene& scene, const Model& model, double dt) {
  const auto& o = scene.output;
  const double steps = std::ceil(scene.run.end_time / dt);
  const double nodes = double(model.n_nodes()), triangles = double(model.n_triangles());
  const double joints = double(model.joints.size());
  OutputEstimate e;
  double total = 0;
  const auto part = [&](double bytes, const std::string& what) {
    total += bytes;
    e.parts += (e.parts.empty() ? "" : ", ") + what;
  };
  if (o.frame_interval > 0) {
    const double frames = samples(scene.run.end_time, o.frame_interval, steps);
    const double frame = frame_bytes_per_node * nodes + frame_bytes_per_triangle * triangles +
                         frame_bytes_per_joint * joints;
    part(frames * frame, fmt::format("{:.3g} frames of about {}", frames, describe_bytes(frame)));
  }
  const double columns =
      30 + 7.0 * double(scene.monitors.size()) + 3.0 * double(scene.boreholes.size());
  const double histories =
      samples(scene.run.end_time, o.history_interval, steps) * columns * history_bytes_per_value;
  part(histories, fmt::format("histories {}", describe_bytes(histories)));
  if (o.checkpoint_interval > 0 || o.checkpoint_every_s > 0) {
    const double checkpoint = checkpoint_bytes_per_node * nodes;
    part(3 * checkpoint, fmt::format("checkpoints of about {}", describe_bytes(checkpoint)));
  }
  part(state_bytes_per_node * nodes + fragment_bytes_per_triangle * triangles,
       "the final state and fragments");
  e.bytes = total >= 1.8e19 ? UINTMAX_MAX : static_cast<std::uintmax_t>(total);
  return e;
}

} // namespace fdemcl
