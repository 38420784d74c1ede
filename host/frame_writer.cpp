#include "frame_writer.hpp"

#include <fmt/format.h>

namespace fdemcl {

FrameWriter::FrameWriter(std::filesystem::path dir, std::size_t depth, Written written)
    : dir_(std::move(dir)), depth_(std::max<std::size_t>(1, depth)), written_(std::move(written)),
      thread_([this] { work(); }) {}

FrameWriter::~FrameWriter() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void FrameWriter::rethrow_error() {
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void FrameWriter::push(int index, Frame triangles, std::optional<JointFrame> joints) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return queue_.size() < depth_ || error_; });
  rethrow_error();
  queue_.push_back({index, std::move(triangles), std::move(joints)});
  changed_.notify_all();
}

void FrameWriter::finish() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
  rethrow_error();
}

void FrameWriter::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !queue_.empty() || stop_; });
    if (queue_.empty()) return; // stopped with nothing left
    Job job = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    changed_.notify_all(); // room in the queue
    lock.unlock();
    try {
      write_frame(dir_, job.index, job.triangles);
      std::vector<std::string> files{fmt::format("frames/triangles_{:04d}.vtu", job.index)};
      if (job.joints) {
        write_joint_frame(dir_, job.index, *job.joints);
        files.push_back(fmt::format("frames/joints_{:04d}.vtu", job.index));
      }
      written_.emplace_back(job.triangles.time, files);
      write_pvd(dir_, written_); // lists only frames already on disk
      lock.lock();
    } catch (...) {
      lock.lock();
      if (!error_) error_ = std::current_exception();
      queue_.clear(); // the run stops at its next push or finish
    }
    busy_ = false;
    changed_.notify_all();
  }
}

} // namespace fdemcl
