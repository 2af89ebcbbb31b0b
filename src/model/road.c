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

static void rect_height(const hd_road *r, double s, double *z, double *slope) {
  if (slope)
    *slope = 0.0;
  if (s < 0.0) {
    *z = 0.0;
    return;
  }
  double u = s - floor(s / r->period_len) * r->period_len;
  *z = u < r->p.width ? r->p.height : 0.0;
}

static const hd_road_type rect_type = {"rectangular",   rect_eval, rect_breakpoint,
                                       rect_max_height, NULL,      rect_height};
const hd_road_type *const hd_road_rectangular = &rect_type;

/* ---- sinusoidal humps ------------------------------------------------------------------
 * Pieces of a period, from their start u (m into the period): the up-ramp at 0, the flat
 * top at R (absent when 2R = S), the down-ramp at S - R, the gap at S (absent when
 * S0 = 0). Breakpoint i is piece i mod nbp of period i / nbp, at
 * t = (k + bp_pos[j]) T (closed form, as the rectangular edges). */
enum {
  SINE_UP = 0,
  SINE_TOP = 1,
  SINE_DOWN = 2,
  SINE_GAP = 3
};

/* z and dz/du of piece @p kind at u (m into the period), its formula extended. */
static void sine_shape(const hd_road *r, int kind, double u, double *z, double *dz) {
  const double H = r->p.height, R = r->ramp, S = r->p.width, w = HD_PI / R;
  switch (kind) {
  case SINE_UP:
    *z = 0.5 * H * (1.0 - cos(w * u));
    *dz = 0.5 * H * w * sin(w * u);
    return;
  case SINE_TOP:
    *z = H;
    *dz = 0.0;
    return;
  case SINE_DOWN:
    *z = 0.5 * H * (1.0 - cos(w * (S - u)));
    *dz = -0.5 * H * w * sin(w * (S - u));
    return;
  default:
    *z = 0.0;
    *dz = 0.0;
  }
}

static void sine_breakpoint(const hd_road *r, long i, double *t, double *jump) {
  const long k = i / r->nbp, j = i % r->nbp;
  *t = ((double)k + r->bp_pos[j]) * r->period;
  *jump = 0.0;
}

static void sine_piece(const hd_road *r, long i, double t, double *xr, double *xr_rate) {
  double z = 0.0, dz = 0.0;
  if (i >= 0) {
    const long k = i / r->nbp;
    sine_shape(r, r->bp_kind[i % r->nbp], (t - (double)k * r->period) * r->p.speed, &z, &dz);
  }
  *xr = z;
  if (xr_rate)
    *xr_rate = r->p.speed * dz;
}

static void sine_eval(const hd_road *r, double t, double *xr, double *xr_rate) {
  if (t < 0.0) {
    sine_piece(r, -1, t, xr, xr_rate);
    return;
  }
  long i = hd_road_first_breakpoint_at_or_after(r, t);
  double tb, jb;
  sine_breakpoint(r, i, &tb, &jb);
  sine_piece(r, tb == t ? i : i - 1, t, xr, xr_rate);
}

static double sine_max_height(const hd_road *r) { return r->p.height; }

static void sine_height(const hd_road *r, double s, double *z, double *slope) {
  double dz = 0.0;
  *z = 0.0;
  if (s >= 0.0) {
    const double L = r->period_len, u = s - floor(s / L) * L;
    int j = r->nbp - 1;
    while (j > 0 && u < r->bp_pos[j] * L)
      --j;
    sine_shape(r, r->bp_kind[j], u, z, &dz);
  }
  if (slope)
    *slope = dz;
}

static const hd_road_type sine_type = {"sine",          sine_eval,  sine_breakpoint,
                                       sine_max_height, sine_piece, sine_height};
const hd_road_type *const hd_road_sine = &sine_type;

const hd_road_type *hd_road_type_of(hd_road_profile profile) {
  switch (profile) {
  case HD_PROFILE_RECTANGULAR:
    return hd_road_rectangular;
  case HD_PROFILE_SINE:
    return hd_road_sine;
  }
  return NULL;
}

/* The breakpoints of a period (positions and piece kinds), from the type. */
static void layout(hd_road *r) {
  if (r->type != hd_road_sine) { /* the rectangular train, or a copy of it */
    r->nbp = 2;
    r->bp_pos[0] = 0.0;
    r->bp_pos[1] = r->duty;
    return;
  }
  const double S = r->p.width, R = r->ramp, L = r->period_len;
  int n = 0;
  r->bp_kind[n] = SINE_UP, r->bp_pos[n++] = 0.0;
  if (2.0 * R < S)
    r->bp_kind[n] = SINE_TOP, r->bp_pos[n++] = R / L;
  r->bp_kind[n] = SINE_DOWN, r->bp_pos[n++] = (S - R) / L;
  if (r->p.gap > 0.0)
    r->bp_kind[n] = SINE_GAP, r->bp_pos[n++] = S / L;
  r->nbp = n;
}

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
    return hd_fail(err, errlen, HD_EINVAL, "road.width = %g m: must be finite and > 0", p->width);
  const int edges = type != hd_road_sine; /* a profile with jumps needs a gap */
  if (!hd_isfinite(p->gap) || !(edges ? p->gap > 0.0 : p->gap >= 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "road.gap = %g m: must be finite and %s 0", p->gap,
                   edges ? ">" : ">=");
  if (!hd_isfinite(p->ramp) || !(p->ramp >= 0.0) || (edges && p->ramp != 0.0) ||
      !(p->ramp <= 0.5 * p->width))
    return hd_fail(err, errlen, HD_EINVAL,
                   edges ? "road.ramp = %g m: the rectangular profile has no ramp (leave it 0)"
                         : "road.ramp = %g m: must be in (0, S/2] (0: S/2)",
                   p->ramp);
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
  if (!(r->duty > 0.0 && (edges ? r->duty < 1.0 : r->duty <= 1.0)) || !hd_isfinite(r->period) ||
      !(r->period > 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "road: duty cycle %g must be in (0, 1%s", r->duty,
                   edges ? ")" : "]");
  r->ramp = edges ? 0.0 : (p->ramp > 0.0 ? p->ramp : 0.5 * p->width);
  layout(r);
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
  const double nb = r->nbp > 0 ? (double)r->nbp : 2.0;
  double est = floor(t / r->period) * nb - nb;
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
  double xr = 0.0;
  if (r->type->piece) {
    r->type->piece(r, i - 1, t, &xr, NULL);
    return xr;
  }
  if (i == 0)
    return 0.0;
  double tb, jb;
  hd_road_breakpoint(r, i - 1, &tb, &jb);
  hd_road_eval(r, tb, &xr, NULL);
  return xr;
}

void hd_road_piece(const hd_road *r, long i, double t, double *xr, double *xr_rate) {
  if (r->type->piece) {
    r->type->piece(r, i, t, xr, xr_rate);
    return;
  }
  double v = 0.0; /* constant pieces: the value at the piece's start (0 before the first) */
  if (i >= 0) {
    double tb, jb;
    hd_road_breakpoint(r, i, &tb, &jb);
    hd_road_eval(r, tb, &v, NULL);
  }
  (void)t;
  *xr = v;
  if (xr_rate)
    *xr_rate = 0.0;
}

void hd_road_height(const hd_road *r, double s, double *z, double *slope) {
  if (r->type->height) {
    r->type->height(r, s, z, slope);
    return;
  }
  hd_road_eval(r, s / r->p.speed, z, NULL);
  if (slope)
    *slope = 0.0;
}
