/*
 * test_comfort.c - vibration strength: the ISO 2631-1 Wk weighting and the comfort figures.
 *
 * Compares:
 *  - the analog |W(j 2 pi f)| of Annex A's filter with the standard's Table 3 Wk factors at
 *    the one-third-octave nominal frequencies 0.1 ... 400 Hz (within 2 %; they agree to
 *    0.3 %: the table is the formula evaluated at the nominal frequencies, rounded).
 *    The issue quoted 4 Hz 1.036, 5 Hz 1.046 and 8 Hz 1.024 from memory; the formula gives
 *    0.967, 1.039 and 1.036 (7 %, 0.7 % and 1.2 % away), and so does Table 3 as listed
 *    here: the formula is trusted;
 *  - the digital (bilinear, prewarped) filter's gain with the analog one (0.2 % to 63 Hz,
 *    1 % to 100 Hz at fs = 2000 Hz);
 *  - a pure sinusoid A sin(2 pi f t): a_rms with A/sqrt2, a_w with |W(f)| A/sqrt2,
 *    VDV with the closed form (3T/8)^(1/4) |W| A, crest factor with sqrt2;
 *  - a_w of a simulated body acceleration (50 km/h, the paper's road) from the IIR filter
 *    with a_w from the analog |W| applied to the window's spectrum by GSL's real FFT
 *    (Parseval), an independent frequency-domain computation (within 0.2 %; 1e-5 seen);
 *  - the VDV for an exposure, hd_comfort_vdv_exposure: from a 2 s window of a sine whose
 *    weighted amplitude A is known (|W_d| x input), the VDV for 60 s and for 3600 s against
 *    the closed form (3 T_exp / 8)^(1/4) A (within 1e-7: the filter's settle level), and
 *    against hd_comfort_compute on a 60 s window of the same sine (within 1e-7);
 *  - the comfort category of ISO 2631-1 Annex C, hd_comfort_category_of: every band of the
 *    standard's table (typed in here, not taken from the library) sampled at 400 points
 *    on a log scale: a value in only one band gets that band, a value in an overlap one of
 *    the two bands and there the one on its side of the overlap's geometric mean (computed
 *    here); the edges 0.315 (in "a little"), just below and above each boundary; monotone;
 *    NaN, negative and infinite input;
 *  - every error code on purpose.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_real.h>

#include "humpdyn/comfort.h"
#include "humpdyn/humpdyn.h"

#define PI 3.14159265358979323846
#define SQRT1_2 0.70710678118654752440

/* ISO 2631-1:1997 Table 3, Wk column, factor x 1000, at the nominal band frequencies. */
static const double nominal_hz[] = {0.1,  0.125, 0.16, 0.2,  0.25, 0.315, 0.4,  0.5, 0.63, 0.8,
                                    1.0,  1.25,  1.6,  2.0,  2.5,  3.15,  4.0,  5.0, 6.3,  8.0,
                                    10.0, 12.5,  16.0, 20.0, 25.0, 31.5,  40.0, 50,  63,   80,
                                    100,  125,   160,  200,  250,  315,   400};
static const double wk_table[] = {31.2, 48.6, 79.0, 121,  182,  263,  352, 418,  459,  477,
                                  482,  484,  494,  531,  631,  804,  967, 1039, 1054, 1036,
                                  988,  902,  768,  636,  513,  405,  314, 246,  186,  132,
                                  88.7, 54.0, 28.5, 15.2, 7.90, 3.98, 1.95};
#define NBANDS (sizeof nominal_hz / sizeof nominal_hz[0])

static void test_wk_matches_table(void **state) {
  (void)state;
  assert_int_equal(NBANDS, sizeof wk_table / sizeof wk_table[0]);
  hd_weighting w;
  hd_weighting_wk(&w);
  double worst = 0.0, worst_f = 0.0;
  for (size_t i = 0; i < NBANDS; ++i) {
    double g = 1000.0 * hd_weighting_response(&w, nominal_hz[i], NULL, NULL);
    double dev = fabs(g / wk_table[i] - 1.0);
    if (dev > worst) {
      worst = dev;
      worst_f = nominal_hz[i];
    }
    assert_true(dev < 0.02);
  }
  printf("# Wk vs ISO 2631-1 Table 3: worst deviation %.3f %% at %g Hz\n", 100 * worst, worst_f);
  /* A few values spelled out (formula, 4 digits): 1 Hz 0.4825, 4 Hz 0.9672, 8 Hz 1.0364. */
  assert_true(fabs(hd_weighting_response(&w, 1.0, NULL, NULL) - 0.4825) < 5e-4);
  assert_true(fabs(hd_weighting_response(&w, 4.0, NULL, NULL) - 0.9672) < 5e-4);
  assert_true(fabs(hd_weighting_response(&w, 8.0, NULL, NULL) - 1.0364) < 5e-4);
  /* zero at DC, and the response's modulus equals its parts */
  double re, im;
  double g = hd_weighting_response(&w, 5.0, &re, &im);
  assert_true(fabs(hypot(re, im) - g) < 1e-15);
  assert_true(hd_weighting_response(&w, 0.0, NULL, NULL) == 0.0);
  /* slowest pole: the 0.4 Hz Butterworth high pass, 2 pi 0.4 / sqrt 2 */
  assert_true(fabs(hd_weighting_slowest_rate(&w) - 2 * PI * 0.4 / sqrt(2.0)) < 1e-12);
}

static void test_digital_gain(void **state) {
  (void)state;
  hd_weighting w;
  hd_weighting_wk(&w);
  hd_wfilter f;
  assert_int_equal(hd_wfilter_init(&f, &w, 2000.0, NULL, 0), HD_OK);
  assert_int_equal(f.nsec, 4);
  double worst63 = 0, worst100 = 0;
  for (size_t i = 0; i < NBANDS && nominal_hz[i] <= 100.0; ++i) {
    double ga = hd_weighting_response(&w, nominal_hz[i], NULL, NULL);
    double dev = fabs(hd_wfilter_gain(&f, nominal_hz[i]) / ga - 1.0);
    if (nominal_hz[i] <= 63.0 && dev > worst63)
      worst63 = dev;
    if (dev > worst100)
      worst100 = dev;
  }
  printf("# digital Wk at fs = 2000 Hz: worst %.3f %% up to 63 Hz, %.3f %% up to 100 Hz\n",
         100 * worst63, 100 * worst100);
  assert_true(worst63 < 0.002);
  assert_true(worst100 < 0.01);
  /* prewarping puts each corner exactly: the low pass's -3 dB... of Hl alone */
  hd_weighting lp = {0.0, 1.0,      100.0, SQRT1_2,  INFINITY, INFINITY,
                     1,   INFINITY, 1,     INFINITY, 1,        1.0};
  assert_int_equal(hd_wfilter_init(&f, &lp, 400.0, NULL, 0), HD_OK);
  assert_int_equal(f.nsec, 1);
  assert_true(fabs(hd_wfilter_gain(&f, 100.0) - SQRT1_2) < 1e-12);
  assert_true(fabs(hd_weighting_response(&lp, 100.0, NULL, NULL) - SQRT1_2) < 1e-12);
  /* impulse response of the filter is real and decays; reset zeroes the state */
  assert_int_equal(hd_wfilter_init(&f, &w, 2000.0, NULL, 0), HD_OK);
  (void)hd_wfilter_step(&f, 1.0);
  hd_wfilter_reset(&f);
  assert_true(hd_wfilter_step(&f, 0.0) == 0.0);
}

static void sine(double *a, size_t n, double A, double f, double fs) {
  for (size_t j = 0; j < n; ++j)
    a[j] = A * sin(2 * PI * f * (double)j / fs);
}

static void test_sinusoid_closed_forms(void **state) {
  (void)state;
  const double fs = 2000.0, T = 10.0, A = 1.3;
  const size_t n = (size_t)(fs * T);
  const double freqs[] = {1.0, 4.0, 8.0, 16.0, 31.5};
  double *a = malloc(n * sizeof *a);
  assert_non_null(a);
  hd_weighting w;
  hd_weighting_wk(&w);
  hd_wfilter f;
  assert_int_equal(hd_wfilter_init(&f, &w, fs, NULL, 0), HD_OK);
  for (size_t i = 0; i < sizeof freqs / sizeof freqs[0]; ++i) {
    sine(a, n, A, freqs[i], fs);
    hd_comfort c;
    assert_int_equal(hd_comfort_compute(a, n, fs, NULL, &c, NULL, 0), HD_OK);
    double W = hd_weighting_response(&w, freqs[i], NULL, NULL);
    double Wd = hd_wfilter_gain(&f, freqs[i]);
    /* a_rms = A / sqrt 2 (rectangle rule exact over whole periods) */
    assert_true(fabs(c.a_rms - A / sqrt(2.0)) < 1e-12 * A);
    assert_true(fabs(c.vs_db - 20 * log10(A / sqrt(2.0) / 1e-6)) < 1e-10);
    assert_true(fabs(c.a_mean) < 1e-12);
    /* a_w = |W_d| A / sqrt 2 to the settle level; = |W| A / sqrt 2 to the digital gain's
     * deviation (< 0.1 % up to 31.5 Hz at 2 kHz) */
    assert_true(fabs(c.a_w / (Wd * A / sqrt(2.0)) - 1.0) < 1e-7);
    assert_true(fabs(c.a_w / (W * A / sqrt(2.0)) - 1.0) < 1e-3);
    /* VDV = (int (|W| A sin)^4 dt)^(1/4) = (3T/8)^(1/4) |W| A */
    double vdv = pow(3.0 * T / 8.0, 0.25) * Wd * A;
    assert_true(fabs(c.vdv / vdv - 1.0) < 1e-7);
    assert_true(fabs(c.vdv / (pow(3.0 * T / 8.0, 0.25) * W * A) - 1.0) < 1e-3);
    /* crest factor of a sinusoid: sqrt 2 (peak of samples within (pi f/fs)^2/2) */
    assert_true(fabs(c.crest - sqrt(2.0)) < 2e-3);
    assert_true(c.duration == T && c.fs == fs && c.n == (long)n);
    printf("# sine %5.1f Hz: a_w/(|W|A/sqrt2) - 1 = %+.2e, vdv/closed - 1 = %+.2e\n", freqs[i],
           c.a_w / (W * A / sqrt(2.0)) - 1.0, c.vdv / (pow(3.0 * T / 8.0, 0.25) * W * A) - 1.0);
  }
  /* a short window (0.5 s) needs many pre-roll passes but gives the same steady state */
  size_t ns = (size_t)(0.5 * fs);
  sine(a, ns, A, 4.0, fs);
  hd_comfort c;
  assert_int_equal(hd_comfort_compute(a, ns, fs, NULL, &c, NULL, 0), HD_OK);
  assert_true(c.preroll >= (long)(log(1e9) / hd_weighting_slowest_rate(&w) * fs));
  assert_true(fabs(c.a_w / (hd_wfilter_gain(&f, 4.0) * A / sqrt(2.0)) - 1.0) < 1e-7);
  free(a);
}

/* Samples of the body acceleration over @p record periods at 50 km/h after 200 periods. */
typedef struct grid_buf {
  double *a;
  size_t n, cap;
} grid_buf;
static int grab(void *ctx, double t, const double x[4], double xr, double a_s) {
  grid_buf *g = ctx;
  (void)t, (void)x, (void)xr;
  if (g->n < g->cap)
    g->a[g->n++] = a_s;
  return 0;
}

static void test_iir_matches_fft(void **state) {
  (void)state;
  hd_vehicle_params vp;
  hd_road_params rp;
  hd_vehicle_params_default(&vp);
  hd_road_params_default(&rp);
  hd_model m;
  assert_int_equal(hd_model_init(&m, &vp, &rp, NULL, 0), HD_OK);
  hd_solver_config sc;
  hd_solver_config_default(&sc);
  hd_model_solver_config(&m, &sc);
  hd_solver *s = hd_solver_alloc(&sc, 4, NULL, 0);
  assert_non_null(s);
  hd_run_spec spec;
  hd_run_spec_default(&spec);
  spec.transient = 200;
  spec.record = 40;
  spec.samples_per_period = hd_comfort_samples_per_period(m.road.freq, 0.0);
  assert_true(spec.samples_per_period * m.road.freq >= HD_COMFORT_FS_MIN);
  size_t n = (size_t)(spec.record * spec.samples_per_period);
  grid_buf g = {malloc((n + 1) * sizeof(double)), 0, n + 1};
  assert_non_null(g.a);
  hd_sinks sk;
  memset(&sk, 0, sizeof sk);
  sk.ctx = &g;
  sk.grid = grab;
  hd_run_result res;
  double x0[4];
  hd_model_initial_state(&m, x0);
  assert_int_equal(hd_trajectory_run(&m, s, x0, &spec, &sk, &res), HD_OK);
  assert_int_equal(g.n, n + 1);
  double fs = spec.samples_per_period * m.road.freq;
  hd_comfort c;
  assert_int_equal(hd_comfort_compute(g.a, n, fs, NULL, &c, NULL, 0), HD_OK);

  /* Frequency domain: FFT of the window (taken as one period), weight each bin by the
   * analog |W(f_k)|, Parseval. GSL's halfcomplex layout: data[0] = DC, then (re, im). */
  double *d = malloc(n * sizeof *d);
  assert_non_null(d);
  memcpy(d, g.a, n * sizeof *d);
  gsl_fft_real_wavetable *wt = gsl_fft_real_wavetable_alloc(n);
  gsl_fft_real_workspace *ws = gsl_fft_real_workspace_alloc(n);
  assert_int_equal(gsl_fft_real_transform(d, 1, n, wt, ws), GSL_SUCCESS);
  hd_weighting w;
  hd_weighting_wk(&w);
  double sum_w = 0.0, sum_raw = d[0] * d[0];
  for (size_t k = 1; k < n; k += 2) {
    size_t bin = (k + 1) / 2;
    double p2 = d[k] * d[k] + (k + 1 < n ? d[k + 1] * d[k + 1] : 0.0);
    double mult = (k + 1 < n) ? 2.0 : 1.0; /* Nyquist bin (even n) counts once */
    double W = hd_weighting_response(&w, (double)bin * fs / (double)n, NULL, NULL);
    sum_w += mult * W * W * p2;
    sum_raw += mult * p2;
  }
  double aw_fft = sqrt(sum_w) / (double)n, arms_fft = sqrt(sum_raw) / (double)n;
  printf("# 50 km/h: a_rms %.6g (FFT %.6g), a_w IIR %.6g vs FFT %.6g (%+.3f %%), vdv %.4g, "
         "crest %.3g, fs %.0f Hz\n",
         c.a_rms, arms_fft, c.a_w, aw_fft, 100 * (c.a_w / aw_fft - 1), c.vdv, c.crest, fs);
  assert_true(fabs(c.a_rms / arms_fft - 1.0) < 1e-10);
  assert_true(fabs(c.a_w / aw_fft - 1.0) < 0.002);
  assert_true(c.a_w > 0.0 && c.vdv > 0.0 && c.crest >= 1.0);
  gsl_fft_real_wavetable_free(wt);
  gsl_fft_real_workspace_free(ws);
  free(d);
  free(g.a);
  hd_solver_free(s);
}

static void test_samples_per_period(void **state) {
  (void)state;
  double f = hd_kmh_to_ms(50.0) / 1.0; /* 13.89 Hz */
  int M = hd_comfort_samples_per_period(f, 2000.0);
  assert_int_equal(M, 144);
  assert_true(M * f >= 2000.0 && (M - 1) * f < 2000.0);
  assert_int_equal(hd_comfort_samples_per_period(10.0, 2000.0), 200); /* exact quotient */
  assert_int_equal(hd_comfort_samples_per_period(1000.0, 400.0), 16); /* floor of 16 */
  assert_int_equal(hd_comfort_samples_per_period(f, 0.0), 144);       /* default rate */
  assert_int_equal(hd_comfort_samples_per_period(0.0, 2000.0), 0);
  assert_int_equal(hd_comfort_samples_per_period(1e-6, 2000.0), 0); /* over 1e6 */
}

static void test_errors(void **state) {
  (void)state;
  double a[8] = {0, 1, 0, -1, 0, 1, 0, -1};
  hd_comfort c;
  char err[200] = "";
  hd_weighting w;
  hd_weighting_wk(&w);
  hd_wfilter f;
  /* 100 Hz low pass needs fs > 200 Hz */
  assert_int_equal(hd_wfilter_init(&f, &w, 150.0, err, sizeof err), HD_EINVAL);
  assert_non_null(strstr(err, "100"));
  assert_int_equal(hd_wfilter_init(&f, &w, NAN, err, sizeof err), HD_EINVAL);
  assert_int_equal(hd_wfilter_init(&f, &w, -1.0, err, sizeof err), HD_EINVAL);
  hd_weighting bad = w;
  bad.q4 = 0.0;
  assert_int_equal(hd_wfilter_init(&f, &bad, 2000.0, err, sizeof err), HD_EINVAL);
  assert_int_equal(hd_comfort_compute(a, 1, 2000.0, NULL, &c, err, sizeof err), HD_EINVAL);
  assert_true(isnan(c.a_rms) && isnan(c.a_w) && c.n == 0);
  assert_int_equal(hd_comfort_compute(NULL, 8, 2000.0, NULL, &c, err, sizeof err), HD_EINVAL);
  assert_int_equal(hd_comfort_compute(a, 8, 100.0, NULL, &c, err, sizeof err), HD_EINVAL);
  a[3] = NAN;
  assert_int_equal(hd_comfort_compute(a, 8, 2000.0, NULL, &c, err, sizeof err), HD_EINVAL);
  assert_non_null(strstr(err, "sample 3"));
  a[3] = -1;
  hd_comfort_config cc;
  hd_comfort_config_default(&cc);
  cc.settle = 1.0;
  assert_int_equal(hd_comfort_compute(a, 8, 2000.0, &cc, &c, err, sizeof err), HD_EINVAL);
  cc.settle = 1e-6;
  assert_int_equal(hd_comfort_compute(a, 8, 2000.0, &cc, &c, err, sizeof err), HD_OK);
  /* an all-zero signal: a_rms 0, dB -inf, crest undefined (NaN), never garbage */
  double z[4] = {0, 0, 0, 0};
  assert_int_equal(hd_comfort_compute(z, 4, 2000.0, NULL, &c, NULL, 0), HD_OK);
  assert_true(c.a_rms == 0.0 && isinf(c.vs_db) && c.vs_db < 0 && isnan(c.crest));
}

static void test_vdv_exposure(void **state) {
  (void)state;
  const double fs = 2000.0, f0 = 4.0, A0 = 0.9;
  const size_t n_short = (size_t)(2.0 * fs), n_long = (size_t)(60.0 * fs);
  double *a = malloc(n_long * sizeof *a);
  assert_non_null(a);
  hd_weighting w;
  hd_weighting_wk(&w);
  hd_wfilter flt;
  assert_int_equal(hd_wfilter_init(&flt, &w, fs, NULL, 0), HD_OK);
  const double A = hd_wfilter_gain(&flt, f0) * A0; /* amplitude of a_w(t) = A sin */
  sine(a, n_short, A0, f0, fs);
  hd_comfort c2;
  assert_int_equal(hd_comfort_compute(a, n_short, fs, NULL, &c2, NULL, 0), HD_OK);
  assert_true(c2.duration == 2.0);
  /* VDV over T of A sin: (int A^4 sin^4 dt)^(1/4) = (3T/8)^(1/4) A */
  const double texp[] = {60.0, 3600.0, 2.0, 0.5};
  for (size_t i = 0; i < sizeof texp / sizeof texp[0]; i++) {
    double v = hd_comfort_vdv_exposure(c2.vdv, c2.duration, texp[i]);
    double closed = pow(3.0 * texp[i] / 8.0, 0.25) * A;
    printf("# vdv for %6g s from a 2 s window: %.9g, closed form %.9g\n", texp[i], v, closed);
    assert_true(fabs(v / closed - 1.0) < 1e-7);
  }
  /* the measured VDV of a 60 s window of the same motion */
  sine(a, n_long, A0, f0, fs);
  hd_comfort c60;
  assert_int_equal(hd_comfort_compute(a, n_long, fs, NULL, &c60, NULL, 0), HD_OK);
  assert_true(fabs(hd_comfort_vdv_exposure(c2.vdv, c2.duration, 60.0) / c60.vdv - 1.0) < 1e-7);
  /* the same exposure as the window: the measured VDV itself */
  assert_true(hd_comfort_vdv_exposure(c60.vdv, 60.0, 60.0) == c60.vdv);
  /* no value from bad input */
  assert_true(isnan(hd_comfort_vdv_exposure(NAN, 1.0, 1.0)));
  assert_true(isnan(hd_comfort_vdv_exposure(-1.0, 1.0, 1.0)));
  assert_true(isnan(hd_comfort_vdv_exposure(1.0, 0.0, 1.0)));
  assert_true(isnan(hd_comfort_vdv_exposure(1.0, 1.0, 0.0)));
  assert_true(isnan(hd_comfort_vdv_exposure(1.0, 1.0, -5.0)));
  assert_true(isnan(hd_comfort_vdv_exposure(1.0, INFINITY, 1.0)));
  assert_true(isnan(hd_comfort_vdv_exposure(1.0, 1.0, INFINITY)));
  assert_true(hd_comfort_vdv_exposure(0.0, 1.0, 2.0) == 0.0);
  free(a);
}

/* ISO 2631-1:1997 Annex C, as printed: the six bands (m/s^2) and their words. */
static const double iso_lo[6] = {0.0, 0.315, 0.5, 0.8, 1.25, 2.0};
static const double iso_hi[6] = {0.315, 0.63, 1.0, 1.6, 2.5, INFINITY};
static const char *const iso_words[6] = {"not uncomfortable",    "a little uncomfortable",
                                         "fairly uncomfortable", "uncomfortable",
                                         "very uncomfortable",   "extremely uncomfortable"};

static int in_band(double v, int b) { return v >= iso_lo[b] && v < iso_hi[b]; }

static void test_comfort_category(void **state) {
  (void)state;
  /* names and bands */
  for (int b = 0; b < 6; b++) {
    assert_string_equal(hd_comfort_category_name((hd_comfort_category)b), iso_words[b]);
    double lo, hi;
    assert_int_equal(hd_comfort_category_band((hd_comfort_category)b, &lo, &hi), HD_OK);
    assert_true(lo == iso_lo[b] && hi == iso_hi[b]);
  }
  assert_string_equal(hd_comfort_category_name(HD_COMFORT_CAT_NONE), "");
  assert_string_equal(hd_comfort_category_name((hd_comfort_category)6), "");
  double lo, hi;
  assert_int_equal(hd_comfort_category_band(HD_COMFORT_CAT_NONE, &lo, &hi), HD_EINVAL);
  assert_true(isnan(lo) && isnan(hi));
  /* boundaries: 0.315, then the geometric means of the overlaps */
  const double bound[6] = {
      0.0, 0.315, sqrt(0.5 * 0.63), sqrt(0.8 * 1.0), sqrt(1.25 * 1.6), sqrt(2.0 * 2.5)};
  for (int b = 0; b < 6; b++)
    assert_true(fabs(hd_comfort_category_lower((hd_comfort_category)b) - bound[b]) <
                1e-15 * (1.0 + bound[b]));
  assert_true(isnan(hd_comfort_category_lower(HD_COMFORT_CAT_NONE)));
  /* the table's edges */
  assert_int_equal(hd_comfort_category_of(0.0), HD_COMFORT_NOT_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(0.3149), HD_COMFORT_NOT_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(0.315), HD_COMFORT_A_LITTLE_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(0.4999), HD_COMFORT_A_LITTLE_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(0.5), HD_COMFORT_A_LITTLE_UNCOMFORTABLE); /* overlap */
  assert_int_equal(hd_comfort_category_of(0.63), HD_COMFORT_FAIRLY_UNCOMFORTABLE);  /* overlap */
  assert_int_equal(hd_comfort_category_of(0.6301), HD_COMFORT_FAIRLY_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(0.7999), HD_COMFORT_FAIRLY_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(1.0001), HD_COMFORT_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(1.2499), HD_COMFORT_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(1.6001), HD_COMFORT_VERY_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(1.9999), HD_COMFORT_VERY_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(2.5001), HD_COMFORT_EXTREMELY_UNCOMFORTABLE);
  assert_int_equal(hd_comfort_category_of(100.0), HD_COMFORT_EXTREMELY_UNCOMFORTABLE);
  for (int b = 2; b < 6; b++) {
    assert_int_equal(hd_comfort_category_of(bound[b] * (1 - 1e-12)), b - 1);
    assert_int_equal(hd_comfort_category_of(bound[b]), b);
  }
  /* a log sweep over 0.1 .. 10 m/s^2 */
  int prev = 0;
  for (int i = 0; i <= 400; i++) {
    double v = 0.1 * pow(100.0, i / 400.0);
    int c = (int)hd_comfort_category_of(v);
    assert_true(c >= 0 && c < 6);
    assert_true(c >= prev); /* monotone */
    prev = c;
    assert_true(in_band(v, c)); /* always one of the standard's bands */
    int nb = 0, first = -1;
    for (int b = 0; b < 6; b++)
      if (in_band(v, b)) {
        nb++;
        if (first < 0)
          first = b;
      }
    assert_true(nb == 1 || nb == 2);
    if (nb == 1)
      assert_int_equal(c, first);
    else /* in the overlap of bands first and first + 1 */
      assert_int_equal(c, v < sqrt(iso_lo[first + 1] * iso_hi[first]) ? first : first + 1);
  }
  assert_int_equal(hd_comfort_category_of(NAN), HD_COMFORT_CAT_NONE);
  assert_int_equal(hd_comfort_category_of(-0.1), HD_COMFORT_CAT_NONE);
  assert_int_equal(hd_comfort_category_of(INFINITY), HD_COMFORT_CAT_NONE);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_wk_matches_table),      cmocka_unit_test(test_digital_gain),
      cmocka_unit_test(test_sinusoid_closed_forms), cmocka_unit_test(test_iir_matches_fft),
      cmocka_unit_test(test_samples_per_period),    cmocka_unit_test(test_errors),
      cmocka_unit_test(test_vdv_exposure),          cmocka_unit_test(test_comfort_category),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
