/*
 * test_format.c - hd_format_g17 against the C library's snprintf("%.17g"), the
 * independent reference: the same bytes for every value tried. Random bit patterns over
 * all finite doubles; random values in the magnitudes the fast path takes (1e-11 ..
 * 1e17) and around its edges; the exact ties of the 18th digit (round-half-to-even);
 * the values where the rounding carries into a new decade (9.99...95); the switches
 * between the fixed and the exponent form (1e-5, 1e-4, 1e16, 1e17); integers, zeros,
 * subnormals, the largest double and non-finite values (the snprintf path).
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

#include "humpdyn/io.h"

static long g_checked;

static void same(double v) {
  char want[64], got[HD_G17_BUF + 8];
  memset(got, 'x', sizeof got);
  int n = snprintf(want, sizeof want, "%.17g", v);
  size_t len = hd_format_g17(got, v);
  if ((size_t)n != len || strcmp(want, got) != 0) {
    uint64_t b;
    memcpy(&b, &v, sizeof b);
    fail_msg("bits 0x%016llx: snprintf \"%s\", hd_format_g17 \"%s\" (length %zu)",
             (unsigned long long)b, want, got, len);
  }
  assert_true(len < HD_G17_BUF);
  g_checked++;
}

/* xorshift64*: reproducible pseudo-random bits */
static uint64_t g_state = 0x9e3779b97f4a7c15ULL;
static uint64_t rnd(void) {
  g_state ^= g_state >> 12;
  g_state ^= g_state << 25;
  g_state ^= g_state >> 27;
  return g_state * 2685821657736338717ULL;
}

static double from_bits(uint64_t b) {
  double v;
  memcpy(&v, &b, sizeof v);
  return v;
}

static void test_random_bits(void **state) {
  (void)state;
  for (long i = 0; i < 1000000; i++) {
    double v = from_bits(rnd());
    if (isfinite(v))
      same(v);
  }
}

/* |v| = mantissa x 10^[-13, 18]: the fast path's range and a little beyond both ends */
static void test_common_magnitudes(void **state) {
  (void)state;
  for (long i = 0; i < 1500000; i++) {
    double u = (double)(rnd() >> 11) / 9007199254740992.0; /* [0, 1) */
    int k = (int)(rnd() % 32) - 13;
    double v = (1.0 + 9.0 * u) * pow(10.0, k);
    same((rnd() & 1) ? -v : v);
    same(nextafter(v, INFINITY));
  }
}

/* Exact ties: |v| 10^s = N + 1/2 exactly (e + s = -1), both parities of N, and the
 * neighbours of each. */
static void test_ties(void **state) {
  (void)state;
  long ties = 0;
  for (int k = -11; k <= 16; k++) {
    for (int i = 0; i < 20000; i++) {
      /* an 18-digit decimal ending in 5 with k + 1 integer digits, if it is a double */
      double base = pow(10.0, k);
      double v = base * (1.0 + 8.9 * (double)(rnd() >> 11) / 9007199254740992.0);
      /* round v to a multiple of 2^(e) with e = -1 - s: ties need m 5^s odd and e + s = -1 */
      int s = 16 - k, e = -1 - s;
      double q = ldexp(1.0, e);
      double t = nearbyint(v / q) * q;
      if (t > 0 && isfinite(t)) {
        same(t);
        same(nextafter(t, 0));
        same(nextafter(t, INFINITY));
        /* an exact tie: t / q an odd integer below 2^53 (t = N' 2^e exactly, and
         * t 10^s = N' 5^s / 2 with N' 5^s odd) */
        double nq = t / q;
        if (nq < 9007199254740992.0 && fmod(nq, 2.0) == 1.0)
          ties++;
      }
    }
  }
  /* hand-made ties: 10^15 + 0.25 (18th digit exactly 5, N even), 10^15 + 0.75 (odd) */
  same(1e15 + 0.25);
  same(1e15 + 0.75);
  same(1e15 + 0.125);
  same(2.5e-1);
  same(0.5);
  same(1.5);
  print_message("%ld exact ties of the 18th digit\n", ties);
  assert_true(ties > 100000);
}

static void test_edges(void **state) {
  (void)state;
  static const double fixed[] = {0.0,
                                 -0.0,
                                 1.0,
                                 -1.0,
                                 0.1,
                                 0.2,
                                 0.3,
                                 1.0 / 3.0,
                                 2.0 / 3.0,
                                 1e-4,
                                 1e-5,
                                 9.9999e-5,
                                 1e16,
                                 1e17,
                                 9.999999999999999e16,
                                 1e-11,
                                 1e-12,
                                 123456789012345678.0,
                                 5e-324,
                                 2.2250738585072014e-308,
                                 1.7976931348623157e308,
                                 4503599627370496.0,
                                 9007199254740992.0,
                                 9007199254740993.0,
                                 299792458.0,
                                 3.14159265358979323846,
                                 2.718281828459045,
                                 6.02214076e23,
                                 1.602176634e-19,
                                 0.1 + 0.2,
                                 100.0,
                                 1e5,
                                 123.456,
                                 -0.000123,
                                 9.5,
                                 99.5,
                                 0.095};
  for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) {
    same(fixed[i]);
    same(nextafter(fixed[i], INFINITY));
    same(nextafter(fixed[i], -INFINITY));
  }
  /* around every power of ten, the decade carries (9.99..95 -> 10) and the form switches */
  for (int k = -330; k <= 308; k++) {
    double p = pow(10.0, k);
    double v = p;
    for (int j = 0; j < 40; j++) {
      same(v);
      same(-v);
      v = nextafter(v, 0);
    }
    v = p;
    for (int j = 0; j < 40; j++) {
      same(v);
      v = nextafter(v, INFINITY);
    }
  }
  /* integers and halves */
  for (long i = -100000; i <= 100000; i++) {
    same((double)i);
    same((double)i + 0.5);
  }
  /* the snprintf path: non-finite values */
  same(INFINITY);
  same(-INFINITY);
  same(NAN);
  print_message("hd_format_g17 = snprintf(\"%%.17g\") for %ld values\n", g_checked);
}

/* The CSV writer's row against the text built here by hand from the same rules (docs/cli.md
 * §3: "%.17g" numbers, empty non-finite fields, quoting by RFC 4180, the shortest exact
 * parameter value), through a memory stream; a row longer than the writer's 512-byte
 * buffer comes out whole. */
static void test_csv_writer(void **state) {
  (void)state;
  char *mem = NULL;
  size_t len = 0;
  FILE *fp = open_memstream(&mem, &len);
  assert_non_null(fp);
  hd_csv_writer w;
  hd_csv_begin(&w, fp, NULL);
  hd_csv_value(&w, 58.6);
  hd_csv_num(&w, 0.1);
  hd_csv_num(&w, NAN);
  hd_csv_num(&w, -INFINITY);
  hd_csv_long(&w, -9223372036854775807L - 1);
  hd_csv_text(&w, "a,b \"c\"");
  hd_csv_bool(&w, 1);
  hd_csv_text(&w, "");
  assert_int_equal(hd_csv_end(&w), 0);
  char big[700];
  memset(big, 'x', sizeof big - 1);
  big[sizeof big - 1] = '\0';
  hd_csv_begin(&w, fp, NULL);
  hd_csv_text(&w, big);
  hd_csv_num(&w, 1e300);
  assert_int_equal(hd_csv_end(&w), 0);
  fclose(fp);
  char want[1024];
  char g[40];
  snprintf(g, sizeof g, "%.17g", 0.1);
  int n = snprintf(want, sizeof want, "58.6,%s,,,-9223372036854775808,\"a,b \"\"c\"\"\",true,\n%s,%.17g\n",
                   g, big, 1e300);
  assert_true(n > 0 && (size_t)n < sizeof want);
  assert_int_equal(len, (size_t)n);
  assert_memory_equal(mem, want, len);
  free(mem);
  /* the shortest exact text */
  char b[40];
  assert_int_equal(hd_format_shortest(b, sizeof b, 58.6), 4);
  assert_string_equal(b, "58.6");
  hd_format_shortest(b, sizeof b, 0.1 + 0.2);
  assert_string_equal(b, "0.30000000000000004");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_random_bits),
      cmocka_unit_test(test_common_magnitudes),
      cmocka_unit_test(test_ties),
      cmocka_unit_test(test_edges),
      cmocka_unit_test(test_csv_writer),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
