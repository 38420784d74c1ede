// A scalar time history of the scene (SPEC 6), evaluated by the same code as on the device.
#pragma once

#include "kernels/fdem_shared.h"

#include <array>
#include <vector>

namespace fdemcl {

// A scalar time history (SPEC 6): constant, half sine, ramp or piecewise-linear table. The
// shapes carry the device's codes, so host and kernels name them the same way.
struct History {
  // pulse: the blast pulse of SPEC 7 (no scene key: made from a [[borehole]] without gas)
  enum class Shape {
    constant = HIST_CONSTANT,
    half_sine = HIST_HALF_SINE,
    ramp = HIST_RAMP,
    table = HIST_TABLE,
    pulse = HIST_PULSE
  };
  Shape shape = Shape::constant;
  double value = 0.0;     // constant value, or the ramp's final value
  double frequency = 0.0; // half_sine: f in Hz; the pulse lasts 1/(2f)
  double amplitude = 0.0; // half_sine
  double start = 0.0;     // half_sine and ramp: time the history begins (0 before)
  double duration = 0.0;  // ramp: time to reach value; pulse: rise time
  double decay = 0.0;     // pulse: time constant of the exponential decay after the rise
  std::vector<std::array<double, 2>> table; // (time, value), strictly increasing times

  // kernels/history.h's history_value in double.
  double operator()(double t) const;
};

} // namespace fdemcl
