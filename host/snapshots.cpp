#include "snapshots.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include <fmt/format.h>

namespace fdemcl {

template <class Real, class Acc>
Snapshots<Real, Acc>::Snapshots(Device& device, cl_program program, const Scene& scene,
                                const Model& model, DeviceModel<Real, Acc>& dm,
                                JointPhase<Real, Acc>* joints, std::filesystem::path out_dir)
    : device_(device), scene_(scene), model_(model), dm_(dm), joints_(joints),
      out_dir_(std::move(out_dir)), stress_(device, model.n_triangles()) {
  stress_kernel_ = Kernel(program, "compute_triangle_stress");
  stress_kernel_.set("n_triangles", static_cast<int>(model.n_triangles())).set("stress", stress_);
  dm.set_triangle_state_args(stress_kernel_);
}

template <class Real, class Acc>
bool Snapshots<Real, Acc>::frame_due(double t, double dt, bool last) {
  const double interval = scene_.output.frame_interval;
  if (!(interval > 0 && (t >= next_frame_ - 1e-9 * dt || last))) return false;
  next_frame_ = (std::floor(t / interval + 1e-9) + 1) * interval;
  return true;
}

template <class Real, class Acc> Snapshot Snapshots<Real, Acc>::take() {
  const std::size_t nn = model_.n_nodes(), nj = model_.joints.size();
  const std::vector<std::array<Real, 2>>& u = dm_.u.read();
  const std::vector<std::array<Real, 2>>& v = dm_.v.read();
  Snapshot s;
  for (std::size_t i = 0; i < nn; ++i) {
    s.u.push_back({double(u[i][0]), double(u[i][1])});
    s.v.push_back({double(v[i][0]), double(v[i][1])});
    s.x.push_back({model_.X[i][0] + s.u[i][0], model_.X[i][1] + s.u[i][1]});
  }
  if (joints_) s.joint_flags = joints_->flags.read();
  if (joints_ && joints_->state.size() > 0) {
    for (const auto& st : joints_->state.read())
      s.joint_state.push_back({double(st[0]), double(st[1]), double(st[2])});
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

template <class Real, class Acc> void Snapshots<Real, Acc>::write_frame(double t) {
  const std::size_t nt = model_.n_triangles();
  device_.launch(stress_kernel_, nt);
  const std::vector<std::array<Real, 4>>& stress = stress_.read();
  const Snapshot snap = take();
  Frame f;
  f.time = t;
  f.points = snap.x;
  f.displacement = snap.u;
  f.velocity = snap.v;
  for (std::size_t e = 0; e < nt; ++e) {
    f.triangles.push_back({model_.triangles[e][0], model_.triangles[e][1], model_.triangles[e][2]});
    f.stress.push_back({double(stress[e][0]), double(stress[e][1]), double(stress[e][2])});
    f.material.push_back(model_.material[e]);
  }
  f.fragment = snap.fragment_of;
  if (!frames_) frames_.emplace(out_dir_);
  frame_times_.push_back(t);
  frames_->push(frame_index_++, std::move(f),
                joints_ ? std::optional<JointFrame>(joint_frame(snap, t)) : std::nullopt);
}

template <class Real, class Acc> void Snapshots<Real, Acc>::finish() {
  if (frames_) frames_->finish();
}

// A frame's files, relative to the output folder, as FrameWriter names them.
template <class Real, class Acc>
std::vector<std::string> Snapshots<Real, Acc>::frame_files(int index) const {
  std::vector<std::string> files{fmt::format("frames/triangles_{:04d}.vtu", index)};
  if (joints_) files.push_back(fmt::format("frames/joints_{:04d}.vtu", index));
  return files;
}

template <class Real, class Acc> void Snapshots<Real, Acc>::checkpoint(CheckpointIO& io) {
  io.value("next_frame", next_frame_);
  io.values("frame_times", frame_times_);
  if (!io.loading()) return;
  frame_index_ = static_cast<int>(frame_times_.size());
  FrameWriter::Written written;
  for (int i = 0; i < frame_index_; ++i) {
    auto files = frame_files(i);
    if (std::all_of(files.begin(), files.end(),
                    [&](const std::string& f) { return std::filesystem::exists(out_dir_ / f); }))
      written.emplace_back(frame_times_[i], std::move(files));
  }
  if (!written.empty()) write_pvd(out_dir_, written);
  frames_.emplace(out_dir_, 2, std::move(written));
}

// Joints for ParaView: each a quad a0, a1, b1, b0 at current positions, its state, largest
// damage (cohesive D; linear: failed points / 3), mean opening and slip, mode of its break, its
// origin (rock or pre-existing joint) and set, and what its break is (new crack or old joint).
template <class Real, class Acc>
JointFrame Snapshots<Real, Acc>::joint_frame(const Snapshot& snap, double t) const {
  JointFrame jf;
  jf.time = t;
  for (std::size_t j = 0; j < model_.joints.size(); ++j) {
    const auto& n = model_.joints[j].nodes;
    for (int k : {n[0], n[1], n[3], n[2]})
      jf.points.push_back(snap.x[k]);
    const int flags = snap.joint_flags[j];
    const int failed = std::popcount(static_cast<unsigned>(flags & JOINT_POINTS));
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
    const int mode = (flags >> JOINT_MODE_SHIFT) & JOINT_MODE_MASK;
    jf.mode.push_back(mode);
    const Joint4& joint = model_.joints[j];
    jf.origin.push_back(joint.pre_existing ? 1 : 0);
    jf.joint_set.push_back(joint.joint_set);
    jf.fracture.push_back(!(flags & JOINT_BROKEN) ? 0
                          : mode == MODE_INITIAL  ? 3
                          : joint.pre_existing    ? 2
                                                  : 1);
  }
  return jf;
}

#define INSTANTIATE(R, A) template class Snapshots<R, A>;
FDEMCL_FOR_EACH_PRECISION(INSTANTIATE)
#undef INSTANTIATE

} // namespace fdemcl
