// Evaluation of the scene's time histories (SPEC 6).
#include "history.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fdemcl {

double History::operator()(double t) const {
  switch (shape) {
  case Shape::constant:
    return value;
  case Shape::half_sine: {
    // One positive half period: a single pulse, zero before and after (SPEC 6).
    if (frequency <= 0.0 || t < start || t > start + 0.5 / frequency) return 0.0;
    return amplitude * std::sin(2.0 * std::numbers::pi * frequency * (t - start));
  }
  case Shape::ramp:
    if (t < start) return 0.0;
    if (duration <= 0.0 || t >= start + duration) return value; // duration 0 is a step
    return value * (t - start) / duration;
  case Shape::pulse: {
    // linear rise to value over `duration`, then exponential decay with `decay` (SPEC 7)
    if (t < start) return 0.0;
    const double s = t - start;
    if (s < duration) return value * s / duration;
    return value * std::exp(-(s - duration) / decay);
  }
  case Shape::table: {
    if (table.empty()) return 0.0;
    if (t <= table.front()[0]) return table.front()[1];
    if (t >= table.back()[0]) return table.back()[1];
    // First point with a time above t; the one before it starts the segment holding t.
    auto hi = std::upper_bound(table.begin(), table.end(), t,
                               [](double x, const std::array<double, 2>& p) { return x < p[0]; });
    auto lo = hi - 1;
    double w = (t - (*lo)[0]) / ((*hi)[0] - (*lo)[0]);
    return (*lo)[1] + w * ((*hi)[1] - (*lo)[1]);
  }
  }
  return 0.0;
}

} // namespace fdemcl
