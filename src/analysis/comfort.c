/*
 * comfort.c - vibration strength of the body acceleration: RMS, dB level, and the
 * ISO 2631-1:1997 Wk-weighted RMS, VDV and crest factor.
 *
 * The weighting (Annex A of the standard) is W(p) = K Hh Hl Ht Hs, see comfort.h for the
 * factors. Its digital form: each analog polynomial P(s) = p2 s^2 + p1 s + p0 is mapped by
 * the bilinear transform s = c (1 - u)/(1 + u), u = z^-1, prewarped at its own corner f0
 * (c = w0 / tan(w0 / (2 fs))), and multiplied by (1 + u)^2:
 *     P -> (p2 c^2 + p1 c + p0) + 2 (p0 - p2 c^2) u + (p2 c^2 - p1 c + p0) u^2,
 * one biquad per analog factor (numerator and denominator of a factor may use different c:
 * both keep their constant term, so DC gains stay exact, and both tend to their leading
 * coefficient at Nyquist). A numerator of degree 1 (Ht) gets the same (1 + u)^2 factor, so
 * it acquires a zero at Nyquist, as the bilinear transform of any strictly proper factor.
 *
 * The window is taken as one period of a periodic signal; the filter is settled by pre-roll
 * passes over the same samples before the measured pass (comfort.h explains the length).
 */
#include <float.h>
#include <math.h>
#include <string.h>

#include "humpdyn/comfort.h"
#include "humpdyn/status.h"
#include "internal.h"

#define TWO_PI 6.283185307179586476925286766559

void hd_weighting_wk(hd_weighting *w) {
  /* ISO 2631-1:1997 Table A.2, row Wk. */
  w->f1 = 0.4;
  w->q1 = 0.70710678118654752440; /* 1/sqrt(2): Butterworth */
  w->f2 = 100.0;
  w->q2 = 0.70710678118654752440;
  w->f3 = 12.5;
  w->f4 = 12.5;
  w->q4 = 0.63;
  w->f5 = 2.37;
  w->q5 = 0.91;
  w->f6 = 3.35;
  w->q6 = 0.91;
  w->k = 1.0;
}

static int has_hp(const hd_weighting *w) { return w->f1 > 0.0 && hd_isfinite(w->f1); }
static int has_lp(const hd_weighting *w) { return hd_isfinite(w->f2); }
static int has_tr(const hd_weighting *w) { return hd_isfinite(w->f4); }
static int has_st(const hd_weighting *w) { return hd_isfinite(w->f5) && hd_isfinite(w->f6); }

/* Complex helpers on (re, im) pairs. */
typedef struct cplx {
  double re, im;
} cplx;
static cplx cmul(cplx a, cplx b) {
  return (cplx){a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
static cplx cdiv(cplx a, cplx b) {
  double d = b.re * b.re + b.im * b.im;
  return (cplx){(a.re * b.re + a.im * b.im) / d, (a.im * b.re - a.re * b.im) / d};
}
/* p2 s^2 + p1 s + p0 at s = j om */
static cplx poly_jw(double p2, double p1, double p0, double om) {
  return (cplx){p0 - p2 * om * om, p1 * om};
}

double hd_weighting_response(const hd_weighting *w, double f, double *re, double *im) {
  double om = TWO_PI * f;
  cplx h = {w->k, 0.0};
  if (has_hp(w)) {
    double w1 = TWO_PI * w->f1;
    h = cmul(h, cdiv(poly_jw(1.0, 0.0, 0.0, om), poly_jw(1.0, w1 / w->q1, w1 * w1, om)));
  }
  if (has_lp(w)) {
    double w2 = TWO_PI * w->f2;
    h = cmul(h, cdiv(poly_jw(0.0, 0.0, w2 * w2, om), poly_jw(1.0, w2 / w->q2, w2 * w2, om)));
  }
  if (has_tr(w)) {
    double w3 = TWO_PI * w->f3, w4 = TWO_PI * w->f4;
    double n1 = hd_isfinite(w3) ? 1.0 / w3 : 0.0;
    h = cmul(
        h, cdiv(poly_jw(0.0, n1, 1.0, om), poly_jw(1.0 / (w4 * w4), 1.0 / (w->q4 * w4), 1.0, om)));
  }
  if (has_st(w)) {
    double w5 = TWO_PI * w->f5, w6 = TWO_PI * w->f6;
    h = cmul(h, cdiv(poly_jw(1.0, w5 / w->q5, w5 * w5, om), poly_jw(1.0, w6 / w->q6, w6 * w6, om)));
  }
  if (re)
    *re = h.re;
  if (im)
    *im = h.im;
  return hypot(h.re, h.im);
}

/* Decay rate (1/s) of the slower root of s^2 + (om/q) s + om^2. */
static double pair_rate(double om, double q) {
  if (q > 0.5)
    return om / (2.0 * q);
  double a = 1.0 / (2.0 * q);
  /* om (a - sqrt(a^2 - 1)) written without cancellation */
  return om / (a + sqrt(a * a - 1.0));
}

double hd_weighting_slowest_rate(const hd_weighting *w) {
  double r = INFINITY;
  if (has_hp(w))
    r = fmin(r, pair_rate(TWO_PI * w->f1, w->q1));
  if (has_lp(w))
    r = fmin(r, pair_rate(TWO_PI * w->f2, w->q2));
  if (has_tr(w))
    r = fmin(r, pair_rate(TWO_PI * w->f4, w->q4));
  if (has_st(w))
    r = fmin(r, pair_rate(TWO_PI * w->f6, w->q6));
  return r;
}

/* ---- digital filter ---------------------------------------------------------------- */

/* Prewarp constant of a corner f0 (Hz) at rate fs: c = w0 / tan(w0 / (2 fs)). */
static double prewarp(double f0, double fs) {
  double w0 = TWO_PI * f0;
  return w0 / tan(w0 / (2.0 * fs));
}

/* Bilinear image of p2 s^2 + p1 s + p0 with constant c, times (1 + u)^2. */
static void bilin(double p2, double p1, double p0, double c, double out[3]) {
  double q2 = p2 * c * c, q1 = p1 * c;
  out[0] = q2 + q1 + p0;
  out[1] = 2.0 * (p0 - q2);
  out[2] = q2 - q1 + p0;
}

static void add_section(hd_wfilter *f, const double num[3], const double den[3], double gain) {
  int i = f->nsec++;
  double a0 = den[0];
  for (int j = 0; j < 3; ++j) {
    f->b[i][j] = gain * num[j] / a0;
    f->a[i][j] = den[j] / a0;
  }
}

static int corner_ok(double f0, double fs) { return f0 > 0.0 && f0 < 0.5 * fs; }

int hd_wfilter_init(hd_wfilter *flt, const hd_weighting *w, double fs, char *err, size_t errlen) {
  memset(flt, 0, sizeof *flt);
  if (!w || !hd_isfinite(fs) || !(fs > 0.0))
    return hd_fail(err, errlen, HD_EINVAL, "comfort: sampling rate %g Hz: must be finite and > 0",
                   fs);
  const double corners[] = {has_hp(w) ? w->f1 : 1.0, has_lp(w) ? w->f2 : 1.0,
                            has_tr(w) ? w->f4 : 1.0, has_st(w) ? w->f5 : 1.0,
                            has_st(w) ? w->f6 : 1.0, has_tr(w) && hd_isfinite(w->f3) ? w->f3 : 1.0};
  double fmax = 0.0;
  for (size_t i = 0; i < sizeof corners / sizeof corners[0]; ++i) {
    if (!corner_ok(corners[i], fs))
      fmax = fmax > corners[i] ? fmax : corners[i];
  }
  if (fmax > 0.0 || !(fs > 2.0))
    return hd_fail(err, errlen, HD_EINVAL,
                   "comfort: sampling rate %g Hz: the weighting's corner %g Hz must lie below "
                   "fs/2",
                   fs, fmax);
  if ((has_hp(w) && !(w->q1 > 0.0)) || (has_lp(w) && !(w->q2 > 0.0)) ||
      (has_tr(w) && !(w->q4 > 0.0)) || (has_st(w) && !(w->q5 > 0.0 && w->q6 > 0.0)) ||
      !hd_isfinite(w->k))
    return hd_fail(err, errlen, HD_EINVAL, "comfort: weighting Q factors must be > 0");
  flt->fs = fs;
  double num[3], den[3], gain = w->k;
  if (has_hp(w)) {
    double w1 = TWO_PI * w->f1, c = prewarp(w->f1, fs);
    bilin(1.0, 0.0, 0.0, c, num);
    bilin(1.0, w1 / w->q1, w1 * w1, c, den);
    add_section(flt, num, den, gain);
    gain = 1.0;
  }
  if (has_lp(w)) {
    double w2 = TWO_PI * w->f2, c = prewarp(w->f2, fs);
    bilin(0.0, 0.0, w2 * w2, c, num);
    bilin(1.0, w2 / w->q2, w2 * w2, c, den);
    add_section(flt, num, den, gain);
    gain = 1.0;
  }
  if (has_tr(w)) {
    double w4 = TWO_PI * w->f4;
    if (hd_isfinite(w->f3))
      bilin(0.0, 1.0 / (TWO_PI * w->f3), 1.0, prewarp(w->f3, fs), num);
    else
      bilin(0.0, 0.0, 1.0, 1.0, num);
    bilin(1.0 / (w4 * w4), 1.0 / (w->q4 * w4), 1.0, prewarp(w->f4, fs), den);
    add_section(flt, num, den, gain);
    gain = 1.0;
  }
  if (has_st(w)) {
    double w5 = TWO_PI * w->f5, w6 = TWO_PI * w->f6;
    bilin(1.0, w5 / w->q5, w5 * w5, prewarp(w->f5, fs), num);
    bilin(1.0, w6 / w->q6, w6 * w6, prewarp(w->f6, fs), den);
    add_section(flt, num, den, gain);
    gain = 1.0;
  }
  if (flt->nsec == 0) { /* no factor at all: a pure gain */
    num[0] = den[0] = 1.0;
    num[1] = num[2] = den[1] = den[2] = 0.0;
    add_section(flt, num, den, gain);
  }
  return HD_OK;
}

void hd_wfilter_reset(hd_wfilter *flt) { memset(flt->z, 0, sizeof flt->z); }

double hd_wfilter_step(hd_wfilter *flt, double x) {
  for (int i = 0; i < flt->nsec; ++i) {
    const double *b = flt->b[i], *a = flt->a[i];
    double *z = flt->z[i];
    double y = b[0] * x + z[0];
    z[0] = b[1] * x - a[1] * y + z[1];
    z[1] = b[2] * x - a[2] * y;
    x = y;
  }
  return x;
}

double hd_wfilter_gain(const hd_wfilter *flt, double f) {
  double th = TWO_PI * f / flt->fs;
  cplx u = {cos(th), -sin(th)}, u2 = cmul(u, u), h = {1.0, 0.0};
  for (int i = 0; i < flt->nsec; ++i) {
    const double *b = flt->b[i], *a = flt->a[i];
    cplx n = {b[0] + b[1] * u.re + b[2] * u2.re, b[1] * u.im + b[2] * u2.im};
    cplx d = {a[0] + a[1] * u.re + a[2] * u2.re, a[1] * u.im + a[2] * u2.im};
    h = cmul(h, cdiv(n, d));
  }
  return hypot(h.re, h.im);
}

/* ---- comfort figures --------------------------------------------------------------- */

void hd_comfort_config_default(hd_comfort_config *c) {
  hd_weighting_wk(&c->w);
  c->settle = HD_COMFORT_SETTLE;
}

void hd_comfort_clear(hd_comfort *c) {
  c->a_rms = c->vs_db = c->a_w = c->vdv = c->crest = NAN;
  c->a_mean = c->peak = c->duration = c->fs = NAN;
  c->n = 0;
  c->preroll = 0;
}

int hd_comfort_samples_per_period(double freq, double fs_min) {
  /* 16 samples per period at least: the excitation's own harmonics up to the 7th stay
   * below Nyquist even when fs_min is tiny. */
  const double min_spp = 16.0, max_spp = 1e6;
  if (!(fs_min > 0.0))
    fs_min = HD_COMFORT_FS_MIN;
  if (!hd_isfinite(freq) || !(freq > 0.0) || !hd_isfinite(fs_min))
    return 0;
  double m = ceil(fs_min / freq);
  /* ceil of a quotient can land one above the exact integer: step back if allowed */
  if (m > 1.0 && (m - 1.0) * freq >= fs_min)
    m -= 1.0;
  if (m < min_spp)
    m = min_spp;
  if (m > max_spp)
    return 0;
  return (int)m;
}

int hd_comfort_compute(const double *a, size_t n, double fs, const hd_comfort_config *cfg,
                       hd_comfort *out, char *err, size_t errlen) {
  hd_comfort_config defcfg;
  if (!cfg) {
    hd_comfort_config_default(&defcfg);
    cfg = &defcfg;
  }
  hd_comfort_clear(out);
  if (!a || n < 2)
    return hd_fail(err, errlen, HD_EINVAL, "comfort: need at least 2 samples");
  if (!(cfg->settle > 0.0 && cfg->settle < 1.0))
    return hd_fail(err, errlen, HD_EINVAL, "comfort: settle = %g: must be in (0, 1)", cfg->settle);
  hd_wfilter flt;
  int rc = hd_wfilter_init(&flt, &cfg->w, fs, err, errlen);
  if (rc)
    return rc;

  double s1 = 0.0, s2 = 0.0;
  for (size_t j = 0; j < n; ++j) {
    if (!hd_isfinite(a[j]))
      return hd_fail(err, errlen, HD_EINVAL, "comfort: sample %zu is not finite", j);
    s1 += a[j];
    s2 += a[j] * a[j];
  }

  /* Pre-roll: whole passes over the window covering ln(1/settle) / rate seconds. */
  double rate = hd_weighting_slowest_rate(&cfg->w);
  double pre_s = hd_isfinite(rate) && rate > 0.0 ? log(1.0 / cfg->settle) / rate : 0.0;
  double passes = ceil(pre_s * fs / (double)n);
  long npass = passes > 0.0 ? (long)passes : 0;
  for (long p = 0; p < npass; ++p)
    for (size_t j = 0; j < n; ++j)
      (void)hd_wfilter_step(&flt, a[j]);

  double w2 = 0.0, w4 = 0.0, peak = 0.0;
  for (size_t j = 0; j < n; ++j) {
    double y = hd_wfilter_step(&flt, a[j]);
    double y2 = y * y;
    w2 += y2;
    w4 += y2 * y2;
    if (fabs(y) > peak)
      peak = fabs(y);
  }
  double dn = (double)n;
  out->n = (long)n;
  out->fs = fs;
  out->duration = dn / fs;
  out->preroll = npass * (long)n;
  out->a_mean = s1 / dn;
  out->a_rms = sqrt(s2 / dn);
  out->vs_db = 20.0 * log10(out->a_rms / HD_COMFORT_A_REF);
  out->a_w = sqrt(w2 / dn);
  out->vdv = pow(w4 / fs, 0.25);
  out->peak = peak;
  out->crest = out->a_w > 0.0 ? peak / out->a_w : NAN;
  return HD_OK;
}

/* ---- exposure and comfort categories ----------------------------------------------- */

double hd_comfort_vdv_exposure(double vdv, double t_rec, double t_exp) {
  if (!hd_isfinite(vdv) || !(vdv >= 0.0) || !hd_isfinite(t_rec) || !(t_rec > 0.0) ||
      !hd_isfinite(t_exp) || !(t_exp > 0.0))
    return NAN;
  return vdv * pow(t_exp / t_rec, 0.25);
}

/* ISO 2631-1:1997 Annex C: the bands of the six categories, m/s^2. */
static const double band_lo[HD_COMFORT_NCATEGORIES] = {0.0, 0.315, 0.5, 0.8, 1.25, 2.0};
static const double band_hi[HD_COMFORT_NCATEGORIES] = {0.315, 0.63, 1.0, 1.6, 2.5, INFINITY};
static const char *const category_names[HD_COMFORT_NCATEGORIES] = {
    "not uncomfortable", "a little uncomfortable", "fairly uncomfortable",
    "uncomfortable",     "very uncomfortable",     "extremely uncomfortable"};

static int category_ok(hd_comfort_category c) {
  return (int)c >= 0 && (int)c < HD_COMFORT_NCATEGORIES;
}

double hd_comfort_category_lower(hd_comfort_category c) {
  if (!category_ok(c))
    return NAN;
  int i = (int)c;
  if (i == 0)
    return 0.0;
  /* where band i-1 ends above band i's start they overlap: the geometric mean of the
   * overlap; else (0.315, where the bands meet) the common edge */
  return band_hi[i - 1] > band_lo[i] ? sqrt(band_lo[i] * band_hi[i - 1]) : band_lo[i];
}

hd_comfort_category hd_comfort_category_of(double a_w) {
  if (!hd_isfinite(a_w) || !(a_w >= 0.0))
    return HD_COMFORT_CAT_NONE;
  int c = 0;
  while (c + 1 < HD_COMFORT_NCATEGORIES &&
         a_w >= hd_comfort_category_lower((hd_comfort_category)(c + 1)))
    c++;
  return (hd_comfort_category)c;
}

const char *hd_comfort_category_name(hd_comfort_category c) {
  return category_ok(c) ? category_names[(int)c] : "";
}

int hd_comfort_category_band(hd_comfort_category c, double *lo, double *hi) {
  int ok = category_ok(c);
  if (lo)
    *lo = ok ? band_lo[(int)c] : NAN;
  if (hi)
    *hi = ok ? band_hi[(int)c] : NAN;
  return ok ? HD_OK : HD_EINVAL;
}
