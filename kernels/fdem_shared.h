/* Types, flags and layouts shared by the host and the kernels (STYLE 6). Plain C99 and
 * OpenCL C 1.2; the host checks the sizes with static_assert. REAL (float or double) and ACC
 * (the energy accumulator: double where the device has fp64) come from -D options on the
 * device and from the including file on the host. */
#ifndef FDEM_SHARED_H
#define FDEM_SHARED_H

/* Every OpenCL C 1.2 compiler defines __OPENCL_C_VERSION__; __OPENCL_VERSION__ is the
 * platform's version, which PoCL defines but clang -x cl (and so a vendor compiler built on
 * it) need not. */
#if defined(__OPENCL_C_VERSION__) || defined(__OPENCL_VERSION__)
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
 * normal times length (nx, ny), impedances rho Cp and rho Cs, static traction (tx, ty), and for
 * a hole wall the vector from the reference midpoint to the hole's centre (cx, cy) and the reach
 * of the cavity from the centre. A wall edge carries its pressure history (the blast pulse
 * without gas) only while it bounds the cavity (docs/physics.md 7.2). */
#define EDGE_VISCOUS 0
#define EDGE_TRACTION 1
#define EDGE_PRESSURE 2
#define EDGE_WALL 3
#define EDGE_INTS 5
#define EDGE_NODE_A 0
#define EDGE_NODE_B 1
#define EDGE_TYPE 2
#define EDGE_HISTORY0 3
#define EDGE_HISTORY1 4
#define EDGE_REALS 9
#define EDGE_NORMAL_X 0
#define EDGE_NORMAL_Y 1
#define EDGE_IMPEDANCE_P 2
#define EDGE_IMPEDANCE_S 3
#define EDGE_STATIC_TX 4
#define EDGE_STATIC_TY 5
#define EDGE_CENTER_X 6
#define EDGE_CENTER_Y 7
#define EDGE_CAVITY_REACH 8
/* For a viscous edge, history 0 is the incident wave's particle velocity and history 1 is the
 * wave kind (0 = P along the inward normal, 1 = S along the tangent) stored as an int. */
#define EDGE_WAVE_KIND EDGE_HISTORY1
#define WAVE_P 0
#define WAVE_S 1

/* Per-edge energy accumulators (ACC): work of the applied load, energy radiated by the dashpot. */
#define EDGE_ENERGIES 2
#define EDGE_ENERGY_WORK 0
#define EDGE_ENERGY_RADIATED 1

/* The status block, written by kernels and read by the host every status_interval steps.
 * Indices of the first offending element (FDEM_NONE when there is none) and fracture counts
 * (joints broken during the run; joints that start failed are not fractures): all, by mode, and
 * of those the pre-existing joints' (JOINT_PRE_EXISTING) by mode; the rest are new cracks
 * through intact rock. */
#define FDEM_NONE 0x7fffffff
typedef struct {
  fdem_int inverted_triangle; /* smallest triangle index with J <= 0 */
  fdem_int nonfinite_node;    /* smallest node index with a NaN or infinite velocity */
  fdem_int fractures_total;
  fdem_int fractures_tensile;
  fdem_int fractures_shear;
  fdem_int fractures_joint_tensile;
  fdem_int fractures_joint_shear;
  fdem_int reserved[1];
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
#define JOINT_POINTS 7 /* all three point bits */
#define JOINT_BROKEN 8
#define JOINT_MODE_SHIFT 4 /* mode in bits 4-5 */
#define JOINT_MODE_MASK 3  /* after the shift */
#define JOINT_COHESIVE 64  /* the element's model; linear otherwise */
#define JOINT_HANDED 128   /* broken and separated: its faces belong to contact now (SPEC 3.1) */
#define JOINT_PRE_EXISTING 256 /* on a [[joint]] or [[joint_set]] curve; else intact rock */

/* Parameters of one joint model in the device's table (JOINT_PARAMS reals each):
 * linear: kn, ks, ft, c, tan(phi), tan(phi_r), maximum closure (m), 10 times the Young's
 * modulus of its rock (the closure law's stiffest tangent is 10 E / h0) and the maximum closure
 * as a strain of the joint's length h0; a joint's maximum closure is
 * LINEAR_MAX_CLOSURE + LINEAR_MAX_CLOSURE_STRAIN h0 (both 0: the seed's linear law);
 * cohesive: p, ft, c, tan(phi), GI, GII (the last three reals unused). */
#define JOINT_PARAMS 9
#define LINEAR_KN 0
#define LINEAR_KS 1
#define LINEAR_FT 2
#define LINEAR_COHESION 3
#define LINEAR_TAN_PHI 4
#define LINEAR_TAN_PHI_R 5
#define LINEAR_MAX_CLOSURE 6
#define LINEAR_CLOSURE_MODULUS 7
#define LINEAR_MAX_CLOSURE_STRAIN 8
#define COHESIVE_PENALTY 0
#define COHESIVE_FT 1
#define COHESIVE_COHESION 2
#define COHESIVE_TAN_PHI 3
#define COHESIVE_GI 4
#define COHESIVE_GII 5

/* Per work-group sums of a sample's joints (joint_sums, JOINT_SUMS per group): stored energy of
 * linear and of cohesive joints, energy absorbed (work done on them) by linear and by cohesive
 * joints, length of the joints broken during the run, and that length split into new cracks through
 * intact rock and pre-existing joints (JOINT_PRE_EXISTING). */
#define JOINT_SUMS 7
#define JOINT_SUM_STORED_LINEAR 0
#define JOINT_SUM_STORED_COHESIVE 1
#define JOINT_SUM_ABSORBED_LINEAR 2
#define JOINT_SUM_ABSORBED_COHESIVE 3
#define JOINT_SUM_BROKEN_LENGTH 4
#define JOINT_SUM_BROKEN_LENGTH_ROCK 5
#define JOINT_SUM_BROKEN_LENGTH_JOINT 6

/* Values per work-group in the reductions' rows: reduce_nodes (kinetic energy, gravity work,
 * largest speed squared, momentum x and y, sum of |m v|, work of the supports' reactions) and
 * the triangles (triangle_sums: elastic energy, damping work, the initial stress's stored
 * energy). */
#define NODE_SUMS 7
#define NODE_SUM_KINETIC 0
#define NODE_SUM_GRAVITY_WORK 1
#define NODE_SUM_SPEED2 2 /* the largest, not the sum */
#define NODE_SUM_MOMENTUM_X 3
#define NODE_SUM_MOMENTUM_Y 4
#define NODE_SUM_MOMENTUM_ABS 5
#define NODE_SUM_REACTION_WORK 6
#define TRIANGLE_SUMS 3
#define TRIANGLE_SUM_ELASTIC 0
#define TRIANGLE_SUM_DAMPING 1
#define TRIANGLE_SUM_INITIAL_STRESS 2

/* Values sampled at a monitor: ux, uy, vx, vy, sxx, syy, sxy. */
#define MONITOR_VALUES 7
#define MONITOR_VX 2
#define MONITOR_VY 3

/* Contact (SPEC 4): each candidate pair writes the forces on its six nodes (the first triangle's
 * three corners, then the second's) into CONTACT_SLOTS slots of its own, and keeps per
 * contactor edge, both ways, a tangential spring (the first CONTACT_SPRINGS reals of its
 * CONTACT_STATE) and, each way, the overlap potential it started with, which it ignores (the
 * next CONTACT_IGNORED; CONTACT_UNSET until the pair first meets: docs/physics.md 4). */
#define CONTACT_SLOTS 6
#define CONTACT_SPRINGS 6
#define CONTACT_IGNORED 2
#define CONTACT_STATE (CONTACT_SPRINGS + CONTACT_IGNORED)
#define CONTACT_UNSET (-1)
/* A pair's entry in the kernel's list (an int8, built at each rebuild): the six nodes in slot
 * order in s0-s5, the joint across the two triangles (-1: none) in s6; s7 is padding. The nodes
 * come with the pair so that its gathers of positions wait on one read, not on two. */
#define CONTACT_PAIR_JOINT 6
#define CONTACT_PAIR_INTS 8
/* With it, per pair, the reference part of its nodes' positions relative to its first node,
 * X_k - X_0 for k = 1..5 (SPEC 1: differences keep float usable), read in sequence rather than
 * gathered. */
#define CONTACT_PAIR_REFS 5

/* A gas chamber's constants in chamber_real (CHAMBER_REALS each, SPEC 7): its gas amount
 * sum (P0 r)^(1/gamma) V0, gamma, the venting start and time constant (vent_time <= 0: none),
 * the area at the last refresh, the smallest area the pressure law accepts, and for the gas in
 * the hole alone the cavity's centre and reach (docs/physics.md 7.3; reach 0 for a chamber of
 * cracks, which has none). */
#define CHAMBER_REALS 9
#define CHAMBER_AMOUNT 0
#define CHAMBER_GAMMA 1
#define CHAMBER_VENT_START 2
#define CHAMBER_VENT_TIME 3
#define CHAMBER_AREA 4
#define CHAMBER_FLOOR 5
#define CHAMBER_CENTER_X 6
#define CHAMBER_CENTER_Y 7
#define CHAMBER_REACH 8

#endif
