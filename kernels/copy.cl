/* The practical roofline for `fdemcl bench` (DESIGN.md "Measure, don't guess"): a plain copy
 * over float4 arrays much larger than the last-level cache gives the bandwidth a memory-bound
 * kernel can reach on this device, and an empty kernel gives the cost of one launch. Built
 * with -cl-std=CL1.2 only (no REAL: the copy moves bytes, whatever the step's precision). */

__kernel void bench_copy(const int n, __global const float4* in, __global float4* out) {
  const int i = get_global_id(0);
  if (i < n) out[i] = in[i];
}

__kernel void bench_empty(const int n) {
  (void)n;
}
