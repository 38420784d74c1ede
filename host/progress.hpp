// The progress line of a run on stderr: a bar with the simulated time, steps per second, the
// time left and the fracture count on a terminal; one line per tenth of the run otherwise.
#pragma once

namespace fdemcl {

class Progress {
public:
  Progress(double end_time, bool quiet) : end_time_(end_time), quiet_(quiet) {}
  // A continued run starts at time t and step `step`: speed and time left count from there.
  void start_at(double t, long step) {
    t0_ = t;
    step0_ = step;
  }
  // At a status read: state at time t after `step` steps and `wall` seconds (since the start).
  void update(double t, long step, double wall, int fractures, double max_speed, bool final);

private:
  double end_time_;
  bool quiet_;
  double t0_ = 0;
  long step0_ = 0;
  int last_decile_ = -1;
};

} // namespace fdemcl
