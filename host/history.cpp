// The host's evaluation of a History: kernels/history.h compiled in double, so the host and the
// device share one implementation of SPEC 6.
#include "history.hpp"

#define REAL double
#include "kernels/history.h"
#undef REAL

namespace fdemcl {

double History::operator()(double t) const {
  // The kernel reads a table as consecutive (time, value) reals.
  static_assert(sizeof(std::array<double, 2>) == 2 * sizeof(double));
  // The scene reader never makes an empty table; a History filled by hand may have one.
  if (shape == Shape::table && table.empty()) return 0.0;
  double p[HIST_REALS];
  p[HIST_REAL_VALUE] = value;
  p[HIST_REAL_FREQUENCY] = frequency;
  p[HIST_REAL_AMPLITUDE] = amplitude;
  p[HIST_REAL_START] = start;
  p[HIST_REAL_DURATION] = duration;
  p[HIST_REAL_DECAY] = decay;
  return history_value(static_cast<int>(shape), p, table.empty() ? nullptr : table.front().data(),
                       static_cast<int>(table.size()), t);
}

} // namespace fdemcl
