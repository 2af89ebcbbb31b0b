/*
 * test_gsl_reference.c - global accuracy over 50 excitation periods against an
 * independent integrator: GSL's rk8pd (Prince-Dormand 8(9)) at rtol 1e-13, driven
 * segment by segment between the hump edges with the same jump maps applied there.
 *
 * Compares, at every up-edge t = k T (k = 0..49, left limits) and at the end, the
 * Poincare samples of rk4 (200 steps per period), dopri5 and dop853 (rtol 1e-10,
 * atol 1e-12) with the GSL solution, for both road-rate treatments at 40, 58.6 and
 * 70 km/h. GSL sees the true non-smooth field (no event location), so it resolves the
 * kinks by step rejection: a genuinely independent path to the same solution.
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

#define NPER 50

typedef struct {
  const hd_model *m;
  double xr;
} gsl_ctx;

static int gsl_rhs(double t, const double y[], double f[], void *params) {
  gsl_ctx *c = params;
  (void)t;
  const hd_vehicle *v = &c->m->veh;
  hd_vehicle_rhs(v, y, c->xr, 0.0, hd_vehicle_mode(v, y, c->xr, 0.0), f);
  return GSL_SUCCESS;
}

/* GSL reference: samples[k] = left limit at t = k T, k = 0..NPER (last = end). */
static void gsl_reference(const hd_model *m, const double x0[4], double samples[NPER + 1][4]) {
  gsl_ctx c = {m, 0.0};
  gsl_odeiv2_system sys = {gsl_rhs, NULL, 4, &c};
  gsl_odeiv2_driver *d =
      gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-15, 1e-13);
  double y[4] = {x0[0], x0[1], x0[2], x0[3]}, t = 0.0;
  for (long i = 0; i < 2 * NPER; ++i) {
    double tb, jump;
    hd_road_breakpoint(&m->road, i, &tb, &jump);
    if (tb > t) {
      assert_int_equal(gsl_odeiv2_driver_apply(d, &t, tb, y), GSL_SUCCESS);
      t = tb; /* GSL lands on tb exactly */
    }
    if (i % 2 == 0) memcpy(samples[i / 2], y, sizeof samples[0]);
    if (m->road.p.xr_rate == HD_XR_IMPULSE) y[3] += hd_vehicle_impulse_dv(&m->veh, jump);
    c.xr = jump > 0 ? m->road.p.height : 0.0;
    gsl_odeiv2_driver_reset(d);
  }
  assert_int_equal(gsl_odeiv2_driver_apply(d, &t, NPER * m->road.period, y), GSL_SUCCESS);
  memcpy(samples[NPER], y, sizeof samples[0]);
  gsl_odeiv2_driver_free(d);
}

typedef struct {
  double s[NPER][4];
} sections;

static int on_section(void *ctx, long k, double t, const double x[4]) {
  (void)t;
  memcpy(((sections *)ctx)->s[k], x, 4 * sizeof x[0]);
  return 0;
}

/* Max displacement error over the samples; from the paper's initial condition, or
 * (from_attractor) from the GSL state after 50 periods. */
static double compare(double kmh, hd_xr_rate rate, const char *method, int steps, double tol_x,
                      double tol_v, int from_attractor) {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  rp.speed = kmh / 3.6;
  rp.xr_rate = rate;
  hd_model m;
  assert_int_equal(hd_model_init(&m, &vp, &rp, NULL, 0), HD_OK);
  static double ref[NPER + 1][4];
  double x0[4];
  hd_model_initial_state(&m, x0);
  gsl_reference(&m, x0, ref);
  if (from_attractor) { /* start from the GSL state after 50 periods instead */
    memcpy(x0, ref[NPER], sizeof x0);
    gsl_reference(&m, x0, ref);
  }

  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  cfg.method = hd_step_type_by_name(method);
  cfg.steps_per_period = steps;
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  spec.transient = 0;
  spec.record = NPER;
  static sections got;
  hd_sinks sinks = {0};
  sinks.ctx = &got;
  sinks.section = on_section;
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(&m, s, x0, &spec, &sinks, &res), HD_OK);
  hd_solver_free(s);
  double ex = 0, ev = 0;
  for (int k = 0; k <= NPER; ++k) {
    const double *a = k < NPER ? got.s[k] : res.x_final;
    ex = fmax(ex, fmax(fabs(a[0] - ref[k][0]), fabs(a[2] - ref[k][2])));
    ev = fmax(ev, fmax(fabs(a[1] - ref[k][1]), fabs(a[3] - ref[k][3])));
  }
  print_message("%6.2f km/h %-7s %-6s: max |dx| = %.2e m, max |dv| = %.2e m/s\n", kmh,
                rate == HD_XR_IMPULSE ? "impulse" : "ignore", method, ex, ev);
  assert_true(ex <= tol_x);
  assert_true(ev <= tol_v);
  return ex;
}

/* Tolerances: the adaptive methods run at rtol 1e-10 on states of size ~1e-2 (x) and
 * ~1e-1 (v); over 50 periods of a contracting flow the global error stays within a
 * small multiple of the local tolerance, so 1e-10 m and 1e-9 m/s leave a margin of
 * ~10-100 over what is observed (~1e-12 m, ~1e-10 m/s). */
static const double kmhs[] = {40.0, 58.6, 70.0};

static void run_method(const char *method, double tx, double tv) {
  for (int i = 0; i < 3; ++i) {
    compare(kmhs[i], HD_XR_IMPULSE, method, 200, tx, tv, 0);
    compare(kmhs[i], HD_XR_IGNORE, method, 200, tx, tv, 0);
  }
}

static void test_dop853(void **state) {
  (void)state;
  run_method("dop853", 1e-10, 1e-9);
}
static void test_dopri5(void **state) {
  (void)state;
  run_method("dopri5", 1e-10, 1e-9);
}

/* rk4 has no error control: check that it converges to the GSL solution at its order.
 * From the paper's initial condition the tire goes into tension (z > 0) during the
 * first ~10 periods; |z|^1.2 is not smooth at z = 0 (its second derivative is
 * unbounded), which no fixed-step method integrates at order 4 even with the crossing
 * located. So: all 50 periods from the initial condition at 200 steps within 1e-8 m,
 * and the order measured over 50 periods started on the attractor (GSL's state after 50
 * periods), where the tire stays in contact: doubling the steps must cut the error by at
 * least 2^3.5. */
static void test_rk4(void **state) {
  (void)state;
  for (int i = 0; i < 3; ++i)
    for (int r = 0; r < 2; ++r) {
      hd_xr_rate rate = r ? HD_XR_IGNORE : HD_XR_IMPULSE;
      compare(kmhs[i], rate, "rk4", 200, 1e-8, 1e-6, 0);
      double e1 = compare(kmhs[i], rate, "rk4", 200, 1e-8, 1e-6, 1);
      double e2 = compare(kmhs[i], rate, "rk4", 400, 1e-8, 1e-6, 1);
      print_message("   rk4 on the attractor, 200 -> 400 steps: error %.2e -> %.2e, ratio %.1f\n",
                    e1, e2, e1 / e2);
      assert_true(e1 / e2 >= pow(2.0, 3.5));
    }
}

int main(void) {
  gsl_set_error_handler_off(); /* never abort: errors come back as return codes */
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_dop853),
      cmocka_unit_test(test_dopri5),
      cmocka_unit_test(test_rk4),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
