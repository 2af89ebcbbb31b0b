/*
 * g17.c - hd_format_g17: the text of printf's "%.17g" (17 significant digits, correctly
 * rounded, the shorter of the fixed and exponent forms, trailing zeros dropped), without
 * printf.
 *
 * Why by hand: formatting numbers is what limits the long sweep commands once the batched
 * engine computes them (docs/performance.md: about 0.35 s of CPU on the main thread for
 * the 600 000 numbers of a 1000-speed bifurcation diagram, and most of rank 0's time per
 * point under MPI, docs/cluster.md). glibc's printf converts through multiple-precision
 * arithmetic whatever the number; here the common magnitudes take an exact integer path.
 *
 * The fast path. A finite double is v = m 2^e (m < 2^53). Let k = floor(log10 |v|) and
 * s = 16 - k, so that |v| 10^s lies in [10^16, 10^17). For 0 <= s <= 27 (|v| from 1e-11 to
 * below 1e17) the product |v| 10^s = m 5^s 2^(e+s) is held exactly in 128 bits
 * (m 5^s < 2^53 5^27 < 2^116): its integer part N and the remainder of the shift give the
 * 17 digits with round-half-to-even on the exact value, which is what glibc does in the
 * default rounding mode. Every other value (and every non-finite one) goes to snprintf.
 * tests/test_format.c compares the two on millions of values, the ties and the
 * boundaries of the two forms included.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "humpdyn/io.h"

#if defined(__SIZEOF_INT128__)
#define HD_G17_FAST 1
__extension__ typedef unsigned __int128 u128;
#endif

#ifdef HD_G17_FAST
static const uint64_t pow5[28] = {1ULL,
                                  5ULL,
                                  25ULL,
                                  125ULL,
                                  625ULL,
                                  3125ULL,
                                  15625ULL,
                                  78125ULL,
                                  390625ULL,
                                  1953125ULL,
                                  9765625ULL,
                                  48828125ULL,
                                  244140625ULL,
                                  1220703125ULL,
                                  6103515625ULL,
                                  30517578125ULL,
                                  152587890625ULL,
                                  762939453125ULL,
                                  3814697265625ULL,
                                  19073486328125ULL,
                                  95367431640625ULL,
                                  476837158203125ULL,
                                  2384185791015625ULL,
                                  11920928955078125ULL,
                                  59604644775390625ULL,
                                  298023223876953125ULL,
                                  1490116119384765625ULL,
                                  7450580596923828125ULL};

/* "00" "01" ... "99" */
static const char two[201] = "00010203040506070809101112131415161718192021222324252627282930313233"
                             "34353637383940414243444546474849505152535455565758596061626364656667"
                             "6869707172737475767778798081828384858687888990919293949596979899";

#define TEN16 10000000000000000ULL
#define TEN17 100000000000000000ULL

/* The 17 digits of |v| (m 2^e, m > 0) as N in [10^16, 10^17) and the decimal exponent of
 * the first, correctly rounded. @return 0, or -1 outside the fast range. */
static int digits17(uint64_t m, int e, uint64_t *out, int *exp10) {
  /* floor(log10 |v|) from the binary exponent (log10 2 ~ 78913 / 2^18), within one of the
   * truth: the loop corrects it */
  int e2 = e + 52; /* floor(log2 |v|) for a normal v */
  int k = e2 >= 0 ? (e2 * 78913) >> 18 : -((-e2 * 78913 + (1 << 18) - 1) >> 18);
  for (int tries = 0; tries < 3; tries++) {
    int s = 16 - k;
    if (s < 0 || s > 27)
      return -1;
    u128 p = (u128)m * pow5[s];
    int sh = e + s; /* |v| 10^s = p 2^sh */
    uint64_t n;
    int up = 0;
    if (sh >= 0) {
      if (sh > 60 || (p >> (64 - sh)) != 0)
        return -1;
      u128 q = p << sh;
      if (q >> 64)
        return -1;
      n = (uint64_t)q;
    } else {
      int r = -sh;
      if (r >= 120)
        return -1;
      u128 q = p >> r;
      if (q >> 64) { /* k too low by much: far above 10^17 */
        k++;
        continue;
      }
      n = (uint64_t)q;
      u128 rem = p - (q << r), half = (u128)1 << (r - 1);
      up = rem > half || (rem == half && (n & 1));
    }
    if (n < TEN16) {
      k--;
      continue;
    }
    if (n >= TEN17) {
      k++;
      continue;
    }
    n += (uint64_t)up;
    if (n == TEN17) { /* 99999999999999999.5 -> 1e17 */
      n = TEN16;
      k++;
    }
    *out = n;
    *exp10 = k;
    return 0;
  }
  return -1;
}
#endif

size_t hd_format_g17(char *buf, double v) {
#ifdef HD_G17_FAST
  uint64_t bits;
  memcpy(&bits, &v, sizeof bits);
  int neg = (int)(bits >> 63), bexp = (int)((bits >> 52) & 0x7ff);
  uint64_t frac = bits & ((1ULL << 52) - 1);
  char *p = buf;
  if (bexp == 0 && frac == 0) {
    if (neg)
      *p++ = '-';
    *p++ = '0';
    *p = '\0';
    return (size_t)(p - buf);
  }
  if (bexp != 0x7ff && bexp != 0) {
    uint64_t n;
    int x;
    if (digits17(frac | (1ULL << 52), bexp - 1075, &n, &x) == 0) {
      char d[17];
      uint32_t hi = (uint32_t)(n / 100000000u), lo = (uint32_t)(n % 100000000u);
      d[0] = (char)('0' + hi / 100000000u); /* 1 .. 9 */
      hi %= 100000000u;
      for (int i = 6; i >= 0; i -= 2) { /* digits 1-8 from hi, 9-16 from lo, two at a time */
        memcpy(d + 1 + i, two + 2 * (hi % 100u), 2);
        memcpy(d + 9 + i, two + 2 * (lo % 100u), 2);
        hi /= 100u;
        lo /= 100u;
      }
      int nd = 17; /* significant digits once the trailing zeros are dropped */
      while (nd > 1 && d[nd - 1] == '0')
        nd--;
      if (neg)
        *p++ = '-';
      if (x < -4 || x >= 17) { /* d.ddde+XX */
        *p++ = d[0];
        if (nd > 1) {
          *p++ = '.';
          memcpy(p, d + 1, (size_t)(nd - 1));
          p += nd - 1;
        }
        *p++ = 'e';
        *p++ = x < 0 ? '-' : '+';
        int ax = x < 0 ? -x : x;
        if (ax >= 100)
          *p++ = (char)('0' + ax / 100);
        *p++ = (char)('0' + ax / 10 % 10);
        *p++ = (char)('0' + ax % 10);
      } else if (x >= 0) { /* ddd.ddd */
        memcpy(p, d, (size_t)(x + 1));
        p += x + 1;
        if (nd > x + 1) {
          *p++ = '.';
          memcpy(p, d + x + 1, (size_t)(nd - x - 1));
          p += nd - x - 1;
        }
      } else { /* 0.000ddd */
        *p++ = '0';
        *p++ = '.';
        for (int i = 0; i < -x - 1; i++)
          *p++ = '0';
        memcpy(p, d, (size_t)nd);
        p += nd;
      }
      *p = '\0';
      return (size_t)(p - buf);
    }
  }
#endif
  int n = snprintf(buf, HD_G17_BUF, "%.17g", v);
  return n > 0 ? (size_t)n : 0;
}
