/*
 * test_sweep.c - one-parameter sweeps: values, points, start modes, parallel driver.
 *
 * Compares:
 *  - a 31-point speed sweep 40-70 km/h (transient 100, record 10) with separate
 *    single-point hd_trajectory_run() calls at each speed (same engine: x_s to 1e-12; in
 *    fact bit-identical), and with runs at rtol/100 (dop853) and at half the step (rk4)
 *    to 1e-8;
 *  - the emitted results (every double of every result, bytewise) for 1, 2 and 8 threads
 *    and several block sizes;
 *  - follow mode: each point's start state with the previous point's final state (bitwise),
 *    up/down/both orders, the parallel independent down sweep (with a buffer so small that it
 *    pauses) with a separate down sweep;
 *  - hd_sweep_run_range() pieces with the whole run (fresh and follow);
 *  - PSP and comfort fields with their definitions (PSP_k from the engine's psp sink; a_rms
 *    with hd_comfort_compute on the same samples; vs_db with 20 log10(a_rms/1e-6));
 *  - duty sweeps keeping width / period with the formulas of docs/physics.md §2.5; vehicle
 *    sweeps with the per-point initial condition; invalid and diverged points reported, not fatal;
 *  - memory: the driver hands out at most `block` distinct result slots whatever the
 *    number of points (the peak-RSS measurement is in the report, not a unit test);
 *  - the summary hook, sink stops and every error code of hd_sweep_alloc.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "humpdyn/humpdyn.h"
#include "humpdyn/sweep.h"

/* ---- helpers ---------------------------------------------------------------------- */

typedef struct setup {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_solver_config sc;
  hd_run_spec spec;
  hd_sweep_config cfg;
} setup;

static void setup_default(setup *s, long transient, long record) {
  hd_vehicle_params_default(&s->vp);
  hd_road_params_default(&s->rp);
  hd_solver_config_default(&s->sc);
  hd_run_spec_default(&s->spec);
  s->spec.transient = transient;
  s->spec.record = record;
  hd_sweep_config_default(&s->cfg);
  s->cfg.param = HD_PARAM_SPEED;
  s->cfg.unit_div = hd_param_info_get(HD_PARAM_SPEED)->user_div;
}

static hd_sweep *make(const setup *s) {
  char err[256] = "";
  hd_sweep *sw = hd_sweep_alloc(&s->cfg, &s->vp, &s->rp, &s->sc, &s->spec, err, sizeof err);
  if (!sw)
    fprintf(stderr, "hd_sweep_alloc: %s\n", err);
  assert_non_null(sw);
  return sw;
}

/* A copy of every emitted result (arrays included), plus the bytes of all its doubles. */
typedef struct collected {
  hd_point_result *r;
  long n, cap;
  unsigned char *bytes;
  size_t nbytes, bcap;
  const hd_point_result *slots[64]; /* distinct result addresses seen */
  int nslots;
  long stop_after; /* > 0: return 1 after that many results */
} collected;

static void put_bytes(collected *c, const void *p, size_t n) {
  if (c->nbytes + n > c->bcap) {
    c->bcap = 2 * (c->nbytes + n) + 1024;
    c->bytes = realloc(c->bytes, c->bcap);
    assert_non_null(c->bytes);
  }
  memcpy(c->bytes + c->nbytes, p, n);
  c->nbytes += n;
}

static int collect(void *ctx, const hd_point_result *r) {
  collected *c = ctx;
  int seen = 0;
  for (int i = 0; i < c->nslots; ++i)
    seen |= c->slots[i] == r;
  if (!seen && c->nslots < 64)
    c->slots[c->nslots++] = r;
  if (c->n == c->cap) {
    c->cap = 2 * c->cap + 8;
    c->r = realloc(c->r, (size_t)c->cap * sizeof *c->r);
    assert_non_null(c->r);
  }
  hd_point_result *d = &c->r[c->n++];
  *d = *r;
  d->poincare = malloc((size_t)r->record * 4 * sizeof(double));
  d->psp = malloc((size_t)r->record * sizeof(double));
  assert_non_null(d->poincare);
  assert_non_null(d->psp);
  memcpy(d->poincare, r->poincare, (size_t)r->nsec * 4 * sizeof(double));
  memcpy(d->psp, r->psp, (size_t)r->npsp * sizeof(double));
  /* the bytes that make the output: everything numeric the CLI could print */
  long tag[6] = {r->index, r->direction, r->status, r->nsec, r->npsp, r->restarted};
  put_bytes(c, tag, sizeof tag);
  double v[] = {r->value,         r->value_si,        r->t_reached,   r->psp_mean,
                r->comfort.a_rms, r->comfort.vs_db,   r->comfort.a_w, r->comfort.vdv,
                r->comfort.crest, r->x_start[0],      r->x_start[1],  r->x_start[2],
                r->x_start[3],    r->x_final[0],      r->x_final[1],  r->x_final[2],
                r->x_final[3],    r->summary.lyapunov};
  put_bytes(c, v, sizeof v);
  put_bytes(c, r->poincare, (size_t)r->nsec * 4 * sizeof(double));
  put_bytes(c, r->psp, (size_t)r->npsp * sizeof(double));
  if (c->stop_after > 0 && c->n >= c->stop_after)
    return 1;
  return 0;
}

static void collected_free(collected *c) {
  for (long i = 0; i < c->n; ++i)
    hd_point_result_free(&c->r[i]);
  free(c->r);
  free(c->bytes);
  memset(c, 0, sizeof *c);
}

static int run_collect(const hd_sweep *sw, collected *c, hd_sweep_stats *st) {
  hd_sweep_sinks sk = {c, collect, NULL};
  return hd_sweep_run(sw, &sk, st);
}

/* A single point run outside the sweep machinery: x_s of the recorded sections. */
typedef struct sec_buf {
  double xs[4096];
  long n;
} sec_buf;
static int grab_section(void *ctx, long k, double t, const double x[4]) {
  sec_buf *b = ctx;
  (void)t;
  if (k >= 0 && k < 4096) {
    b->xs[k] = x[0];
    if (k + 1 > b->n)
      b->n = k + 1;
  }
  return 0;
}

static void single_run(const setup *s, const hd_solver_config *sc, double speed_ms, sec_buf *out) {
  hd_road_params rp = s->rp;
  rp.speed = speed_ms;
  hd_model m;
  char err[200];
  assert_int_equal(hd_model_init(&m, &s->vp, &rp, err, sizeof err), HD_OK);
  hd_solver_config c = *sc;
  hd_model_solver_config(&m, &c);
  hd_solver *sol = hd_solver_alloc(&c, 4, err, sizeof err);
  assert_non_null(sol);
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_sinks sk;
  memset(&sk, 0, sizeof sk);
  sk.ctx = out;
  sk.section = grab_section;
  hd_run_result res;
  out->n = 0;
  assert_int_equal(hd_trajectory_run(&m, sol, x0, &s->spec, &sk, &res), HD_OK);
  hd_solver_free(sol);
}

/* ---- tests ------------------------------------------------------------------------ */

static void test_values_and_params(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 10, 2);
  s.cfg.from = 40;
  s.cfg.to = 70;
  s.cfg.points = 31;
  hd_sweep *sw = make(&s);
  for (long i = 0; i < 31; ++i)
    assert_true(hd_sweep_value(sw, i) == 40.0 + (double)i);
  assert_int_equal(hd_sweep_total(sw), 31);
  hd_model m;
  assert_int_equal(hd_sweep_point_model(sw, 17, &m, NULL, 0), HD_OK);
  assert_true(m.road.p.speed == hd_kmh_to_ms(57.0)); /* division, like --speed 57 */
  hd_sweep_free(sw);

  /* the last value is `to` exactly, also for an awkward spacing; points = 1 is `from` */
  s.cfg.from = 0.1;
  s.cfg.to = 0.7;
  s.cfg.points = 7;
  sw = make(&s);
  assert_true(hd_sweep_value(sw, 6) == 0.7 && hd_sweep_value(sw, 0) == 0.1);
  assert_true(hd_sweep_value(sw, 3) == 0.1 + 3.0 * (0.7 - 0.1) / 6.0);
  hd_sweep_free(sw);
  s.cfg.points = 1;
  sw = make(&s);
  assert_true(hd_sweep_value(sw, 0) == 0.1);
  hd_sweep_free(sw);

  /* names */
  assert_int_equal(hd_param_by_name("speed"), HD_PARAM_SPEED);
  assert_int_equal(hd_param_by_name("duty"), HD_PARAM_DUTY);
  assert_int_equal(hd_param_by_name("c4"), HD_PARAM_C4);
  assert_int_equal(hd_param_by_name("g"), HD_PARAM_G);
  assert_int_equal(hd_param_by_name("warp"), -1);
  assert_null(hd_param_info_get(HD_PARAM_COUNT));
  for (int i = 0; i < HD_PARAM_COUNT; ++i)
    assert_int_equal(hd_param_by_name(hd_param_info_get(i)->name), i);

  /* duty: keep width S0 = S/phi - S; keep period S = phi L, S0 = L - S (docs/physics.md §2.5) */
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  assert_int_equal(hd_param_apply(HD_PARAM_DUTY, 0.424, 0, &vp, &rp), HD_OK);
  assert_true(rp.width == 0.5 && rp.gap == 0.5 / 0.424 - 0.5);
  hd_road_params_default(&rp);
  assert_int_equal(hd_param_apply(HD_PARAM_DUTY, 0.424, 1, &vp, &rp), HD_OK);
  assert_true(rp.width == 0.424 * 1.0 && rp.gap == 1.0 - 0.424);
  assert_true(fabs(hd_param_value(HD_PARAM_DUTY, &vp, &rp) - 0.424) < 1e-15);
  assert_int_equal(hd_param_apply(HD_PARAM_K3, 3e6, 0, &vp, &rp), HD_OK);
  assert_true(vp.k3 == 3e6 && hd_param_value(HD_PARAM_K3, &vp, &rp) == 3e6);
  assert_int_equal(hd_param_apply(99, 1.0, 0, &vp, &rp), HD_EINVAL);
  assert_true(isnan(hd_param_value(99, &vp, &rp)));
}

/* The headline check: sweep rows vs separate single-point runs and vs finer runs. */
static void test_speed_sweep_matches_single_runs(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 100, 10);
  s.cfg.from = 40;
  s.cfg.to = 70;
  s.cfg.points = 31;
  s.cfg.comfort = 0; /* this test is about x_s */
  const hd_step_type *methods[] = {hd_step_dop853, hd_step_rk4};
  for (int mi = 0; mi < 2; ++mi) {
    s.sc.method = methods[mi];
    hd_sweep *sw = make(&s);
    collected c;
    memset(&c, 0, sizeof c);
    hd_sweep_stats st;
    assert_int_equal(run_collect(sw, &c, &st), HD_OK);
    assert_int_equal(c.n, 31);
    assert_int_equal(st.ok, 31);
    hd_solver_config fine = s.sc;
    if (hd_step_type_is_adaptive(fine.method)) {
      fine.rtol /= 100;
      fine.atol /= 100;
    } else {
      fine.steps_per_period *= 2;
    }
    double same = 0, ref = 0, ref_at = 0;
    for (long i = 0; i < 31; ++i) {
      const hd_point_result *r = &c.r[i];
      assert_int_equal(r->index, i);
      assert_int_equal(r->nsec, 10);
      assert_true(r->value == 40.0 + (double)i);
      sec_buf a, b;
      single_run(&s, &s.sc, hd_kmh_to_ms(r->value), &a);
      single_run(&s, &fine, hd_kmh_to_ms(r->value), &b);
      assert_int_equal(a.n, 10);
      for (long k = 0; k < 10; ++k) {
        double xs = r->poincare[4 * k];
        same = fmax(same, fabs(xs - a.xs[k]));
        if (fabs(xs - b.xs[k]) > ref) {
          ref = fabs(xs - b.xs[k]);
          ref_at = r->value;
        }
      }
    }
    printf("# %s: 31 x 10 rows; |x_s - single run| max %.3g m, |x_s - %s| max %.3g m "
           "(at %g km/h)\n",
           hd_step_type_name(s.sc.method), same, mi == 0 ? "rtol/100" : "half step", ref, ref_at);
    assert_true(same <= 1e-12);
    assert_true(ref <= 1e-8);
    collected_free(&c);
    hd_sweep_free(sw);
  }
}

static void test_threads_bit_identical(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 60, 8);
  s.cfg.from = 45;
  s.cfg.to = 65;
  s.cfg.points = 13; /* not a multiple of any block */
  const int threads[] = {1, 2, 8, 8, 2};
  const long blocks[] = {0, 0, 0, 3, 1};
  collected ref;
  memset(&ref, 0, sizeof ref);
  for (int t = 0; t < 5; ++t) {
    s.cfg.threads = threads[t];
    s.cfg.block = blocks[t];
    hd_sweep *sw = make(&s);
    collected c;
    memset(&c, 0, sizeof c);
    assert_int_equal(run_collect(sw, &c, NULL), HD_OK);
    assert_int_equal(c.n, 13);
    /* bounded buffer: at most `block` result slots were ever handed out */
    long block = blocks[t] ? blocks[t] : 4L * threads[t];
    assert_true(c.nslots <= (block < 13 ? block : 13));
    if (t == 0) {
      ref = c;
    } else {
      assert_int_equal(c.nbytes, ref.nbytes);
      assert_memory_equal(c.bytes, ref.bytes, ref.nbytes);
      printf("# threads %d block %ld: %zu bytes identical to 1 thread\n", threads[t], block,
             c.nbytes);
      collected_free(&c);
    }
    hd_sweep_free(sw);
  }
  /* the fields are what they say */
  for (long i = 0; i < ref.n; ++i) {
    const hd_point_result *r = &ref.r[i];
    assert_int_equal(r->status, HD_OK);
    assert_int_equal(r->npsp, 8);
    double m = 0, mx = 0;
    for (long k = 0; k < 8; ++k) {
      m += r->psp[k];
      mx = fmax(mx, r->psp[k]);
      assert_true(r->psp[k] > 0.0);
    }
    assert_true(fabs(r->psp_mean - m / 8) <= 1e-15 * mx);
    assert_true(r->comfort.a_rms > 0.0 && r->comfort.a_w > 0.0 && r->comfort.vdv > 0.0);
    assert_true(r->comfort.fs >= HD_COMFORT_FS_MIN);
    assert_true(fabs(r->comfort.vs_db - 20 * log10(r->comfort.a_rms / 1e-6)) < 1e-12);
    assert_true(fabs(r->comfort.duration - 8.0 / r->freq) < 1e-9);
    assert_int_equal(r->summary.motion, HD_MOTION_UNKNOWN);
    assert_int_equal(r->summary.period, 0);
    assert_true(isnan(r->summary.lyapunov));
    /* PSP_k >= the spread of x_s over the period's section samples... at least the
     * difference of consecutive section samples of x_s */
    for (long k = 0; k + 1 < r->nsec; ++k)
      assert_true(fabs(r->poincare[4 * (k + 1)] - r->poincare[4 * k]) <= r->psp[k] + 1e-15);
  }
  collected_free(&ref);
}

/* Comfort inside the sweep equals hd_comfort_compute on the same grid samples. */
typedef struct acc_buf {
  double *a;
  size_t n, cap;
} acc_buf;
static int grab_acc(void *ctx, double t, const double x[4], double xr, double a_s) {
  acc_buf *b = ctx;
  (void)t, (void)x, (void)xr;
  if (b->n < b->cap)
    b->a[b->n++] = a_s;
  return 0;
}

static void test_comfort_in_sweep(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 50, 12);
  s.cfg.from = 58.6;
  s.cfg.to = 58.6;
  s.cfg.points = 1;
  hd_sweep *sw = make(&s);
  collected c;
  memset(&c, 0, sizeof c);
  assert_int_equal(run_collect(sw, &c, NULL), HD_OK);
  const hd_point_result *r = &c.r[0];

  hd_model m;
  assert_int_equal(hd_sweep_point_model(sw, 0, &m, NULL, 0), HD_OK);
  hd_solver_config sc = s.sc;
  hd_model_solver_config(&m, &sc);
  hd_solver *sol = hd_solver_alloc(&sc, 4, NULL, 0);
  hd_run_spec spec = s.spec;
  spec.samples_per_period = hd_comfort_samples_per_period(m.road.freq, 0);
  spec.psp = 1;
  size_t n = (size_t)(spec.samples_per_period * spec.record);
  acc_buf b = {malloc((n + 1) * sizeof(double)), 0, n + 1};
  hd_sinks sk;
  memset(&sk, 0, sizeof sk);
  sk.ctx = &b;
  sk.grid = grab_acc;
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(&m, sol, x0, &spec, &sk, &res), HD_OK);
  hd_comfort cf;
  assert_int_equal(
      hd_comfort_compute(b.a, n, spec.samples_per_period * m.road.freq, NULL, &cf, NULL, 0), HD_OK);
  assert_true(cf.a_rms == r->comfort.a_rms && cf.a_w == r->comfort.a_w &&
              cf.vdv == r->comfort.vdv && cf.crest == r->comfort.crest);
  printf("# 58.6 km/h: a_rms %.4g m/s^2 (%.2f dB), a_w %.4g, vdv %.4g, crest %.3g, "
         "psp_mean %.4g mm\n",
         r->comfort.a_rms, r->comfort.vs_db, r->comfort.a_w, r->comfort.vdv, r->comfort.crest,
         1e3 * r->psp_mean);
  free(b.a);
  hd_solver_free(sol);
  collected_free(&c);
  hd_sweep_free(sw);
}

static void check_chain(const collected *c, long from, long n, int dir, long points) {
  for (long j = 0; j < n; ++j) {
    const hd_point_result *r = &c->r[from + j];
    assert_int_equal(r->direction, dir);
    assert_int_equal(r->index, dir == HD_DIR_UP ? j : points - 1 - j);
    if (j > 0) {
      assert_memory_equal(r->x_start, c->r[from + j - 1].x_final, sizeof r->x_start);
      assert_int_equal(r->restarted, 0);
    }
  }
}

static void test_follow_modes(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 40, 5);
  s.cfg.from = 50;
  s.cfg.to = 60;
  s.cfg.points = 6;
  s.cfg.mode = HD_SWEEP_FOLLOW;
  s.cfg.comfort = 0;

  s.cfg.direction = HD_DIR_UP;
  hd_sweep *sw = make(&s);
  collected up;
  memset(&up, 0, sizeof up);
  assert_int_equal(run_collect(sw, &up, NULL), HD_OK);
  assert_int_equal(up.n, 6);
  check_chain(&up, 0, 6, HD_DIR_UP, 6);
  assert_int_equal(up.r[0].restarted, 1);
  /* the first point starts from the paper's initial condition */
  hd_model m;
  assert_int_equal(hd_sweep_point_model(sw, 0, &m, NULL, 0), HD_OK);
  assert_true(up.r[0].x_start[0] == -m.veh.delta_s && up.r[0].x_start[2] == -m.veh.delta_u);
  hd_sweep_free(sw);

  s.cfg.direction = HD_DIR_DOWN;
  sw = make(&s);
  collected down;
  memset(&down, 0, sizeof down);
  assert_int_equal(run_collect(sw, &down, NULL), HD_OK);
  check_chain(&down, 0, 6, HD_DIR_DOWN, 6);
  hd_sweep_free(sw);

  /* both, continuing: the down chain starts from the up chain's last final state */
  s.cfg.direction = HD_DIR_BOTH;
  s.cfg.down_from_start = 0;
  sw = make(&s);
  assert_int_equal(hd_sweep_total(sw), 12);
  collected both;
  memset(&both, 0, sizeof both);
  assert_int_equal(run_collect(sw, &both, NULL), HD_OK);
  assert_int_equal(both.n, 12);
  check_chain(&both, 0, 6, HD_DIR_UP, 6);
  check_chain(&both, 6, 6, HD_DIR_DOWN, 6);
  assert_memory_equal(both.r[6].x_start, both.r[5].x_final, 4 * sizeof(double));
  assert_memory_equal(both.bytes, up.bytes, up.nbytes); /* the up half is the up sweep */
  hd_sweep_free(sw);
  collected_free(&both);

  /* both, independent down (parallel beside the up chain), for 1 and 2 threads and a
   * buffer that holds only 2 down results (it pauses, then resumes): exactly the up sweep
   * followed by the down sweep */
  const int threads[] = {1, 2, 2};
  const size_t buffers[] = {0, 0, 1};
  for (int t = 0; t < 3; ++t) {
    s.cfg.down_from_start = 1;
    s.cfg.threads = threads[t];
    s.cfg.buffer_bytes = buffers[t] ? 2 * (sizeof(hd_point_result) + 5 * 5 * sizeof(double)) : 0;
    sw = make(&s);
    memset(&both, 0, sizeof both);
    assert_int_equal(run_collect(sw, &both, NULL), HD_OK);
    assert_int_equal(both.n, 12);
    assert_int_equal(both.nbytes, up.nbytes + down.nbytes);
    assert_memory_equal(both.bytes, up.bytes, up.nbytes);
    assert_memory_equal(both.bytes + up.nbytes, down.bytes, down.nbytes);
    collected_free(&both);
    hd_sweep_free(sw);
  }
  collected_free(&up);
  collected_free(&down);
}

static void test_run_range(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 30, 4);
  s.cfg.from = 50;
  s.cfg.to = 62;
  s.cfg.points = 9;
  s.cfg.threads = 2;
  for (int mode = 0; mode < 2; ++mode) {
    s.cfg.mode = mode;
    hd_sweep *sw = make(&s);
    collected all, part;
    memset(&all, 0, sizeof all);
    memset(&part, 0, sizeof part);
    assert_int_equal(run_collect(sw, &all, NULL), HD_OK);
    hd_sweep_sinks sk = {&part, collect, NULL};
    hd_sweep_stats st;
    /* the second part of the run, as a resumed run or another rank would compute it */
    const double *x0 = mode == HD_SWEEP_FOLLOW ? all.r[3].x_final : NULL;
    assert_int_equal(hd_sweep_run_range(sw, HD_DIR_UP, 4, 5, x0, &sk, &st), HD_OK);
    assert_int_equal(st.emitted, 5);
    for (long j = 0; j < 5; ++j) {
      const hd_point_result *a = &all.r[4 + j], *b = &part.r[j];
      assert_int_equal(a->index, b->index);
      assert_memory_equal(a->poincare, b->poincare, 4 * 4 * sizeof(double));
      assert_memory_equal(a->x_final, b->x_final, 4 * sizeof(double));
      assert_true(a->comfort.a_w == b->comfort.a_w);
    }
    assert_int_equal(hd_sweep_run_range(sw, HD_DIR_UP, 5, 5, NULL, &sk, NULL), HD_EINVAL);
    assert_int_equal(hd_sweep_run_range(sw, HD_DIR_BOTH, 0, 1, NULL, &sk, NULL), HD_EINVAL);
    if (mode == HD_SWEEP_FRESH)
      assert_int_equal(hd_sweep_run_range(sw, HD_DIR_DOWN, 0, 1, NULL, &sk, NULL), HD_EINVAL);
    collected_free(&all);
    collected_free(&part);
    hd_sweep_free(sw);
  }
}

static void test_duty_and_vehicle_sweeps(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 20, 3);
  s.cfg.param = HD_PARAM_DUTY;
  s.cfg.unit_div = hd_param_info_get(HD_PARAM_DUTY)->user_div;
  s.cfg.from = 40;
  s.cfg.to = 60;
  s.cfg.points = 3;
  for (int keep = 0; keep < 2; ++keep) {
    s.cfg.keep = keep;
    hd_sweep *sw = make(&s);
    hd_model m;
    assert_int_equal(hd_sweep_point_model(sw, 0, &m, NULL, 0), HD_OK);
    if (keep == 0) {
      assert_true(m.road.p.width == 0.5 && fabs(m.road.p.gap - 0.75) < 1e-15);
    } else {
      assert_true(fabs(m.road.p.width - 0.4) < 1e-15 && fabs(m.road.period_len - 1.0) < 1e-15);
    }
    assert_true(fabs(m.road.duty - 0.4) < 1e-15);
    collected c;
    memset(&c, 0, sizeof c);
    assert_int_equal(run_collect(sw, &c, NULL), HD_OK);
    assert_int_equal(c.n, 3);
    assert_true(c.r[1].value == 50.0 && c.r[1].value_si == 0.5);
    collected_free(&c);
    hd_sweep_free(sw);
  }
  /* a vehicle parameter: each point starts from its own static equilibrium */
  setup_default(&s, 20, 3);
  s.cfg.param = HD_PARAM_MS;
  s.cfg.unit_div = 1.0;
  s.cfg.from = 250;
  s.cfg.to = 350;
  s.cfg.points = 3;
  hd_sweep *sw = make(&s);
  collected c;
  memset(&c, 0, sizeof c);
  assert_int_equal(run_collect(sw, &c, NULL), HD_OK);
  for (long i = 0; i < 3; ++i) {
    hd_model m;
    assert_int_equal(hd_sweep_point_model(sw, i, &m, NULL, 0), HD_OK);
    assert_true(m.veh.p.ms == 250.0 + 50.0 * (double)i);
    assert_true(c.r[i].x_start[0] == -m.veh.delta_s);
  }
  assert_true(c.r[0].x_start[0] != c.r[2].x_start[0]);
  collected_free(&c);
  hd_sweep_free(sw);
  /* a given x0 is used at every point */
  setup_default(&s, 20, 3);
  s.cfg.from = 50;
  s.cfg.to = 55;
  s.cfg.points = 2;
  s.cfg.have_x0 = 1;
  s.cfg.x0[0] = 0.001;
  sw = make(&s);
  memset(&c, 0, sizeof c);
  assert_int_equal(run_collect(sw, &c, NULL), HD_OK);
  assert_true(c.r[0].x_start[0] == 0.001 && c.r[1].x_start[0] == 0.001);
  collected_free(&c);
  hd_sweep_free(sw);
}

static void test_invalid_and_diverged_points(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 20, 4);
  /* heights -10, -5 (invalid: H must be >= 0), 0 (flat road), 5 mm */
  s.cfg.param = HD_PARAM_HEIGHT;
  s.cfg.unit_div = 1000.0;
  s.cfg.from = -10;
  s.cfg.to = 5;
  s.cfg.points = 4;
  s.cfg.mode = HD_SWEEP_FOLLOW;
  hd_sweep *sw = make(&s);
  collected c;
  memset(&c, 0, sizeof c);
  hd_sweep_stats st;
  assert_int_equal(run_collect(sw, &c, &st), HD_OK);
  assert_int_equal(c.n, 4);
  assert_int_equal(st.invalid, 2);
  assert_int_equal(st.ok, 2);
  assert_int_equal(c.r[0].status, HD_EINVAL);
  assert_true(strlen(c.r[0].msg) > 0);
  assert_int_equal(c.r[0].summary.motion, HD_MOTION_INVALID);
  assert_int_equal(c.r[0].nsec, 0);
  assert_true(isnan(c.r[0].comfort.a_rms) && isnan(c.r[0].psp_mean));
  assert_int_equal(c.r[2].status, HD_OK);
  assert_int_equal(c.r[2].restarted, 1); /* after an invalid point: from the start */
  assert_int_equal(c.r[3].restarted, 0);
  printf("# invalid point: %s\n", c.r[0].msg);
  collected_free(&c);
  hd_sweep_free(sw);

  /* a 60 mm hump at 70 km/h drives the printed damper law past w = -c1/c2 */
  setup_default(&s, 20, 4);
  s.cfg.param = HD_PARAM_HEIGHT;
  s.cfg.unit_div = 1000.0;
  s.rp.speed = hd_kmh_to_ms(70.0);
  s.cfg.from = 5;
  s.cfg.to = 60;
  s.cfg.points = 2;
  sw = make(&s);
  memset(&c, 0, sizeof c);
  assert_int_equal(run_collect(sw, &c, &st), HD_OK);
  assert_int_equal(c.n, 2);
  assert_int_equal(c.r[0].status, HD_OK);
  assert_int_equal(c.r[1].status, HD_EDIVERGED);
  assert_int_equal(st.diverged, 1);
  assert_non_null(c.r[1].why);
  assert_int_equal(c.r[1].summary.motion, HD_MOTION_DIVERGED);
  assert_true(c.r[1].t_reached > 0.0 && isfinite(c.r[1].x_final[0]));
  assert_true(isnan(c.r[1].comfort.a_rms));
  printf("# 60 mm at 70 km/h: diverged at t = %.4g s (%s), %ld sections kept\n", c.r[1].t_reached,
         c.r[1].why, c.r[1].nsec);
  collected_free(&c);
  hd_sweep_free(sw);
}

/* Summary hook: per-worker state, fills fields, runs in workers; a negative return stops
 * the sweep. The worker state counts the points each worker saw. */
typedef struct hook_ctx {
  int fail_at;
  int allocs, frees; /* updated under a critical section */
} hook_ctx;

static void *hook_alloc(void *ctx) {
  hook_ctx *h = ctx;
#pragma omp critical(test_hook)
  h->allocs++;
  return calloc(1, sizeof(long));
}
static void hook_free(void *ctx, void *ws) {
  hook_ctx *h = ctx;
#pragma omp critical(test_hook)
  h->frees++;
  free(ws);
}
static void *null_alloc(void *ctx) {
  (void)ctx;
  return NULL;
}
static int fake_classify(void *ctx, void *ws, const hd_model *m, hd_solver *s,
                         const hd_run_spec *spec, hd_point_result *r) {
  const hook_ctx *h = ctx;
  assert_non_null(ws);
  assert_non_null(m);
  assert_non_null(s);
  assert_int_equal(spec->record, r->record);
  ++*(long *)ws;
  if (r->index == h->fail_at)
    return HD_ENOMEM;
  r->summary.motion = HD_MOTION_PERIODIC;
  r->summary.period = 1;
  r->summary.lyapunov = -(double)r->index;
  return HD_OK;
}

static void test_summary_hook_and_stops(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 10, 2);
  s.cfg.from = 50;
  s.cfg.to = 60;
  s.cfg.points = 5;
  s.cfg.threads = 2;
  hd_sweep *sw = make(&s);
  hook_ctx hc = {-1, 0, 0};
  hd_sweep_hook hook = {&hc, hook_alloc, hook_free, fake_classify, NULL};
  hd_sweep_set_hook(sw, &hook);
  collected c;
  memset(&c, 0, sizeof c);
  assert_int_equal(run_collect(sw, &c, NULL), HD_OK);
  for (long i = 0; i < 5; ++i) {
    assert_int_equal(c.r[i].summary.motion, HD_MOTION_PERIODIC);
    assert_true(c.r[i].summary.lyapunov == -(double)i);
  }
  assert_int_equal(hc.allocs, 2); /* one worker state per workspace (2 threads) */
  assert_int_equal(hc.frees, 2);
  collected_free(&c);
  hc.fail_at = 3;
  memset(&c, 0, sizeof c);
  assert_int_equal(run_collect(sw, &c, NULL), HD_ENOMEM);
  assert_true(c.n < 5);
  assert_int_equal(hc.allocs, hc.frees);
  collected_free(&c);
  /* a worker state that cannot be made: the run fails with HD_ENOMEM, emits nothing */
  hd_sweep_hook nohook = {&hc, null_alloc, NULL, fake_classify, NULL};
  hd_sweep_set_hook(sw, &nohook);
  memset(&c, 0, sizeof c);
  assert_int_equal(run_collect(sw, &c, NULL), HD_ENOMEM);
  assert_int_equal(c.n, 0);
  assert_null(hd_sweep_work_alloc(sw, NULL, 0));
  collected_free(&c);
  hd_sweep_set_hook(sw, NULL);

  /* a sink that says stop (positive) after 2 results: HD_STOPPED, 2 emitted */
  memset(&c, 0, sizeof c);
  c.stop_after = 2;
  hd_sweep_stats st;
  assert_int_equal(run_collect(sw, &c, &st), HD_STOPPED);
  assert_int_equal(c.n, 2);
  assert_int_equal(st.emitted, 2);
  collected_free(&c);
  hd_sweep_free(sw);
}

static int count_progress(void *ctx, long done, long total) {
  long *p = ctx;
  assert_int_equal(done, p[0] + 1);
  p[0] = done;
  p[1] = total;
  return done == 3 ? -1 : 0; /* a negative return: HD_ESINK */
}

static void test_progress_and_errors(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 10, 2);
  s.cfg.from = 50;
  s.cfg.to = 60;
  s.cfg.points = 5;
  s.cfg.mode = HD_SWEEP_FOLLOW;
  s.cfg.direction = HD_DIR_BOTH;
  hd_sweep *sw = make(&s);
  long prog[2] = {0, 0};
  hd_sweep_sinks sk = {prog, NULL, count_progress};
  assert_int_equal(hd_sweep_run(sw, &sk, NULL), HD_ESINK);
  assert_int_equal(prog[0], 3);
  assert_int_equal(prog[1], 10);
  /* the work unit refuses what is not its own */
  hd_sweep_work *w = hd_sweep_work_alloc(sw, NULL, 0);
  hd_point_result r;
  assert_int_equal(hd_point_result_init(&r, sw), HD_OK);
  assert_int_equal(hd_sweep_point_run(sw, w, 5, HD_DIR_UP, NULL, &r), HD_EINVAL);
  assert_int_equal(hd_sweep_point_run(sw, w, -1, HD_DIR_UP, NULL, &r), HD_EINVAL);
  assert_int_equal(hd_sweep_point_run(sw, w, 4, HD_DIR_DOWN, NULL, &r), HD_OK);
  assert_int_equal(r.direction, HD_DIR_DOWN);
  hd_point_result_free(&r);
  hd_point_result_free(&r); /* twice is fine */
  hd_sweep_work_free(w);
  hd_sweep_work_free(NULL);
  hd_sweep_free(sw);
  hd_sweep_free(NULL);

  char err[256];
  setup b;
  setup_default(&b, 10, 2);
  b.cfg.points = 0;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  assert_non_null(strstr(err, "points"));
  setup_default(&b, 10, 2);
  b.cfg.param = HD_PARAM_COUNT;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.cfg.to = NAN;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.cfg.unit_div = 0;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.cfg.mode = 7;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.cfg.direction = HD_DIR_BOTH + 1; /* not a direction */
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.cfg.direction = HD_DIR_UP - 1;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 0);
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  assert_non_null(strstr(err, "record"));
  setup_default(&b, 10, 2);
  b.spec.theta = 1.0;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.cfg.threads = -1;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.cfg.have_x0 = 1;
  b.cfg.x0[2] = INFINITY;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  setup_default(&b, 10, 2);
  b.sc.rtol = -1;
  assert_null(hd_sweep_alloc(&b.cfg, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  assert_non_null(strstr(err, "rtol"));
  assert_null(hd_sweep_alloc(NULL, &b.vp, &b.rp, &b.sc, &b.spec, err, sizeof err));
  assert_int_equal(hd_sweep_run(NULL, NULL, NULL), HD_EINVAL);
}

/* The batched engine inside the sweep (engine HD_SWEEP_ENGINE_BATCH, the CLI's default of
 * bifurcation, regions, map and design):
 *  - bit-identical results for 1, 2 and 3 threads and several block sizes, and for
 *    hd_sweep_point_run (one lane) against the whole-block runs (a lane's result does not
 *    depend on the others);
 *  - Poincare samples against the scalar engine (dop853, rtol 1e-10) to 1e-8 m over
 *    40-70 km/h; comfort figures (scalar replay of the record window) to 1e-6 relative;
 *  - follow mode runs (one lane per point) and matches the scalar engine's chain to 1e-8 m;
 *  - a diverging point (H = 12 mm at 50.6 km/h) is reported diverged, not fatal. */
static void test_batched_engine(void **state) {
  (void)state;
  setup s;
  setup_default(&s, 150, 10);
  s.cfg.from = 40;
  s.cfg.to = 70;
  s.cfg.points = 37;
  s.cfg.engine = HD_SWEEP_ENGINE_BATCH;
  const int threads[] = {1, 2, 3, 2};
  const long blocks[] = {0, 0, 5, 64};
  collected ref;
  memset(&ref, 0, sizeof ref);
  for (int t = 0; t < 4; ++t) {
    s.cfg.threads = threads[t];
    s.cfg.block = blocks[t];
    hd_sweep *sw = make(&s);
    collected c;
    memset(&c, 0, sizeof c);
    assert_int_equal(run_collect(sw, &c, NULL), HD_OK);
    assert_int_equal(c.n, 37);
    if (t == 0) {
      ref = c;
    } else {
      assert_int_equal(c.nbytes, ref.nbytes);
      assert_memory_equal(c.bytes, ref.bytes, ref.nbytes);
      collected_free(&c);
    }
    hd_sweep_free(sw);
  }
  printf("# batched sweep: threads 1/2/3, blocks 5/64: %zu bytes identical\n", ref.nbytes);
  /* one lane at a time: the same bits */
  {
    hd_sweep *sw = make(&s);
    hd_sweep_work *w = hd_sweep_work_alloc(sw, NULL, 0);
    assert_non_null(w);
    hd_point_result r;
    assert_int_equal(hd_point_result_init(&r, sw), HD_OK);
    for (long i = 0; i < 37; i += 6) {
      assert_int_equal(hd_sweep_point_run(sw, w, i, HD_DIR_UP, NULL, &r), HD_OK);
      assert_int_equal(r.nsec, ref.r[i].nsec);
      assert_memory_equal(r.poincare, ref.r[i].poincare, (size_t)r.nsec * 4 * sizeof(double));
      assert_memory_equal(r.x_final, ref.r[i].x_final, sizeof r.x_final);
      assert_memory_equal(&r.comfort.a_w, &ref.r[i].comfort.a_w, sizeof(double));
    }
    hd_point_result_free(&r);
    hd_sweep_work_free(w);
    hd_sweep_free(sw);
  }
  /* against the scalar engine */
  s.cfg.engine = HD_SWEEP_ENGINE_SCALAR;
  s.cfg.threads = 2;
  s.cfg.block = 0;
  hd_sweep *sws = make(&s);
  collected sc;
  memset(&sc, 0, sizeof sc);
  assert_int_equal(run_collect(sws, &sc, NULL), HD_OK);
  hd_sweep_free(sws);
  double ex = 0.0, ev = 0.0, ec = 0.0;
  for (long i = 0; i < 37; ++i) {
    const hd_point_result *a = &ref.r[i], *b = &sc.r[i];
    assert_int_equal(a->status, HD_OK);
    assert_int_equal(a->nsec, b->nsec);
    for (long k = 0; k < a->nsec; ++k) {
      ex = fmax(ex, fmax(fabs(a->poincare[4 * k] - b->poincare[4 * k]),
                         fabs(a->poincare[4 * k + 2] - b->poincare[4 * k + 2])));
      ev = fmax(ev, fmax(fabs(a->poincare[4 * k + 1] - b->poincare[4 * k + 1]),
                         fabs(a->poincare[4 * k + 3] - b->poincare[4 * k + 3])));
    }
    ec = fmax(ec, fabs(a->comfort.a_w - b->comfort.a_w) / b->comfort.a_w);
    ec = fmax(ec, fabs(a->comfort.a_rms - b->comfort.a_rms) / b->comfort.a_rms);
  }
  printf("# batched vs scalar (dop853 1e-10): max |dx| %.3g m, |dv| %.3g m/s, comfort rel %.3g\n",
         ex, ev, ec);
  assert_true(ex <= 1e-8);
  assert_true(ev <= 1e-6);
  assert_true(ec <= 1e-6);
  collected_free(&sc);
  collected_free(&ref);

  /* follow mode: a chain of one-lane runs, against the scalar chain */
  s.cfg.mode = HD_SWEEP_FOLLOW;
  s.cfg.direction = HD_DIR_BOTH;
  s.cfg.points = 7;
  s.cfg.comfort = 0;
  collected fb, fs;
  memset(&fb, 0, sizeof fb);
  memset(&fs, 0, sizeof fs);
  s.cfg.engine = HD_SWEEP_ENGINE_BATCH;
  hd_sweep *swf = make(&s);
  assert_int_equal(run_collect(swf, &fb, NULL), HD_OK);
  hd_sweep_free(swf);
  s.cfg.engine = HD_SWEEP_ENGINE_SCALAR;
  swf = make(&s);
  assert_int_equal(run_collect(swf, &fs, NULL), HD_OK);
  hd_sweep_free(swf);
  assert_int_equal(fb.n, 14);
  double ef = 0.0;
  for (long i = 0; i < 14; ++i) {
    assert_int_equal(fb.r[i].index, fs.r[i].index);
    if (i > 0)
      assert_memory_equal(fb.r[i].x_start, fb.r[i - 1].x_final, sizeof fb.r[i].x_start);
    for (long k = 0; k < fb.r[i].nsec; ++k)
      ef = fmax(ef, fabs(fb.r[i].poincare[4 * k] - fs.r[i].poincare[4 * k]));
  }
  printf("# follow both, batched vs scalar: max |dx_s| %.3g m\n", ef);
  assert_true(ef <= 1e-8);
  collected_free(&fb);
  collected_free(&fs);

  /* a point that leaves the valid region is a result */
  setup_default(&s, 100, 10);
  s.cfg.engine = HD_SWEEP_ENGINE_BATCH;
  s.cfg.param = HD_PARAM_HEIGHT;
  s.cfg.unit_div = hd_param_info_get(HD_PARAM_HEIGHT)->user_div;
  s.cfg.from = 5;
  s.cfg.to = 30;
  s.cfg.points = 2;
  s.rp.speed = 50.6 / 3.6;
  hd_sweep *swd = make(&s);
  collected cd;
  memset(&cd, 0, sizeof cd);
  assert_int_equal(run_collect(swd, &cd, NULL), HD_OK);
  assert_int_equal(cd.r[0].status, HD_OK);
  assert_int_equal(cd.r[1].status, HD_EDIVERGED);
  assert_int_equal(cd.r[1].summary.motion, HD_MOTION_DIVERGED);
  assert_non_null(cd.r[1].why);
  collected_free(&cd);
  hd_sweep_free(swd);

  /* a bad batched configuration is refused at hd_sweep_alloc */
  setup_default(&s, 10, 10);
  s.cfg.engine = HD_SWEEP_ENGINE_BATCH;
  s.cfg.batch.method = HD_BATCH_RK6; /* scalar twin only */
  char err[256] = "";
  assert_null(hd_sweep_alloc(&s.cfg, &s.vp, &s.rp, &s.sc, &s.spec, err, sizeof err));
  assert_non_null(strstr(err, "batched method"));
  s.cfg.batch.method = HD_BATCH_DP8;
  s.cfg.batch.block_lanes = 12;
  assert_null(hd_sweep_alloc(&s.cfg, &s.vp, &s.rp, &s.sc, &s.spec, err, sizeof err));
  s.cfg.batch.block_lanes = 64;
  s.cfg.engine = 7;
  assert_null(hd_sweep_alloc(&s.cfg, &s.vp, &s.rp, &s.sc, &s.spec, err, sizeof err));
  assert_non_null(strstr(err, "engine"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_values_and_params),
      cmocka_unit_test(test_speed_sweep_matches_single_runs),
      cmocka_unit_test(test_threads_bit_identical),
      cmocka_unit_test(test_comfort_in_sweep),
      cmocka_unit_test(test_follow_modes),
      cmocka_unit_test(test_run_range),
      cmocka_unit_test(test_duty_and_vehicle_sweeps),
      cmocka_unit_test(test_invalid_and_diverged_points),
      cmocka_unit_test(test_summary_hook_and_stops),
      cmocka_unit_test(test_progress_and_errors),
      cmocka_unit_test(test_batched_engine),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
