/*
 * dopri5.c - Dormand-Prince 5(4) with FSAL and Hairer's 4th-order dense output.
 *
 * Coefficients: J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta
 * formulae", J. Comp. Appl. Math. 6 (1980); dense output from E. Hairer, S. P. Norsett,
 * G. Wanner, Solving ODEs I, 2nd ed., Sect. II.6 (code DOPRI5, CONTD5).
 * The 5th-order solution is propagated (local extrapolation); the error estimate is the
 * difference to the embedded 4th-order solution.
 */
#include "solver_internal.h"

static const double c2 = 1.0 / 5.0, c3 = 3.0 / 10.0, c4 = 4.0 / 5.0, c5 = 8.0 / 9.0;
static const double a21 = 1.0 / 5.0;
static const double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
static const double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
static const double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0,
                    a54 = -212.0 / 729.0;
static const double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0,
                    a64 = 49.0 / 176.0, a65 = -5103.0 / 18656.0;
static const double a71 = 35.0 / 384.0, a73 = 500.0 / 1113.0, a74 = 125.0 / 192.0,
                    a75 = -2187.0 / 6784.0, a76 = 11.0 / 84.0;
/* e = b5 - b4 */
static const double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0,
                    e5 = -17253.0 / 339200.0, e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
/* dense output */
static const double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                    d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                    d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

static double dopri5_step(hd_solver *s, double t, double h, const double *x, const double *k1,
                          double *x1, double *k7) {
  const size_t n = s->dim;
  double *k2 = s->k[1], *k3 = s->k[2], *k4 = s->k[3], *k5 = s->k[4], *k6 = s->k[5];
  double *y = s->ytmp, *err = s->k[7];
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + h * a21 * k1[i];
  hd_solver_rhs(s, t + c2 * h, y, k2);
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + h * (a31 * k1[i] + a32 * k2[i]);
  hd_solver_rhs(s, t + c3 * h, y, k3);
  for (size_t i = 0; i < n; ++i) y[i] = x[i] + h * (a41 * k1[i] + a42 * k2[i] + a43 * k3[i]);
  hd_solver_rhs(s, t + c4 * h, y, k4);
  for (size_t i = 0; i < n; ++i)
    y[i] = x[i] + h * (a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]);
  hd_solver_rhs(s, t + c5 * h, y, k5);
  for (size_t i = 0; i < n; ++i)
    y[i] = x[i] + h * (a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]);
  hd_solver_rhs(s, t + h, y, k6);
  for (size_t i = 0; i < n; ++i)
    x1[i] = x[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
  hd_solver_rhs(s, t + h, x1, k7);
  for (size_t i = 0; i < n; ++i)
    err[i] = h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
  return hd_solver_err_norm(s, err, x, x1);
}

static void dopri5_dense(hd_solver *s, double th, double *out) {
  const size_t n = s->dim;
  const double h = s->st_h;
  const double *x0 = s->st_x0, *x1 = s->st_x1, *k1 = s->st_f0, *k7 = s->st_f1;
  double *r2 = s->rc[0], *r3 = s->rc[1], *r4 = s->rc[2], *r5 = s->rc[3];
  if (!s->dense_ready) {
    const double *k3 = s->k[2], *k4 = s->k[3], *k5 = s->k[4], *k6 = s->k[5];
    for (size_t i = 0; i < n; ++i) {
      r2[i] = x1[i] - x0[i];
      r3[i] = h * k1[i] - r2[i];
      r4[i] = r2[i] - h * k7[i] - r3[i];
      r5[i] = h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
    }
    s->dense_ready = 1;
  }
  const double u = 1.0 - th;
  for (size_t i = 0; i < n; ++i)
    out[i] = x0[i] + th * (r2[i] + u * (r3[i] + th * (r4[i] + u * r5[i])));
}

const hd_step_type hd_dopri5_type = {"dopri5", 5, 4, 1, dopri5_step, dopri5_dense};
const hd_step_type *const hd_step_dopri5 = &hd_dopri5_type;
