/* numfmt.c - "%.10g" without printf's exact conversion (cs_numfmt.h) */
#include "cs_numfmt.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* 10^k as a long double, exact for 0 <= k <= 27 (5^27 < 2^64) */
static const long double P10[28] = {1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
                                    1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
                                    1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};

/* a 10^k with at most two roundings (|k| <= 54) */
static long double scale10(double a, int k) {
  long double y = a;
  if (k >= 0) return k > 27 ? y * P10[27] * P10[k - 27] : y * P10[k];
  return -k > 27 ? y / P10[27] / P10[-k - 27] : y / P10[-k];
}

/* the 10 significant digits of a > 0 (n in [1e9, 1e10)) and its decimal
 * exponent; 0 when the one rounding here might differ from the exact one */
static int digits10(double a, uint64_t *n, int *e) {
  uint64_t bits;
  memcpy(&bits, &a, sizeof bits);
  int b2 = (int)((bits >> 52) & 0x7ff) - 1023; /* a in [2^b2, 2^(b2+1)) (a normal number) */
  int x = (int)floor(b2 * 0.30102999566398120); /* the decimal exponent, within one */
  for (int pass = 0; pass < 2; pass++) {
    int k = 9 - x;
    if (k > 54 || k < -54) return 0; /* beyond 1e-45 .. 1e63: rare, printf */
    long double y = scale10(a, k);
    if (y < 1e9L) {
      x--;
      continue;
    }
    if (y >= 1e10L) {
      x++;
      continue;
    }
    uint64_t fl = (uint64_t)y; /* y > 0: truncation is the floor */
    long double frac = y - (long double)fl;
    /* y is within 2e-9 of the exact value (two roundings of a 64-bit
     * mantissa, y < 1e10): only a fraction near one half could round the
     * other way */
    if (fabsl(frac - 0.5L) < 1e-6L) return 0;
    uint64_t m = fl + (frac > 0.5L);
    if (m == 10000000000ULL) {
      m = 1000000000ULL;
      x++;
    }
    *n = m;
    *e = x;
    return 1;
  }
  return 0;
}

int cs_fmt_g10(double v, char *buf) {
  if (v == 0) {
    int k = 0;
    if (signbit(v)) buf[k++] = '-';
    buf[k++] = '0';
    buf[k] = '\0';
    return k;
  }
  double a = fabs(v);
  uint64_t n;
  int e;
  if (!isfinite(v) || a < 1e-300 || a > 1e300 || !digits10(a, &n, &e))
    return snprintf(buf, CS_FMT_G10_MAX, "%.10g", v);
  char d[10];
  static const char PAIRS[] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                              "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                              "8081828384858687888990919293949596979899";
  uint32_t hi = (uint32_t)(n / 100000), lo = (uint32_t)(n % 100000); /* 5 digits each */
  for (int half = 0; half < 2; half++) {
    uint32_t part = half ? lo : hi;
    char *p = d + (half ? 5 : 0);
    p[4] = (char)('0' + part % 10);
    part /= 10;
    memcpy(p + 2, PAIRS + 2 * (part % 100), 2);
    memcpy(p, PAIRS + 2 * (part / 100), 2);
  }
  int nd = 10; /* the significant digits left after the trailing zeros */
  while (nd > 1 && d[nd - 1] == '0') nd--;
  int k = 0;
  if (v < 0) buf[k++] = '-';
  if (e < -4 || e >= 10) { /* d.ddde+XX */
    buf[k++] = d[0];
    if (nd > 1) {
      buf[k++] = '.';
      for (int i = 1; i < nd; i++) buf[k++] = d[i];
    }
    buf[k++] = 'e';
    buf[k++] = e < 0 ? '-' : '+';
    int ae = e < 0 ? -e : e;
    if (ae >= 100) buf[k++] = (char)('0' + ae / 100);
    buf[k++] = (char)('0' + (ae / 10) % 10);
    buf[k++] = (char)('0' + ae % 10);
  } else if (e >= 0) { /* ddd.ddd */
    for (int i = 0; i <= e; i++) buf[k++] = d[i];
    if (nd > e + 1) {
      buf[k++] = '.';
      for (int i = e + 1; i < nd; i++) buf[k++] = d[i];
    }
  } else { /* 0.000ddd */
    buf[k++] = '0';
    buf[k++] = '.';
    for (int i = 0; i < -e - 1; i++) buf[k++] = '0';
    for (int i = 0; i < nd; i++) buf[k++] = d[i];
  }
  buf[k] = '\0';
  return k;
}
