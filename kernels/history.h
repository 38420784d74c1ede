/* Time histories of SPEC 6 (and the blast pulse of SPEC 7): the one implementation, evaluated
 * by the kernels on the device, so a step needs no host upload, and by the host's
 * History::operator(). Plain C99 / OpenCL C; REAL comes from the includer. */
#ifndef HISTORY_H
#define HISTORY_H

#include "fdem_shared.h"

/* The values are read in place: from the device's tables in a kernel, from host memory on the
 * host, where OpenCL's address space qualifier does not exist. (clang -x cl, the syntax check of
 * STYLE 4, defines only __OPENCL_C_VERSION__.) */
#if defined(__OPENCL_VERSION__) || defined(__OPENCL_C_VERSION__)
#define HIST_MEM __global
#else
#define HIST_MEM
#endif

/* The value at time t of a history of shape `shape` (HIST_*) with the HIST_REALS parameters `p`
 * (fdem_shared.h) and, for a table, its n >= 1 (time, value) pairs `tab` with strictly
 * increasing times. */
FDEM_FN REAL history_value(int shape, HIST_MEM const REAL* p, HIST_MEM const REAL* tab, int n,
                           REAL t) {
  if (shape == HIST_CONSTANT) return p[HIST_REAL_VALUE];
  if (shape == HIST_HALF_SINE) { /* one positive half period: zero before and after */
    const REAL s = t - p[HIST_REAL_START];
    const REAL half_period = (REAL)0.5 / p[HIST_REAL_FREQUENCY];
    if (s < 0 || s > half_period) return 0;
    return p[HIST_REAL_AMPLITUDE] * sin((REAL)(2.0 * M_PI) * p[HIST_REAL_FREQUENCY] * s);
  }
  if (shape == HIST_PULSE) { /* blast pulse (SPEC 7): rise over `duration`, then decay */
    const REAL s = t - p[HIST_REAL_START];
    if (s < 0) return 0;
    if (s < p[HIST_REAL_DURATION]) return p[HIST_REAL_VALUE] * s / p[HIST_REAL_DURATION];
    return p[HIST_REAL_VALUE] * exp(-(s - p[HIST_REAL_DURATION]) / p[HIST_REAL_DECAY]);
  }
  if (shape == HIST_RAMP) { /* then constant; a duration of 0 is a step at the start */
    const REAL s = t - p[HIST_REAL_START];
    if (s < 0) return 0;
    if (s >= p[HIST_REAL_DURATION]) return p[HIST_REAL_VALUE];
    return p[HIST_REAL_VALUE] * s / p[HIST_REAL_DURATION];
  }
  /* table: piecewise linear, clamped outside */
  if (t <= tab[0]) return tab[1];
  for (int i = 1; i < n; ++i) {
    if (t <= tab[2 * i]) {
      const REAL w = (t - tab[2 * i - 2]) / (tab[2 * i] - tab[2 * i - 2]);
      return tab[2 * i - 1] + w * (tab[2 * i + 1] - tab[2 * i - 1]);
    }
  }
  return tab[2 * n - 1];
}

/* History h of the device's tables (layout in fdem_shared.h). */
FDEM_FN REAL eval_history(HIST_MEM const fdem_int* hist_int, HIST_MEM const REAL* hist_real,
                          HIST_MEM const REAL* hist_table, int h, REAL t) {
  HIST_MEM const fdem_int* hi = hist_int + HIST_INTS * h;
  return history_value(hi[HIST_INT_SHAPE], hist_real + HIST_REALS * h,
                       hist_table + 2 * hi[HIST_INT_TABLE_START], hi[HIST_INT_TABLE_LENGTH], t);
}

#endif
