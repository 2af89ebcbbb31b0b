/*
 * test_duffing.c - a textbook system with a period doubling: the base-excited Duffing
 * oscillator. It is the single-degree-of-freedom body (hd_vehicle_sdof) with a cubic spring
 * (k3 = 3e7 N/m^3, k2 = 0), light damping (c1 = 300 N s/m) and no quadratic damper, over
 * sinusoidal humps with no gap (x_r = H sin^2(pi V t / S): a pure harmonic base motion,
 * H = 80 mm, S = 3 m):
 *   y = x - x_r - delta,  ms x'' = -(k1 y + k3 y^3) - c1 (x' - x_r') - ms g,
 *   k1 delta + k3 delta^3 = ms g.
 * `continue` locates its period doublings. Each is checked here by a route that shares no
 * code with it: the equation above written out in this file, integrated by GSL's rk8pd
 * (gsl_odeiv2), the period-1 orbit found by Newton with a finite-difference Jacobian of
 * that Poincare map, and the multipliers of that Jacobian (a 2 x 2 matrix: from its trace
 * and determinant). 0.05 km/h either side of the doubling, one of them must lie on either
 * side of -1; at the doubling itself it must be -1 within 1e-4.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "humpdyn/humpdyn.h"

#define G_ACC 9.81
#define PI 3.14159265358979323846

typedef struct duffing {
  double ms, k1, k3, c1, g, delta; /* the body */
  double H, S, V;                  /* the road: x_r = H sin^2(pi V t / S) */
} duffing;

static int f_duffing(double t, const double x[], double f[], void *params) {
  const duffing *d = params;
  const double a = PI * d->V / d->S;
  const double xr = d->H * sin(a * t) * sin(a * t);
  const double vr = d->H * a * sin(2.0 * a * t);
  const double y = x[0] - xr - d->delta, w = x[1] - vr;
  f[0] = x[1];
  f[1] = -(d->k1 * y + d->k3 * y * y * y + d->c1 * w) / d->ms - d->g;
  return GSL_SUCCESS;
}

/* P(x): one period T = S / V from t = 0 by rk8pd. */
static void gsl_map(const duffing *d, const double *x, double *px) {
  gsl_odeiv2_system sys = {f_duffing, NULL, 2, (void *)d};
  gsl_odeiv2_driver *drv =
      gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-4, 1e-13, 1e-13);
  double t = 0.0, y[2] = {x[0], x[1]};
  assert_int_equal(gsl_odeiv2_driver_apply(drv, &t, d->S / d->V, y), GSL_SUCCESS);
  gsl_odeiv2_driver_free(drv);
  px[0] = y[0];
  px[1] = y[1];
}

/* The period-1 orbit by Newton from x (in place) and the multipliers of its Jacobian
 * (central differences), real parts in mu[0], mu[1] (a complex pair: both the real part,
 * *complex = 1). */
static void gsl_orbit(const duffing *d, double *x, double *mu, int *complex) {
  const double h[2] = {1e-7, 1e-6};
  double J[4];
  for (int it = 0; it < 12; ++it) {
    double px[2];
    gsl_map(d, x, px);
    for (int j = 0; j < 2; ++j) {
      double xp[2] = {x[0], x[1]}, xm[2] = {x[0], x[1]}, pp[2], pm[2];
      xp[j] += h[j];
      xm[j] -= h[j];
      gsl_map(d, xp, pp);
      gsl_map(d, xm, pm);
      for (int i = 0; i < 2; ++i)
        J[i * 2 + j] = (pp[i] - pm[i]) / (2.0 * h[j]);
    }
    /* (J - I) dx = -(P(x) - x) */
    const double a = J[0] - 1.0, b = J[1], c = J[2], e = J[3] - 1.0, det = a * e - b * c;
    const double r0 = -(px[0] - x[0]), r1 = -(px[1] - x[1]);
    const double d0 = (r0 * e - b * r1) / det, d1 = (a * r1 - c * r0) / det;
    x[0] += d0;
    x[1] += d1;
    if (fabs(d0) < 1e-12 && fabs(d1) < 1e-11)
      break;
  }
  const double tr = J[0] + J[3], dt = J[0] * J[3] - J[1] * J[2], disc = tr * tr / 4.0 - dt;
  *complex = disc < 0.0;
  mu[0] = tr / 2.0 - (disc > 0.0 ? sqrt(disc) : 0.0);
  mu[1] = tr / 2.0 + (disc > 0.0 ? sqrt(disc) : 0.0);
}

typedef struct pds {
  double v[8];
  double x[8][2];
  int n;
} pds;

static int on_point(void *ctx, const hd_cont_point *p) {
  pds *s = ctx;
  if (p->event == HD_CONT_PD && s->n < 8) {
    s->v[s->n] = p->value;
    s->x[s->n][0] = p->orbit.x[0];
    s->x[s->n][1] = p->orbit.x[1];
    s->n++;
  }
  return 0;
}

static void test_duffing_period_doubling(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  vp.model = HD_VEHICLE_SDOF;
  vp.k2 = 0.0;
  vp.c2 = 0.0;
  vp.c1 = 300.0;
  vp.k3 = 3e7;
  rp.profile = HD_PROFILE_SINE;
  rp.height = 0.08;
  rp.width = 3.0;
  rp.gap = 0.0;
  rp.ramp = 0.0;
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_opts_default(&o);
  o.from = 20.0;
  o.to = 30.0;
  pds s;
  memset(&s, 0, sizeof s);
  hd_cont_result r;
  char err[200];
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, on_point, &s, &r, err, sizeof err), HD_OK);
  assert_true(s.n >= 1);
  duffing d = {vp.ms, vp.k1, vp.k3, vp.c1, vp.g, 0.0, rp.height, rp.width, 0.0};
  /* the static deflection, by Newton on k1 delta + k3 delta^3 = ms g */
  for (int it = 0; it < 50; ++it)
    d.delta -= (d.k1 * d.delta + d.k3 * pow(d.delta, 3) - d.ms * d.g) /
               (d.k1 + 3.0 * d.k3 * d.delta * d.delta);
  assert_true(fabs(vp.g - G_ACC) < 0.01);
  for (int k = 0; k < s.n; ++k) {
    double mu_lo[2], mu_at[2], mu_hi[2];
    int cx_lo, cx_at, cx_hi;
    double x[2] = {s.x[k][0], s.x[k][1]};
    d.V = (s.v[k] - 0.05) / 3.6;
    gsl_orbit(&d, x, mu_lo, &cx_lo);
    x[0] = s.x[k][0], x[1] = s.x[k][1];
    d.V = s.v[k] / 3.6;
    gsl_orbit(&d, x, mu_at, &cx_at);
    const double dx = fmax(fabs(x[0] - s.x[k][0]), fabs(x[1] - s.x[k][1]) / 10.0);
    x[0] = s.x[k][0], x[1] = s.x[k][1];
    d.V = (s.v[k] + 0.05) / 3.6;
    gsl_orbit(&d, x, mu_hi, &cx_hi);
    print_message("Duffing: pd at %.5f km/h; GSL's multiplier nearest -1: %.5f at -0.05, %.6f at "
                  "the pd, %.5f at +0.05 km/h; the orbit's point %.1e from continue's\n",
                  s.v[k], mu_lo[0], mu_at[0], mu_hi[0], dx);
    assert_true(!cx_lo && !cx_at && !cx_hi);
    assert_true(fabs(mu_at[0] + 1.0) <= 1e-4);
    assert_true((mu_lo[0] + 1.0) * (mu_hi[0] + 1.0) < 0.0);
    assert_true(dx <= 1e-7);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_duffing_period_doubling),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
