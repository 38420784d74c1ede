#include "progress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace fdemcl {

namespace {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = std::lround(s);
  return t >= 3600 ? fmt::format("{}h{:02}m", t / 3600, t / 60 % 60)
                   : fmt::format("{}m{:02}s", t / 60, t % 60);
}

} // namespace

void Progress::update(double t, long step, double wall, int fractures, double max_speed,
                      bool final) {
  if (quiet_) return;
  const double frac = std::min(1.0, t / end_time_), done = frac - t0_ / end_time_;
  const double rate = wall > 0 ? (step - step0_) / wall : 0;
  const double eta = done > 0 ? wall * (1 - frac) / done : NAN;
  if (isatty(fileno(stderr))) {
    const int width = 30, filled = static_cast<int>(frac * width);
    std::fprintf(stderr, "\r[%s%s] t = %.4g / %.4g s  %.0f steps/s  ETA %s  fractures %d ",
                 std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), t,
                 end_time_, rate, format_duration(eta).c_str(), fractures);
    if (final) std::fprintf(stderr, "\n");
  } else if (const int decile = static_cast<int>(frac * 10); decile != last_decile_ || final) {
    last_decile_ = decile;
    std::fprintf(stderr,
                 "t = %.4g / %.4g s (%3.0f%%), %ld steps, %.0f steps/s, max speed %.3g m/s\n", t,
                 end_time_, 100 * frac, step, rate, max_speed);
  }
}

} // namespace fdemcl
