/*
 * test_zero_one.c - the 0-1 test for chaos (Gottwald & Melbourne 2009, correlation method
 * with the oscillatory term removed, K = median over 100 random c in (pi/5, 4 pi/5)).
 *
 * Compares with Gottwald & Melbourne's findings (SIAM J. Appl. Dyn. Syst. 8 (2009),
 * section 4): K ~ 1 for the logistic map at r = 4 and for a chaotic Lorenz series, K ~ 0
 * for periodic and quasi-periodic series. Thresholds here: K > 0.9 chaotic, K < 0.1
 * regular. Also: the same seed gives bit-identical K; a constant series is degenerate
 * (K = 0); every error code.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "humpdyn/chaos.h"
#include "humpdyn/humpdyn.h"

#define PI 3.14159265358979323846
#define N 2000

static double S[N];

static double K_of(const double *x, size_t n) {
  double K = hd_zero_one_K(x, n, 1);
  assert_true(isfinite(K));
  return K;
}

static void logistic(double r, double x0, size_t skip, double *out, size_t n) {
  double x = x0;
  for (size_t i = 0; i < skip; ++i)
    x = r * x * (1.0 - x);
  for (size_t i = 0; i < n; ++i) {
    x = r * x * (1.0 - x);
    out[i] = x;
  }
}

static void test_logistic_chaotic(void **state) {
  (void)state;
  logistic(4.0, 0.3, 100, S, N);
  double K = K_of(S, N);
  print_message("logistic r = 4: K = %.4f\n", K);
  assert_true(K > 0.9);
  /* r = 3.97, also chaotic (lambda ~ 0.44) */
  logistic(3.97, 0.3, 1000, S, N);
  K = K_of(S, N);
  print_message("logistic r = 3.97: K = %.4f\n", K);
  assert_true(K > 0.9);
}

static void test_logistic_periodic(void **state) {
  (void)state;
  /* r = 3.5: stable period-4 orbit; r = 3.83: the period-3 window */
  logistic(3.5, 0.3, 2000, S, N);
  double K = K_of(S, N);
  print_message("logistic r = 3.5 (period 4): K = %.4f\n", K);
  assert_true(K < 0.1);
  logistic(3.83, 0.3, 2000, S, N);
  K = K_of(S, N);
  print_message("logistic r = 3.83 (period 3): K = %.4f\n", K);
  assert_true(K < 0.1);
}

static void test_periodic_and_quasiperiodic_signals(void **state) {
  (void)state;
  /* period-7 signal with two harmonics */
  for (size_t i = 0; i < N; ++i) {
    double a = 2.0 * PI * (double)i / 7.0;
    S[i] = cos(a) + 0.5 * sin(2.0 * a + 0.3);
  }
  double K = K_of(S, N);
  print_message("period-7 signal: K = %.4f\n", K);
  assert_true(K < 0.1);
  /* quasi-periodic: two incommensurate frequencies (1 and sqrt 2, radians per sample) */
  for (size_t i = 0; i < N; ++i)
    S[i] = sin((double)i) + sin(sqrt(2.0) * (double)i);
  K = K_of(S, N);
  print_message("quasi-periodic sin(n) + sin(sqrt(2) n): K = %.4f\n", K);
  assert_true(K < 0.1);
  /* and a torus sampled stroboscopically: golden-mean rotation */
  const double g = 0.5 * (sqrt(5.0) - 1.0);
  for (size_t i = 0; i < N; ++i)
    S[i] = cos(2.0 * PI * g * (double)i) + 0.3 * cos(4.0 * PI * g * (double)i);
  K = K_of(S, N);
  print_message("quasi-periodic golden rotation: K = %.4f\n", K);
  assert_true(K < 0.1);
}

/* Lorenz x(t) sampled every 0.5 time units on the attractor, through the solver. */
typedef struct {
  double s, r, b;
} lorenz;
static void lz_rhs(void *c_, double t, const double *x, unsigned mode, double *f) {
  const lorenz *c = c_;
  (void)t;
  (void)mode;
  f[0] = c->s * (x[1] - x[0]);
  f[1] = x[0] * (c->r - x[2]) - x[1];
  f[2] = x[0] * x[1] - c->b * x[2];
}

static void test_lorenz_series(void **state) {
  (void)state;
  lorenz c = {10.0, 28.0, 8.0 / 3.0};
  hd_ode ode;
  memset(&ode, 0, sizeof ode);
  ode.dim = 3;
  ode.ctx = &c;
  ode.rhs = lz_rhs;
  hd_solver_config cfg;
  hd_solver_config_default(&cfg);
  cfg.rtol = 1e-9;
  cfg.atol = 1e-9;
  hd_solver *s = hd_solver_alloc(&cfg, 3, NULL, 0);
  assert_non_null(s);
  double x[3] = {1.0, 1.0, 1.0}, t = 0.0;
  assert_int_equal(hd_solver_run(s, &ode, &t, x, 50.0), HD_OK);
  for (size_t i = 0; i < N; ++i) {
    assert_int_equal(hd_solver_run(s, &ode, &t, x, 50.0 + 0.5 * (double)(i + 1)), HD_OK);
    S[i] = x[0];
  }
  hd_solver_free(s);
  double K = K_of(S, N);
  print_message("Lorenz x every 0.5: K = %.4f\n", K);
  assert_true(K > 0.9);
}

static void test_reproducible_and_degenerate(void **state) {
  (void)state;
  logistic(4.0, 0.3, 100, S, 500);
  hd_zero_one_workspace *w = hd_zero_one_alloc(N, 100);
  assert_non_null(w);
  hd_zero_one_opts o;
  hd_zero_one_opts_default(&o);
  hd_zero_one_result a, b, c;
  assert_int_equal(hd_zero_one_test(w, S, 500, &o, &a), HD_OK);
  assert_int_equal(hd_zero_one_test(w, S, 500, &o, &b), HD_OK);
  assert_true(memcmp(&a.K, &b.K, sizeof a.K) == 0); /* bit-identical */
  assert_int_equal(a.ncut, 50);
  assert_true(a.K_min <= a.K && a.K <= a.K_max);
  o.seed = 12345;
  assert_int_equal(hd_zero_one_test(w, S, 500, &o, &c), HD_OK);
  assert_true(c.K > 0.8); /* another set of c: still chaotic */
  assert_true(c.K != a.K);
  /* constant series: K = 0 by convention */
  for (size_t i = 0; i < 100; ++i)
    S[i] = 3.0;
  assert_int_equal(hd_zero_one_test(w, S, 100, &o, &a), HD_OK);
  assert_int_equal(a.degenerate, 1);
  assert_true(a.K == 0.0);
  /* constant within const_tol */
  for (size_t i = 0; i < 100; ++i)
    S[i] = 3.0 + 1e-12 * sin((double)i);
  o.const_tol = 1e-9;
  assert_int_equal(hd_zero_one_test(w, S, 100, &o, &a), HD_OK);
  assert_int_equal(a.degenerate, 1);
  hd_zero_one_free(w);
  hd_zero_one_free(NULL);
}

static void test_errors(void **state) {
  (void)state;
  hd_zero_one_workspace *w = hd_zero_one_alloc(100, 10);
  assert_non_null(w);
  assert_null(hd_zero_one_alloc(0, 10));
  assert_null(hd_zero_one_alloc(10, 0));
  hd_zero_one_opts o;
  hd_zero_one_opts_default(&o);
  hd_zero_one_result r;
  logistic(4.0, 0.3, 100, S, 200);
  o.nc = 10;
  assert_int_equal(hd_zero_one_test(w, S, 19, &o, &r), HD_EINVAL); /* too short */
  assert_true(isnan(r.K));
  assert_int_equal(hd_zero_one_test(w, S, 101, &o, &r), HD_EINVAL); /* beyond the workspace */
  o.nc = 11;
  assert_int_equal(hd_zero_one_test(w, S, 100, &o, &r), HD_EINVAL); /* nc beyond it */
  o.nc = 10;
  o.c_lo = 0.0;
  assert_int_equal(hd_zero_one_test(w, S, 100, &o, &r), HD_EINVAL);
  o.c_lo = 1.0;
  o.c_hi = 0.5;
  assert_int_equal(hd_zero_one_test(w, S, 100, &o, &r), HD_EINVAL);
  hd_zero_one_opts_default(&o);
  o.nc = 10;
  o.ncut = 100;
  assert_int_equal(hd_zero_one_test(w, S, 100, &o, &r), HD_EINVAL);
  o.ncut = 0;
  S[5] = NAN;
  assert_int_equal(hd_zero_one_test(w, S, 100, &o, &r), HD_EINVAL);
  assert_int_equal(hd_zero_one_test(NULL, S, 100, &o, &r), HD_EINVAL);
  assert_int_equal(hd_zero_one_test(w, NULL, 100, &o, &r), HD_EINVAL);
  assert_true(isnan(hd_zero_one_K(S, 10, 1)));
  hd_zero_one_free(w);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_logistic_chaotic),
      cmocka_unit_test(test_logistic_periodic),
      cmocka_unit_test(test_periodic_and_quasiperiodic_signals),
      cmocka_unit_test(test_lorenz_series),
      cmocka_unit_test(test_reproducible_and_degenerate),
      cmocka_unit_test(test_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
