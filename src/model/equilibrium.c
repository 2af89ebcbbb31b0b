/*
 * equilibrium.c - static deflections of the suspension and the tire (eqs. 5-7).
 *
 * Eq. (5): the flat-road equilibrium x = 0 needs
 *     Ms g = k1 d - k2 d^2 + k3 d^3                 (suspension, d = delta_s)
 *     (Ms + Mu) g = 100^(n-1) ku du^n               (tire, du = delta_u)
 * so delta_u = ((Ms+Mu) g / (100^(n-1) ku))^(1/n)   (eq. 6).
 *
 * Eq. (7) as printed in the paper is Cardano's formula with two typos:
 *   - inside U2 the term is  k1^2 k2^2  (printed: k1^2 k2^3),
 *   - the numerator of the middle term is  6 k1 k3 - 2 k2^2  (printed: 6 k1 k2 - 2 k2^2).
 * As printed it gives 0.136 m, which does not satisfy eq. (5); corrected it gives
 * 0.0800438 m with the paper's parameters. Corrected:
 *   U1 = -36 k1 k2 k3 + 108 Ms g k3^2 + 8 k2^3
 *   U2 = 12 sqrt(3) k3 sqrt(4 k1^3 k3 - k1^2 k2^2 - 18 k1 k2 k3 Ms g + 27 (Ms g)^2 k3^2
 *                           + 4 Ms g k2^3)
 *   delta_s = cbrt(U1+U2)/(6 k3) - (6 k1 k3 - 2 k2^2)/(3 k3 cbrt(U1+U2)) + k2/(3 k3)
 * It holds when the radicand of U2 is >= 0 (the cubic has one real root).
 */
#include <float.h>
#include <math.h>

#include "humpdyn/status.h"
#include "humpdyn/vehicle.h"
#include "internal.h"

/* Residual and slope of the suspension equilibrium cubic, N and N/m. */
static double eq_res(const hd_vehicle_params *p, double d) {
  return ((p->k3 * d - p->k2) * d + p->k1) * d - p->ms * p->g;
}
static double eq_slope(const hd_vehicle_params *p, double d) {
  return (3.0 * p->k3 * d - 2.0 * p->k2) * d + p->k1;
}

int hd_static_deflection_closed(const hd_vehicle_params *p, double *delta_s) {
  const double k1 = p->k1, k2 = p->k2, k3 = p->k3, w = p->ms * p->g;
  if (!(k3 > 0.0)) return HD_EROOTS;
  double rad = 4.0 * k1 * k1 * k1 * k3 - k1 * k1 * k2 * k2 - 18.0 * k1 * k2 * k3 * w +
               27.0 * w * w * k3 * k3 + 4.0 * w * k2 * k2 * k2;
  if (!(rad >= 0.0)) return HD_EROOTS;
  double u1 = -36.0 * k1 * k2 * k3 + 108.0 * w * k3 * k3 + 8.0 * k2 * k2 * k2;
  double u2 = 12.0 * sqrt(3.0) * k3 * sqrt(rad);
  double c = cbrt(u1 + u2);
  if (c == 0.0) return HD_EROOTS;
  *delta_s = c / (6.0 * k3) - (6.0 * k1 * k3 - 2.0 * k2 * k2) / (3.0 * k3 * c) + k2 / (3.0 * k3);
  return hd_isfinite(*delta_s) ? HD_OK : HD_EROOTS;
}

int hd_static_deflection_newton(const hd_vehicle_params *p, double guess, double *delta_s) {
  double d = guess;
  /* Quadratic convergence from a good guess; 100 iterations is a generous cap for a
   * monotone cubic started anywhere in (0, inf) with bisection-free damping below. */
  for (int it = 0; it < 100; ++it) {
    double f = eq_res(p, d), fp = eq_slope(p, d);
    if (!(fp > 0.0)) return HD_EROOTS;
    double step = f / fp;
    double dn = d - step;
    if (dn <= 0.0) dn = 0.5 * d; /* stay positive */
    /* Stop when the update is at the level of round-off in d (4 ulps). */
    if (fabs(dn - d) <= 4.0 * DBL_EPSILON * fabs(dn)) {
      *delta_s = dn;
      return HD_OK;
    }
    d = dn;
  }
  return HD_EROOTS;
}

double hd_static_deflection_tire(const hd_vehicle_params *p) {
  double kt = pow(100.0, p->n - 1.0) * p->ku;
  return pow((p->ms + p->mu) * p->g / kt, 1.0 / p->n);
}
