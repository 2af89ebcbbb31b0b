/**
 * @file comfort.h
 * @brief Vibration strength and ride comfort of the body acceleration
 *        (docs/physics.md §4.6 "VS").
 *
 * From the body acceleration a_s (m/s^2) sampled uniformly over the recorded window:
 *  - a_rms  = sqrt(mean a_s^2)                      (m/s^2; the paper's VS, as defined here)
 *  - vs_db  = 20 log10(a_rms / 1e-6 m/s^2)          (dB re 1 micro-m/s^2, ISO 1683)
 *  - a_w    = RMS of the ISO 2631-1 Wk-weighted signal  (m/s^2)
 *  - vdv    = (integral of a_w(t)^4 dt)^(1/4)       (m/s^1.75, the vibration dose value)
 *  - crest  = max |a_w(t)| / a_w                    (dimensionless)
 *
 * Frequency weighting Wk (ISO 2631-1:1997, Annex A, vertical whole-body vibration), with
 * p = j 2 pi f:
 *   band limiting, high pass  Hh = p^2 / (p^2 + w1 p / Q1 + w1^2)      f1 = 0.4 Hz, Q1 = 1/sqrt2
 *   band limiting, low pass   Hl = w2^2 / (p^2 + w2 p / Q2 + w2^2)     f2 = 100 Hz, Q2 = 1/sqrt2
 *   acceleration-velocity     Ht = (1 + p/w3) / (1 + p/(Q4 w4) + p^2/w4^2)
 *                                                        f3 = f4 = 12.5 Hz, Q4 = 0.63
 *   upward step               Hs = (p^2 + w5 p/Q5 + w5^2) / (p^2 + w6 p/Q6 + w6^2)
 *                                                        f5 = 2.37 Hz, Q5 = 0.91,
 *                                                        f6 = 3.35 Hz, Q6 = 0.91
 *   W(p) = K Hh Hl Ht Hs,  K = 1,   w_i = 2 pi f_i.
 * (Hs has DC gain (f5/f6)^2 = 0.50 and unit gain at high frequency; this is what makes
 * |W| = 0.482 at 1 Hz and 1.036 at 8 Hz, as in the standard's Table 3.)
 *
 * Time-domain weighting: a digital IIR filter, a cascade of four biquads obtained from the
 * four analog factors by the bilinear transform, each analog polynomial prewarped at its own
 * corner frequency (s = c (1 - z^-1)/(1 + z^-1), c = w0 / tan(w0 / (2 fs))), so that every
 * corner lands on its analog frequency exactly. The bilinear transform keeps the zero of W
 * at DC exactly (no mean removal needed: a_w has no DC part) and maps the analog response
 * onto [0, fs/2) with a frequency warp that grows towards Nyquist; with fs >= 2000 Hz the
 * digital gain stays within 0.2 % of the analog |W| up to 63 Hz and 1 % up to 100 Hz
 * (tests/test_comfort.c); above the band limit it falls off faster than the analog one.
 * Hence the default sampling rate HD_COMFORT_FS_MIN = 2000 Hz, far above the 100 Hz band
 * limit: the body acceleration jumps at every hump edge, so it is not band limited, and a
 * low rate would alias the edge's high-frequency content into the band.
 *
 * Transient-free start: the window is treated as one period of a periodic signal (the
 * motion is on an attractor once the transient has died out). The filter runs over the
 * periodic extension of the window (pre-roll passes over the same samples) until its
 * start-up transient has decayed below @c settle of its initial size, then one more pass
 * is measured. The slowest pole of Wk (the 0.4 Hz high pass: decay rate
 * w1 / (2 Q1) = 1.78 1/s) sets the pre-roll length: ln(1/settle) / 1.78 s, about 12 s of
 * signal for settle = 1e-9 however short the window. For a periodic attractor whose period
 * divides the window this is the exact steady-state response; for a quasi-periodic or
 * chaotic one the only approximation is the jump at the wrap-around of the pre-roll.
 *
 * Everything here is plain numerics on caller storage: no allocation, no I/O, no globals.
 */
#ifndef HUMPDYN_COMFORT_H
#define HUMPDYN_COMFORT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/** Reference acceleration of the vs_db level, m/s^2 (ISO 1683: 1 micro-m/s^2). */
#define HD_COMFORT_A_REF 1e-6
/** Default lowest sampling rate of the body acceleration for comfort figures, Hz. */
#define HD_COMFORT_FS_MIN 2000.0
/** Default relative size of the filter's start-up transient left after the pre-roll. */
#define HD_COMFORT_SETTLE 1e-9

/**
 * A frequency weighting of ISO 2631-1 Annex A form (Hh Hl Ht Hs K). A corner frequency of
 * +INFINITY (or 0 for f1) switches its factor off: f1 = 0 no high pass, f2 = inf no low
 * pass, f3 = f4 = inf no acceleration-velocity transition, f5 = f6 = inf no upward step.
 */
typedef struct hd_weighting {
  double f1, q1; /**< high-pass corner (Hz) and its Q */
  double f2, q2; /**< low-pass corner (Hz) and its Q */
  double f3;     /**< acceleration-velocity transition: zero (Hz) */
  double f4, q4; /**< ... and pole pair (Hz), Q */
  double f5, q5; /**< upward step: zero pair (Hz), Q */
  double f6, q6; /**< upward step: pole pair (Hz), Q */
  double k;      /**< gain K */
} hd_weighting;

/** Fill @p w with Wk of ISO 2631-1:1997 (vertical, seated/standing/recumbent z-axis). */
void hd_weighting_wk(hd_weighting *w);

/**
 * Analog frequency response W(j 2 pi f) of @p w at @p f (Hz, >= 0): real and imaginary
 * parts into @p re, @p im (either may be NULL). @return |W(j 2 pi f)|.
 */
double hd_weighting_response(const hd_weighting *w, double f, double *re, double *im);

/**
 * Slowest decay rate of the weighting's poles, 1/s (for Wk: the 0.4 Hz high pass,
 * 2 pi 0.4 / (2 Q1) = 1.777 1/s). Sets the pre-roll length.
 */
double hd_weighting_slowest_rate(const hd_weighting *w);

/** Number of second-order sections of a digital weighting filter. */
#define HD_WFILTER_NSEC 4

/**
 * The digital (bilinear, prewarped) form of a weighting at one sampling rate: a cascade
 * of biquads y = (b0 + b1 z^-1 + b2 z^-2)/(1 + a1 z^-1 + a2 z^-2) x, transposed direct
 * form II. Caller storage; fill with hd_wfilter_init().
 */
typedef struct hd_wfilter {
  double fs;                    /**< sampling rate, Hz */
  int nsec;                     /**< sections in use */
  double b[HD_WFILTER_NSEC][3]; /**< numerators */
  double a[HD_WFILTER_NSEC][3]; /**< denominators, a[i][0] = 1 */
  double z[HD_WFILTER_NSEC][2]; /**< state */
} hd_wfilter;

/**
 * Design the digital filter of @p w at sampling rate @p fs (Hz). Every finite corner
 * frequency must lie below fs/2 (the bilinear prewarp needs tan(pi f/fs) finite).
 * The state starts at zero.
 * @return HD_OK, or HD_EINVAL (fs not finite or <= 0, a corner at or above fs/2, a Q <= 0)
 *         with a message in @p err (may be NULL).
 */
int hd_wfilter_init(hd_wfilter *flt, const hd_weighting *w, double fs, char *err, size_t errlen);

/** Zero the filter state. */
void hd_wfilter_reset(hd_wfilter *flt);

/** Filter one sample: returns the weighted output for input @p x. */
double hd_wfilter_step(hd_wfilter *flt, double x);

/** Digital gain |H(e^{j 2 pi f / fs})| of the designed filter at @p f (Hz). */
double hd_wfilter_gain(const hd_wfilter *flt, double f);

/** The comfort figures of one window. Non-finite input never yields finite garbage. */
typedef struct hd_comfort {
  double a_rms;    /**< RMS of the unweighted body acceleration, m/s^2 */
  double vs_db;    /**< 20 log10(a_rms / 1e-6 m/s^2), dB (-inf if a_rms = 0) */
  double a_w;      /**< RMS of the Wk-weighted acceleration, m/s^2 */
  double vdv;      /**< vibration dose value of the weighted signal, m/s^1.75 */
  double crest;    /**< crest factor max|a_w(t)| / a_w, 1 (NaN if a_w = 0) */
  double a_mean;   /**< mean of the unweighted acceleration, m/s^2 (about 0 on an attractor) */
  double peak;     /**< max |a_w(t)|, m/s^2 */
  double duration; /**< window length n / fs, s */
  double fs;       /**< sampling rate used, Hz */
  long n;          /**< samples in the window */
  long preroll;    /**< samples run through the filter before the measured pass */
} hd_comfort;

/** Settings of hd_comfort_compute(). */
typedef struct hd_comfort_config {
  hd_weighting w; /**< weighting (Wk by default) */
  double settle;  /**< relative transient left after the pre-roll (default 1e-9), in (0, 1) */
} hd_comfort_config;

/** Defaults: Wk, settle = HD_COMFORT_SETTLE. */
void hd_comfort_config_default(hd_comfort_config *c);

/** Set every field of @p c to NaN (and the counts to 0): "not computed". */
void hd_comfort_clear(hd_comfort *c);

/**
 * Samples per excitation period for a comfort window: the smallest integer M >= 16 with
 * M f >= fs_min (so the sampling rate M f is at least fs_min and the window holds a whole
 * number of samples per period). @p freq excitation frequency (Hz, > 0), @p fs_min
 * lowest rate (Hz; <= 0: HD_COMFORT_FS_MIN). Returns 0 if the result would exceed 1e6.
 */
int hd_comfort_samples_per_period(double freq, double fs_min);

/**
 * Comfort figures of the window @p a[0..n-1] (m/s^2), sampled at @p fs (Hz) at times
 * t_j = t_0 + j / fs, taken as one period of a periodic signal (a[n] would equal a[0]: pass
 * the samples of [t_0, t_0 + n/fs), not the closing endpoint). Integrals are sums times
 * 1/fs (the rectangle rule, exact for trigonometric polynomials below fs/2 over whole
 * periods). @p cfg NULL: defaults.
 * @return HD_OK; HD_EINVAL (n < 2, a NULL pointer, fs invalid for the weighting, a
 *         non-finite sample) with a message in @p err; @p out is then cleared.
 */
int hd_comfort_compute(const double *a, size_t n, double fs, const hd_comfort_config *cfg,
                       hd_comfort *out, char *err, size_t errlen);

/**
 * Vibration dose value for an exposure of @p t_exp seconds from one measured over
 * @p t_rec seconds: VDV_exp = vdv (t_exp / t_rec)^(1/4). This is the estimated VDV of
 * ISO 2631-1 (its eVDV = 1.4 a_w T^(1/4) scales the same way with T) applied to the
 * measured fourth-power dose: the dose integral of a steady (periodic or statistically
 * stationary) motion grows in proportion to the time, so its fourth root grows as T^(1/4).
 * @return VDV_exp, m/s^1.75; NaN when vdv is not finite or negative, or a time is not
 *         finite or not > 0.
 */
double hd_comfort_vdv_exposure(double vdv, double t_rec, double t_exp);

/**
 * Comfort categories of ISO 2631-1:1997 Annex C (C.2.3, public transport), from the
 * weighted RMS acceleration a_w:
 *   less than 0.315 m/s^2      not uncomfortable
 *   0.315 to 0.63 m/s^2        a little uncomfortable
 *   0.5 to 1 m/s^2             fairly uncomfortable
 *   0.8 to 1.6 m/s^2           uncomfortable
 *   1.25 to 2.5 m/s^2          very uncomfortable
 *   greater than 2 m/s^2       extremely uncomfortable
 * The standard's bands overlap (0.5-0.63, 0.8-1, 1.25-1.6, 2-2.5). Rule here: where two
 * bands overlap the boundary is the geometric mean of the overlap, the middle of it on the
 * logarithmic scale the bands are laid out on: sqrt(0.5 * 0.63) = 0.5612,
 * sqrt(0.8 * 1) = 0.8944, sqrt(1.25 * 1.6) = 1.4142, sqrt(2 * 2.5) = 2.2361 m/s^2; the first
 * boundary (no overlap) is 0.315. A value on a boundary belongs to the upper category.
 * So every a_w falls in one of the standard's bands for its category, and the boundaries
 * step by a nearly constant ratio (1.78, then 1.59, 1.58, 1.58).
 */
typedef enum hd_comfort_category {
  HD_COMFORT_CAT_NONE = -1,          /**< a_w not finite or negative: no category */
  HD_COMFORT_NOT_UNCOMFORTABLE = 0,  /**< a_w < 0.315 */
  HD_COMFORT_A_LITTLE_UNCOMFORTABLE, /**< [0.315, 0.5612) */
  HD_COMFORT_FAIRLY_UNCOMFORTABLE,   /**< [0.5612, 0.8944) */
  HD_COMFORT_UNCOMFORTABLE,          /**< [0.8944, 1.4142) */
  HD_COMFORT_VERY_UNCOMFORTABLE,     /**< [1.4142, 2.2361) */
  HD_COMFORT_EXTREMELY_UNCOMFORTABLE /**< >= 2.2361 */
} hd_comfort_category;

/** Number of comfort categories (HD_COMFORT_NOT_UNCOMFORTABLE .. _EXTREMELY_...). */
#define HD_COMFORT_NCATEGORIES 6

/** The category of a weighted RMS acceleration @p a_w (m/s^2), by the rule above. */
hd_comfort_category hd_comfort_category_of(double a_w);

/**
 * The standard's words for @p c: "not uncomfortable", "a little uncomfortable", "fairly
 * uncomfortable", "uncomfortable", "very uncomfortable", "extremely uncomfortable";
 * "" for HD_COMFORT_CAT_NONE or any other value.
 */
const char *hd_comfort_category_name(hd_comfort_category c);

/**
 * Lower boundary of category @p c used by hd_comfort_category_of(), m/s^2 (0 for
 * HD_COMFORT_NOT_UNCOMFORTABLE; NaN for no category). The upper boundary of c is the
 * lower one of c + 1 (+inf for the last).
 */
double hd_comfort_category_lower(hd_comfort_category c);

/**
 * The standard's own band of category @p c (Annex C), m/s^2, into @p lo and @p hi (0 for
 * the first band's lower end, +inf for the last band's upper end). @return HD_OK, or
 * HD_EINVAL for no category (lo, hi then NaN).
 */
int hd_comfort_category_band(hd_comfort_category c, double *lo, double *hi);

#ifdef __cplusplus
}
#endif
#endif
