/*
 * test_regions.c - the region finder (hd_regions_find, docs/physics.md §4.8) on synthetic
 * classifiers whose boundaries are known by construction.
 *
 * Compares with:
 *  - a classifier that changes class at x = 0.3 and x = 0.71 (period-1, chaotic,
 *    period-2) on an 11-value grid over [0, 1]: three intervals in that order, each
 *    boundary inside its bracket [lo, hi] with hi - lo <= resolution, every classified
 *    value of the class the classifier gives it, the intervals' ends classified values
 *    of their class; the bisection steps per boundary are the smallest k with
 *    h / 2^k <= resolution (h the grid step), computed here independently; the same grid
 *    given in decreasing order gives the same result;
 *  - a narrow third class met by a midpoint: a bracket opens on each side of it, and
 *    both of its boundaries are located;
 *  - degenerate grids: one class (one interval, no bisection); a class change between
 *    every two grid values (every boundary located); a resolution larger than the grid
 *    step (no bisection, the brackets are the grid neighbours); two neighbours with no
 *    double between them (the bisection stops);
 *  - a callback that stops the finder, and every invalid argument.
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

typedef struct synth {
  double b1, b2; /* class changes: c0 below b1, c1 in [b1, b2), c2 from b2 */
  hd_region_class c[3];
  long calls, values; /* callback calls and values classified */
  double last;        /* the previous value asked within a call (increasing check) */
  int stop_at;        /* return 7 at this call (0: never) */
} synth;

static hd_region_class synth_class(const synth *s, double x) {
  return x < s->b1 ? s->c[0] : x < s->b2 ? s->c[1] : s->c[2];
}

static int synth_fn(void *ctx, size_t n, const double *v, hd_region_class *out) {
  synth *s = ctx;
  s->calls++;
  if (s->stop_at && s->calls == s->stop_at)
    return 7;
  for (size_t i = 0; i < n; i++) {
    if (i > 0)
      assert_true(v[i] > v[i - 1]); /* increasing within a round */
    out[i] = synth_class(s, v[i]);
    s->values++;
  }
  return 0;
}

static void synth_init(synth *s, double b1, double b2) {
  memset(s, 0, sizeof *s);
  s->b1 = b1;
  s->b2 = b2;
  s->c[0] = (hd_region_class){HD_MOTION_PERIODIC, 1, 0};
  s->c[1] = (hd_region_class){HD_MOTION_CHAOTIC, 0, 0};
  s->c[2] = (hd_region_class){HD_MOTION_PERIODIC, 2, 0};
}

/* grid of n values from a to b (b exactly at the end) and its classes */
static void grid(const synth *s, double a, double b, size_t n, double *v, hd_region_class *c) {
  for (size_t i = 0; i < n; i++) {
    v[i] = i + 1 == n ? b : a + (double)i * (b - a) / (double)(n - 1);
    c[i] = synth_class(s, v[i]);
  }
}

/* the smallest k with h / 2^k <= res (by repeated halving, as bisection does it) */
static long halvings(double h, double res) {
  long k = 0;
  while (h > res) {
    h *= 0.5;
    k++;
  }
  return k;
}

/* every classified value carries the classifier's class; intervals and brackets agree */
static void check_consistent(const synth *s, const hd_regions *r, double res) {
  for (size_t i = 0; i < r->ns; i++) {
    hd_region_class c = synth_class(s, r->s[i].value);
    assert_true(hd_region_class_same(&c, &r->s[i].cls));
    if (i > 0)
      assert_true(r->s[i].value > r->s[i - 1].value);
  }
  assert_int_equal(r->nbd + 1, r->niv);
  for (size_t i = 0; i < r->niv; i++) {
    hd_region_class a = synth_class(s, r->iv[i].from), b = synth_class(s, r->iv[i].to);
    assert_true(r->iv[i].from <= r->iv[i].to);
    assert_true(hd_region_class_same(&a, &r->iv[i].cls));
    assert_true(hd_region_class_same(&b, &r->iv[i].cls));
    if (i + 1 < r->niv) {
      assert_true(!hd_region_class_same(&r->iv[i].cls, &r->iv[i + 1].cls));
      assert_true(r->bd[i].lo == r->iv[i].to);
      assert_true(r->bd[i].hi == r->iv[i + 1].from);
      assert_true(r->bd[i].hi - r->bd[i].lo <= res);
    }
  }
}

/* The same motion and period inside and outside the physical range are two classes: the
 * interval where the motion leaves the range is its own, and its ends are bisected like
 * any other boundary (here at 0.237 and 0.613 on [0, 1], by the closed form of synth). */
static void test_outside_is_a_class(void **state) {
  (void)state;
  synth s;
  double v[11], res = 0.001;
  hd_region_class c[11];
  hd_regions r;
  synth_init(&s, 0.237, 0.613);
  s.c[1] = (hd_region_class){HD_MOTION_PERIODIC, 1, 1};
  s.c[2] = (hd_region_class){HD_MOTION_PERIODIC, 1, 0};
  grid(&s, 0.0, 1.0, 11, v, c);
  assert_int_equal(hd_regions_find(v, c, 11, res, synth_fn, &s, &r), HD_OK);
  assert_int_equal(r.niv, 3);
  assert_int_equal(r.iv[1].cls.outside, 1);
  assert_int_equal(r.iv[0].cls.outside, 0);
  assert_true(r.bd[0].lo < 0.237 && r.bd[0].hi >= 0.237);
  assert_true(r.bd[1].lo < 0.613 && r.bd[1].hi >= 0.613);
  check_consistent(&s, &r, res);
  hd_regions_free(&r);
}

static void test_two_boundaries(void **state) {
  (void)state;
  synth s;
  double v[11], res = 0.01;
  hd_region_class c[11];
  hd_regions r;
  synth_init(&s, 0.3, 0.71);
  grid(&s, 0.0, 1.0, 11, v, c);
  assert_int_equal(hd_regions_find(v, c, 11, res, synth_fn, &s, &r), HD_OK);
  check_consistent(&s, &r, res);
  assert_int_equal(r.niv, 3);
  assert_true(hd_region_class_same(&r.iv[0].cls, &s.c[0]));
  assert_true(hd_region_class_same(&r.iv[1].cls, &s.c[1]));
  assert_true(hd_region_class_same(&r.iv[2].cls, &s.c[2]));
  assert_true(r.iv[0].from == 0.0 && r.iv[2].to == 1.0);
  /* the known boundaries inside their brackets (lo of the class below, hi of above) */
  assert_true(r.bd[0].lo < 0.3 && 0.3 <= r.bd[0].hi);
  assert_true(r.bd[1].lo < 0.71 && 0.71 <= r.bd[1].hi);
  /* the middle within res/2 of the boundary */
  assert_true(fabs(0.5 * (r.bd[0].lo + r.bd[0].hi) - 0.3) <= 0.5 * res);
  assert_true(fabs(0.5 * (r.bd[1].lo + r.bd[1].hi) - 0.71) <= 0.5 * res);
  /* bisection steps: two brackets of one grid step each (0.2-0.3 and 0.7-0.8) */
  long k1 = halvings(v[3] - v[2], res), k2 = halvings(v[8] - v[7], res);
  assert_int_equal(k1, 4); /* 0.1 / 16 = 0.00625 <= 0.01 < 0.1 / 8 */
  assert_int_equal(r.steps, k1 + k2);
  assert_int_equal(s.values, r.steps);
  assert_int_equal(r.rounds, k1 > k2 ? k1 : k2);
  assert_int_equal(s.calls, r.rounds);
  assert_int_equal((long)r.ns, 11 + r.steps);
  /* ids: the grid's indices, then 11 + k in the order bisection asked */
  long seen[64] = {0};
  for (size_t i = 0; i < r.ns; i++) {
    assert_true(r.s[i].id >= 0 && r.s[i].id < (long)r.ns);
    seen[r.s[i].id]++;
    if (r.s[i].id < 11)
      assert_true(r.s[i].value == v[r.s[i].id]);
  }
  for (size_t i = 0; i < r.ns; i++)
    assert_int_equal(seen[i], 1);

  /* the grid in decreasing order: the same intervals and brackets */
  double w[11];
  hd_region_class wc[11];
  hd_regions q;
  for (int i = 0; i < 11; i++) {
    w[i] = v[10 - i];
    wc[i] = c[10 - i];
  }
  synth_init(&s, 0.3, 0.71);
  assert_int_equal(hd_regions_find(w, wc, 11, res, synth_fn, &s, &q), HD_OK);
  assert_int_equal(q.niv, r.niv);
  for (size_t i = 0; i < r.niv; i++) {
    assert_true(q.iv[i].from == r.iv[i].from && q.iv[i].to == r.iv[i].to);
    assert_true(hd_region_class_same(&q.iv[i].cls, &r.iv[i].cls));
  }
  assert_int_equal(q.steps, r.steps);
  hd_regions_free(&q);
  hd_regions_free(&r);
  hd_regions_free(&r); /* twice: safe */
}

/* a class narrower than the grid step, met by the midpoint 0.4375 of [0, 1] */
static void test_third_class(void **state) {
  (void)state;
  synth s;
  double v[2] = {0.0, 1.0}, res = 0.001;
  hd_region_class c[2];
  hd_regions r;
  synth_init(&s, 0.4, 0.46);
  c[0] = synth_class(&s, 0.0);
  c[1] = synth_class(&s, 1.0);
  assert_int_equal(hd_regions_find(v, c, 2, res, synth_fn, &s, &r), HD_OK);
  check_consistent(&s, &r, res);
  assert_int_equal(r.niv, 3);
  assert_true(hd_region_class_same(&r.iv[1].cls, &s.c[1]));
  assert_true(r.bd[0].lo < 0.4 && 0.4 <= r.bd[0].hi);
  assert_true(r.bd[1].lo < 0.46 && 0.46 <= r.bd[1].hi);
  hd_regions_free(&r);
}

static void test_one_class(void **state) {
  (void)state;
  synth s;
  double v[7];
  hd_region_class c[7];
  hd_regions r;
  synth_init(&s, 10.0, 20.0); /* everything below b1: one class */
  grid(&s, 2.0, 5.0, 7, v, c);
  assert_int_equal(hd_regions_find(v, c, 7, 0.01, synth_fn, &s, &r), HD_OK);
  assert_int_equal(r.niv, 1);
  assert_int_equal(r.nbd, 0);
  assert_null(r.bd);
  assert_true(r.iv[0].from == 2.0 && r.iv[0].to == 5.0);
  assert_int_equal(r.steps, 0);
  assert_int_equal(s.calls, 0);
  hd_regions_free(&r);
  /* a single value */
  assert_int_equal(hd_regions_find(v, c, 1, 0.01, synth_fn, &s, &r), HD_OK);
  assert_int_equal(r.niv, 1);
  assert_true(r.iv[0].from == 2.0 && r.iv[0].to == 2.0);
  hd_regions_free(&r);
}

/* class = parity of the nearest multiple of 0.1: a change between every two grid values */
static int alt_fn(void *ctx, size_t n, const double *v, hd_region_class *out) {
  long *values = ctx;
  for (size_t i = 0; i < n; i++) {
    long k = (long)floor(v[i] * 10.0 + 0.5);
    out[i] = k % 2 ? (hd_region_class){HD_MOTION_CHAOTIC, 0, 0} : (hd_region_class){HD_MOTION_PERIODIC, 1, 0};
    (*values)++;
  }
  return 0;
}

static void test_every_step(void **state) {
  (void)state;
  double v[11], res = 0.005;
  hd_region_class c[11];
  hd_regions r;
  long values = 0, expect = 0;
  for (int i = 0; i < 11; i++) {
    v[i] = i / 10.0;
    alt_fn(&values, 1, &v[i], &c[i]);
  }
  values = 0;
  assert_int_equal(hd_regions_find(v, c, 11, res, alt_fn, &values, &r), HD_OK);
  assert_int_equal(r.niv, 11);
  for (int i = 0; i < 10; i++) {
    double b = (i + 0.5) / 10.0; /* where the class changes */
    assert_true(r.bd[i].hi - r.bd[i].lo <= res);
    assert_true(r.bd[i].lo <= b + 1e-12 && b - 1e-12 <= r.bd[i].hi);
    assert_true(r.bd[i].lo >= v[i] && r.bd[i].hi <= v[i + 1]);
    assert_true(!hd_region_class_same(&r.iv[i].cls, &r.iv[i + 1].cls));
    expect += halvings(v[i + 1] - v[i], res);
  }
  assert_int_equal(r.steps, expect);
  assert_int_equal(values, expect);
  hd_regions_free(&r);
}

static void test_coarse_resolution(void **state) {
  (void)state;
  synth s;
  double v[11];
  hd_region_class c[11];
  hd_regions r;
  synth_init(&s, 0.3, 0.71);
  grid(&s, 0.0, 1.0, 11, v, c);
  assert_int_equal(hd_regions_find(v, c, 11, 0.5, synth_fn, &s, &r), HD_OK);
  assert_int_equal(r.steps, 0);
  assert_int_equal(s.calls, 0);
  assert_int_equal(r.niv, 3);
  /* the brackets are the grid neighbours around each change */
  assert_true(r.bd[0].lo == v[2] && r.bd[0].hi == v[3]);
  assert_true(r.bd[1].lo == v[7] && r.bd[1].hi == v[8]);
  hd_regions_free(&r);
  /* no classifier given: the same */
  assert_int_equal(hd_regions_find(v, c, 11, 0.01, NULL, NULL, &r), HD_OK);
  assert_int_equal(r.steps, 0);
  assert_int_equal(r.niv, 3);
  hd_regions_free(&r);
}

/* neighbours with no double between them: nothing to bisect, however fine res is */
static void test_adjacent_doubles(void **state) {
  (void)state;
  synth s;
  double v[2] = {1.0, nextafter(1.0, 2.0)};
  hd_region_class c[2];
  hd_regions r;
  synth_init(&s, v[1], 5.0);
  c[0] = synth_class(&s, v[0]);
  c[1] = synth_class(&s, v[1]);
  assert_int_equal(hd_regions_find(v, c, 2, 1e-300, synth_fn, &s, &r), HD_OK);
  assert_int_equal(r.niv, 2);
  assert_int_equal(r.steps, 0);
  hd_regions_free(&r);
}

static void test_stop_and_errors(void **state) {
  (void)state;
  synth s;
  double v[11];
  hd_region_class c[11];
  hd_regions r;
  synth_init(&s, 0.3, 0.71);
  grid(&s, 0.0, 1.0, 11, v, c);
  s.stop_at = 2;
  assert_int_equal(hd_regions_find(v, c, 11, 0.01, synth_fn, &s, &r), 7);
  assert_int_equal(s.calls, 2);
  assert_null(r.iv);
  assert_int_equal(r.niv, 0);
  s.stop_at = 0;
  assert_int_equal(hd_regions_find(v, c, 0, 0.01, synth_fn, &s, &r), HD_EINVAL);
  assert_int_equal(hd_regions_find(v, c, 11, 0.0, synth_fn, &s, &r), HD_EINVAL);
  assert_int_equal(hd_regions_find(v, c, 11, -1.0, synth_fn, &s, &r), HD_EINVAL);
  assert_int_equal(hd_regions_find(v, c, 11, NAN, synth_fn, &s, &r), HD_EINVAL);
  assert_int_equal(hd_regions_find(v, c, 11, INFINITY, synth_fn, &s, &r), HD_EINVAL);
  assert_int_equal(hd_regions_find(NULL, c, 11, 0.01, synth_fn, &s, &r), HD_EINVAL);
  assert_int_equal(hd_regions_find(v, NULL, 11, 0.01, synth_fn, &s, &r), HD_EINVAL);
  assert_int_equal(hd_regions_find(v, c, 11, 0.01, synth_fn, &s, NULL), HD_EINVAL);
  v[4] = NAN;
  assert_int_equal(hd_regions_find(v, c, 11, 0.01, synth_fn, &s, &r), HD_EINVAL);
  v[4] = 0.4;
  c[5].motion = (hd_motion)HD_MOTION_COUNT; /* not a motion */
  assert_int_equal(hd_regions_find(v, c, 11, 0.01, synth_fn, &s, &r), HD_EINVAL);
  assert_null(r.s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_two_boundaries),    cmocka_unit_test(test_third_class),
      cmocka_unit_test(test_one_class),         cmocka_unit_test(test_every_step),
      cmocka_unit_test(test_coarse_resolution), cmocka_unit_test(test_adjacent_doubles),
      cmocka_unit_test(test_stop_and_errors),   cmocka_unit_test(test_outside_is_a_class),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
