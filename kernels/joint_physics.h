/* Joint constitutive laws of SPEC 3 at one integration point: the linear ("realistic") joint
 * with stress-based Mohr-Coulomb failure and Coulomb slip (3.1), and Munjiza's cohesive joint
 * with energy-consistent softening (3.2). Plain C99 / OpenCL C, tested on the host. */
#ifndef JOINT_PHYSICS_H
#define JOINT_PHYSICS_H

#include "fdem_shared.h"

typedef struct {
  REAL sigma, tau; /* normal (tension > 0) and shear traction, Pa */
} Traction;

/* Integral of z from 0 to 1 (SPEC 3.2), so the softening branch dissipates exactly GI. */
#define SOFTENING_IZ ((REAL)0.3863)

/* Munjiza's softening curve z(D), z(0) = 1, z(1) = 0, decreasing (SPEC 3.2). */
FDEM_FN REAL softening_z(REAL d) {
  const REAL a = (REAL)0.63, b = (REAL)1.8, cc = (REAL)6.0;
  if (d >= 1) return 0;
  /* the same value at D = 0 (exp(0) and pow(1, 6) are exactly 1) without exp and pow, which
   * every point of every intact cohesive joint would otherwise pay each step: 3.5 times the
   * whole-run rate of bench_blast on a CPU, bitwise the same histories */
  if (d == 0) return (1 - (a + b - 1) / (a + b)) * (a + b);
  const REAL e = exp(d * (a + cc * b) / ((a + b) * (1 - a - b)));
  return (1 - (a + b - 1) / (a + b) * e) * (a * (1 - d) + b * pow(1 - d, cc));
}

/* The normal law of a linear joint (SPEC 3.1 and the closure bound of docs/physics.md): its
 * normal stiffness kn, maximum closure vm and, with vm > 0, the constants that depend on the
 * joint's length alone, so that a step computes them once per joint rather than at each point.
 * The closure is c = -o > 0. With vm = 0 the seed's linear kn o. With a maximum closure vm > 0,
 * Bandis and Barton's hyperbolic closure sigma = -kn c / (1 - c / vm) in compression: its tangent
 * kn / (1 - c / vm)^2 grows without bound as c nears vm, so from the closure c* where the tangent
 * reaches k_max (10 E / h0, E the rock's modulus) the joint goes on linearly with k_max. The
 * stable step follows k_max, and the closure beyond c* is no more than the shortening of a layer
 * of the rock h0 / 10 thick under the same stress. */
typedef struct {
  REAL kn, vm;
  REAL k;      /* the linear stiffness beyond c*, max(k_max, kn) */
  REAL r;      /* 1 - c* / vm = sqrt(kn / k) */
  REAL c_star; /* the closure where the tangent reaches k */
} ClosureLaw;

FDEM_FN ClosureLaw closure_law(REAL kn, REAL vm, REAL k_max) {
  ClosureLaw law;
  law.kn = kn;
  law.vm = vm;
  law.k = fmax(k_max, kn);
  law.r = vm > 0 ? sqrt(kn / law.k) : 1;
  law.c_star = vm * (1 - law.r);
  return law;
}

/* The normal traction of that law at opening o. */
FDEM_FN REAL closure_traction(ClosureLaw law, REAL o) {
  if (!(law.vm > 0) || o >= 0) return law.kn * o;
  const REAL c = -o;
  if (c <= law.c_star) return -law.kn * c / (1 - c / law.vm);
  return -(law.kn * law.c_star / law.r + law.k * (c - law.c_star));
}

/* closure_traction of the law of kn, vm and k_max. */
FDEM_FN REAL linear_normal_traction(REAL o, REAL kn, REAL vm, REAL k_max) {
  return closure_traction(closure_law(kn, vm, k_max), o);
}

/* Energy per unit length stored by that normal law at opening o: the integral of the traction
 * over the closure, kn vm^2 (-y - ln(1 - y)) with y = c / vm up to c*, the linear part beyond. */
FDEM_FN REAL linear_normal_energy(REAL o, REAL kn, REAL vm, REAL k_max) {
  if (!(vm > 0) || o >= 0) return (REAL)0.5 * kn * o * o;
  const ClosureLaw law = closure_law(kn, vm, k_max);
  const REAL c = -o, c_star = law.c_star, y = fmin(c, c_star) / vm;
  REAL e = kn * vm * vm * (-y - log1p(-y));
  if (c > c_star) e += (c - c_star) * (kn * c_star / law.r + (REAL)0.5 * law.k * (c - c_star));
  return e;
}

/* The opening at which that normal law carries sigma: its inverse, for the preload of a joint
 * in a rock under initial stress (joint_preload). */
FDEM_FN REAL linear_normal_opening(REAL sigma, REAL kn, REAL vm, REAL k_max) {
  if (!(vm > 0) || sigma >= 0) return sigma / kn;
  const ClosureLaw law = closure_law(kn, vm, k_max);
  const REAL c_star = law.c_star, sigma_star = kn * c_star / law.r, p = -sigma;
  if (p <= sigma_star) return -p * vm / (kn * vm + p); /* c = p / (kn + p / vm) */
  return -(c_star + (p - sigma_star) / law.k);
}

/* Linear joint point (SPEC 3.1) with the normal law `law` and shear stiffness ks. `failed` and
 * `slip_p` (plastic slip) are the point's state, updated here; `new_mode` is set to
 * MODE_TENSILE or MODE_SHEAR when the point fails now. */
FDEM_FN Traction linear_joint_point(REAL o, REAL s, ClosureLaw law, REAL ks, REAL ft, REAL c,
                                    REAL tan_phi, REAL tan_phi_r, int* failed, REAL* slip_p,
                                    int* new_mode) {
  Traction q;
  if (!*failed) {
    q.sigma = closure_traction(law, o);
    q.tau = ks * s;
    const REAL shear_strength = c + tan_phi * fmax(-q.sigma, (REAL)0);
    if (q.sigma > ft)
      *new_mode = MODE_TENSILE;
    else if (fabs(q.tau) > shear_strength)
      *new_mode = MODE_SHEAR;
    else
      return q;
    *failed = 1;
  }
  /* failed: no tension; Coulomb friction with plastic slip memory (return mapping) */
  q.sigma = closure_traction(law, fmin(o, (REAL)0));
  q.tau = ks * (s - *slip_p);
  const REAL limit = tan_phi_r * fmax(-q.sigma, (REAL)0);
  if (fabs(q.tau) > limit) {
    q.tau = copysign(limit, q.tau);
    *slip_p = s - q.tau / ks;
  }
  return q;
}

/* Cohesive joint point (SPEC 3.2) for a joint of reference length h0 and penalty p.
 * `damage` (D) never decreases; `new_mode` is set when D reaches 1 now: tensile when opening
 * drove it ((o - o_p)/o_t >= (|s| - s_p)/s_t), shear otherwise. */
FDEM_FN Traction cohesive_joint_point(REAL o, REAL s, REAL h0, REAL p, REAL ft, REAL c,
                                      REAL tan_phi, REAL gi, REAL gii, REAL* damage,
                                      int* new_mode) {
  const REAL stiffness = p / h0;
  const REAL o_p = 2 * h0 * ft / p;
  const REAL compression = o < 0 ? -stiffness * o : 0;
  const REAL fs = c + tan_phi * compression;
  const REAL s_p = 2 * h0 * fs / p;
  const REAL dn = (o - o_p) / (gi / (SOFTENING_IZ * ft));
  const REAL ds = (fabs(s) - s_p) / (gii / (SOFTENING_IZ * fs));
  REAL d = 0;
  if (dn > 0 && ds > 0)
    d = sqrt(dn * dn + ds * ds);
  else if (dn > 0)
    d = dn;
  else if (ds > 0)
    d = ds;
  d = fmin(d, (REAL)1);
  if (d > *damage) {
    if (d >= 1) *new_mode = dn >= ds ? MODE_TENSILE : MODE_SHEAR;
    *damage = d;
  }
  const REAL z = softening_z(*damage);
  Traction q;
  if (o < 0)
    q.sigma = stiffness * o;
  else if (o <= o_p) {
    const REAL x = o / o_p;
    q.sigma = (2 * x - x * x) * z * ft;
  } else
    q.sigma = z * ft;
  const REAL y = fabs(s) / s_p;
  q.tau = copysign((y <= 1 ? 2 * y - y * y : (REAL)1) * z * fs, s);
  return q;
}

/* The opening and slip at which a cohesive joint point (SPEC 3.2) of reference length h0
 * carries the normal traction sigma and the shear traction tau with no damage: the inverse of
 * its pre-peak branches, (2x - x^2) f = q with x = 1 - sqrt(1 - q / f), for the preload of a
 * joint in a rock under initial stress (joint_preload). A traction beyond the strength puts the
 * point at its peak. */
FDEM_FN REAL cohesive_opening(REAL sigma, REAL h0, REAL p, REAL ft) {
  if (sigma < 0) return sigma * h0 / p;
  return (1 - sqrt(1 - fmin(sigma / ft, (REAL)1))) * 2 * h0 * ft / p;
}
FDEM_FN REAL cohesive_slip(REAL sigma, REAL tau, REAL h0, REAL p, REAL c, REAL tan_phi) {
  const REAL fs = c + tan_phi * fmax(-sigma, (REAL)0);
  return copysign((1 - sqrt(1 - fmin(fabs(tau) / fs, (REAL)1))) * 2 * h0 * fs / p, tau);
}

/* Stored (recoverable) energy per unit length of one point of a pre-peak-shaped cohesive
 * branch: integral of (2x - x^2) z f from 0 to x, then z f beyond the peak. */
FDEM_FN REAL cohesive_branch_energy(REAL x, REAL peak, REAL zf) {
  if (x <= 0) return 0;
  if (x <= 1) return zf * peak * (x * x - x * x * x / 3);
  return zf * peak * ((REAL)2 / 3 + (x - 1));
}

/* Energy stored per unit length at one point of a cohesive joint (SPEC 3.2) of reference
 * length h0 at opening o, slip s and damage d: the penalty's in compression, else the normal
 * branch's, plus the shear branch's with the friction-raised shear strength. */
FDEM_FN REAL cohesive_point_energy(REAL o, REAL s, REAL h0, REAL p, REAL ft, REAL c, REAL tan_phi,
                                   REAL d) {
  const REAL z = softening_z(d);
  const REAL fs = c + tan_phi * (o < 0 ? -p / h0 * o : 0);
  REAL e = o < 0 ? (REAL)0.5 * p / h0 * o * o
                 : cohesive_branch_energy(o / (2 * h0 * ft / p), 2 * h0 * ft / p, z * ft);
  e += cohesive_branch_energy(fabs(s) / (2 * h0 * fs / p), 2 * h0 * fs / p, z * fs);
  return e;
}

/* Energy stored per unit length at one point of a linear joint (SPEC 3.1): its springs, with
 * a failed point storing no tension and only the slip beyond its plastic slip. */
FDEM_FN REAL linear_point_energy(REAL o, REAL s, REAL kn, REAL ks, REAL vm, REAL k_max, int failed,
                                 REAL slip_p) {
  const REAL on = failed ? fmin(o, (REAL)0) : o;
  const REAL ds = s - (failed ? slip_p : 0);
  if (vm > 0) return linear_normal_energy(on, kn, vm, k_max) + (REAL)0.5 * ks * ds * ds;
  return (REAL)0.5 * (kn * on * on + ks * ds * ds);
}

#endif
