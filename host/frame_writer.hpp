// Frames written beside the step loop (DESIGN.md "Outputs"): the loop reads a frame's data from
// the device and hands it over; a background thread encodes and writes the .vtu files and the
// .pvd, so the loop goes on enqueuing steps meanwhile. At most `depth` frames wait, so a slow
// disk slows the run down instead of filling memory.
#pragma once

#include "output.hpp"

#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace fdemcl {

class FrameWriter {
public:
  // The frames on disk, for the .pvd: (time, files relative to dir).
  using Written = std::vector<std::pair<double, std::vector<std::string>>>;

  // `written`: frames already on disk that the .pvd lists before the new ones (a continued run's).
  explicit FrameWriter(std::filesystem::path dir, std::size_t depth = 2, Written written = {});
  ~FrameWriter(); // finishes the queue; an error is lost here (call finish() to see it)
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Queues frame `index` (triangles, and the joints when given); waits while `depth` frames
  // wait. Rethrows the error of an earlier frame.
  void push(int index, Frame triangles, std::optional<JointFrame> joints);
  // Waits until every queued frame and the .pvd are on disk; rethrows the first error.
  void finish();

private:
  struct Job {
    int index = 0;
    Frame triangles;
    std::optional<JointFrame> joints;
  };
  void work();
  void rethrow_error();

  std::filesystem::path dir_;
  std::size_t depth_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
  Written written_; // for the .pvd
  std::thread thread_;
};

} // namespace fdemcl
