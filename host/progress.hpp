// The progress line of a run on stderr: a bar with the simulated time, steps per second, the
// time left and the fracture count on a terminal; one line per tenth of the run otherwise.
#pragma once

namespace fdemcl {

class Progress {
public:
  Progress(double end_time, bool quiet) : end_time_(end_time), quiet_(quiet) {}
  // At a status read: state at time t after `step` steps and `wall` seconds.
  void update(double t, long step, double wall, int fractures, double max_speed, bool final);

private:
  double end_time_;
  bool quiet_;
  int last_decile_ = -1;
};

} // namespace fdemcl
