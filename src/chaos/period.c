/*
 * period.c - period detection and transient control on Poincare samples
 * (docs/physics.md §4.7).
 *
 * Period: N is a period of the window x_0..x_{n-1} iff |x_k,i - x_{k-N},i| <= tol_i for
 * all i and all k in [N, n), i.e. the whole window repeats, every point of the orbit seen
 * at least twice (n >= 2N). The smallest such N <= N_max is the period.
 *
 * Contraction: on the way to a stable period-N orbit the distances
 *     d_j = max_i |x_j,i - x_{j-N},i| / tol_i
 * decay geometrically, d_j ~ C rho^j with rho = |mu_1|^N (mu_1 the leading Floquet
 * multiplier of the Poincare map). A least-squares line through the logs of the block
 * maxima of d_j (only blocks above the tolerance, max d_j > 1: below it the distances sit
 * on the integration noise) gives rho = e^b and the index j1 = -a/b where the envelope
 * reaches the tolerance. A fit
 * whose correlation is <= -0.9 is taken as a geometric decay (the threshold separates a
 * straight line in the log from the irregular d_j of chaotic or quasi-periodic windows,
 * whose correlation is near 0). Remaining distance to the attractor, by the geometric
 * tail: d_last rho / (1 - rho).
 *
 * Late period: if for some M (smaller than the detected period, or any M when none was
 * found) the last half of the window is M-periodic but the first half is not, the
 * window still starts inside the transient; this catches a transient that has decayed
 * to a few tolerances at the window's start, too little to fit but enough to spoil
 * (or fake, see below) the period test.
 *
 * A decaying candidate makes the window unsettled even when a period was detected: a
 * transient that has nearly died out and turns with the Floquet rotation can repeat
 * within the tolerance with some period N > 1 while its envelope still shrinks toward
 * the true (e.g. period-1) orbit. A settled period-N orbit has d^(N) <= 1 (no points to
 * fit) and d^(M) roughly constant for the other M: no candidate.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "humpdyn/chaos.h"
#include "humpdyn/status.h"
#include "internal.h"

/* Correlation at or below which the log-linear fit counts as a geometric decay. */
#define DECAY_R_MAX (-0.9)
/* Candidates whose slope is within this fraction of the steepest count as tied (the
 * multiples kN of a period N decay at the same rate; the smallest N is preferred). */
#define SLOPE_TIE 0.05
/* Fewest blocks above the tolerance for a fit. */
#define FIT_MIN 4
/* The distances are fitted through their block maxima (about BLOCKS blocks over the
 * window, each at least BLOCK_MIN long): on the way to an orbit with complex Floquet
 * multipliers d_j oscillates, with deep dips where the rotation brings x_j close to
 * x_{j-N}; the maxima over a block follow the geometric envelope. */
#define BLOCKS 20
#define BLOCK_MIN 4
/* Candidate periods examined by the contraction estimate. */
#define CAND_MAX 256

static double scaled_dist(const double *a, const double *b, size_t dim, const double *tol) {
  double d = 0.0;
  for (size_t i = 0; i < dim; ++i) {
    double r = fabs(a[i] - b[i]) / tol[i];
    if (!(r <= d))
      d = r; /* NaN propagates as +inf below */
  }
  return hd_isfinite(d) ? d : INFINITY;
}

static int tol_ok(const double *tol, size_t dim) {
  for (size_t i = 0; i < dim; ++i)
    if (!(tol[i] > 0.0))
      return 0;
  return 1;
}

int hd_detect_period(const double *samples, size_t n, size_t dim, int max_period, const double *tol,
                     hd_period_result *res) {
  if (!res)
    return HD_EINVAL;
  memset(res, 0, sizeof *res);
  res->residual = INFINITY;
  if (!samples || !tol || dim == 0 || max_period < 1 || !tol_ok(tol, dim))
    return HD_EINVAL;
  double best = INFINITY;
  for (int N = 1; N <= max_period && (size_t)(2 * N) <= n; ++N) {
    res->max_tried = N;
    double worst = 0.0;
    for (size_t k = (size_t)N; k < n; ++k) {
      double d = scaled_dist(samples + k * dim, samples + (k - (size_t)N) * dim, dim, tol);
      if (d > worst)
        worst = d;
      if (worst > best && worst > 1.0)
        break; /* cannot beat the best, nor be periodic */
    }
    if (worst < best) {
      best = worst;
      res->best = N;
    }
    if (worst <= 1.0) {
      res->period = N;
      res->residual = worst;
      res->best = N;
      return HD_OK;
    }
  }
  res->residual = best;
  return HD_OK;
}

void hd_period_tolerance(const double *samples, size_t n, size_t dim, double rel,
                         const double *floor, double *tol) {
  for (size_t i = 0; i < dim; ++i) {
    double mx = 0.0;
    for (size_t k = 0; k < n; ++k) {
      double a = fabs(samples[k * dim + i]);
      if (a > mx && hd_isfinite(a))
        mx = a;
    }
    double f = floor ? floor[i] : 0.0;
    tol[i] = fmax(rel * mx, f);
  }
}

/* Least-squares fit of log D_b = a + b c_b over the block maxima D_b of d_j
 * (j = N..n-1, blocks of B consecutive j, c_b the block's centre) with D_b > 1.
 * Returns the number of blocks used; a, b, r (correlation) and d at the window's end. */
static int fit_decay(const double *samples, size_t n, size_t dim, const double *tol, int N,
                     size_t B, double *a, double *b, double *r, double *d_last) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  int cnt = 0;
  *d_last = 0.0;
  for (size_t j0 = (size_t)N; j0 + B <= n; j0 += B) {
    double D = 0.0;
    for (size_t j = j0; j < j0 + B; ++j) {
      double d = scaled_dist(samples + j * dim, samples + (j - (size_t)N) * dim, dim, tol);
      if (d > D)
        D = d;
    }
    if (!(D > 1.0) || !hd_isfinite(D))
      continue;
    double x = (double)j0 + 0.5 * (double)(B - 1), y = log(D);
    sx += x;
    sy += y;
    sxx += x * x;
    syy += y * y;
    sxy += x * y;
    ++cnt;
  }
  if (n > (size_t)N)
    *d_last = scaled_dist(samples + (n - 1) * dim, samples + (n - 1 - (size_t)N) * dim, dim, tol);
  if (cnt < FIT_MIN)
    return cnt;
  double c = (double)cnt;
  double vx = sxx - sx * sx / c, vy = syy - sy * sy / c, cxy = sxy - sx * sy / c;
  if (!(vx > 0.0))
    return 0;
  *b = cxy / vx;
  *a = (sy - *b * sx) / c;
  *r = vy > 0.0 ? cxy / sqrt(vx * vy) : 0.0;
  return cnt;
}

int hd_contraction_estimate(const double *samples, size_t n, size_t dim, int max_period,
                            const double *tol, int period, hd_contraction *res) {
  if (!res)
    return HD_EINVAL;
  memset(res, 0, sizeof *res);
  res->rate = NAN;
  res->fit_r = NAN;
  res->periods_needed = -1;
  if (!samples || !tol || dim == 0 || max_period < 1 || !tol_ok(tol, dim))
    return HD_EINVAL;
  res->period = period > 0 ? period : 1;
  /* 1. Late period: the smallest M (below the detected period, if any) with the last
   * half of the window M-periodic. Then the window's start is still transient. */
  const size_t half = n / 2;
  int mmax = period > 0 ? period - 1 : max_period;
  for (int M = 1; M <= mmax && (size_t)M <= half; ++M) {
    long jlast = -1; /* last pair index with d > 1 */
    int late_ok = 1;
    for (size_t j = (size_t)M; j < n; ++j) {
      double d = scaled_dist(samples + j * dim, samples + (j - (size_t)M) * dim, dim, tol);
      if (d > 1.0) {
        if (j >= half) {
          late_ok = 0;
          break;
        }
        jlast = (long)j;
      }
    }
    if (!late_ok || jlast < 0)
      continue;
    res->period = M;
    res->decaying = 1;
    res->d_last =
        scaled_dist(samples + (n - 1) * dim, samples + (n - 1 - (size_t)M) * dim, dim, tol);
    res->remaining = 0.0;
    /* shift the window so that its first pair comes after jlast */
    res->periods_needed = jlast + 1 - M > 1 ? jlast + 1 - M : 1;
    double a = 0, b = 0, r = 0, dl = 0;
    size_t B = (n - (size_t)M) / BLOCKS;
    if (B < BLOCK_MIN)
      B = BLOCK_MIN;
    if (fit_decay(samples, n, dim, tol, M, B, &a, &b, &r, &dl) >= FIT_MIN && b < 0.0) {
      res->rate = exp(b);
      res->fit_r = r;
    }
    res->settled = 0;
    return HD_OK;
  }
  /* 2. The clearest geometric decay among the candidate periods. */
  double best_b = 0.0;
  struct {
    int N;
    double a, b, r, dl;
  } cand[CAND_MAX];
  int nc = 0;
  for (int N = 1; N <= max_period && N <= CAND_MAX; ++N) {
    size_t B = (n - (size_t)N) / BLOCKS;
    if (B < BLOCK_MIN)
      B = BLOCK_MIN;
    if ((size_t)N + FIT_MIN * B > n)
      break;
    double a = 0, b = 0, r = 0, dl = 0;
    int cnt = fit_decay(samples, n, dim, tol, N, B, &a, &b, &r, &dl);
    if (cnt < FIT_MIN || !(b < 0.0) || !(r <= DECAY_R_MAX))
      continue;
    cand[nc].N = N;
    cand[nc].a = a;
    cand[nc].b = b;
    cand[nc].r = r;
    cand[nc].dl = dl;
    ++nc;
    if (b < best_b)
      best_b = b;
  }
  if (nc == 0) {
    /* No geometric decay: nothing suggests the window is still approaching an orbit. */
    size_t N = (size_t)res->period;
    res->d_last =
        n > N ? scaled_dist(samples + (n - 1) * dim, samples + (n - 1 - N) * dim, dim, tol) : 0.0;
    res->remaining = 0.0;
    res->periods_needed = 0;
    res->settled = 1;
    return HD_OK;
  }
  int pick = 0;
  for (int i = 0; i < nc; ++i)
    if (cand[i].b <= best_b * (1.0 - SLOPE_TIE)) {
      pick = i;
      break;
    }
  res->period = cand[pick].N;
  res->decaying = 1;
  res->rate = exp(cand[pick].b);
  res->fit_r = cand[pick].r;
  res->d_last = cand[pick].dl;
  double rho = res->rate;
  res->remaining = rho < 1.0 ? res->d_last * rho / (1.0 - rho) : INFINITY;
  /* Index where the fitted envelope reaches the tolerance; the whole window (from its
   * first pair j = N) must lie beyond it. */
  double j1 = -cand[pick].a / cand[pick].b;
  double need = ceil(j1 - (double)cand[pick].N) + 1.0;
  if (!(need >= 1.0))
    need = 1.0;
  if (need > 1e9)
    need = 1e9;
  res->periods_needed = (long)need;
  res->settled = 0;
  return HD_OK;
}
