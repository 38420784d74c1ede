/* Boundary edge loads (SPEC 6) as the step kernels use them. Shared by apply_boundary_loads
 * (nodes.cl) and compute_forces_fused (forces.cl). */
#ifndef BOUNDARY_EDGE_H
#define BOUNDARY_EDGE_H

#include "cavity.h"
#include "fdem_shared.h"
#include "history.h"

/* Loads of boundary edges, lumped half to each node, into two slots per edge:
 * viscous (Lysmer-Kuhlemeyer dashpots, incident wave input 2 rho C v_in, static traction),
 * traction history (tx, ty), pressure history (along the current outward normal) and a hole
 * wall's pulse (a pressure while the edge bounds the cavity).
 * Energies: leapfrog's energy E_k = v_{k-1/2} M v_{k+1/2} / 2 + U(u_k) changes by the
 * trapezoidal work (u_k - u_{k-1}) . (f_k + f_{k-1}) / 2, with u_k - u_{k-1} = v_{k-1/2} dt and
 * f_{k-1} still in the slots; split into the applied part and the dashpot part. */

/* The applied (not velocity-dependent) part of a viscous edge's nodal force at time t. */
FDEM_FN REAL2 viscous_input(__global const fdem_int* ei, __global const REAL* er,
                            __global const fdem_int* hist_int, __global const REAL* hist_real,
                            __global const REAL* hist_table, REAL2 n, REAL2 tg, REAL half_length,
                            REAL t) {
  REAL2 input =
      half_length *
      (REAL2)(er[EDGE_STATIC_TX], er[EDGE_STATIC_TY]); /* static traction of the initial stress */
  if (ei[EDGE_HISTORY0] >= 0) {
    const REAL vin = eval_history(hist_int, hist_real, hist_table, ei[EDGE_HISTORY0], t);
    input += ei[EDGE_WAVE_KIND] == WAVE_P ? -half_length * 2 * er[EDGE_IMPEDANCE_P] * vin * n
                                          : half_length * 2 * er[EDGE_IMPEDANCE_S] * vin * tg;
  }
  return input;
}

/* Whether a hole-wall edge bounds the cavity (bounds_cavity_at), from the current positions:
 * ua and ub are its nodes' displacements, nl its outward normal times length, and the edge's
 * reals hold the vector from its reference midpoint to the hole's centre and the reach. The
 * blast pulse acts on it only then. */
FDEM_FN bool bounds_cavity(__global const REAL* er, REAL2 nl, REAL2 ua, REAL2 ub) {
  const REAL2 to_center =
      (REAL2)(er[EDGE_CENTER_X], er[EDGE_CENTER_Y]) - (REAL)0.5 * (ua + ub); /* midpoint -> c */
  return bounds_cavity_at(to_center, er[EDGE_CAVITY_REACH], nl);
}

/* The loads of boundary edge e into its two slots, and its energies. */
FDEM_FN void boundary_edge_loads(int e, const int slot_base, __global const fdem_int* edge_int,
                                 __global const REAL* edge_real, __global const fdem_int* hist_int,
                                 __global const REAL* hist_real, __global const REAL* hist_table,
                                 __global const REAL2* u, __global const REAL2* v, const REAL t,
                                 const REAL dt, __global ACC* edge_energy,
                                 __global REAL2* slot_force) {
  __global const fdem_int* ei = edge_int + EDGE_INTS * e;
  __global const REAL* er = edge_real + EDGE_REALS * e;
  const int a = ei[EDGE_NODE_A], b = ei[EDGE_NODE_B], type = ei[EDGE_TYPE];
  const REAL2 n0 =
      (REAL2)(er[EDGE_NORMAL_X], er[EDGE_NORMAL_Y]); /* reference outward normal times length */
  const REAL2 va = v[a], vb = v[b];
  __global REAL2* slot = slot_force + slot_base + 2 * e;
  const REAL2 fa_old = slot[0], fb_old = slot[1];
  const bool first_step = t <= 0;

  REAL2 fa, fb;
  if (type == EDGE_VISCOUS) {
    const REAL len = length(n0);
    const REAL2 n = n0 / len;
    const REAL2 tg = (REAL2)(-n.y, n.x); /* outward normal turned +90 degrees */
    const REAL zp = er[EDGE_IMPEDANCE_P], zs = er[EDGE_IMPEDANCE_S];
    const REAL half_length = (REAL)0.5 * len;
    const REAL2 input =
        viscous_input(ei, er, hist_int, hist_real, hist_table, n, tg, half_length, t);
    const REAL2 da = -half_length * (zp * dot(va, n) * n + zs * dot(va, tg) * tg);
    const REAL2 db = -half_length * (zp * dot(vb, n) * n + zs * dot(vb, tg) * tg);
    fa = da + input;
    fb = db + input;
    if (!first_step) {
      const REAL2 input_old =
          viscous_input(ei, er, hist_int, hist_real, hist_table, n, tg, half_length, t - dt);
      const REAL h = (REAL)0.5 * dt;
      edge_energy[EDGE_ENERGIES * e + EDGE_ENERGY_WORK] +=
          (ACC)(h * (dot(va, input_old + input) + dot(vb, input_old + input)));
      edge_energy[EDGE_ENERGIES * e + EDGE_ENERGY_RADIATED] -=
          (ACC)(h * (dot(va, fa_old - input_old + da) + dot(vb, fb_old - input_old + db)));
    }
  } else {
    if (type == EDGE_TRACTION) {
      const REAL len = length(n0);
      const REAL tx = ei[EDGE_HISTORY0] >= 0
                          ? eval_history(hist_int, hist_real, hist_table, ei[EDGE_HISTORY0], t)
                          : 0;
      const REAL ty = ei[EDGE_HISTORY1] >= 0
                          ? eval_history(hist_int, hist_real, hist_table, ei[EDGE_HISTORY1], t)
                          : 0;
      fa = fb = (REAL)0.5 * len * (REAL2)(tx, ty);
    } else { /* pressure on the current edge: -p n L, with n L = (dy, -dx) of a -> b */
      const REAL2 ua = u[a], ub = u[b];
      const REAL2 d = (REAL2)(-n0.y, n0.x) + (ub - ua); /* current a -> b */
      const REAL2 nl = (REAL2)(d.y, -d.x);
      const REAL p = type == EDGE_WALL && !bounds_cavity(er, nl, ua, ub)
                         ? 0
                         : eval_history(hist_int, hist_real, hist_table, ei[EDGE_HISTORY0], t);
      fa = fb = (REAL)-0.5 * p * nl;
    }
    /* a wall edge that stops bounding the cavity still has last step's force in its slots: the
     * trapezoid keeps that half, which the leapfrog's energy does receive */
    if (!first_step)
      edge_energy[EDGE_ENERGIES * e + EDGE_ENERGY_WORK] +=
          (ACC)((REAL)0.5 * dt * (dot(va, fa_old + fa) + dot(vb, fb_old + fb)));
  }
  slot[0] = fa;
  slot[1] = fb;
}

#endif
