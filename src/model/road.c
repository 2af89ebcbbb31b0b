/*
 * road.c - road profiles in time: the rectangular consecutive-hump train of eq. (1).
 *
 * Periodic rectangular train, L = S + S0, T = L / V, phi = S / L:
 *   x_r(t) = H  while frac(t / T) < phi,  else 0          (right-continuous)
 *   breakpoint 2k   : t = k T          (up-edge,   jump +H)
 *   breakpoint 2k+1 : t = (k + phi) T  (down-edge, jump -H)
 * Times are computed from the index, never accumulated, so stops are exact and the
 * same expression (k + theta) T gives the Poincare section times elsewhere.
 * Paper form: H/2 (square(2 pi f t, 100 phi) + 1), MATLAB's square() being +1 on the
 * first phi of each period.
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "humpdyn/road.h"
#include "humpdyn/status.h"
#include "internal.h"

static void rect_breakpoint(const hd_road *r, long i, double *t, double *jump);

/* x_r = H iff the last breakpoint at or before t is an up-edge (even index). Uses the
 * same closed-form times as the stops, so it agrees with them bit for bit. */
static void rect_eval(const hd_road *r, double t, double *xr, double *xr_rate) {
  if (xr_rate) *xr_rate = 0.0;
  if (t < 0.0) {
    *xr = 0.0;
    return;
  }
  long i = hd_road_first_breakpoint_at_or_after(r, t);
  double tb, jb;
  rect_breakpoint(r, i, &tb, &jb);
  long last = (tb == t) ? i : i - 1;
  *xr = (last >= 0 && last % 2 == 0) ? r->p.height : 0.0;
}

static void rect_breakpoint(const hd_road *r, long i, double *t, double *jump) {
  long k = i / 2;
  if (i % 2 == 0) {
    *t = (double)k * r->period;
    *jump = r->p.height;
  } else {
    *t = ((double)k + r->duty) * r->period;
    *jump = -r->p.height;
  }
}

static double rect_max_height(const hd_road *r) { return r->p.height; }

static const hd_road_type rect_type = {"rectangular", rect_eval, rect_breakpoint,
                                       rect_max_height};
const hd_road_type *const hd_road_rectangular = &rect_type;

void hd_road_params_default(hd_road_params *p) {
  memset(p, 0, sizeof *p);
  p->height = 0.005;
  p->width = 0.5;
  p->gap = 0.5;
  p->speed = 50.0 / 3.6;
  p->xr_rate = HD_XR_IMPULSE;
}

int hd_road_init(hd_road *r, const hd_road_type *type, const hd_road_params *p, char *err,
                 size_t errlen) {
  if (!type) return hd_fail(err, errlen, HD_EINVAL, "road: no profile type");
  if (!hd_isfinite(p->height) || !(p->height >= 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "road.height = %g m: must be finite and >= 0",
                   p->height);
  if (!hd_isfinite(p->width) || !(p->width > 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "road.width = %g m: must be finite and > 0",
                   p->width);
  if (!hd_isfinite(p->gap) || !(p->gap > 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "road.gap = %g m: must be finite and > 0", p->gap);
  if (!hd_isfinite(p->speed) || !(p->speed > 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "road.speed = %g m/s: must be finite and > 0",
                   p->speed);
  if (p->xr_rate != HD_XR_IMPULSE && p->xr_rate != HD_XR_IGNORE)
    return hd_fail(err, errlen, HD_EINVAL, "road.xr_rate: must be impulse or ignore");
  memset(r, 0, sizeof *r);
  r->type = type;
  r->p = *p;
  r->period_len = p->width + p->gap;
  r->period = r->period_len / p->speed;
  r->freq = p->speed / r->period_len;
  r->duty = p->width / r->period_len;
  if (!(r->duty > 0.0 && r->duty < 1.0) || !hd_isfinite(r->period) || !(r->period > 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "road: duty cycle %g must be in (0, 1)", r->duty);
  /* T and f = 1/T must both be normal numbers: a subnormal T has lost its precision and
   * its f overflows to inf (found by fuzz/fuzz_params). */
  if (!(r->period >= DBL_MIN) || !hd_isfinite(r->freq) || !(r->freq >= DBL_MIN))
    return hd_fail(err, errlen, HD_EINVAL,
                   "road: excitation period T = (S + S0) / V = %g s is out of range", r->period);
  return HD_OK;
}

void hd_road_eval(const hd_road *r, double t, double *xr, double *xr_rate) {
  r->type->eval(r, t, xr, xr_rate);
}

void hd_road_breakpoint(const hd_road *r, long i, double *t, double *jump) {
  r->type->breakpoint(r, i, t, jump);
}

long hd_road_first_breakpoint_at_or_after(const hd_road *r, double t) {
  /* Start from an estimate and correct with the exact closed-form times. */
  double est = floor(t / r->period) * 2.0 - 2.0;
  long i = est > 0.0 ? (long)est : 0;
  double tb, jb;
  for (;;) {
    hd_road_breakpoint(r, i, &tb, &jb);
    if (tb >= t) break;
    ++i;
  }
  while (i > 0) {
    hd_road_breakpoint(r, i - 1, &tb, &jb);
    if (tb < t) break;
    --i;
  }
  return i;
}

double hd_road_height_left(const hd_road *r, double t) {
  /* x_r just before t: the value on the piece that ends at or after t. */
  long i = hd_road_first_breakpoint_at_or_after(r, t);
  if (i == 0) return 0.0;
  double tb, jb, xr = 0.0;
  hd_road_breakpoint(r, i - 1, &tb, &jb);
  hd_road_eval(r, tb, &xr, NULL);
  return xr;
}
