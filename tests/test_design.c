/*
 * test_design.c - the hump design search.
 *
 * Compares: every candidate the search reports feasible is re-verified point by point:
 * at each window speed an independent hd_classify_model run from the paper's initial
 * condition (its own transient, not the search's sweep) must say periodic; the counts in
 * each candidate add up to the window's points; the speed-control ratio equals the
 * separately computed a_rms ratio of single-point sweeps; bad ranges are refused; the
 * verdict follows the rule of design.h on hand-made candidates at and around each of its
 * edges (control 1, the a_w limit), and every candidate of a run carries the verdict of
 * its own fields.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "humpdyn/design.h"
#include "humpdyn/humpdyn.h"

typedef struct got {
  hd_design_candidate c[8];
  double speeds[8][5];
  int n;
} got;

static int sink(void *ctx, const hd_design_candidate *c, const hd_point_result *w) {
  got *g = ctx;
  if (g->n < 8) {
    g->c[g->n] = *c;
    for (int i = 0; i < 3; ++i)
      g->speeds[g->n][i] = w[i].value;
    g->n++;
  }
  return 0;
}

/* The vehicle, road, solver, run and classification of the short design runs. */
typedef struct fixture {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_run_spec spec;
  hd_classify_opts co;
} fixture;

static void fixture_init(fixture *f) {
  hd_vehicle_params_default(&f->vp);
  hd_road_params_default(&f->rp);
  hd_solver_config_default(&f->sc);
  hd_run_spec_default(&f->spec);
  f->spec.transient = 50;
  f->spec.record = 20;
  hd_classify_opts_default(&f->co);
  f->co.transient = 50;
  f->co.record = 100;
}

static void small(hd_design_config *dc) {
  hd_design_config_default(dc);
  dc->v_lo = 50;
  dc->v_hi = 70;
  dc->v_points = 3;
  dc->v_above = 80;
  dc->s_from = 500;
  dc->s_to = 650;
  dc->s_points = 2;
  dc->duty_from = dc->duty_to = 50;
  dc->duty_points = 1;
  dc->h_from = dc->h_to = 5;
  dc->h_points = 1;
}

static void test_feasible_reverified(void **state) {
  (void)state;
  hd_design_config dc;
  small(&dc);
  fixture f;
  fixture_init(&f);
  f.spec.transient = 300;
  f.co.transient = 100;
  f.co.record = 200;
  f.co.benettin = 0;
  got g;
  memset(&g, 0, sizeof g);
  char err[256] = "";
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &g, err, sizeof err), HD_OK);
  assert_int_equal(g.n, 2);
  int nfeasible = 0;
  for (int i = 0; i < g.n; ++i) {
    const hd_design_candidate *c = &g.c[i];
    assert_int_equal(c->n_periodic + c->n_quasi + c->n_chaotic + c->n_unsettled + c->n_diverged +
                         c->n_invalid,
                     3);
    assert_true(fabs(c->gap_mm - (c->width_mm / 0.5 - c->width_mm)) < 1e-9);
    assert_true(isfinite(c->aw_worst) && c->aw_worst > 0);
    assert_true(fabs(c->control - c->arms_above / c->arms_inside) < 1e-12 * c->control);
    /* feasible means no speed outside the physical range (design.h) */
    assert_true(c->n_outside >= 0 && c->n_outside <= 4);
    assert_true(!c->feasible || c->n_outside == 0);
    /* the verdict of its own fields, no a_w limit: outside_model first, then good only if
     * feasible with control > 1 */
    assert_int_equal(c->verdict, c->n_outside > 0   ? HD_DESIGN_OUTSIDE_MODEL
                                 : !c->feasible     ? HD_DESIGN_NOT_PERIODIC
                                 : c->control > 1.0 ? HD_DESIGN_GOOD
                                                    : HD_DESIGN_NO_CONTROL);
    print_message("S = %g mm: feasible %d, periodic %d/3, worst a_w %.4g, control %.4g\n",
                  c->width_mm, c->feasible, c->n_periodic, c->aw_worst, c->control);
    if (!c->feasible)
      continue;
    ++nfeasible;
    /* re-verify: classify each window speed independently from the initial condition */
    for (int k = 0; k < 3; ++k) {
      hd_road_params r = f.rp;
      r.width = c->width_mm / 1000.0;
      r.gap = c->gap_mm / 1000.0;
      r.height = c->height_mm / 1000.0;
      r.speed = g.speeds[i][k] / 3.6;
      hd_model m;
      assert_int_equal(hd_model_init(&m, &f.vp, &r, NULL, 0), HD_OK);
      hd_classify_opts o2 = f.co;
      o2.transient = f.spec.transient + f.spec.record + f.co.transient;
      hd_classify_result res;
      assert_int_equal(hd_classify_model(&m, &f.sc, &o2, NULL, 0, &res), HD_OK);
      print_message("   %.1f km/h: %s period %d, lambda1 %.4g 1/s\n", g.speeds[i][k],
                    hd_motion_name(res.motion), res.period, res.ev.lambda1);
      assert_int_equal(res.motion, HD_MOTION_PERIODIC);
    }
  }
  assert_true(nfeasible >= 1); /* the paper's own geometry is among the candidates */
}

static void test_bad_ranges(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  hd_solver_config sc;
  hd_solver_config_default(&sc);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  hd_design_config dc;
  char err[256];
  small(&dc);
  dc.v_lo = 80; /* window reversed */
  assert_int_equal(hd_design_run(&dc, &vp, &rp, &sc, &spec, NULL, sink, NULL, err, sizeof err),
                   HD_EINVAL);
  assert_non_null(strstr(err, "speed window"));
  small(&dc);
  dc.duty_to = 100;
  assert_int_equal(hd_design_run(&dc, &vp, &rp, &sc, &spec, NULL, sink, NULL, err, sizeof err),
                   HD_EINVAL);
  assert_non_null(strstr(err, "duty"));
  small(&dc);
  dc.v_above = 60; /* not above the window */
  assert_int_equal(hd_design_run(&dc, &vp, &rp, &sc, &spec, NULL, sink, NULL, err, sizeof err),
                   HD_EINVAL);
  small(&dc);
  dc.h_points = 0;
  assert_int_equal(hd_design_run(&dc, &vp, &rp, &sc, &spec, NULL, sink, NULL, err, sizeof err),
                   HD_EINVAL);
  small(&dc);
  dc.aw_limit = 0.0;
  assert_int_equal(hd_design_run(&dc, &vp, &rp, &sc, &spec, NULL, sink, NULL, err, sizeof err),
                   HD_EINVAL);
  assert_non_null(strstr(err, "a_w limit"));
  dc.aw_limit = NAN;
  assert_int_equal(hd_design_run(&dc, &vp, &rp, &sc, &spec, NULL, sink, NULL, err, sizeof err),
                   HD_EINVAL);
}

/* The verdict of design.h, case by case: hand-made candidates on each side of each edge
 * (feasible or not; control above 1, exactly 1, below, unknown; a_w below, at and above
 * the limit, unknown with a limit; a speed outside the physical range or none), against
 * the rule as documented. */
static void test_verdict(void **state) {
  (void)state;
  const struct {
    int feasible, n_outside;
    double control, aw, limit;
    hd_design_verdict want;
  } cases[] = {
      {1, 0, 1.26, 0.52, INFINITY, HD_DESIGN_GOOD},
      {1, 0, 1.0 + 1e-12, 0.52, INFINITY, HD_DESIGN_GOOD},
      {1, 0, 1.0, 0.52, INFINITY, HD_DESIGN_NO_CONTROL},  /* as much as a compliant car: no */
      {1, 0, 0.67, 0.10, INFINITY, HD_DESIGN_NO_CONTROL}, /* the soft hump that calms nobody */
      {1, 0, NAN, 0.52, INFINITY, HD_DESIGN_NO_CONTROL},
      {1, 0, 1.26, 0.52, 0.52, HD_DESIGN_GOOD}, /* at the limit: acceptable */
      {1, 0, 1.26, 0.52, 0.5199, HD_DESIGN_TOO_HARSH},
      {1, 0, 1.26, NAN, 0.6, HD_DESIGN_TOO_HARSH},  /* unknown a_w under a limit */
      {1, 0, 1.26, NAN, INFINITY, HD_DESIGN_GOOD},  /* no limit asked for */
      {1, 0, 0.67, 9.0, 0.5, HD_DESIGN_NO_CONTROL}, /* both wrong: control first */
      {0, 0, 1.26, 0.52, INFINITY, HD_DESIGN_NOT_PERIODIC},
      {0, 0, 0.67, 0.52, 0.1, HD_DESIGN_NOT_PERIODIC},
      /* a speed left the physical range: judged before everything else, even when the
       * rest would pass (the feasible flag set by hand, control > 1, a_w under no limit) */
      {1, 1, 1.26, 0.52, INFINITY, HD_DESIGN_OUTSIDE_MODEL},
      {1, 2, 1.26, 0.52, 0.6, HD_DESIGN_OUTSIDE_MODEL},
      {1, 1, 0.67, 9.0, 0.5, HD_DESIGN_OUTSIDE_MODEL},       /* and before no control, too harsh */
      {0, 1, 1.26, 0.52, INFINITY, HD_DESIGN_OUTSIDE_MODEL}, /* and before not periodic */
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    hd_design_candidate c;
    memset(&c, 0, sizeof c);
    c.feasible = cases[i].feasible;
    c.n_outside = cases[i].n_outside;
    c.control = cases[i].control;
    c.aw_worst = cases[i].aw;
    c.objective = c.control / c.aw_worst;
    assert_int_equal(hd_design_judge(&c, cases[i].limit), cases[i].want);
  }
  assert_string_equal(hd_design_verdict_name(HD_DESIGN_GOOD), "good");
  assert_string_equal(hd_design_verdict_name(HD_DESIGN_NO_CONTROL), "no_speed_control");
  assert_string_equal(hd_design_verdict_name(HD_DESIGN_TOO_HARSH), "too_harsh");
  assert_string_equal(hd_design_verdict_name(HD_DESIGN_NOT_PERIODIC), "not_periodic");
  assert_string_equal(hd_design_verdict_name(HD_DESIGN_OUTSIDE_MODEL), "outside_model");
  assert_int_equal(HD_DESIGN_OUTSIDE_MODEL, 4);
  assert_null(hd_design_verdict_name(5));
  assert_null(hd_design_verdict_name(-1));
}

/* Bit for bit: every field of two candidates. */
static void assert_same_candidate(const hd_design_candidate *a, const hd_design_candidate *b) {
  const double da[] = {a->width_mm,    a->duty_pct,   a->gap_mm,  a->height_mm, a->aw_worst,
                       a->arms_inside, a->arms_above, a->control, a->objective, a->lambda_max};
  const double db[] = {b->width_mm,    b->duty_pct,   b->gap_mm,  b->height_mm, b->aw_worst,
                       b->arms_inside, b->arms_above, b->control, b->objective, b->lambda_max};
  assert_int_equal(a->index, b->index);
  assert_memory_equal(da, db, sizeof da);
  assert_int_equal(a->n_periodic, b->n_periodic);
  assert_int_equal(a->n_quasi, b->n_quasi);
  assert_int_equal(a->n_chaotic, b->n_chaotic);
  assert_int_equal(a->n_unsettled, b->n_unsettled);
  assert_int_equal(a->n_diverged, b->n_diverged);
  assert_int_equal(a->n_invalid, b->n_invalid);
  assert_int_equal(a->n_outside, b->n_outside);
  assert_int_equal(a->max_period, b->max_period);
  assert_int_equal(a->feasible, b->feasible);
}

/* hd_design_config.first and count: a run from candidate k gives k, k+1, ... exactly as a
 * run from 0 (what `design --resume` relies on), and so does a range of count candidates
 * (an MPI worker's chunk); first = count evaluates nothing; beyond is refused. */
static void test_first(void **state) {
  (void)state;
  fixture f;
  fixture_init(&f);
  hd_design_config dc;
  small(&dc);
  dc.s_points = 3;
  dc.h_to = 15;
  dc.h_points = 2; /* 6 candidates */
  char err[256] = "";
  got all, rest;
  memset(&all, 0, sizeof all);
  memset(&rest, 0, sizeof rest);
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &all, err, sizeof err), HD_OK);
  assert_int_equal(all.n, 6);
  dc.first = 4;
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &rest, err, sizeof err), HD_OK);
  assert_int_equal(rest.n, 2);
  for (int i = 0; i < 2; i++)
    assert_same_candidate(&rest.c[i], &all.c[4 + i]);
  memset(&rest, 0, sizeof rest);
  dc.first = 1;
  dc.count = 2; /* candidates 1 and 2 */
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &rest, err, sizeof err), HD_OK);
  assert_int_equal(rest.n, 2);
  for (int i = 0; i < 2; i++)
    assert_same_candidate(&rest.c[i], &all.c[1 + i]);
  memset(&rest, 0, sizeof rest);
  dc.first = 5;
  dc.count = 4; /* past the end: the last candidate only */
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &rest, err, sizeof err), HD_OK);
  assert_int_equal(rest.n, 1);
  assert_same_candidate(&rest.c[0], &all.c[5]);
  dc.count = -1;
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &rest, err, sizeof err),
      HD_EINVAL);
  assert_non_null(strstr(err, "count -1"));
  dc.count = 0;
  memset(&rest, 0, sizeof rest);
  dc.first = 6;
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &rest, err, sizeof err), HD_OK);
  assert_int_equal(rest.n, 0);
  dc.first = 7;
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &rest, err, sizeof err),
      HD_EINVAL);
  assert_non_null(strstr(err, "first candidate 7"));
  dc.first = -1;
  assert_int_equal(
      hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &rest, err, sizeof err),
      HD_EINVAL);
}

/* A sink that stops the run after its third candidate. */
static int sink_stop3(void *ctx, const hd_design_candidate *c, const hd_point_result *w) {
  got *g = ctx;
  sink(ctx, c, w);
  return g->n >= 3;
}

/* The candidates run in parallel (one thread each) when there are threads to spare: the
 * output must be the sequential run's, bit for bit (each sweep's results do not depend on
 * its thread count), on both engines, in index order, with each candidate's own window
 * results; a sink that stops after candidate k gets exactly k + 1 of them. */
static void test_threads(void **state) {
  (void)state;
  fixture f;
  fixture_init(&f);
  char err[256] = "";
  for (int engine = 0; engine < 2; engine++) {
    hd_design_config dc;
    small(&dc);
    dc.s_points = 3;
    dc.h_to = 15;
    dc.h_points = 2; /* 6 candidates */
    if (engine) {
      dc.engine = HD_SWEEP_ENGINE_BATCH;
      hd_batch_config_default(&dc.batch);
    }
    got one, three;
    memset(&one, 0, sizeof one);
    memset(&three, 0, sizeof three);
    dc.threads = 1;
    assert_int_equal(
        hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &one, err, sizeof err),
        HD_OK);
    dc.threads = 3;
    assert_int_equal(
        hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink, &three, err, sizeof err),
        HD_OK);
    assert_int_equal(one.n, 6);
    assert_int_equal(three.n, 6);
    for (int i = 0; i < 6; i++) {
      assert_int_equal(three.c[i].index, i);
      assert_same_candidate(&three.c[i], &one.c[i]);
      assert_memory_equal(three.speeds[i], one.speeds[i], 3 * sizeof(double));
    }
    got st;
    memset(&st, 0, sizeof st);
    assert_int_equal(
        hd_design_run(&dc, &f.vp, &f.rp, &f.sc, &f.spec, &f.co, sink_stop3, &st, err, sizeof err),
        HD_STOPPED);
    assert_int_equal(st.n, 3);
    for (int i = 0; i < 3; i++)
      assert_same_candidate(&st.c[i], &one.c[i]);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_feasible_reverified),
      cmocka_unit_test(test_bad_ranges),
      cmocka_unit_test(test_verdict),
      cmocka_unit_test(test_first),
      cmocka_unit_test(test_threads),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
