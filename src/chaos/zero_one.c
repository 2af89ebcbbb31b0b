/*
 * zero_one.c - the 0-1 test for chaos, correlation method (Gottwald & Melbourne,
 * "On the implementation of the 0-1 test for chaos", SIAM J. Appl. Dyn. Syst. 8 (2009)
 * 129-145, section 3).
 *
 * For a scalar series phi_j, j = 1..N, and a frequency c in (0, pi):
 *   p_c(n) = sum_{j=1}^n phi_j cos(j c),   q_c(n) = sum_{j=1}^n phi_j sin(j c)
 * (a random walk for chaotic phi, bounded for regular phi). Mean-square displacement
 *   M_c(n) = 1/(N - ncut) sum_{j=1}^{N-ncut} ([p_c(j+n) - p_c(j)]^2 + [q_c(j+n) - q_c(j)]^2)
 * for n = 1..ncut (ncut = N/10), with the oscillatory term removed (eq. 3.4 there):
 *   D_c(n) = M_c(n) - (E phi)^2 (1 - cos n c) / (1 - cos c),
 * and K_c = corr(xi, Delta), xi = (1..ncut), Delta = (D_c(1..ncut)). K = median over
 * nc frequencies drawn uniformly in (pi/5, 4 pi/5) (away from the resonances c = 0, pi).
 *
 * The frequencies come from splitmix64 (Steele, Lea & Flood 2014) seeded by the caller:
 * the same seed gives the same K on every machine and thread count.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "humpdyn/chaos.h"
#include "humpdyn/status.h"
#include "internal.h"

struct hd_zero_one_workspace {
  size_t nmax;
  int nc;
  double *p, *q, *kc;
};

void hd_zero_one_opts_default(hd_zero_one_opts *o) {
  memset(o, 0, sizeof *o);
  o->nc = 100;
  o->c_lo = HD_PI / 5.0;
  o->c_hi = 4.0 * HD_PI / 5.0;
  o->ncut = 0;
  o->seed = 1;
  o->const_tol = 0.0;
}

/* Lengths of the arrays p, q (each) and kc, for hd_zero_one_alloc and hd_zero_one_bytes. */
static size_t pq_len(size_t nmax) { return nmax + 1; }
static size_t kc_len(int nc) { return (size_t)nc; }

size_t hd_zero_one_bytes(size_t nmax, int nc) {
  if (nmax < 1 || nc < 1)
    return 0;
  return sizeof(hd_zero_one_workspace) + (2 * pq_len(nmax) + kc_len(nc)) * sizeof(double);
}

hd_zero_one_workspace *hd_zero_one_alloc(size_t nmax, int nc) {
  if (nmax < 1 || nc < 1)
    return NULL;
  hd_zero_one_workspace *w = calloc(1, sizeof *w);
  if (!w)
    return NULL;
  w->nmax = nmax;
  w->nc = nc;
  w->p = malloc(pq_len(nmax) * sizeof *w->p);
  w->q = malloc(pq_len(nmax) * sizeof *w->q);
  w->kc = malloc(kc_len(nc) * sizeof *w->kc);
  if (!w->p || !w->q || !w->kc) {
    hd_zero_one_free(w);
    return NULL;
  }
  return w;
}

void hd_zero_one_free(hd_zero_one_workspace *w) {
  if (!w)
    return;
  free(w->p);
  free(w->q);
  free(w->kc);
  free(w);
}

static uint64_t splitmix64(uint64_t *s) {
  uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/* Uniform in (0, 1): 53 random bits, offset by half an ulp so 0 is never drawn. */
static double uniform01(uint64_t *s) {
  return ((double)(splitmix64(s) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* K_c for one frequency. */
static double k_of_c(hd_zero_one_workspace *w, const double *phi, size_t N, size_t ncut,
                     double mean, double c) {
  double *p = w->p, *q = w->q;
  p[0] = q[0] = 0.0;
  for (size_t j = 1; j <= N; ++j) {
    double a = (double)j * c;
    p[j] = p[j - 1] + phi[j - 1] * cos(a);
    q[j] = q[j - 1] + phi[j - 1] * sin(a);
  }
  const size_t nav = N - ncut;
  const double osc = mean * mean / (1.0 - cos(c));
  /* correlation of xi = n with D(n), accumulated in one pass */
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (size_t n = 1; n <= ncut; ++n) {
    double acc = 0.0;
    for (size_t j = 1; j <= nav; ++j) {
      double dp = p[j + n] - p[j], dq = q[j + n] - q[j];
      acc += dp * dp + dq * dq;
    }
    double D = acc / (double)nav - osc * (1.0 - cos((double)n * c));
    double x = (double)n;
    sx += x;
    sy += D;
    sxx += x * x;
    syy += D * D;
    sxy += x * D;
  }
  double m = (double)ncut;
  double vx = sxx - sx * sx / m, vy = syy - sy * sy / m, cxy = sxy - sx * sy / m;
  if (!(vy > 0.0) || !(vx > 0.0))
    return 0.0;
  double r = cxy / sqrt(vx * vy);
  return r > 1.0 ? 1.0 : (r < -1.0 ? -1.0 : r);
}

int hd_zero_one_test(hd_zero_one_workspace *w, const double *series, size_t n,
                     const hd_zero_one_opts *opts, hd_zero_one_result *res) {
  hd_zero_one_opts def;
  if (!opts) {
    hd_zero_one_opts_default(&def);
    opts = &def;
  }
  if (!res)
    return HD_EINVAL;
  memset(res, 0, sizeof *res);
  res->K = res->K_mean = res->K_min = res->K_max = NAN;
  if (!w || !series || n < 20 || n > w->nmax || opts->nc < 1 || opts->nc > w->nc ||
      !(opts->c_lo > 0.0) || !(opts->c_hi > opts->c_lo) || !(opts->c_hi < HD_PI))
    return HD_EINVAL;
  size_t ncut = opts->ncut ? opts->ncut : n / 10;
  if (ncut < 2 || ncut >= n)
    return HD_EINVAL;
  res->ncut = ncut;
  double lo = INFINITY, hi = -INFINITY, sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!hd_isfinite(series[i]))
      return HD_EINVAL;
    if (series[i] < lo)
      lo = series[i];
    if (series[i] > hi)
      hi = series[i];
    sum += series[i];
  }
  if (hi - lo <= opts->const_tol) {
    res->K = res->K_mean = res->K_min = res->K_max = 0.0;
    res->degenerate = 1;
    return HD_OK;
  }
  double mean = sum / (double)n;
  uint64_t st = (uint64_t)opts->seed;
  double ksum = 0.0;
  for (int i = 0; i < opts->nc; ++i) {
    double c = opts->c_lo + (opts->c_hi - opts->c_lo) * uniform01(&st);
    w->kc[i] = k_of_c(w, series, n, ncut, mean, c);
    ksum += w->kc[i];
  }
  qsort(w->kc, (size_t)opts->nc, sizeof w->kc[0], cmp_double);
  size_t nc = (size_t)opts->nc;
  res->K = nc % 2 ? w->kc[nc / 2] : 0.5 * (w->kc[nc / 2 - 1] + w->kc[nc / 2]);
  res->K_mean = ksum / (double)nc;
  res->K_min = w->kc[0];
  res->K_max = w->kc[nc - 1];
  return HD_OK;
}

double hd_zero_one_K(const double *series, size_t n, unsigned long seed) {
  hd_zero_one_opts o;
  hd_zero_one_opts_default(&o);
  o.seed = seed;
  hd_zero_one_workspace *w = hd_zero_one_alloc(n ? n : 1, o.nc);
  if (!w)
    return NAN;
  hd_zero_one_result r;
  int rc = hd_zero_one_test(w, series, n, &o, &r);
  hd_zero_one_free(w);
  return rc == HD_OK ? r.K : NAN;
}
