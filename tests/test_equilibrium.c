/*
 * test_equilibrium.c - static deflections (eqs. 5-7) and parameter validation.
 *
 * Compares: the corrected closed form of eq. (7) with Newton on eq. (5) (agreement to
 * 1e-12 relative); both with the residual of eq. (5) itself; eq. (6) with the residual of
 * the tire equation; the printed (typo) eq. (7) with eq. (5), which it does not satisfy.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "humpdyn/humpdyn.h"

/* Eq. (7) exactly as printed in the paper (two typos): k1^2 k2^3 inside U2 and
 * 6 k1 k2 - 2 k2^2 in the middle term's numerator. */
static double eq7_as_printed(const hd_vehicle_params *p) {
  double k1 = p->k1, k2 = p->k2, k3 = p->k3, w = p->ms * p->g;
  double u1 = -36 * k1 * k2 * k3 + 108 * w * k3 * k3 + 8 * k2 * k2 * k2;
  double rad = 4 * k1 * k1 * k1 * k3 - k1 * k1 * k2 * k2 * k2 - 18 * k1 * k2 * k3 * w +
               27 * w * w * k3 * k3 + 4 * w * k2 * k2 * k2;
  double u2 = 12 * sqrt(3.0) * k3 * sqrt(rad);
  double c = cbrt(u1 + u2);
  return c / (6 * k3) - (6 * k1 * k2 - 2 * k2 * k2) / (3 * k3 * c) + k2 / (3 * k3);
}

static double eq5_residual(const hd_vehicle_params *p, double d) {
  return p->k1 * d - p->k2 * d * d + p->k3 * d * d * d - p->ms * p->g;
}

static void test_closed_form_matches_newton(void **state) {
  (void)state;
  hd_vehicle_params p;
  hd_vehicle_params_default(&p);
  double dc = 0, dn = 0;
  assert_int_equal(hd_static_deflection_closed(&p, &dc), HD_OK);
  assert_int_equal(hd_static_deflection_newton(&p, 0.01, &dn), HD_OK);
  assert_true(fabs(dc - dn) <= 1e-12 * dn);
  /* docs/physics.md §3.3: 0.0800438 m */
  assert_true(fabs(dc - 0.0800438) < 5e-8);
  /* eq. (5) residual at round-off level relative to Ms g */
  assert_true(fabs(eq5_residual(&p, dn)) < 1e-12 * p.ms * p.g);
}

static void test_printed_eq7_is_wrong(void **state) {
  (void)state;
  hd_vehicle_params p;
  hd_vehicle_params_default(&p);
  double d = eq7_as_printed(&p);
  /* the paper's printed formula gives about 0.136 m ... */
  assert_true(fabs(d - 0.136) < 0.001);
  /* ... which leaves a residual of hundreds of newtons in eq. (5) */
  assert_true(fabs(eq5_residual(&p, d)) > 100.0);
}

static void test_tire_deflection(void **state) {
  (void)state;
  hd_vehicle_params p;
  hd_vehicle_params_default(&p);
  double du = hd_static_deflection_tire(&p);
  double kt = pow(100.0, p.n - 1.0) * p.ku;
  assert_true(fabs(kt * pow(du, p.n) - (p.ms + p.mu) * p.g) < 1e-12 * (p.ms + p.mu) * p.g);
  assert_true(fabs(du - 0.0164) < 1e-4); /* docs/physics.md §3.3: delta_u ~ 0.0164 m */
}

static void test_equilibrium_is_rest(void **state) {
  (void)state;
  /* x = 0 on flat road is an equilibrium: the right-hand side vanishes there. */
  hd_vehicle_params p;
  hd_vehicle_params_default(&p);
  hd_vehicle v;
  assert_int_equal(hd_vehicle_init(&v, &p, NULL, 0), HD_OK);
  double x[4] = {0, 0, 0, 0}, f[4];
  hd_vehicle_rhs(&v, x, 0.0, 0.0, hd_vehicle_mode(&v, x, 0.0, 0.0), f);
  for (int i = 0; i < 4; ++i) assert_true(fabs(f[i]) < 1e-12);
}

static void test_closed_form_on_other_parameters(void **state) {
  (void)state;
  /* Random-ish but monotone springs: closed form and Newton still agree. */
  hd_vehicle_params p;
  hd_vehicle_params_default(&p);
  const double k2s[] = {-150000, -50000, 0, 30000, 80000};
  const double mss[] = {150, 315, 600};
  for (size_t i = 0; i < 5; ++i)
    for (size_t j = 0; j < 3; ++j) {
      p.k2 = k2s[i];
      p.ms = mss[j];
      hd_vehicle v;
      assert_int_equal(hd_vehicle_init(&v, &p, NULL, 0), HD_OK);
      double dc = 0;
      if (hd_static_deflection_closed(&p, &dc) == HD_OK)
        assert_true(fabs(dc - v.delta_s) <= 1e-12 * v.delta_s);
      assert_true(fabs(eq5_residual(&p, v.delta_s)) < 1e-10 * p.ms * p.g);
    }
}

static void test_snap_through_refused(void **state) {
  (void)state;
  /* Spring force k3 d^3 - k2 d^2 + k1 d = 1e7 d (d - 0.05)(d - 0.1): zero at 0, 0.05 and
   * 0.1 m, local maximum ~ +481 N near d = 0.021 m, minimum ~ -481 N near 0.079 m.
   * Ms g = 98.1 N then has three positive roots: the spring would snap through. */
  hd_vehicle_params p;
  hd_vehicle_params_default(&p);
  p.k3 = 1e7;
  p.k2 = 1.5e6;
  p.k1 = 5e4;
  p.ms = 10.0;
  hd_vehicle v;
  char err[256] = "";
  int rc = hd_vehicle_init(&v, &p, err, sizeof err);
  assert_int_equal(rc, HD_EROOTS);
  assert_non_null(strstr(err, "positive roots"));
}

/* k3 = 0: eq. (5) is k1 d - k2 d^2 = Ms g, solved here by the quadratic formula. */
static void test_k3_zero(void **state) {
  (void)state;
  hd_vehicle_params p;
  hd_vehicle v;
  char err[256] = "";
  hd_vehicle_params_default(&p);
  const double w = p.ms * p.g;
  p.k3 = 0.0;
  p.k2 = 0.0; /* linear: d = Ms g / k1 */
  assert_int_equal(hd_vehicle_init(&v, &p, err, sizeof err), HD_OK);
  assert_true(fabs(v.delta_s - w / p.k1) <= 4e-16 * (w / p.k1));
  p.k2 = -73696.0; /* stiffening: the positive root of -k2 d^2 + k1 d - w = 0 */
  assert_int_equal(hd_vehicle_init(&v, &p, err, sizeof err), HD_OK);
  const double d = (-p.k1 + sqrt(p.k1 * p.k1 - 4.0 * p.k2 * w)) / (-2.0 * p.k2);
  assert_true(fabs(v.delta_s - d) <= 1e-14 * d);
  p.k2 = 100000.0; /* softening, k1^2 < 4 k2 w: no positive root */
  assert_int_equal(hd_vehicle_init(&v, &p, err, sizeof err), HD_EROOTS);
  assert_non_null(strstr(err, "no positive root"));
  p.k2 = 100.0; /* softening, k1^2 > 4 k2 w: two positive roots */
  assert_int_equal(hd_vehicle_init(&v, &p, err, sizeof err), HD_EROOTS);
  assert_non_null(strstr(err, "2 positive roots"));
}

static void test_bad_parameters(void **state) {
  (void)state;
  hd_vehicle_params p;
  hd_vehicle v;
  char err[256];
  double *fields[] = {&p.ms, &p.mu, &p.k1, &p.k3, &p.ku, &p.c1, &p.g};
  const char *names[] = {"ms", "mu", "k1", "k3", "ku", "c1", "g"};
  const double bad[] = {0.0, -1.0, NAN, INFINITY};
  for (size_t i = 0; i < sizeof fields / sizeof fields[0]; ++i)
    for (size_t b = 0; b < 4; ++b) {
      if (fields[i] == &p.k3 && bad[b] == 0.0) continue; /* k3 = 0: test_k3_zero */
      hd_vehicle_params_default(&p);
      *fields[i] = bad[b];
      err[0] = 0;
      assert_int_equal(hd_vehicle_init(&v, &p, err, sizeof err), HD_EINVAL);
      assert_non_null(strstr(err, names[i])); /* the message names the parameter */
    }
  hd_vehicle_params_default(&p);
  p.n = 3.5;
  assert_int_equal(hd_vehicle_init(&v, &p, err, sizeof err), HD_EINVAL);
  hd_vehicle_params_default(&p);
  p.c3 = -1;
  assert_int_equal(hd_vehicle_init(&v, &p, err, sizeof err), HD_EINVAL);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_closed_form_matches_newton),
      cmocka_unit_test(test_printed_eq7_is_wrong),
      cmocka_unit_test(test_tire_deflection),
      cmocka_unit_test(test_equilibrium_is_rest),
      cmocka_unit_test(test_closed_form_on_other_parameters),
      cmocka_unit_test(test_k3_zero),
      cmocka_unit_test(test_snap_through_refused),
      cmocka_unit_test(test_bad_parameters),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
