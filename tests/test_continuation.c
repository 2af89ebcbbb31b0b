/*
 * test_continuation.c - pseudo-arclength continuation of periodic orbits
 * (continuation.h), checked by routes that do not use it:
 *
 *  - the paper's period-1 branch over 40-70 km/h: every point against the orbit that
 *    hd_floquet_model finds there on its own (a transient from the paper's initial
 *    condition, then Newton at that parameter alone);
 *  - the period doubling of the quarter car with the symmetric damper and tire lift-off
 *    over 80 mm humps near 16.6 km/h: located by the continuation, then checked by plain
 *    trajectory runs (no variational equations, no multipliers) started a small distance
 *    from the period-1 orbit 0.01 km/h below and above it: the distance grows below (the
 *    orbit is unstable, |mu1| > 1) and shrinks above (stable);
 *  - the branch switch at that period doubling: the period-2 orbit born there, against
 *    the attractors plain runs reach from the paper's initial condition;
 *  - the locus of that period doubling in speed x height (a bordered test function,
 *    Newton in three more unknowns): points of it against the doubling the one-parameter
 *    continuation locates at that height alone (bisection on the sign of det(M + I)), and
 *    one of them against plain runs as above; the locus of the period-2 orbit's fold the
 *    same way against the one-parameter fold;
 *  - the grazes on the stable period-2 branch of that case: at each of the first two, the
 *    number of sign changes of each switching function (written here from the documented
 *    equations: v_u, x_r + delta_u - x_u, v_s - v_u), sampled 4000 times a period along
 *    the orbit found alone by hd_floquet_model, differs 0.005 km/h below and above it,
 *    and not 0.02 and 0.03 km/h past the first (sign changes at the edges' jumps are
 *    counted too: a crossing that moves onto a jump changes no count);
 *  - the refusals.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "humpdyn/humpdyn.h"

typedef struct pts {
  long n;
  hd_cont_point p[400];
} pts;

static int keep(void *ctx, const hd_cont_point *p) {
  pts *s = ctx;
  if (s->n < 400)
    s->p[s->n] = *p;
  s->n++;
  return 0;
}

static void test_paper_branch(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_opts_default(&o);
  static pts s;
  memset(&s, 0, sizeof s);
  hd_cont_result r;
  char err[200];
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, keep, &s, &r, err, sizeof err), HD_OK);
  assert_true(s.n >= 20 && s.n <= 400);
  assert_true(s.p[0].value == 40.0 && s.p[s.n - 1].value == 70.0);
  assert_int_equal(r.events, 0);
  double worst = 0.0, wmu = 0.0;
  for (long i = 0; i < s.n; i += 3) {
    const hd_cont_point *p = &s.p[i];
    assert_true(i == 0 || p->value > s.p[i - 1].value); /* no fold here */
    assert_true(p->orbit.stable);
    hd_road_params q = rp;
    q.speed = p->value / 3.6;
    hd_model m;
    assert_int_equal(hd_model_init(&m, &vp, &q, NULL, 0), HD_OK);
    hd_floquet_opts fo;
    hd_floquet_opts_default(&fo);
    hd_floquet_result f;
    assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &fo, &f, err, sizeof err), HD_OK);
    hd_model_lyap ml;
    hd_model_lyap_system(&m, 0.0, &ml);
    for (int k = 0; k < 4; ++k)
      worst = fmax(worst, fabs(f.x[k] - p->orbit.x[k]) / ml.scale[k]);
    wmu = fmax(wmu, fabs(f.mu_abs[0] - p->orbit.mu_abs[0]));
  }
  print_message("paper branch: %ld points; against floquet alone: state %.1e (scaled), |mu1| "
                "%.1e\n",
                s.n, worst, wmu);
  /* both solve P(x) = x to 1e-9 in the scaled norm, and M - I is well conditioned here
   * (|mu| <= 0.95): the two solutions agree to a few times that */
  assert_true(worst <= 1e-8);
  assert_true(wmu <= 1e-8);
}

typedef struct devs {
  const double *xs;
  double first, last;
  long k_last;
} devs;

static int on_sec(void *ctx, long k, double t, const double *x) {
  devs *d = ctx;
  (void)t;
  double a = 0.0;
  for (int i = 0; i < 4; ++i)
    a = fmax(a, fabs(x[i] - d->xs[i]));
  if (k == 0)
    d->first = a;
  d->last = a;
  d->k_last = k;
  return 0;
}

/* The case of the period doubling: the symmetric damper and tire lift-off over 80 mm humps
 * (the paper's values otherwise). */
static void pd80(hd_vehicle_params *vp, hd_road_params *rp) {
  hd_vehicle_params_default(vp);
  hd_road_params_default(rp);
  vp->symmetric_damper = 1;
  vp->tire_liftoff = 1;
  rp->height = 0.08;
}

/* The distance from the period-1 orbit after 2000 periods over the distance at the start,
 * by a plain run from the orbit's point displaced by 1e-7 m in x_s. */
static double growth(const hd_vehicle_params *vp, const hd_road_params *rp, double kmh) {
  hd_road_params q = *rp;
  q.speed = kmh / 3.6;
  hd_model m;
  assert_int_equal(hd_model_init(&m, vp, &q, NULL, 0), HD_OK);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_floquet_opts fo;
  hd_floquet_opts_default(&fo);
  hd_floquet_result f;
  char err[200];
  assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &fo, &f, err, sizeof err), HD_OK);
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  double x0[4];
  memcpy(x0, f.x, sizeof x0);
  x0[0] += 1e-7;
  devs d = {f.x, 0, 0, 0};
  hd_run_spec sp;
  hd_run_spec_default(&sp);
  sp.transient = 0;
  sp.record = 2001;
  hd_sinks sk = {0};
  sk.ctx = &d;
  sk.section = on_sec;
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(&m, s, x0, &sp, &sk, &res), HD_OK);
  hd_solver_free(s);
  assert_int_equal(d.k_last, 2000);
  return d.last / d.first;
}

static void test_period_doubling(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  pd80(&vp, &rp);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_opts_default(&o);
  o.from = 15.0;
  o.to = 18.0;
  static pts s;
  memset(&s, 0, sizeof s);
  hd_cont_result r;
  char err[200];
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, keep, &s, &r, err, sizeof err), HD_OK);
  long ipd = -1, npd = 0;
  for (long i = 0; i < s.n; ++i)
    if (s.p[i].event == HD_CONT_PD)
      ipd = i, npd++;
  assert_true(ipd > 0 && npd == 1); /* (the unstable orbit also grazes, at 15.66 km/h) */
  const hd_cont_point *pd = &s.p[ipd];
  /* at the event the leading multiplier is -1 */
  assert_true(fabs(pd->orbit.mu_re[0] + 1.0) <= 1e-5 && pd->orbit.mu_im[0] == 0.0);
  assert_true(!s.p[ipd - 1].orbit.stable && s.p[ipd + 1].orbit.stable);
  const double gb = growth(&vp, &rp, pd->value - 0.01), ga = growth(&vp, &rp, pd->value + 0.01);
  print_message("period doubling at %.5f km/h; a plain run's distance from the period-1 orbit "
                "after 2000 periods: x%.3g at %.5f km/h, x%.3g at %.5f km/h\n",
                pd->value, gb, pd->value - 0.01, ga, pd->value + 0.01);
  assert_true(gb > 10.0);
  assert_true(ga < 0.1);
}

typedef struct last3 {
  double x[3][4];
  long n;
} last3;

static int on_last(void *ctx, long k, double t, const double *x) {
  last3 *l = ctx;
  (void)t;
  memcpy(l->x[k % 3], x, 4 * sizeof *x);
  l->n = k + 1;
  return 0;
}

/* The attractor reached from @p from (NULL: the paper's initial state) after 3000
 * periods: its last three Poincare samples (oldest first). */
static void attractor(const hd_vehicle_params *vp, const hd_road_params *rp, double kmh,
                      const double *from, double x[3][4]) {
  hd_road_params q = *rp;
  q.speed = kmh / 3.6;
  hd_model m;
  assert_int_equal(hd_model_init(&m, vp, &q, NULL, 0), HD_OK);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  double x0[4];
  hd_model_initial_state(&m, x0);
  if (from)
    memcpy(x0, from, sizeof x0);
  last3 l;
  memset(&l, 0, sizeof l);
  hd_run_spec sp;
  hd_run_spec_default(&sp);
  sp.transient = 3000;
  sp.record = 3;
  hd_sinks sk = {0};
  sk.ctx = &l;
  sk.section = on_last;
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(&m, s, x0, &sp, &sk, &res), HD_OK);
  hd_solver_free(s);
  for (int k = 0; k < 3; ++k)
    memcpy(x[k], l.x[(l.n - 3 + k) % 3], sizeof x[k]);
}

static double dist4(const double *a, const double *b) {
  double d = 0.0;
  for (int i = 0; i < 4; ++i)
    d = fmax(d, fabs(a[i] - b[i]));
  return d;
}

/* The branch switch at the period doubling: the period-2 branch born there (subcritical:
 * unstable, to a fold, then stable back down in speed). Checked by plain runs: from the
 * paper's initial state the stable period-2 orbit near 16 km/h is the attractor there (one
 * of its two Poincare points within 1e-8 m of the branch's point); started from the
 * branch's stable point nearest the fold, the motion keeps period 2 0.02 km/h below the
 * fold and falls to period 1 0.02 km/h above it, where the period-2 orbit is gone. */
static void test_switch_at_period_doubling(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  pd80(&vp, &rp);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_opts_default(&o);
  o.from = 15.0;
  o.to = 18.0;
  o.switch_pd = 1;
  static pts s;
  memset(&s, 0, sizeof s);
  hd_cont_result r;
  char err[200];
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, keep, &s, &r, err, sizeof err), HD_OK);
  assert_int_equal(r.switches, 1);
  /* the cascade stops at once: the period-2 branch has a fold, no doubling */
  assert_int_equal(r.ncascade, 1);
  assert_int_equal(r.cascade_period[0], 1);
  long ifold = -1, inear = -1, iedge = -1;
  for (long i = 0; i < s.n && i < 400; ++i) {
    const hd_cont_point *p = &s.p[i];
    if (p->orbit.period == 2 && p->event == HD_CONT_FOLD)
      ifold = i;
    if (p->orbit.period == 2 && p->event == HD_CONT_NONE && p->orbit.stable &&
        (inear < 0 || fabs(p->value - 16.0) < fabs(s.p[inear].value - 16.0)))
      inear = i;
  }
  assert_true(ifold > 0 && inear > 0);
  const double vf = s.p[ifold].value;
  for (long i = ifold + 1; i < s.n && i < 400; ++i) /* the stable side nearest vf - 0.02 */
    if (s.p[i].orbit.period == 2 && s.p[i].orbit.stable &&
        (iedge < 0 || fabs(s.p[i].value - (vf - 0.02)) < fabs(s.p[iedge].value - (vf - 0.02))))
      iedge = i;
  assert_true(iedge > 0);
  double x[3][4];
  attractor(&vp, &rp, s.p[inear].value, NULL, x);
  const double d = fmin(dist4(x[2], s.p[inear].orbit.x), dist4(x[1], s.p[inear].orbit.x));
  print_message("period-2 branch: fold at %.5f km/h; its stable point at %.5f km/h against the "
                "attractor there: %.1e m\n",
                vf, s.p[inear].value, d);
  assert_true(d <= 1e-8);
  /* hd_floquet_sections: the orbit's two section points are the attractor's two */
  {
    hd_road_params q = rp;
    q.speed = s.p[inear].value / 3.6;
    hd_model m;
    assert_int_equal(hd_model_init(&m, &vp, &q, NULL, 0), HD_OK);
    double sec[2 * HD_STATE_MAX];
    assert_int_equal(hd_floquet_sections(&m, &cfg, 0.0, 2, s.p[inear].orbit.x, sec), HD_OK);
    const int j = dist4(x[2], sec) < dist4(x[1], sec) ? 2 : 1; /* x[j] is sec[0] */
    const double d2 = fmax(dist4(x[j], sec), dist4(x[3 - j], sec + 4));
    print_message("hd_floquet_sections: both points against the attractor's: %.1e m\n", d2);
    assert_true(d2 <= 1e-8 && dist4(sec, sec + 4) > 1e-2);
    assert_int_equal(hd_floquet_sections(&m, &cfg, 0.0, 0, s.p[inear].orbit.x, sec), HD_EINVAL);
  }
  attractor(&vp, &rp, vf - 0.02, s.p[iedge].orbit.x, x); /* below the fold: period 2 */
  assert_true(dist4(x[2], x[0]) <= 1e-8 && dist4(x[2], x[1]) > 1e-3);
  attractor(&vp, &rp, vf + 0.02, s.p[iedge].orbit.x, x); /* above: period 1 */
  assert_true(dist4(x[2], x[1]) <= 1e-8);
}

/* The first event of kind e on the period-N branch over [from, to] km/h at height h (m),
 * by one-parameter continuation; its speed. */
static double event_at(const hd_vehicle_params *vp, const hd_road_params *rp, double h, int N,
                       hd_cont_event e, double from, double to) {
  hd_road_params q = *rp;
  q.height = h;
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_opts_default(&o);
  o.from = from;
  o.to = to;
  o.period = N;
  static pts s;
  memset(&s, 0, sizeof s);
  hd_cont_result r;
  char err[200];
  assert_int_equal(hd_continue(vp, &q, &cfg, &o, keep, &s, &r, err, sizeof err), HD_OK);
  for (long i = 0; i < s.n && i < 400; ++i)
    if (s.p[i].event == e)
      return s.p[i].value;
  fail_msg("no %s at %g mm", hd_cont_event_name(e), 1e3 * h);
  return NAN;
}

/* The locus of event e of the period-N orbit in speed x height from the base height
 * rp->height, over [from, to] km/h x [h_lo, h_hi] mm, into *s; checks every point has a
 * multiplier at the critical value (-1 for pd, +1 for fold). */
static void locus(const hd_vehicle_params *vp, const hd_road_params *rp, int N, hd_cont_event e,
                  double from, double to, double h_lo, double h_hi, pts *s) {
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_opts_default(&o);
  o.from = from;
  o.to = to;
  o.period = N;
  o.curve = e;
  o.param2 = HD_PARAM_HEIGHT;
  o.from2 = h_lo;
  o.to2 = h_hi;
  o.ds = 0.02;
  o.ds_max = 0.05;
  memset(s, 0, sizeof *s);
  hd_cont_result r;
  char err[200];
  assert_int_equal(hd_continue(vp, rp, &cfg, &o, keep, s, &r, err, sizeof err), HD_OK);
  assert_true(s->n >= 5 && s->n <= 400 && r.points == s->n);
  const double crit = e == HD_CONT_PD ? -1.0 : 1.0;
  int nstart = 0;
  for (long i = 0; i < s->n; ++i) {
    const hd_floquet_result *f = &s->p[i].orbit;
    double best = INFINITY;
    for (size_t k = 0; k < f->n; ++k)
      best = fmin(best, hypot(f->mu_re[k] - crit, f->mu_im[k]));
    assert_true(best <= 1e-6);
    assert_true(s->p[i].value2 >= h_lo - 1e-9 && s->p[i].value2 <= h_hi + 1e-9);
    nstart += s->p[i].event == e;
  }
  assert_int_equal(nstart, 1); /* the point located on the branch at the base height */
}

static void test_pd_locus(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  pd80(&vp, &rp);
  static pts s;
  locus(&vp, &rp, 1, HD_CONT_PD, 15.0, 18.0, 60.0, 100.0, &s);
  /* three points far from the base height: the doubling located there alone */
  double worst = 0.0;
  const double want[3] = {62.0, 72.0, 84.0};
  long used[3];
  for (int q = 0; q < 3; ++q) {
    long best = 0;
    for (long i = 1; i < s.n; ++i)
      if (fabs(s.p[i].value2 - want[q]) < fabs(s.p[best].value2 - want[q]))
        best = i;
    used[q] = best;
    const hd_cont_point *p = &s.p[best];
    const double v1 = event_at(&vp, &rp, p->value2 / 1e3, 1, HD_CONT_PD, 15.0, 18.0);
    worst = fmax(worst, fabs(v1 - p->value));
    print_message("pd locus: %.5f km/h at %.4f mm; one-parameter continuation there: %.5f\n",
                  p->value, p->value2, v1);
  }
  assert_true(worst <= 2e-5);
  /* plain runs 0.01 km/h either side of the locus at the first of them */
  hd_road_params q = rp;
  q.height = s.p[used[0]].value2 / 1e3;
  const double gb = growth(&vp, &q, s.p[used[0]].value - 0.01);
  const double ga = growth(&vp, &q, s.p[used[0]].value + 0.01);
  print_message("pd locus at %.4f mm: plain-run growth x%.3g below, x%.3g above\n", 1e3 * q.height,
                gb, ga);
  assert_true(gb > 10.0 && ga < 0.1);
}

static void test_fold_locus(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  pd80(&vp, &rp);
  static pts s;
  locus(&vp, &rp, 2, HD_CONT_FOLD, 15.0, 18.0, 75.0, 82.0, &s);
  double worst = 0.0;
  for (long i = 0; i < s.n; i += s.n / 3) {
    const hd_cont_point *p = &s.p[i];
    const double v1 = event_at(&vp, &rp, p->value2 / 1e3, 2, HD_CONT_FOLD, 15.0, 18.0);
    worst = fmax(worst, fabs(v1 - p->value));
    print_message("fold locus: %.5f km/h at %.4f mm; one-parameter continuation there: %.5f\n",
                  p->value, p->value2, v1);
  }
  assert_true(worst <= 2e-5);
}

typedef struct signs {
  const hd_model *m;
  double prev[3];
  long n, changes[3];
} signs;

static int on_grid(void *ctx, double t, const double *x, double xr, double a_s) {
  signs *s = ctx;
  (void)t;
  (void)a_s;
  /* between the edges x_r is constant: the tire damper's switch is at v_u = 0 */
  const double g[3] = {x[3], xr + s->m->veh.delta_u - x[2], x[1] - x[3]};
  for (int i = 0; i < 3; ++i) {
    if (s->n > 0 && (g[i] < 0.0) != (s->prev[i] < 0.0))
      s->changes[i]++;
    s->prev[i] = g[i];
  }
  s->n++;
  return 0;
}

/* The sign changes of the three switching functions along the period-2 orbit that
 * hd_floquet_model finds at @p kmh (from the paper's initial state), sampled 4000 times a
 * period over its two periods. */
static void guard_signs(const hd_vehicle_params *vp, const hd_road_params *rp, double kmh,
                        long changes[3]) {
  hd_road_params q = *rp;
  q.speed = kmh / 3.6;
  hd_model m;
  assert_int_equal(hd_model_init(&m, vp, &q, NULL, 0), HD_OK);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_floquet_opts fo;
  hd_floquet_opts_default(&fo);
  fo.period = 2;
  hd_floquet_result f;
  char err[200];
  assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &fo, &f, err, sizeof err), HD_OK);
  hd_model_solver_config(&m, &cfg);
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  signs sg;
  memset(&sg, 0, sizeof sg);
  sg.m = &m;
  hd_run_spec sp;
  hd_run_spec_default(&sp);
  sp.transient = 0;
  sp.record = 2;
  sp.samples_per_period = 4000;
  hd_sinks sk = {0};
  sk.ctx = &sg;
  sk.grid = on_grid;
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(&m, s, f.x, &sp, &sk, &res), HD_OK);
  hd_solver_free(s);
  memcpy(changes, sg.changes, 3 * sizeof *changes);
}

static void test_graze(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  pd80(&vp, &rp);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_opts_default(&o);
  o.from = 15.0;
  o.to = 16.9;
  o.period = 2;
  static pts s;
  memset(&s, 0, sizeof s);
  hd_cont_result r;
  char err[200];
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, keep, &s, &r, err, sizeof err), HD_OK);
  double gz[8];
  int ng = 0;
  for (long i = 0; i < s.n && i < 400 && ng < 8; ++i)
    if (s.p[i].event == HD_CONT_GRAZE)
      gz[ng++] = s.p[i].value;
  assert_true(ng >= 2);
  for (int k = 0; k < 2; ++k) {
    long lo[3], hi[3];
    const double off = 0.005;
    guard_signs(&vp, &rp, gz[k] - off, lo);
    guard_signs(&vp, &rp, gz[k] + off, hi);
    print_message("graze at %.5f km/h: sign changes of the switches %ld %ld %ld below, %ld %ld "
                  "%ld above\n",
                  gz[k], lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    assert_true(lo[0] != hi[0] || lo[1] != hi[1] || lo[2] != hi[2]);
  }
  /* a control: 0.025 km/h past the first graze, where the branch shows no change */
  long lo[3], hi[3];
  guard_signs(&vp, &rp, gz[0] + 0.02, lo);
  guard_signs(&vp, &rp, gz[0] + 0.03, hi);
  assert_true(lo[0] == hi[0] && lo[1] == hi[1] && lo[2] == hi[2]);
}

/* hd_cont_cascade_ratios against the published ratios of the logistic map's cascade: its
 * period doublings at r = 3, 3.449490, 3.544090, 3.564407, 3.568759, 3.569692, 3.569891,
 * 3.569934 give 4.7514, 4.6562, 4.6683, 4.6686, 4.6692, 4.6694 (Feigenbaum's delta is
 * 4.6692...), each within the error bound that the values' rounding gives. */
static void test_cascade_ratios(void **state) {
  (void)state;
  const double r[8] = {3.0, 3.449490, 3.544090, 3.564407, 3.568759, 3.569692, 3.569891, 3.569934};
  const double want[6] = {4.7514, 4.6562, 4.6683, 4.6686, 4.6692, 4.6694};
  double d[8], e[8];
  /* the values are rounded to 6 decimals: each within 5e-7 of the doubling */
  assert_int_equal(hd_cont_cascade_ratios(r, 8, 5e-7, d, e), 6);
  for (int k = 0; k < 6; ++k) /* the published ratio (itself to 4 decimals) within the bound */
    assert_true(fabs(d[k] - want[k]) <= e[k] + 5e-5);
  for (int k = 0; k < 3; ++k) /* and, while the intervals are long, close */
    assert_true(fabs(d[k] - want[k]) <= 4e-4);
  assert_true(fabs(e[0] - 1e-6 * (1.0 + d[0]) / (r[2] - r[1])) <= 1e-15);
  assert_int_equal(hd_cont_cascade_ratios(r, 2, 1e-6, d, e), 0);
}

static void test_refusals(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  hd_cont_opts o;
  hd_cont_result r;
  char err[200] = "";
  hd_cont_opts_default(&o);
  o.to = o.from;
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, NULL, NULL, &r, err, sizeof err), HD_EINVAL);
  hd_cont_opts_default(&o);
  o.param = 999;
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, NULL, NULL, &r, err, sizeof err), HD_EINVAL);
  hd_cont_opts_default(&o);
  o.period = 0;
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, NULL, NULL, &r, err, sizeof err), HD_EINVAL);
  /* no orbit at the start: Newton cannot reach 1e-15 */
  hd_cont_opts_default(&o);
  o.tol = 1e-15;
  o.transient = 0;
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, NULL, NULL, &r, err, sizeof err), HD_ENOCONV);
  assert_int_equal(r.points, 0);
  assert_true(r.start.residual > 1e-15);
  /* a locus: a base value outside the second range, the same parameter twice */
  hd_cont_opts_default(&o);
  o.curve = HD_CONT_PD;
  o.param2 = HD_PARAM_HEIGHT;
  o.from2 = 10.0;
  o.to2 = 20.0; /* the base height is 5 mm */
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, NULL, NULL, &r, err, sizeof err), HD_EINVAL);
  o.param2 = o.param;
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, NULL, NULL, &r, err, sizeof err), HD_EINVAL);
  /* no period doubling on the paper's branch over 40-70 km/h: HD_ENOCONV, said */
  o.param2 = HD_PARAM_HEIGHT;
  o.from2 = 3.0;
  o.to2 = 15.0;
  assert_int_equal(hd_continue(&vp, &rp, &cfg, &o, NULL, NULL, &r, err, sizeof err), HD_ENOCONV);
  assert_non_null(strstr(err, "no pd"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_paper_branch),
      cmocka_unit_test(test_period_doubling),
      cmocka_unit_test(test_switch_at_period_doubling),
      cmocka_unit_test(test_pd_locus),
      cmocka_unit_test(test_fold_locus),
      cmocka_unit_test(test_graze),
      cmocka_unit_test(test_cascade_ratios),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
