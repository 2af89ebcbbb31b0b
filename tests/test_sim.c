/*
 * test_sim.c - the road train, trajectory runs and their samplers.
 *
 * Compares: x_r with the paper's MATLAB form H/2 (square(2 pi f t, 100 phi) + 1) at
 * many times; the Poincare samples of rk4, dopri5 and dop853 after 500 transient
 * periods with each other (1e-9 m) at the paper's three speeds; PSP from the dense
 * output with a brute-force maximum over a fine dense grid; divergence reporting with
 * no non-finite state.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "humpdyn/humpdyn.h"

static void model_at(hd_model *m, double kmh, double h_mm) {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  rp.speed = kmh / 3.6;
  rp.height = h_mm * 1e-3;
  assert_int_equal(hd_model_init(m, &vp, &rp, NULL, 0), HD_OK);
}

/* MATLAB square(t, duty): +1 while mod(t, 2 pi) < 2 pi duty/100, else -1. */
static double matlab_square(double t, double duty) {
  const double tp = 2.0 * 3.14159265358979323846;
  double r = fmod(t, tp);
  if (r < 0) r += tp;
  return r < tp * duty / 100.0 ? 1.0 : -1.0;
}

static void test_road_matches_paper_form(void **state) {
  (void)state;
  const double phis[] = {0.5, 0.424, 0.3, 0.75};
  for (int i = 0; i < 4; ++i) {
    hd_road_params rp;
    hd_road_params_default(&rp);
    rp.width = 0.5;
    rp.gap = rp.width / phis[i] - rp.width;
    hd_road r;
    assert_int_equal(hd_road_init(&r, hd_road_rectangular, &rp, NULL, 0), HD_OK);
    int mismatches = 0;
    for (int j = 0; j < 20000; ++j) {
      double t = (j + 0.37) * r.period * 0.0101; /* avoid landing exactly on edges */
      double xr, rate;
      hd_road_eval(&r, t, &xr, &rate);
      double paper = rp.height / 2.0 *
                     (matlab_square(2.0 * 3.14159265358979323846 * r.freq * t, 100.0 * r.duty) + 1.0);
      if (fabs(xr - paper) > 1e-15) ++mismatches;
      assert_true(rate == 0.0);
    }
    assert_int_equal(mismatches, 0);
  }
}

static void test_road_breakpoints_exact(void **state) {
  (void)state;
  hd_road_params rp;
  hd_road_params_default(&rp);
  hd_road r;
  assert_int_equal(hd_road_init(&r, hd_road_rectangular, &rp, NULL, 0), HD_OK);
  double prev = -1.0;
  for (long i = 0; i < 2000; ++i) {
    double t, jump;
    hd_road_breakpoint(&r, i, &t, &jump);
    assert_true(t > prev);
    prev = t;
    /* closed form, not accumulated */
    double expect = (i % 2 == 0) ? (double)(i / 2) * r.period : ((double)(i / 2) + r.duty) * r.period;
    assert_true(t == expect);
    assert_true(jump == ((i % 2 == 0) ? rp.height : -rp.height));
    /* right-continuous at the edge, left limit before it */
    double xr;
    hd_road_eval(&r, t, &xr, NULL);
    assert_true(xr == ((i % 2 == 0) ? rp.height : 0.0));
    if (i > 0) assert_true(hd_road_height_left(&r, t) == ((i % 2 == 0) ? 0.0 : rp.height));
    assert_int_equal(hd_road_first_breakpoint_at_or_after(&r, t), i);
  }
}

static void test_road_bad_input(void **state) {
  (void)state;
  hd_road_params rp;
  hd_road r;
  char err[200];
  double *fields[4];
  const char *names[] = {"height", "width", "gap", "speed"};
  const double bad[] = {-1.0, NAN, INFINITY};
  for (int f = 0; f < 4; ++f)
    for (int b = 0; b < 3; ++b) {
      hd_road_params_default(&rp);
      fields[0] = &rp.height, fields[1] = &rp.width, fields[2] = &rp.gap, fields[3] = &rp.speed;
      *fields[f] = bad[b];
      err[0] = 0;
      assert_int_equal(hd_road_init(&r, hd_road_rectangular, &rp, err, sizeof err), HD_EINVAL);
      assert_non_null(strstr(err, names[f]));
    }
}

typedef struct {
  double s[100][4];
  long n;
} secs;

static int on_sec(void *ctx, long k, double t, const double x[4]) {
  secs *c = ctx;
  (void)t;
  memcpy(c->s[k], x, sizeof c->s[0]);
  c->n = k + 1;
  return 0;
}

static void run_sections(const hd_model *m, const char *method, long transient, secs *out) {
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  cfg.method = hd_step_type_by_name(method);
  hd_model_solver_config(m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  spec.transient = transient;
  spec.record = 100;
  hd_sinks sk = {0};
  sk.ctx = out;
  sk.section = on_sec;
  double x0[4];
  hd_model_initial_state(m, x0);
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(m, s, x0, &spec, &sk, &res), HD_OK);
  assert_int_equal(out->n, 100);
  hd_solver_free(s);
}

/* After 500 transient periods the three methods (rk4: 200 steps/period; adaptive:
 * rtol 1e-10) give the same Poincare samples to 1e-9 m at the paper's three speeds. */
static void test_methods_agree(void **state) {
  (void)state;
  const double kmhs[] = {50.6, 58.6, 66.98};
  static secs a, b, c;
  for (int i = 0; i < 3; ++i) {
    hd_model m;
    model_at(&m, kmhs[i], 5.0);
    run_sections(&m, "rk4", 500, &a);
    run_sections(&m, "dopri5", 500, &b);
    run_sections(&m, "dop853", 500, &c);
    double dab = 0, dac = 0, dbc = 0;
    for (int k = 0; k < 100; ++k)
      for (int j = 0; j < 4; j += 2) {
        dab = fmax(dab, fabs(a.s[k][j] - b.s[k][j]));
        dac = fmax(dac, fabs(a.s[k][j] - c.s[k][j]));
        dbc = fmax(dbc, fabs(b.s[k][j] - c.s[k][j]));
      }
    print_message("%.2f km/h: |rk4-dopri5| %.2e, |rk4-dop853| %.2e, |dopri5-dop853| %.2e m\n",
                  kmhs[i], dab, dac, dbc);
    assert_true(dab <= 1e-9 && dac <= 1e-9 && dbc <= 1e-9);
  }
}

/* PSP from the dense output against a brute-force max/min over 2000 dense points per
 * period evaluated in a step observer. */
typedef struct {
  double psp[20];
  double bmax[20], bmin[20];
  double T, t_rec;
} pspc;

static int on_psp(void *ctx, long k, double t0, double xmin, double xmax) {
  pspc *c = ctx;
  (void)t0;
  c->psp[k] = xmax - xmin;
  return 0;
}

static int on_step(void *ctx, const hd_step_info *s) {
  pspc *c = ctx;
  if (s->t1 <= c->t_rec) return 0;
  double y[4];
  for (int i = 0; i <= 64; ++i) {
    double t = s->t0 + (s->t1 - s->t0) * i / 64.0;
    if (t < c->t_rec) continue;
    double u = (t - c->t_rec) / c->T;
    long k = (long)floor(u), klo = k, khi = k;
    hd_solver_dense(s->solver, t, y);
    /* a point on a window boundary belongs to both windows (the sup over [t_k, t_{k+1})
     * of the continuous x_s includes x_s(t_{k+1})) */
    if (fabs(u - floor(u + 0.5)) < 1e-9) {
      khi = (long)floor(u + 0.5);
      klo = khi - 1;
    }
    for (long kk = klo; kk <= khi; ++kk) {
      if (kk < 0 || kk >= 20) continue;
      if (y[0] > c->bmax[kk]) c->bmax[kk] = y[0];
      if (y[0] < c->bmin[kk]) c->bmin[kk] = y[0];
    }
  }
  return 0;
}

static void test_psp_dense(void **state) {
  (void)state;
  hd_model m;
  model_at(&m, 58.6, 5.0);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  spec.transient = 30;
  spec.record = 20;
  spec.psp = 1;
  static pspc c;
  for (int k = 0; k < 20; ++k) c.bmax[k] = -1, c.bmin[k] = 1;
  c.T = m.road.period;
  c.t_rec = 30 * m.road.period;
  hd_sinks sk = {0};
  sk.ctx = &c;
  sk.psp = on_psp;
  sk.step = on_step;
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(&m, s, x0, &spec, &sk, &res), HD_OK);
  hd_solver_free(s);
  for (int k = 0; k < 20; ++k) {
    double brute = c.bmax[k] - c.bmin[k];
    /* the located extremum is at least as extreme as any grid point, and the grid
     * (64 points per step) comes within 1e-9 m of it */
    assert_true(c.psp[k] >= brute - 1e-15);
    assert_true(c.psp[k] - brute < 1e-9);
    assert_true(c.psp[k] > 0.0);
  }
}

/* Large humps at speed drive the printed damper law out of its dissipative range: the
 * run must stop with HD_EDIVERGED, a reason, and a finite last state. */
static void test_divergence_reported(void **state) {
  (void)state;
  hd_model m;
  model_at(&m, 120.0, 150.0);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  spec.transient = 200;
  spec.record = 10;
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_run_result res;
  int rc = hd_trajectory_run(&m, s, x0, &spec, NULL, &res);
  hd_solver_free(s);
  print_message("H = 150 mm at 120 km/h: status %d (%s) at t = %g s: %s\n", rc, hd_strerror(rc),
                res.t_reached, res.why ? res.why : "-");
  assert_int_equal(rc, HD_EDIVERGED);
  assert_non_null(res.why);
  for (int i = 0; i < 4; ++i) assert_true(isfinite(res.x_final[i]));
}

/* The physical range inside a step: at 50.6 km/h the damper velocity w leaves its
 * dissipative range (w > -c1/c2) for a moment in the first periods above H = 10.23 mm.
 * dop853 at rtol 1e-10 takes steps that straddle the excursion; with only the step ends
 * checked it missed it (and placed the boundary near 10.27 mm). The check of the cubic
 * Hermite inside each step makes it agree with rk4 at 4000 steps per period (steps
 * ~12 us), which needs no interior check to see the excursion: both see the damper leave
 * its range at 10.234375 mm, neither at 10.22 mm. The window is judged from t = 0 here
 * (no transient), where the excursion lies; both heights also put the tire in tension in
 * the first bounce (the paper's initial state drops the body 80 mm), which is not what
 * this test is about. */
static int run_500s(double h_mm, const char *method, int steps, int stop, hd_run_result *out) {
  hd_model m;
  model_at(&m, 50.6, h_mm);
  m.veh.p.stop_outside = stop;
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  cfg.method = hd_step_type_by_name(method);
  cfg.steps_per_period = steps;
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  assert_non_null(s);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  spec.transient = 0;
  spec.record = 210;
  double x0[4];
  hd_model_initial_state(&m, x0);
  int rc = hd_trajectory_run(&m, s, x0, &spec, NULL, out);
  hd_solver_free(s);
  return rc;
}

static void test_validity_inside_steps(void **state) {
  (void)state;
  hd_run_result a, b;
  assert_int_equal(run_500s(10.234375, "dop853", 200, 0, &a), HD_OK);
  assert_int_equal(run_500s(10.234375, "rk4", 4000, 0, &b), HD_OK);
  print_message("H = 10.234375 mm: dop853 %s, rk4/4000 %s\n", hd_outside_name(a.validity.why),
                hd_outside_name(b.validity.why));
  assert_true(a.validity.why & HD_OUTSIDE_DAMPER);
  assert_true(b.validity.why & HD_OUTSIDE_DAMPER);
  assert_int_equal(run_500s(10.22, "dop853", 200, 0, &a), HD_OK);
  assert_int_equal(run_500s(10.22, "rk4", 4000, 0, &b), HD_OK);
  assert_false(a.validity.why & HD_OUTSIDE_DAMPER);
  assert_false(b.validity.why & HD_OUTSIDE_DAMPER);
  /* The run goes on past the excursions (the laws are defined there; the motion stays
   * bounded: HD_OK, not HD_EDIVERGED) and reports them: valid = 0, the first time, a
   * fraction of the time in (0, 1). Asked to stop there, it stops at that time (within a
   * step: the last state checked inside), with HD_EOUTSIDE and the reasons as text. */
  hd_run_result r, rs;
  assert_int_equal(run_500s(10.234375, "dop853", 200, 0, &r), HD_OK);
  assert_int_equal(run_500s(10.234375, "dop853", 200, 1, &rs), HD_EOUTSIDE);
  print_message("going on: valid %d, first %s at %.6f s, fraction %.3g; stopped at %.6f s\n",
                r.validity.valid, hd_outside_name(r.validity.first), r.validity.t_first,
                r.validity.fraction, rs.t_reached);
  assert_int_equal(r.validity.valid, 0);
  assert_true(r.validity.t_first >= rs.t_reached && r.validity.t_first - rs.t_reached < 0.01);
  assert_true(r.validity.fraction > 0.0 && r.validity.fraction < 1.0);
  assert_string_equal(rs.why, hd_outside_name(rs.validity.first));
  /* With the default 500-period transient the excursions are the transient's: the
   * recorded motion is inside (valid) and the transient's reasons are kept apart. */
  hd_model m;
  model_at(&m, 50.6, 10.234375);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  double x0[4];
  hd_model_initial_state(&m, x0);
  assert_int_equal(hd_trajectory_run(&m, s, x0, &spec, NULL, &r), HD_OK);
  hd_solver_free(s);
  assert_int_equal(r.validity.valid, 1);
  assert_true(r.validity.fraction == 0.0 && isinf(r.validity.t_first));
  assert_int_equal(r.validity.transient_why, HD_OUTSIDE_DAMPER | HD_OUTSIDE_TIRE);
}

/* The record window's samples are left limits at the edges: with theta = 0 each sample
 * is the state before that period's up-edge, so v_u there equals the end of the previous
 * period, and the first grid row of a full run is the initial condition itself. */
typedef struct {
  int n;
  double t0, x0[4], xr0;
} firstrow;

static int on_grid(void *ctx, double t, const double x[4], double xr, double a) {
  firstrow *c = ctx;
  (void)a;
  if (c->n++ == 0) {
    c->t0 = t;
    memcpy(c->x0, x, sizeof c->x0);
    c->xr0 = xr;
  }
  return 0;
}

static void test_grid_left_limits(void **state) {
  (void)state;
  hd_model m;
  model_at(&m, 50.0, 5.0);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  spec.transient = 2;
  spec.record = 2;
  spec.grid_all = 1;
  spec.samples_per_period = 50;
  firstrow c = {0};
  hd_sinks sk = {0};
  sk.ctx = &c;
  sk.grid = on_grid;
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(&m, s, x0, &spec, &sk, &res), HD_OK);
  hd_solver_free(s);
  assert_int_equal(c.n, 4 * 50 + 1);
  assert_true(c.t0 == 0.0 && c.xr0 == 0.0);
  for (int i = 0; i < 4; ++i) assert_true(c.x0[i] == x0[i]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_road_matches_paper_form),
      cmocka_unit_test(test_road_breakpoints_exact),
      cmocka_unit_test(test_road_bad_input),
      cmocka_unit_test(test_methods_agree),
      cmocka_unit_test(test_psp_dense),
      cmocka_unit_test(test_divergence_reported),
      cmocka_unit_test(test_validity_inside_steps),
      cmocka_unit_test(test_grid_left_limits),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
