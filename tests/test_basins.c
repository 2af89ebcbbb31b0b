/*
 * test_basins.c - basins of attraction over a grid of initial states (basins.h), checked
 * against computations made here by other routes:
 *
 *  - the grid values (hd_basins_axis) against the closed form from + i (to - from)/(n - 1),
 *    the ends exact;
 *  - the coexistence of a period-1 and a period-2 attractor (symmetric damper, tire
 *    lift-off, 80 mm humps, 16.8 km/h; docs/physics.md §9.4): the groups' Poincare points
 *    are orbits of the Poincare map, checked by integrating them with hd_batch_run one
 *    and two periods (P(p0) = p1, P(p1) = p0 for the 2-cycle, P(q) = q for the fixed
 *    point) within 1e-8; lanes that end in either phase of the 2-cycle are one attractor
 *    (their last section taken from a separate hd_batch_run of the grid's lanes);
 *  - the result the same, bit for bit, for block sizes 8 and 1024 and 1 or 2 threads;
 *  - the refusals of hd_basins_check.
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

static void lift_model(hd_model *m) {
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  vp.symmetric_damper = 1;
  vp.tire_liftoff = 1;
  rp.height = 0.080;
  rp.speed = 16.8 / 3.6;
  assert_int_equal(hd_model_init(m, &vp, &rp, NULL, 0), HD_OK);
}

static void grid_of(const hd_model *m, hd_basins_grid *g, long n) {
  memset(g, 0, sizeof *g);
  g->ix = 0;
  g->iy = 1;
  g->x_from = -0.1;
  g->x_to = 0.1;
  g->y_from = -1.0;
  g->y_to = 1.0;
  g->nx = g->ny = n;
  hd_model_initial_state(m, g->base);
}

static void test_axis(void **state) {
  (void)state;
  assert_true(hd_basins_axis(-0.1, 0.3, 5, 0) == -0.1);
  assert_true(hd_basins_axis(-0.1, 0.3, 5, 4) == 0.3);
  for (long i = 1; i < 4; ++i)
    assert_true(fabs(hd_basins_axis(-0.1, 0.3, 5, i) - (-0.1 + 0.1 * (double)i)) <= 1e-16);
}

/* state after @p periods of the batched engine from @p x (t = 0, theta = 0) */
static void map_n(const hd_model *m, const hd_batch_config *bc, const double *x, long periods,
                  double *out) {
  hd_batch_workspace *w = hd_batch_alloc(1, periods);
  hd_run_spec spec;
  hd_batch_out o;
  assert_non_null(w);
  hd_run_spec_default(&spec);
  spec.transient = 0;
  spec.record = periods;
  spec.samples_per_period = 0;
  assert_int_equal(hd_batch_run(w, bc, 1, m, x, &spec, &o, NULL), HD_OK);
  assert_int_equal(o.status[0], HD_OK);
  memcpy(out, o.x_final, 4 * sizeof *out);
  hd_batch_free(w);
}

static double dist(const double *a, const double *b) {
  double d = 0;
  for (int c = 0; c < 4; ++c)
    d = fmax(d, fabs(a[c] - b[c]));
  return d;
}

static void test_coexistence(void **state) {
  (void)state;
  hd_model m;
  hd_basins_grid g;
  hd_classify_opts co;
  hd_basins_opts o;
  hd_batch_config bc;
  hd_basins_result r;
  lift_model(&m);
  grid_of(&m, &g, 7);
  hd_classify_opts_default(&co);
  hd_basins_opts_default(&o);
  hd_batch_config_default(&bc);
  bc.threads = 2;
  char err[256];
  assert_int_equal(hd_basins_run(&m, &bc, &co, &g, &o, &r, err, sizeof err), HD_OK);
  const hd_basins_group *p1 = NULL, *p2 = NULL;
  long sum = 0;
  for (size_t k = 0; k < r.ngroups; ++k) {
    const hd_basins_group *gr = &r.group[k];
    assert_int_equal(gr->label, (int)k + 1);
    if (k > 0)
      assert_true(gr->count <= r.group[k - 1].count);
    sum += gr->count;
    if (gr->motion == HD_MOTION_PERIODIC && gr->period == 1)
      p1 = gr;
    if (gr->motion == HD_MOTION_PERIODIC && gr->period == 2)
      p2 = gr;
  }
  assert_int_equal(sum, 49);
  assert_non_null(p1);
  assert_non_null(p2);
  /* the points are orbits of the Poincare map */
  double x[4];
  map_n(&m, &bc, p1->points[0], 1, x);
  assert_true(dist(x, p1->points[0]) <= 1e-8);
  map_n(&m, &bc, p2->points[0], 1, x);
  assert_true(dist(x, p2->points[1]) <= 1e-8);
  map_n(&m, &bc, p2->points[1], 1, x);
  assert_true(dist(x, p2->points[0]) <= 1e-8);
  assert_true(dist(p2->points[0], p2->points[1]) > 1e-3); /* a true 2-cycle */
  assert_true(p2->points[0][0] <= p2->points[1][0]);      /* from the smallest x_s */
  /* the lanes of the 2-cycle end in both phases, and are one attractor */
  hd_batch_workspace *w = hd_batch_alloc(49, co.record);
  hd_model *ms = malloc(49 * sizeof *ms);
  double *x0 = malloc(49 * 4 * sizeof *x0);
  assert_non_null(w);
  assert_non_null(ms);
  assert_non_null(x0);
  for (long i = 0; i < 49; ++i) {
    ms[i] = m;
    memcpy(x0 + 4 * i, g.base, sizeof g.base);
    x0[4 * i] = hd_basins_axis(g.x_from, g.x_to, g.nx, i % g.nx);
    x0[4 * i + 1] = hd_basins_axis(g.y_from, g.y_to, g.ny, i / g.nx);
  }
  hd_run_spec spec;
  hd_batch_out out;
  hd_run_spec_default(&spec);
  spec.transient = co.transient;
  spec.record = co.record;
  spec.samples_per_period = 0;
  assert_int_equal(hd_batch_run(w, &bc, 49, ms, x0, &spec, &out, NULL), HD_OK);
  int phase[2] = {0, 0};
  for (long i = 0; i < 49; ++i) {
    if (r.label[i] != p2->label)
      continue;
    const double *last = out.sections + ((size_t)i * (size_t)co.record + (size_t)co.record - 1) * 4;
    int q = dist(last, p2->points[0]) <= 1e-6 ? 0 : 1;
    assert_true(dist(last, p2->points[q]) <= 1e-6);
    phase[q]++;
  }
  assert_true(phase[0] > 0 && phase[1] > 0);
  hd_batch_free(w);
  free(ms);
  free(x0);
  /* bit-identical for another block size and thread count */
  hd_basins_result r2;
  o.block = 8;
  bc.threads = 1;
  assert_int_equal(hd_basins_run(&m, &bc, &co, &g, &o, &r2, err, sizeof err), HD_OK);
  assert_int_equal(r2.ngroups, r.ngroups);
  assert_memory_equal(r2.label, r.label, 49 * sizeof *r.label);
  for (size_t k = 0; k < r.ngroups; ++k) {
    assert_int_equal(r2.group[k].count, r.group[k].count);
    assert_memory_equal(r2.group[k].points, r.group[k].points, sizeof r.group[k].points);
  }
  hd_basins_result_free(&r2);
  hd_basins_result_free(&r);
}

static void test_refusals(void **state) {
  (void)state;
  hd_model m;
  hd_basins_grid g;
  hd_classify_opts co;
  hd_basins_opts o;
  hd_basins_result r;
  hd_batch_config bc;
  char err[256];
  lift_model(&m);
  hd_classify_opts_default(&co);
  hd_basins_opts_default(&o);
  hd_batch_config_default(&bc);
  grid_of(&m, &g, 3);
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_OK);
  g.iy = 0;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  grid_of(&m, &g, 3);
  g.x_to = g.x_from;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  grid_of(&m, &g, 3);
  g.y_from = NAN;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  grid_of(&m, &g, 1);
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  grid_of(&m, &g, 3);
  g.base[3] = INFINITY;
  assert_int_equal(hd_basins_run(&m, &bc, &co, &g, &o, &r, err, sizeof err), HD_EINVAL);
  assert_null(r.label);
  grid_of(&m, &g, 3);
  co.transient_auto = 1;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  co.transient_auto = 0;
  co.max_period = 65;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  co.max_period = 64;
  co.record = 19;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  co.record = 500;
  o.match_tol = 0;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  hd_basins_opts_default(&o);
  o.block = 7;
  assert_int_equal(hd_basins_check(&g, &co, &o, err, sizeof err), HD_EINVAL);
  assert_true(hd_basins_bytes(&g, &co, &o) == 0);
  hd_basins_opts_default(&o);
  assert_true(hd_basins_bytes(&g, &co, &o) > 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_axis),
      cmocka_unit_test(test_coexistence),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
