/* Time histories of SPEC 6 evaluated on the device, so a step needs no host upload. The
 * layout is described in fdem_shared.h; the host's History::operator() is the reference. */
#ifndef HISTORY_H
#define HISTORY_H

#include "fdem_shared.h"

FDEM_FN REAL eval_history(__global const fdem_int* hist_int, __global const REAL* hist_real,
                          __global const REAL* hist_table, int h, REAL t) {
  const int shape = hist_int[HIST_INTS * h];
  __global const REAL* p = hist_real + HIST_REALS * h;
  if (shape == HIST_CONSTANT) return p[0];
  if (shape == HIST_HALF_SINE) {
    const REAL s = t - p[3];
    const REAL half_period = (REAL)0.5 / p[1];
    if (s < 0 || s > half_period) return 0;
    return p[2] * sin((REAL)(2.0 * M_PI) * p[1] * s);
  }
  if (shape == HIST_PULSE) { /* blast pulse (SPEC 7): rise over `duration`, then decay */
    const REAL s = t - p[3];
    if (s < 0) return 0;
    if (s < p[4]) return p[0] * s / p[4];
    return p[0] * exp(-(s - p[4]) / p[5]);
  }
  if (shape == HIST_RAMP) {
    const REAL s = t - p[3];
    if (s < 0) return 0;
    if (s >= p[4]) return p[0];
    return p[0] * s / p[4];
  }
  /* table: piecewise linear, clamped outside */
  __global const REAL* tab = hist_table + 2 * hist_int[HIST_INTS * h + 1];
  const int n = hist_int[HIST_INTS * h + 2];
  if (t <= tab[0]) return tab[1];
  for (int i = 1; i < n; ++i) {
    if (t <= tab[2 * i]) {
      const REAL w = (t - tab[2 * i - 2]) / (tab[2 * i] - tab[2 * i - 2]);
      return tab[2 * i - 1] + w * (tab[2 * i + 1] - tab[2 * i - 1]);
    }
  }
  return tab[2 * n - 1];
}

#endif
