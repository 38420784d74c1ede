/* The work-group reduction behind the status block's sums (OpenCL only; the host reads the
 * per-group rows and adds them). */
#ifndef GROUP_SUMS_H
#define GROUP_SUMS_H

#include "fdem_shared.h"

/* Adds `rows` values per work item (`values`, this item's) over its work group, by a tree in
 * `scratch` (rows x work-group size ACC), into row `row` of `partial` (`rows` values per group).
 * Row `max_row` takes the largest value instead of the sum (-1: none). Any power-of-two
 * work-group size; every item of the group must call it.
 *
 * The tree pairs item l with l + s for s = size/2, ..., 1. A GPU runs each level in parallel;
 * a CPU runs the whole work group on one core, where a barrier per level costs more than the
 * additions, so there (SERIAL_GROUP_SUMS, set by Device::build for CPU devices) the first item
 * walks the same tree alone: the same additions in the same order, so the same bits. */
FDEM_FN void group_sums(const ACC* values, const int rows, const int max_row, __local ACC* scratch,
                        const int row, __global ACC* partial) {
  const int l = get_local_id(0);
  const int nl = get_local_size(0);
  for (int k = 0; k < rows; ++k)
    scratch[k * nl + l] = values[k];
  barrier(CLK_LOCAL_MEM_FENCE);
#if SERIAL_GROUP_SUMS
  if (l != 0) return;
  for (int s = nl / 2; s > 0; s >>= 1)
    for (int i = 0; i < s; ++i)
      for (int k = 0; k < rows; ++k)
        scratch[k * nl + i] = k == max_row ? fmax(scratch[k * nl + i], scratch[k * nl + i + s])
                                           : scratch[k * nl + i] + scratch[k * nl + i + s];
#else
  for (int s = nl / 2; s > 0; s >>= 1) {
    if (l < s)
      for (int k = 0; k < rows; ++k)
        scratch[k * nl + l] = k == max_row ? fmax(scratch[k * nl + l], scratch[k * nl + l + s])
                                           : scratch[k * nl + l] + scratch[k * nl + l + s];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (l != 0) return;
#endif
  for (int k = 0; k < rows; ++k)
    partial[rows * (row * get_num_groups(0) + get_group_id(0)) + k] = scratch[k * nl];
}

#endif
