/* Types, flags and layouts shared by the host and the kernels (STYLE 6). Plain C99 and
 * OpenCL C 1.2; the host checks the sizes with static_assert. REAL (float or double) and ACC
 * (the energy accumulator: double where the device has fp64) come from -D options on the
 * device and from the including file on the host. */
#ifndef FDEM_SHARED_H
#define FDEM_SHARED_H

#ifdef __OPENCL_VERSION__
typedef int fdem_int;
#define FDEM_FN static inline
#else
#include <math.h>
#include <stdint.h>
typedef int32_t fdem_int;
#define FDEM_FN static inline
#endif

/* Fixed displacement components of a node (SPEC 6). */
#define FIX_X 1
#define FIX_Y 2

/* History shapes (SPEC 6) and the layout of history h in the device's tables:
 * hist_int[HIST_INTS h + HIST_INT_*] = shape, first table pair, number of table pairs;
 * hist_real[HIST_REALS h + HIST_REAL_*] = value, frequency, amplitude, start, duration, decay;
 * hist_table holds (time, value) pairs. */
#define HIST_CONSTANT 0
#define HIST_HALF_SINE 1
#define HIST_RAMP 2
#define HIST_TABLE 3
#define HIST_PULSE 4
#define HIST_INT_SHAPE 0
#define HIST_INT_TABLE_START 1
#define HIST_INT_TABLE_LENGTH 2
#define HIST_INTS 3
#define HIST_REAL_VALUE 0
#define HIST_REAL_FREQUENCY 1
#define HIST_REAL_AMPLITUDE 2
#define HIST_REAL_START 3
#define HIST_REAL_DURATION 4
#define HIST_REAL_DECAY 5
#define HIST_REALS 6

/* Boundary edge loads: per edge, edge_int[EDGE_INTS e + ...] = node a, node b, type,
 * history 0, history 1 (-1 = none), and edge_real[EDGE_REALS e + ...] = reference outward
 * normal times length (nx, ny), impedances rho Cp and rho Cs, static traction (tx, ty). */
#define EDGE_VISCOUS 0
#define EDGE_TRACTION 1
#define EDGE_PRESSURE 2
#define EDGE_INTS 5
#define EDGE_REALS 6
/* For a viscous edge, history 0 is the incident wave's particle velocity and history 1 is the
 * wave kind (0 = P along the inward normal, 1 = S along the tangent) stored as an int. */
#define WAVE_P 0
#define WAVE_S 1

/* Per-edge energy accumulators (ACC): work of the applied load, energy radiated by the dashpot. */
#define EDGE_ENERGIES 2

/* The status block, written by kernels and read by the host every status_interval steps.
 * Indices of the first offending element (FDEM_NONE when there is none) and fracture counts
 * (joints broken during the run; joints that start failed are not fractures). */
#define FDEM_NONE 0x7fffffff
typedef struct {
  fdem_int inverted_triangle; /* smallest triangle index with J <= 0 */
  fdem_int nonfinite_node;    /* smallest node index with a NaN or infinite velocity */
  fdem_int fractures_total;
  fdem_int fractures_tensile;
  fdem_int fractures_shear;
  fdem_int reserved[3];
} StatusBlock;

/* Joint elements (SPEC 3). Failure modes of a point or an element. */
#define MODE_NONE 0
#define MODE_TENSILE 1
#define MODE_SHEAR 2
#define MODE_INITIAL 3 /* state = "failed" in the scene: broken from the start */

/* joint_flags bits: failed points (linear: failed; cohesive: D >= 1), broken element, mode. */
#define JOINT_POINT0 1
#define JOINT_POINT_MID 2
#define JOINT_POINT1 4
#define JOINT_BROKEN 8
#define JOINT_MODE_SHIFT 4 /* mode in bits 4-5 */
#define JOINT_COHESIVE 64  /* the element's model; linear otherwise */
#define JOINT_HANDED 128   /* broken and separated: its faces belong to contact now (SPEC 3.1) */

/* Parameters of one joint model in the device's table (JOINT_PARAMS reals each):
 * linear: kn, ks, ft, c, tan(phi), tan(phi_r); cohesive: p, ft, c, tan(phi), GI, GII. */
#define JOINT_PARAMS 6

/* Per work-group sums of reduce_joints (JOINT_SUMS per group): stored energy of linear and of
 * cohesive joints, energy absorbed (work done on them) by linear and by cohesive joints, length
 * of the joints broken during the run. */
#define JOINT_SUMS 5

/* Values per work-group in the reductions' rows: reduce_nodes (kinetic energy, gravity work,
 * largest speed squared, momentum x and y, sum of |m v|, work of the supports' reactions) and
 * reduce_triangles (elastic energy, damping work). */
#define NODE_SUMS 7
#define TRIANGLE_SUMS 2

/* Values sampled at a monitor: ux, uy, vx, vy, sxx, syy, sxy. */
#define MONITOR_VALUES 7

#endif
