/*
 * test_floquet.c - periodic orbits and Floquet multipliers (floquet.h), each checked
 * against something computed here by another route:
 *
 *  - hd_eigenvalues against GSL's gsl_eigen_nonsymm (Francis QR) on fixed pseudo-random
 *    matrices of sizes 1..8, and on a matrix built with known eigenvalues;
 *  - the linear single-degree-of-freedom body (hd_vehicle_sdof, k2 = k3 = c2 = 0) over the
 *    rectangular humps: its fixed point from the closed-form period map (sdof_closed.c)
 *    and its multipliers exp((-a/2 +- i beta) T), beta = sqrt(b - a^2/4), in closed form;
 *  - the quarter car at 50 km/h: the monodromy matrix against central differences of the
 *    Poincare map computed by plain trajectory runs (hd_trajectory_run: the base solver,
 *    no variational equations, no saltation matrices), lambda1 against the Lyapunov code
 *    (hd_lyapunov_model, its own run and renormalisation), the period-2 multipliers
 *    against the squares of the period-1 ones;
 *  - the refusals: a period out of range, and a Newton that cannot converge (exit status
 *    HD_ENOCONV with its residual).
 */
#include <complex.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_matrix.h>

#include "humpdyn/humpdyn.h"
#include "sdof_closed.h"

/* sort eigenvalues by decreasing modulus, then by imaginary part (as hd_floquet_result) */
typedef struct ev {
  double re, im;
} ev;
static int ev_cmp(const void *a, const void *b) {
  const ev *x = a, *y = b;
  double mx = hypot(x->re, x->im), my = hypot(y->re, y->im);
  if (fabs(mx - my) > 1e-9 * fmax(mx, my))
    return mx < my ? 1 : -1;
  return x->im < y->im ? 1 : (x->im > y->im ? -1 : 0);
}

static void test_eigen_against_gsl(void **state) {
  (void)state;
  uint64_t seed = 12345;
  for (size_t n = 1; n <= 8; ++n)
    for (int rep = 0; rep < 20; ++rep) {
      double A[64];
      for (size_t i = 0; i < n * n; ++i) {
        seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
        A[i] = (double)(seed >> 11) / 9007199254740992.0 * 2.0 - 1.0;
      }
      ev mine[8], ref[8];
      double re[8], im[8];
      assert_int_equal(hd_eigenvalues(n, A, re, im), HD_OK);
      for (size_t i = 0; i < n; ++i)
        mine[i] = (ev){re[i], im[i]};
      gsl_matrix *g = gsl_matrix_alloc(n, n);
      for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < n; ++j)
          gsl_matrix_set(g, i, j, A[i * n + j]);
      gsl_vector_complex *e = gsl_vector_complex_alloc(n);
      gsl_eigen_nonsymm_workspace *ws = gsl_eigen_nonsymm_alloc(n);
      assert_int_equal(gsl_eigen_nonsymm(g, e, ws), 0);
      for (size_t i = 0; i < n; ++i) {
        gsl_complex z = gsl_vector_complex_get(e, i);
        ref[i] = (ev){GSL_REAL(z), GSL_IMAG(z)};
      }
      gsl_eigen_nonsymm_free(ws);
      gsl_vector_complex_free(e);
      gsl_matrix_free(g);
      qsort(mine, n, sizeof *mine, ev_cmp);
      qsort(ref, n, sizeof *ref, ev_cmp);
      for (size_t i = 0; i < n; ++i)
        assert_true(hypot(mine[i].re - ref[i].re, mine[i].im - ref[i].im) <= 1e-10);
    }
  /* known eigenvalues: S diag-blocks(r cos t, r sin t; 0.3; -0.05) S^-1 with S unit lower
   * triangular (its inverse by forward substitution, exact for these small integers) */
  const double r = 0.9, t = 0.7;
  double D[16] = {r * cos(t), -r * sin(t), 0,   0, r * sin(t), r * cos(t), 0, 0,
                  0,          0,           0.3, 0, 0,          0,          0, -0.05};
  const double S[16] = {1, 0, 0, 0, 2, 1, 0, 0, -1, 3, 1, 0, 4, -2, 1, 1};
  double Si[16] = {0}, SD[16] = {0}, A[16] = {0};
  for (int c = 0; c < 4; ++c) /* columns of S^-1 */
    for (int i = 0; i < 4; ++i) {
      double acc = (i == c) ? 1.0 : 0.0;
      for (int j = 0; j < i; ++j)
        acc -= S[i * 4 + j] * Si[j * 4 + c];
      Si[i * 4 + c] = acc;
    }
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        SD[i * 4 + j] += S[i * 4 + k] * D[k * 4 + j];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k)
        A[i * 4 + j] += SD[i * 4 + k] * Si[k * 4 + j];
  double re[4], im[4];
  assert_int_equal(hd_eigenvalues(4, A, re, im), HD_OK);
  ev got[4];
  for (int i = 0; i < 4; ++i)
    got[i] = (ev){re[i], im[i]};
  qsort(got, 4, sizeof *got, ev_cmp);
  const ev want[4] = {{r * cos(t), r * sin(t)}, {r * cos(t), -r * sin(t)}, {0.3, 0}, {-0.05, 0}};
  for (int i = 0; i < 4; ++i)
    assert_true(hypot(got[i].re - want[i].re, got[i].im - want[i].im) <= 1e-12);
}

static void solver_cfg(const hd_model *m, hd_solver_config *cfg) {
  hd_solver_config_default(cfg);
  cfg->rtol = 1e-11;
  cfg->atol = 1e-13;
  hd_model_solver_config(m, cfg);
}

/* The linear body: fixed point within 1e-12 m, 1e-11 m/s of the closed form (the solver at
 * rtol 1e-11 on x ~ 2e-3 m); multipliers within 1e-8 of exp((-a/2 +- i beta) T) (the
 * monodromy by the variational equations, the same accuracy). */
static void test_sdof_closed_form(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  vp.model = HD_VEHICLE_SDOF;
  vp.k2 = vp.k3 = vp.c2 = 0.0;
  const double kmhs[] = {30.0, 50.0};
  for (int q = 0; q < 2; ++q) {
    rp.speed = kmhs[q] / 3.6;
    hd_model m;
    assert_int_equal(hd_model_init(&m, &vp, &rp, NULL, 0), HD_OK);
    hd_solver_config cfg;
    solver_cfg(&m, &cfg);
    hd_floquet_opts o;
    hd_floquet_opts_default(&o);
    o.transient = 5; /* far from settled: Newton has work to do */
    hd_floquet_result r;
    char err[200];
    assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &o, &r, err, sizeof err), HD_OK);
    sdof_lin L = sdof_lin_of(&m);
    double xs[2];
    sdof_fixed_point(&L, xs);
    const double al = 0.5 * L.a, be = sqrt(L.b - al * al), T = m.road.period;
    const double complex mu = cexp((-al + I * be) * T);
    print_message("sdof %.0f km/h: %d Newton steps, residual %.1e; x* %.9e %.9e (closed form "
                  "%.9e %.9e); mu1 %.9f%+.9fi (closed form %.9f%+.9fi)\n",
                  kmhs[q], r.iterations, r.residual, r.x[0], r.x[1], xs[0], xs[1], r.mu_re[0],
                  r.mu_im[0], creal(mu), cimag(mu));
    assert_true(r.iterations >= 1);
    assert_true(fabs(r.x[0] - xs[0]) <= 1e-12);
    assert_true(fabs(r.x[1] - xs[1]) <= 1e-11);
    assert_true(cabs(r.mu_re[0] + I * r.mu_im[0] - mu) <= 1e-8);
    assert_true(cabs(r.mu_re[1] + I * r.mu_im[1] - conj(mu)) <= 1e-8);
    assert_true(r.stable);
    assert_true(fabs(r.lambda1 + al) <= 1e-7 * al);
  }
}

typedef struct last {
  double x[4];
} last;

static int on_sec(void *ctx, long k, double t, const double *x) {
  (void)k;
  (void)t;
  memcpy(((last *)ctx)->x, x, 4 * sizeof *x);
  return 0;
}

/* P(x): one period from x at t = 0 by a plain run (the road is T-periodic, so the section
 * time does not matter), the sample at t = T. */
static void poincare(const hd_model *m, hd_solver *s, const double *x, double *px) {
  hd_run_spec sp;
  hd_run_spec_default(&sp);
  sp.transient = 1;
  sp.record = 1;
  last l;
  hd_sinks sk = {0};
  sk.ctx = &l;
  sk.section = on_sec;
  hd_run_result res;
  assert_int_equal(hd_trajectory_run(m, s, x, &sp, &sk, &res), HD_OK);
  memcpy(px, l.x, 4 * sizeof *px);
}

static void test_quarter_car(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  hd_model m;
  assert_int_equal(hd_model_init(&m, &vp, &rp, NULL, 0), HD_OK);
  hd_solver_config cfg;
  solver_cfg(&m, &cfg);
  hd_floquet_opts o;
  hd_floquet_opts_default(&o);
  hd_floquet_result r;
  char err[200];
  assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &o, &r, err, sizeof err), HD_OK);
  assert_true(r.residual <= o.tol);
  assert_true(r.ncross >= 1); /* the orbit crosses the c3/c4 switch: saltation matters */

  /* the fixed point is one: P(x*) = x* by a plain run */
  hd_solver *s = hd_solver_alloc(&cfg, 4, NULL, 0);
  double px[4], dmax = 0.0;
  poincare(&m, s, r.x, px);
  for (int i = 0; i < 4; ++i)
    dmax = fmax(dmax, fabs(px[i] - r.x[i]));
  assert_true(dmax <= 1e-10);

  /* M against central differences of P: h = 1e-6 of each component's scale; the
   * difference quotient's truncation error is ~h^2 |P'''| and its round-off ~rtol |x| / h
   * (1e-11 / 1e-6). Compared in the scaled norm, column by column against the column's
   * largest entry: observed 1e-7, bound 1e-6 */
  hd_model_lyap ml;
  hd_model_lyap_system(&m, 0.0, &ml);
  double worst = 0.0;
  for (int k = 0; k < 4; ++k) {
    const double h = 1e-6 * ml.scale[k];
    double xp[4], xm[4], pp[4], pm[4];
    memcpy(xp, r.x, sizeof xp);
    memcpy(xm, r.x, sizeof xm);
    xp[k] += h;
    xm[k] -= h;
    poincare(&m, s, xp, pp);
    poincare(&m, s, xm, pm);
    double col = 0.0, d = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double fd = (pp[i] - pm[i]) / (2.0 * h);
      col = fmax(col, fabs(r.M[i * 4 + k]) * ml.scale[k] / ml.scale[i]);
      d = fmax(d, fabs(fd - r.M[i * 4 + k]) * ml.scale[k] / ml.scale[i]);
    }
    worst = fmax(worst, d / col);
  }
  print_message("quarter car 50 km/h: |mu| %.6f %.6f %.6f %.6f, lambda1 %.6f 1/s; M against "
                "finite differences of P: %.1e of the column\n",
                r.mu_abs[0], r.mu_abs[1], r.mu_abs[2], r.mu_abs[3], r.lambda1, worst);
  assert_true(worst <= 1e-6);
  hd_solver_free(s);

  /* lambda1 against the Lyapunov code's estimate over 2000 periods (its uncertainty: the
   * larger of half the spread and two standard errors, as the lyapunov command) */
  hd_lyap_workspace *w = hd_lyap_alloc(&cfg, 4, 1, NULL, 0);
  hd_lyap_opts lo;
  hd_lyap_opts_default(&lo);
  lo.n_transient = 20;
  lo.n_record = 2000;
  double x0[4];
  hd_model_initial_state(&m, x0);
  hd_lyap_result lr;
  assert_int_equal(hd_lyapunov_model(w, &m, x0, 480, 0.0, &lo, &lr), HD_OK);
  hd_lyap_free(w);
  double unc = fmax(0.5 * lr.spread, 2.0 * lr.sem);
  print_message("lambda1: Floquet %.6f, Lyapunov %.6f +- %.6f 1/s\n", r.lambda1, lr.lambda[0], unc);
  assert_true(fabs(r.lambda1 - lr.lambda[0]) <= fmax(unc, 1e-3));

  /* period 2: the multipliers of P^2 are the squares of P's */
  hd_floquet_result r2;
  o.period = 2;
  assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &o, &r2, err, sizeof err), HD_OK);
  for (int i = 0; i < 4; ++i) {
    const double complex a = r.mu_re[i] + I * r.mu_im[i], b = r2.mu_re[i] + I * r2.mu_im[i];
    assert_true(cabs(a * a - b) <= 1e-7 * fmax(1.0, cabs(b)) ||
                cabs(conj(a * a) - b) <= 1e-7 * fmax(1.0, cabs(b)));
  }
  assert_true(fabs(r2.lambda1 - r.lambda1) <= 1e-6);
  for (int i = 0; i < 4; ++i)
    assert_true(fabs(r2.x[i] - r.x[i]) <= 1e-9);
}

static void test_refusals(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  hd_model m;
  assert_int_equal(hd_model_init(&m, &vp, &rp, NULL, 0), HD_OK);
  hd_solver_config cfg;
  solver_cfg(&m, &cfg);
  hd_floquet_opts o;
  hd_floquet_opts_default(&o);
  hd_floquet_result r;
  char err[200] = "";
  o.period = 0;
  assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &o, &r, err, sizeof err), HD_EINVAL);
  assert_non_null(strstr(err, "period 0"));
  o.period = HD_FLOQUET_MAX_PERIOD + 1;
  assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &o, &r, err, sizeof err), HD_EINVAL);
  /* from the paper's drop, one Newton step allowed: not converged, the residual said */
  hd_floquet_opts_default(&o);
  o.transient = 0;
  o.max_iter = 1;
  o.tol = 1e-14;
  assert_int_equal(hd_floquet_model(&m, &cfg, NULL, &o, &r, err, sizeof err), HD_ENOCONV);
  assert_true(r.residual > o.tol && isfinite(r.residual));
  assert_non_null(r.why);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_eigen_against_gsl),
      cmocka_unit_test(test_sdof_closed_form),
      cmocka_unit_test(test_quarter_car),
      cmocka_unit_test(test_refusals),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
