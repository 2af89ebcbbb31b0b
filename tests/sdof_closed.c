/* sdof_closed.c - see sdof_closed.h. */
#include "sdof_closed.h"

#include <math.h>

sdof_lin sdof_lin_of(const hd_model *m) {
  const hd_vehicle_params *p = &m->veh.p;
  sdof_lin L = {p->c1 / p->ms, p->k1 / p->ms,  m->road.p.height,
                p->c1 / p->ms, m->road.period, m->road.duty};
  return L;
}

void sdof_propagate(const sdof_lin *L, double r, double tau, double *x, double *v) {
  const double al = 0.5 * L->a, be = sqrt(L->b - al * al);
  const double u0 = *x - r, v0 = *v, e = exp(-al * tau), c = cos(be * tau), s = sin(be * tau);
  *x = r + e * (u0 * c + (v0 + al * u0) / be * s);
  *v = e * (v0 * c - (al * v0 + L->b * u0) / be * s);
}

void sdof_period_map(const sdof_lin *L, const double in[2], double out[2]) {
  double x = in[0], v = in[1] + L->c_over_m * L->H;
  sdof_propagate(L, L->H, L->phi * L->T, &x, &v);
  v -= L->c_over_m * L->H;
  sdof_propagate(L, 0.0, (1.0 - L->phi) * L->T, &x, &v);
  out[0] = x;
  out[1] = v;
}

/* P(x) = M x + p: M's columns from P(e_i) - P(0); then (I - M) x = p. */
void sdof_fixed_point(const sdof_lin *L, double xs[2]) {
  const double z[2] = {0, 0}, e1[2] = {1, 0}, e2[2] = {0, 1};
  double p[2], q1[2], q2[2];
  sdof_period_map(L, z, p);
  sdof_period_map(L, e1, q1);
  sdof_period_map(L, e2, q2);
  const double a11 = 1.0 - (q1[0] - p[0]), a12 = -(q2[0] - p[0]);
  const double a21 = -(q1[1] - p[1]), a22 = 1.0 - (q2[1] - p[1]);
  const double det = a11 * a22 - a12 * a21;
  xs[0] = (p[0] * a22 - a12 * p[1]) / det;
  xs[1] = (a11 * p[1] - a21 * p[0]) / det;
}
