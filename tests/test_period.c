/*
 * test_period.c - period detection and transient diagnosis on synthetic Poincare
 * sequences whose answer is known by construction.
 *
 * Compares with:
 *  - exact period-N orbits (N = 1, 2, 3, 7, 64) with noise below the tolerance: the
 *    smallest period is N; with noise above it, none; too short a window, none;
 *  - a quasi-periodic sequence (golden-mean rotation): no period, no contraction;
 *  - a geometric approach rho^k with a Floquet rotation toward a period-2 orbit: decay
 *    detected with rate rho (per period) within 1 %, the window unsettled, and the
 *    predicted extension gets the window periodic (checked by generating it);
 *  - a transient that has decayed to about twice the tolerance at the window's start:
 *    the period test alone is fooled into N = 14 (the rotation per period is 2 pi / 14),
 *    the late-period check exposes it (period 1 in the last half, unsettled);
 *  - hd_period_tolerance's closed form, and every error code.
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
#define NMAX 4000

static double X[4 * NMAX];
static const double TOL[4] = {1e-9, 1e-7, 1e-9, 1e-7};

/* deterministic pseudo-noise in [-1, 1] */
static double noise(unsigned long *s) {
  *s = *s * 6364136223846793005ul + 1442695040888963407ul;
  return (double)(*s >> 11) / 4503599627370496.0 - 1.0;
}

/* period-N orbit: the points of a closed curve, plus noise of amplitude eps * tol */
static void orbit(int N, size_t n, double eps, unsigned long seed) {
  unsigned long s = seed;
  for (size_t k = 0; k < n; ++k) {
    double ph = 2.0 * PI * (double)(k % (size_t)N) / (double)N;
    X[4 * k + 0] = 1e-3 * cos(ph) + 2e-4 * sin(3.0 * ph);
    X[4 * k + 1] = 5e-2 * sin(ph);
    X[4 * k + 2] = 1e-4 * cos(2.0 * ph + 0.1);
    X[4 * k + 3] = 1e-2 * sin(ph + 0.7);
    for (int i = 0; i < 4; ++i)
      X[4 * k + (size_t)i] += eps * TOL[i] * noise(&s);
  }
}

static void test_exact_periods(void **state) {
  (void)state;
  const int Ns[] = {1, 2, 3, 7, 64};
  for (size_t i = 0; i < sizeof Ns / sizeof Ns[0]; ++i) {
    int N = Ns[i];
    orbit(N, 200, 0.45, 7u + (unsigned long)N); /* pair differences <= 0.9 tol */
    hd_period_result r;
    assert_int_equal(hd_detect_period(X, 200, 4, 64, TOL, &r), HD_OK);
    assert_int_equal(r.period, N);
    assert_true(r.residual <= 1.0);
    assert_int_equal(r.best, N);
    hd_contraction c;
    assert_int_equal(hd_contraction_estimate(X, 200, 4, 64, TOL, r.period, &c), HD_OK);
    assert_int_equal(c.settled, 1);
    assert_int_equal(c.period, N);
    /* noise above the tolerance: no period */
    orbit(N, 200, 3.0, 11u);
    assert_int_equal(hd_detect_period(X, 200, 4, 64, TOL, &r), HD_OK);
    assert_int_equal(r.period, 0);
    assert_true(r.residual > 1.0);
  }
  /* a window shorter than two periods cannot show the period */
  orbit(64, 127, 0.0, 1u);
  hd_period_result r;
  assert_int_equal(hd_detect_period(X, 127, 4, 64, TOL, &r), HD_OK);
  assert_int_equal(r.period, 0);
  assert_int_equal(r.max_tried, 63);
  /* max_period below the true period */
  orbit(7, 200, 0.0, 1u);
  assert_int_equal(hd_detect_period(X, 200, 4, 6, TOL, &r), HD_OK);
  assert_int_equal(r.period, 0);
}

static void test_quasiperiodic(void **state) {
  (void)state;
  const double g = 0.5 * (sqrt(5.0) - 1.0);
  const size_t n = 500;
  for (size_t k = 0; k < n; ++k) {
    double ph = 2.0 * PI * g * (double)k;
    X[4 * k + 0] = 1e-3 * cos(ph);
    X[4 * k + 1] = 5e-2 * sin(ph);
    X[4 * k + 2] = 1e-4 * cos(ph + 1.0);
    X[4 * k + 3] = 1e-2 * sin(ph + 2.0);
  }
  hd_period_result r;
  assert_int_equal(hd_detect_period(X, n, 4, 64, TOL, &r), HD_OK);
  assert_int_equal(r.period, 0);
  hd_contraction c;
  assert_int_equal(hd_contraction_estimate(X, n, 4, 64, TOL, 0, &c), HD_OK);
  assert_int_equal(c.settled, 1);
  assert_int_equal(c.decaying, 0);
}

/* x_k = P_{k mod 2} + A rho^k (rotation by theta per period) */
static void approach(size_t k0, size_t n, double A, double rho, double theta) {
  for (size_t j = 0; j < n; ++j) {
    size_t k = k0 + j;
    double sgn = (k % 2) ? 1.0 : -1.0;
    double amp = A * pow(rho, (double)k), ph = theta * (double)k;
    X[4 * j + 0] = 2e-3 * sgn + amp * 1e-9 * cos(ph);
    X[4 * j + 1] = 3e-2 * sgn + amp * 1e-7 * sin(ph);
    X[4 * j + 2] = 1e-4 * sgn + amp * 0.5e-9 * cos(ph + 0.4);
    X[4 * j + 3] = 1e-2 * sgn + amp * 0.5e-7 * sin(ph + 0.4);
  }
}

static void test_geometric_approach(void **state) {
  (void)state;
  const double rho = 0.97, theta = 0.45, A = 1e4;
  const size_t n = 300;
  approach(0, n, A, rho, theta);
  hd_period_result r;
  assert_int_equal(hd_detect_period(X, n, 4, 64, TOL, &r), HD_OK);
  assert_int_equal(r.period, 0);
  hd_contraction c;
  assert_int_equal(hd_contraction_estimate(X, n, 4, 64, TOL, r.period, &c), HD_OK);
  print_message("approach: settled %d period %d rate %.5f (exact %.5f) r %.4f remaining %.3g "
                "needed %ld\n",
                c.settled, c.period, c.rate, rho, c.fit_r, c.remaining, c.periods_needed);
  assert_int_equal(c.settled, 0);
  assert_int_equal(c.decaying, 1);
  assert_int_equal(c.period % 2, 0); /* period 2 or a multiple (same rate) */
  assert_true(fabs(c.rate - rho) < 0.01 * rho);
  assert_true(c.fit_r < -0.9);
  assert_true(c.periods_needed > 0);
  /* the predicted extension (with 20 % + 10 periods of slack) makes the window periodic */
  size_t shift = (size_t)((double)c.periods_needed * 1.2) + 10;
  approach(shift, n, A, rho, theta);
  assert_int_equal(hd_detect_period(X, n, 4, 64, TOL, &r), HD_OK);
  assert_int_equal(r.period, 2);
  assert_int_equal(hd_contraction_estimate(X, n, 4, 64, TOL, r.period, &c), HD_OK);
  assert_int_equal(c.settled, 1);
  /* ... and it was not grossly pessimistic: half of it does not suffice */
  approach(shift / 2, n, A, rho, theta);
  assert_int_equal(hd_detect_period(X, n, 4, 64, TOL, &r), HD_OK);
  assert_int_equal(r.period, 0);
}

static void test_dying_transient_fakes_period(void **state) {
  (void)state;
  /* Period-1 orbit plus a transient turning by 2 pi / 14 per period, rho = e^-0.035, of
   * amplitude 2.55 tol at the start: |1 - rho^14| = 0.39 < |1 - rho e^(i theta)| = 0.45,
   * so N = 14 passes where N = 1 fails on the first pairs. */
  const size_t n = 500;
  const double rho = exp(-0.035), theta = 2.0 * PI / 14.0, A = 2.55;
  for (size_t k = 0; k < n; ++k) {
    double amp = A * pow(rho, (double)k), ph = theta * (double)k;
    X[4 * k + 0] = 1e-3 + amp * TOL[0] * cos(ph);
    X[4 * k + 1] = 2e-2 + amp * TOL[1] * sin(ph);
    X[4 * k + 2] = 3e-4;
    X[4 * k + 3] = 1e-3;
  }
  hd_period_result r;
  assert_int_equal(hd_detect_period(X, n, 4, 64, TOL, &r), HD_OK);
  assert_int_equal(r.period, 14); /* fooled */
  hd_contraction c;
  assert_int_equal(hd_contraction_estimate(X, n, 4, 64, TOL, r.period, &c), HD_OK);
  print_message("dying transient: detected %d, contraction says settled %d period %d needed "
                "%ld\n",
                r.period, c.settled, c.period, c.periods_needed);
  assert_int_equal(c.settled, 0);
  assert_int_equal(c.period, 1);
  assert_true(c.periods_needed >= 1 && c.periods_needed < 100);
  /* after the suggested shift the window is period 1 */
  size_t sh = (size_t)c.periods_needed;
  assert_int_equal(hd_detect_period(X + 4 * sh, n - sh, 4, 64, TOL, &r), HD_OK);
  assert_int_equal(r.period, 1);
}

static void test_tolerance_and_errors(void **state) {
  (void)state;
  double s[8] = {1.0, -3.0, 0.0, 0.0, -2.0, 1.0, 0.0, 1e-20};
  double fl[4] = {0.1, 0.1, 1e-9, 0.0}, tol[4];
  hd_period_tolerance(s, 2, 4, 0.01, fl, tol);
  assert_true(tol[0] == 0.1);              /* max(0.01 * 2, 0.1) */
  assert_true(fabs(tol[1] - 0.1) < 1e-15); /* max(0.01 * 3, 0.1) */
  assert_true(tol[2] == 1e-9);
  assert_true(tol[3] == 0.01 * 1e-20);
  hd_period_tolerance(s, 2, 4, 0.1, NULL, tol);
  assert_true(fabs(tol[0] - 0.2) < 1e-15 && fabs(tol[1] - 0.3) < 1e-15);

  hd_period_result r;
  hd_contraction c;
  double bad[4] = {1e-9, 0.0, 1e-9, 1e-9};
  assert_int_equal(hd_detect_period(NULL, 10, 4, 8, TOL, &r), HD_EINVAL);
  assert_int_equal(hd_detect_period(X, 10, 0, 8, TOL, &r), HD_EINVAL);
  assert_int_equal(hd_detect_period(X, 10, 4, 0, TOL, &r), HD_EINVAL);
  assert_int_equal(hd_detect_period(X, 10, 4, 8, bad, &r), HD_EINVAL);
  assert_int_equal(hd_detect_period(X, 10, 4, 8, NULL, &r), HD_EINVAL);
  assert_int_equal(hd_detect_period(X, 10, 4, 8, TOL, NULL), HD_EINVAL);
  assert_int_equal(hd_contraction_estimate(X, 10, 4, 8, bad, 0, &c), HD_EINVAL);
  assert_int_equal(hd_contraction_estimate(NULL, 10, 4, 8, TOL, 0, &c), HD_EINVAL);
  assert_int_equal(hd_contraction_estimate(X, 10, 4, 0, TOL, 0, &c), HD_EINVAL);
  assert_int_equal(hd_contraction_estimate(X, 10, 4, 8, TOL, 0, NULL), HD_EINVAL);
  /* an empty window: nothing tried, no period */
  assert_int_equal(hd_detect_period(X, 0, 4, 8, TOL, &r), HD_OK);
  assert_int_equal(r.period, 0);
  assert_int_equal(r.max_tried, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_exact_periods),
      cmocka_unit_test(test_quasiperiodic),
      cmocka_unit_test(test_geometric_approach),
      cmocka_unit_test(test_dying_transient_fakes_period),
      cmocka_unit_test(test_tolerance_and_errors),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
