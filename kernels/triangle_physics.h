/* Triangle mechanics of SPEC 2: St Venant-Kirchhoff on the displacement gradient, optional
 * viscous damping, first Piola-Kirchhoff stress for the nodal forces. Plain C99 / OpenCL C:
 * the kernels include it and the host tests compile it with REAL defined. */
#ifndef TRIANGLE_PHYSICS_H
#define TRIANGLE_PHYSICS_H

#include "fdem_shared.h"

typedef struct {
  REAL xx, xy, yx, yy;
} Mat2;

FDEM_FN Mat2 mat2(REAL xx, REAL xy, REAL yx, REAL yy) {
  Mat2 m;
  m.xx = xx;
  m.xy = xy;
  m.yx = yx;
  m.yy = yy;
  return m;
}

FDEM_FN Mat2 mat2_mul(Mat2 a, Mat2 b) {
  return mat2(a.xx * b.xx + a.xy * b.yx, a.xx * b.xy + a.xy * b.yy, a.yx * b.xx + a.yy * b.yx,
              a.yx * b.xy + a.yy * b.yy);
}

FDEM_FN Mat2 mat2_transpose(Mat2 a) {
  return mat2(a.xx, a.yx, a.xy, a.yy);
}

FDEM_FN REAL mat2_det(Mat2 a) {
  return a.xx * a.yy - a.xy * a.yx;
}

/* H = [u1-u0, u2-u0] F0^-1: the columns of the first factor are the displacement differences
 * (SPEC 1: differences of displacements, never of positions, so float keeps small strains). */
FDEM_FN Mat2 displacement_gradient(REAL du1x, REAL du1y, REAL du2x, REAL du2y, Mat2 f0inv) {
  return mat2_mul(mat2(du1x, du2x, du1y, du2y), f0inv);
}

/* Green-Lagrange strain from H: E = (H + H^T + H^T H) / 2 (SPEC 2). */
FDEM_FN Mat2 green_strain(Mat2 h) {
  Mat2 hth = mat2_mul(mat2_transpose(h), h);
  REAL off = (REAL)0.5 * (h.xy + h.yx + hth.xy);
  return mat2((REAL)0.5 * (2 * h.xx + hth.xx), off, off, (REAL)0.5 * (2 * h.yy + hth.yy));
}

/* Second Piola-Kirchhoff stress S = lambda tr(E) I + 2 mu E. */
FDEM_FN Mat2 svk_stress(Mat2 e, REAL lambda, REAL mu) {
  REAL tr = lambda * (e.xx + e.yy);
  return mat2(tr + 2 * mu * e.xx, 2 * mu * e.xy, 2 * mu * e.yx, tr + 2 * mu * e.yy);
}

/* Strain energy per unit reference area, lambda/2 tr(E)^2 + mu E:E. */
FDEM_FN REAL svk_energy(Mat2 e, REAL lambda, REAL mu) {
  REAL tr = e.xx + e.yy;
  return (REAL)0.5 * lambda * tr * tr +
         mu * (e.xx * e.xx + e.xy * e.xy + e.yx * e.yx + e.yy * e.yy);
}

/* Stored energy per unit area of a stress sigma0 (sxx, syy, sxy) in linear elasticity with the
 * same lambda, mu: sigma0 : C^-1 : sigma0 / 2 = (sigma0:sigma0 - lambda/(2(lambda+mu)) tr^2) /
 * (4 mu), with C^-1 sigma = (sigma - lambda/(2(lambda+mu)) tr(sigma) I) / (2 mu) the 2D
 * compliance (physics.md 2.4: the energy the initial stress holds at t = 0). */
FDEM_FN REAL initial_stress_energy(REAL sxx, REAL syy, REAL sxy, REAL lambda, REAL mu) {
  REAL tr = sxx + syy;
  REAL ss = sxx * sxx + syy * syy + 2 * sxy * sxy;
  return (ss - lambda / (2 * (lambda + mu)) * tr * tr) / (4 * mu);
}

FDEM_FN Mat2 mat2_inverse(Mat2 a, REAL det) {
  REAL r = 1 / det;
  return mat2(a.yy * r, -a.xy * r, -a.yx * r, a.xx * r);
}

/* Rate of deformation D = sym(L), L = [v1-v0, v2-v0] F0^-1 F^-1. */
FDEM_FN Mat2 rate_of_deformation(REAL dv1x, REAL dv1y, REAL dv2x, REAL dv2y, Mat2 f0inv,
                                 Mat2 finv) {
  Mat2 l = mat2_mul(displacement_gradient(dv1x, dv1y, dv2x, dv2y, f0inv), finv);
  REAL off = (REAL)0.5 * (l.xy + l.yx);
  return mat2(l.xx, off, off, l.yy);
}

/* Cauchy stress sigma = F S F^T / J + sigma_extra, where sigma_extra (damping eta D plus the
 * initial stress) is already a Cauchy stress. */
FDEM_FN Mat2 cauchy_stress(Mat2 f, Mat2 s, REAL j, Mat2 sigma_extra) {
  Mat2 c = mat2_mul(mat2_mul(f, s), mat2_transpose(f));
  REAL r = 1 / j;
  return mat2(c.xx * r + sigma_extra.xx, c.xy * r + sigma_extra.xy, c.yx * r + sigma_extra.yx,
              c.yy * r + sigma_extra.yy);
}

/* First Piola-Kirchhoff stress P = F S + J sigma_extra F^-T. The force on corner i is
 * -A0 P grad0(N_i) = P n0_i / 2 = sigma n_i / 2 (SPEC 2, Nanson's formula), so the kernel needs
 * no current coordinates. */
FDEM_FN Mat2 first_piola(Mat2 f, Mat2 s, REAL j, Mat2 finv, Mat2 sigma_extra) {
  Mat2 p = mat2_mul(f, s);
  Mat2 q = mat2_mul(sigma_extra, mat2_transpose(finv));
  return mat2(p.xx + j * q.xx, p.xy + j * q.xy, p.yx + j * q.yx, p.yy + j * q.yy);
}

/* Corner forces from P: f1 = -A0 P g1, f2 = -A0 P g2, f0 = -(f1 + f2), with g1, g2 the rows of
 * F0^-1 (the reference gradients of the shape functions of nodes 1 and 2). */
FDEM_FN void corner_forces(Mat2 p, Mat2 f0inv, REAL area0, REAL f[6]) {
  f[2] = -area0 * (p.xx * f0inv.xx + p.xy * f0inv.xy);
  f[3] = -area0 * (p.yx * f0inv.xx + p.yy * f0inv.xy);
  f[4] = -area0 * (p.xx * f0inv.yx + p.xy * f0inv.yy);
  f[5] = -area0 * (p.yx * f0inv.yx + p.yy * f0inv.yy);
  f[0] = -(f[2] + f[4]);
  f[1] = -(f[3] + f[5]);
}

#endif
