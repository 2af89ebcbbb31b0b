/*
 * floquet.c - periodic orbits of the stroboscopic map by Newton's method with the
 * monodromy matrix of the variational equations, and their Floquet multipliers
 * (floquet.h, docs/physics.md §9.1); a small nonsymmetric eigenvalue solver for them.
 */
#include <complex.h>
#include <float.h>
#include <math.h>
#include <string.h>

#include "humpdyn/floquet.h"
#include "floquet_internal.h"
#include "humpdyn/status.h"
#include "internal.h"

void hd_floquet_opts_default(hd_floquet_opts *o) {
  memset(o, 0, sizeof *o);
  o->period = 1;
  o->transient = 500;
  o->theta = 0.0;
  o->max_iter = 40;
  o->tol = 1e-9;
}

/* ---- eigenvalues ---------------------------------------------------------------------- */

/* Householder reduction of A (n x n, row-major, in place) to upper Hessenberg form. */
static void hessenberg(size_t n, double *A) {
  for (size_t k = 0; k + 2 < n; ++k) {
    double v[HD_LYAP_MAX_DIM] = {0}, alpha = 0.0;
    for (size_t i = k + 1; i < n; ++i)
      alpha += A[i * n + k] * A[i * n + k];
    alpha = sqrt(alpha);
    if (alpha == 0.0)
      continue;
    if (A[(k + 1) * n + k] > 0.0)
      alpha = -alpha;
    double vv = 0.0;
    for (size_t i = k + 1; i < n; ++i)
      v[i] = A[i * n + k];
    v[k + 1] -= alpha;
    for (size_t i = k + 1; i < n; ++i)
      vv += v[i] * v[i];
    if (vv == 0.0)
      continue;
    /* A <- H A H, H = I - 2 v v^T / (v^T v) */
    for (size_t j = 0; j < n; ++j) {
      double d = 0.0;
      for (size_t i = k + 1; i < n; ++i)
        d += v[i] * A[i * n + j];
      d *= 2.0 / vv;
      for (size_t i = k + 1; i < n; ++i)
        A[i * n + j] -= d * v[i];
    }
    for (size_t i = 0; i < n; ++i) {
      double d = 0.0;
      for (size_t j = k + 1; j < n; ++j)
        d += A[i * n + j] * v[j];
      d *= 2.0 / vv;
      for (size_t j = k + 1; j < n; ++j)
        A[i * n + j] -= d * v[j];
    }
  }
}

int hd_eigenvalues(size_t n, const double *A, double *re, double *im) {
  if (n < 1 || n > HD_LYAP_MAX_DIM || !A || !re || !im)
    return HD_EINVAL;
  double B[HD_LYAP_MAX_DIM * HD_LYAP_MAX_DIM];
  double complex H[HD_LYAP_MAX_DIM][HD_LYAP_MAX_DIM], ev[HD_LYAP_MAX_DIM];
  memcpy(B, A, n * n * sizeof *B);
  hessenberg(n, B);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      H[i][j] = (i > j + 1) ? 0.0 : B[i * n + j];
  long hi = (long)n - 1;
  int iter = 0, total = 0;
  while (hi >= 0) {
    if (hi == 0) {
      ev[0] = H[0][0];
      break;
    }
    long l = hi;
    while (l > 0) {
      double sc = cabs(H[l][l]) + cabs(H[l - 1][l - 1]);
      if (sc == 0.0)
        sc = 1.0;
      if (cabs(H[l][l - 1]) <= DBL_EPSILON * sc) {
        H[l][l - 1] = 0.0;
        break;
      }
      --l;
    }
    if (l == hi) { /* deflated */
      ev[hi] = H[hi][hi];
      --hi;
      iter = 0;
      continue;
    }
    if (++total > 200 * (int)n)
      return HD_ENOCONV;
    /* Wilkinson's shift from the trailing 2 x 2 block; an exceptional one now and then */
    const double complex a = H[hi - 1][hi - 1], b = H[hi - 1][hi], c = H[hi][hi - 1], d = H[hi][hi];
    const double complex tr = 0.5 * (a + d), disc = csqrt(tr * tr - (a * d - b * c));
    double complex mu = cabs(tr + disc - d) < cabs(tr - disc - d) ? tr + disc : tr - disc;
    if (++iter % 10 == 0)
      mu = d + 0.75 * cabs(H[hi][hi - 1]);
    /* one QR step on rows and columns l..hi of H - mu I, with Givens rotations */
    double complex gc[HD_LYAP_MAX_DIM], gs[HD_LYAP_MAX_DIM];
    for (long k = l; k <= hi; ++k)
      H[k][k] -= mu;
    for (long k = l; k < hi; ++k) {
      const double complex x = H[k][k], y = H[k + 1][k];
      const double r = hypot(cabs(x), cabs(y));
      const double complex cc = r > 0.0 ? x / r : 1.0, ss = r > 0.0 ? y / r : 0.0;
      gc[k] = cc;
      gs[k] = ss;
      for (long j = k; j <= hi; ++j) {
        const double complex p = H[k][j], q = H[k + 1][j];
        H[k][j] = conj(cc) * p + conj(ss) * q;
        H[k + 1][j] = -ss * p + cc * q;
      }
    }
    for (long k = l; k < hi; ++k) {
      const double complex cc = gc[k], ss = gs[k];
      const long top = k + 2 < hi ? k + 2 : hi;
      for (long i = l; i <= top; ++i) {
        const double complex p = H[i][k], q = H[i][k + 1];
        H[i][k] = p * cc + q * ss;
        H[i][k + 1] = -p * conj(ss) + q * conj(cc);
      }
    }
    for (long k = l; k <= hi; ++k)
      H[k][k] += mu;
  }
  for (size_t i = 0; i < n; ++i) {
    re[i] = creal(ev[i]);
    im[i] = cimag(ev[i]);
  }
  return HD_OK;
}

/* ---- Newton on the stroboscopic map ----------------------------------------------------- */

static double scaled_norm(size_t n, const double *r, const double *scale) {
  double acc = 0.0;
  for (size_t i = 0; i < n; ++i)
    acc += (r[i] / scale[i]) * (r[i] / scale[i]);
  return sqrt(acc);
}

int hd_linsolve(size_t n, double *A, double *b) {
  for (size_t k = 0; k < n; ++k) {
    size_t p = k;
    for (size_t i = k + 1; i < n; ++i)
      if (fabs(A[i * n + k]) > fabs(A[p * n + k]))
        p = i;
    if (!(fabs(A[p * n + k]) > 0.0))
      return 0;
    if (p != k) {
      for (size_t j = 0; j < n; ++j) {
        double t = A[k * n + j];
        A[k * n + j] = A[p * n + j];
        A[p * n + j] = t;
      }
      double t = b[k];
      b[k] = b[p];
      b[p] = t;
    }
    for (size_t i = k + 1; i < n; ++i) {
      double f = A[i * n + k] / A[k * n + k];
      for (size_t j = k; j < n; ++j)
        A[i * n + j] -= f * A[k * n + j];
      b[i] -= f * b[k];
    }
  }
  for (size_t k = n; k-- > 0;) {
    double acc = b[k];
    for (size_t j = k + 1; j < n; ++j)
      acc -= A[k * n + j] * b[j];
    b[k] = acc / A[k * n + k];
  }
  return 1;
}

/* P^N and its monodromy from x at t0; the residual P^N(x) - x and its scaled norm. */
static int evaluate(hd_lyap_workspace *w, const hd_model *m, double t0, double t1, const double *x,
                    hd_monodromy *md, double *r, double *rn, const char **why) {
  hd_model_lyap ml;
  hd_model_lyap_system(m, t0, &ml);
  int rc = hd_monodromy_ode(w, &ml.sys, t0, t1, 1, x, md);
  *why = rc == HD_EDIVERGED ? ml.ctx.why : NULL;
  if (rc != HD_OK)
    return rc;
  const size_t n = hd_model_dim(m);
  for (size_t i = 0; i < n; ++i)
    r[i] = md->x_end[i] - x[i];
  *rn = scaled_norm(n, r, ml.scale);
  return hd_isfinite(*rn) ? HD_OK : HD_EDIVERGED;
}

/* The transient from x0 to t0 on the base system. */
static int settle(const hd_solver_config *cfg, const hd_model *m, const double *x0, double t0,
                  double *x, const char **why) {
  hd_model_ode_ctx bc;
  hd_ode bode;
  hd_model_ode(m, &bc, 0.0, &bode);
  bc.judge_from = INFINITY;
  hd_solver *s = hd_solver_alloc(cfg, hd_model_dim(m), NULL, 0);
  if (!s)
    return HD_ENOMEM;
  hd_solver_set_ref_period(s, m->road.period);
  double t = 0.0;
  memcpy(x, x0, hd_model_dim(m) * sizeof *x);
  int rc = hd_solver_run(s, &bode, &t, x, t0);
  *why = rc == HD_EDIVERGED ? bc.why : NULL;
  hd_solver_free(s);
  return rc;
}

int hd_floquet_sections(const hd_model *m, const hd_solver_config *cfg, double theta, int period,
                        const double *x, double *pts) {
  if (!m || !cfg || !x || !pts || period < 1 || period > HD_FLOQUET_MAX_PERIOD)
    return HD_EINVAL;
  const size_t n = hd_model_dim(m);
  hd_solver_config c = *cfg;
  hd_model_solver_config(m, &c);
  const double t0 = theta * m->road.period;
  hd_model_ode_ctx bc;
  hd_ode ode;
  hd_model_ode(m, &bc, t0, &ode);
  bc.judge_from = INFINITY;
  hd_solver *s = hd_solver_alloc(&c, n, NULL, 0);
  if (!s)
    return HD_ENOMEM;
  hd_solver_set_ref_period(s, m->road.period);
  double t = t0, y[HD_STATE_MAX];
  memcpy(y, x, n * sizeof *y);
  memcpy(pts, x, n * sizeof *pts);
  int rc = HD_OK;
  for (int k = 1; rc == HD_OK && k < period; ++k) {
    rc = hd_solver_run(s, &ode, &t, y, ((double)k + theta) * m->road.period);
    memcpy(pts + (size_t)k * n, y, n * sizeof *y);
  }
  hd_solver_free(s);
  return rc;
}

int hd_floquet_multipliers(hd_floquet_result *res, double tau) {
  const size_t n = res->n;
  double re[HD_LYAP_MAX_DIM], im[HD_LYAP_MAX_DIM];
  int rc = hd_eigenvalues(n, res->M, re, im);
  if (rc != HD_OK)
    return rc;
  /* M is real: its complex eigenvalues come in conjugate pairs, which the complex QR
   * returns a rounding apart; each pair is made exactly conjugate (the mean of one and the
   * other's conjugate), so that its two multipliers share one modulus; a real eigenvalue
   * comes back with a rounding's imaginary part, which is dropped */
  int paired[HD_LYAP_MAX_DIM] = {0};
  for (size_t i = 0; i < n; ++i) {
    if (paired[i] || im[i] <= 0.0)
      continue;
    size_t best = n;
    double dbest = INFINITY;
    for (size_t j = 0; j < n; ++j) {
      if (j == i || paired[j] || im[j] >= 0.0)
        continue;
      double dj = hypot(re[j] - re[i], im[j] + im[i]);
      if (dj < dbest)
        best = j, dbest = dj;
    }
    if (best == n || dbest > 1e-8 * hypot(re[i], im[i]))
      continue;
    const double mr = 0.5 * (re[i] + re[best]), mi = 0.5 * (im[i] - im[best]);
    re[i] = re[best] = mr;
    im[i] = mi;
    im[best] = -mi;
    paired[i] = paired[best] = 1;
  }
  for (size_t i = 0; i < n; ++i) /* without a conjugate partner an eigenvalue is real */
    if (!paired[i])
      im[i] = 0.0;
  int used[HD_LYAP_MAX_DIM] = {0};
  for (size_t k = 0; k < n; ++k) {
    size_t best = n;
    for (size_t i = 0; i < n; ++i) {
      if (used[i])
        continue;
      double a = hypot(re[i], im[i]);
      double b = best < n ? hypot(re[best], im[best]) : -1.0;
      /* decreasing modulus; a conjugate pair: positive imaginary part first */
      if (best == n || a > b * (1.0 + 1e-12) || (fabs(a - b) <= 1e-12 * b && im[i] > im[best]))
        best = i;
    }
    used[best] = 1;
    res->mu_re[k] = re[best];
    res->mu_im[k] = im[best];
    res->mu_abs[k] = hypot(re[best], im[best]);
    res->mu_arg[k] = atan2(im[best], re[best]);
  }
  res->stable = res->mu_abs[0] < 1.0;
  res->lambda1 = log(res->mu_abs[0]) / tau;
  return HD_OK;
}

static int check_opts(const hd_model *m, const hd_solver_config *cfg, const hd_floquet_opts *o,
                      char *err, size_t errlen) {
  if (!m || !cfg || !o)
    return hd_fail(err, errlen, HD_EINVAL, "floquet: missing argument");
  if (o->period < 1 || o->period > HD_FLOQUET_MAX_PERIOD)
    return hd_fail(err, errlen, HD_EINVAL, "floquet: period %d: must be in [1, %d]", o->period,
                   HD_FLOQUET_MAX_PERIOD);
  if (o->transient < 0 || !(o->theta >= 0.0 && o->theta < 1.0) || o->max_iter < 1 ||
      !(o->tol > 0.0) || !hd_isfinite(o->tol))
    return hd_fail(err, errlen, HD_EINVAL,
                   "floquet: transient %ld >= 0, theta %g in [0, 1), max_iter %d >= 1 and tol "
                   "%g > 0 needed",
                   o->transient, o->theta, o->max_iter, o->tol);
  if (hd_model_dim(m) > HD_LYAP_MAX_DIM)
    return hd_fail(err, errlen, HD_EINVAL, "floquet: state dimension %zu above %d", hd_model_dim(m),
                   HD_LYAP_MAX_DIM);
  return HD_OK;
}

/* Newton from the settled x (in res->x) at res->t0; leaves the last evaluation in *md. */
static int newton(hd_lyap_workspace *w, const hd_model *m, const hd_floquet_opts *o, double t1,
                  hd_floquet_result *res, hd_monodromy *md) {
  const size_t n = res->n;
  double r[HD_LYAP_MAX_DIM], rn;
  int rc = evaluate(w, m, res->t0, t1, res->x, md, r, &rn, &res->why);
  for (res->iterations = 0; rc == HD_OK; ++res->iterations) {
    res->residual = rn;
    memcpy(res->residual_si, r, n * sizeof *r);
    if (rn <= o->tol)
      return HD_OK;
    if (res->iterations >= o->max_iter)
      return HD_ENOCONV;
    /* (M - I) dx = -r */
    double A[HD_LYAP_MAX_DIM * HD_LYAP_MAX_DIM], dx[HD_LYAP_MAX_DIM];
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j)
        A[i * n + j] = md->M[i * n + j] - (i == j ? 1.0 : 0.0);
      dx[i] = -r[i];
    }
    if (!hd_linsolve(n, A, dx))
      return HD_ENOCONV; /* a multiplier at 1: the orbit is not isolated */
    /* halve the step while the residual grows (at most 20 times) */
    double xn[HD_LYAP_MAX_DIM], rt[HD_LYAP_MAX_DIM], rtn = INFINITY;
    hd_monodromy mt;
    double lam = 1.0;
    for (int h = 0; h <= 20; ++h, lam *= 0.5) {
      for (size_t i = 0; i < n; ++i)
        xn[i] = res->x[i] + lam * dx[i];
      rc = evaluate(w, m, res->t0, t1, xn, &mt, rt, &rtn, &res->why);
      if (rc == HD_OK && rtn < rn)
        break;
    }
    if (rc != HD_OK || !(rtn < rn))
      return rc != HD_OK ? rc : HD_ENOCONV;
    memcpy(res->x, xn, n * sizeof *xn);
    memcpy(r, rt, n * sizeof *rt);
    rn = rtn;
    *md = mt;
  }
  return rc;
}

int hd_floquet_model(const hd_model *m, const hd_solver_config *cfg, const double *x0,
                     const hd_floquet_opts *o, hd_floquet_result *res, char *err, size_t errlen) {
  if (!res)
    return hd_fail(err, errlen, HD_EINVAL, "floquet: missing result");
  memset(res, 0, sizeof *res);
  res->status = check_opts(m, cfg, o, err, errlen);
  if (res->status != HD_OK)
    return res->status;
  const size_t n = hd_model_dim(m);
  res->n = n;
  res->period = o->period;
  hd_validity_clear(&res->validity);
  hd_solver_config c = *cfg;
  hd_model_solver_config(m, &c);
  hd_lyap_workspace *w = hd_lyap_alloc(&c, n, (int)n, err, errlen);
  if (!w)
    return res->status = HD_ENOMEM;
  const double T = m->road.period, tau = (double)o->period * T;
  res->t0 = ((double)o->transient + o->theta) * T;
  /* the end as the stops are computed: (k + theta) T */
  const double t1 = ((double)(o->transient + o->period) + o->theta) * T;
  double xs[HD_LYAP_MAX_DIM];
  if (x0)
    memcpy(xs, x0, n * sizeof *xs);
  else
    hd_model_initial_state(m, xs);
  int rc = settle(&c, m, xs, res->t0, res->x, &res->why);
  hd_monodromy md;
  memset(&md, 0, sizeof md);
  if (rc == HD_OK)
    rc = newton(w, m, o, t1, res, &md);
  if (rc == HD_OK || rc == HD_ENOCONV) {
    memcpy(res->M, md.M, n * n * sizeof *md.M);
    res->ncross = md.ncross;
    memcpy(res->guard_cross, md.guard_cross, sizeof res->guard_cross);
    res->validity = md.validity;
    int er = hd_floquet_multipliers(res, tau);
    if (er != HD_OK && rc == HD_OK)
      rc = er;
  }
  if (rc == HD_ENOCONV && !res->why)
    res->why = "Newton on the stroboscopic map did not converge";
  hd_lyap_free(w);
  res->status = rc;
  return rc;
}
