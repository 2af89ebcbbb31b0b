/*
 * rk4.c - classical fourth-order Runge-Kutta, fixed step.
 *
 *   k1 = f(t, x), k2 = f(t + h/2, x + h/2 k1), k3 = f(t + h/2, x + h/2 k2),
 *   k4 = f(t + h, x + h k3),  x1 = x + h/6 (k1 + 2 k2 + 2 k3 + k4).
 * Dense output: cubic Hermite interpolation from (x0, f0, x1, f1), order 3.
 * The driver places the steps so that every stop (hump edge) is a step boundary.
 */
#include "solver_internal.h"

static double rk4_step(hd_solver *s, double t, double h, const double *x, const double *f0,
                       double *x1, double *f1) {
  const size_t n = s->dim;
  double *k2 = s->k[1], *k3 = s->k[2], *k4 = s->k[3], *y = s->ytmp;
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * f0[i];
  hd_solver_rhs(s, t + 0.5 * h, y, k2);
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + 0.5 * h * k2[i];
  hd_solver_rhs(s, t + 0.5 * h, y, k3);
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + h * k3[i];
  hd_solver_rhs(s, t + h, y, k4);
  for (size_t i = 0; i < n; ++i)
    x1[i] = x[i] + h / 6.0 * (f0[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
  hd_solver_rhs(s, t + h, x1, f1);
  return 0.0;
}

/* Cubic Hermite on [t0, t0 + h]. */
static void rk4_dense(hd_solver *s, double th, double *out) {
  hd_hermite3(s->dim, s->st_h, s->st_x0, s->st_f0, s->st_x1, s->st_f1, th, out);
}

const hd_step_type hd_rk4_type = {"rk4", 4, 0, 0, rk4_step, rk4_dense};
const hd_step_type *const hd_step_rk4 = &hd_rk4_type;
