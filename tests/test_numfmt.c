/* test_numfmt.c - cs_fmt_g10 gives the bytes of printf("%.10g"): special
 * values, halfway cases, the edges of fixed and exponent notation, and
 * millions of random doubles of every magnitude and bit pattern. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "cs_numfmt.h"

static uint64_t state = 88172645463325252ULL;
static uint64_t next(void) {
  state ^= state << 13;
  state ^= state >> 7;
  state ^= state << 17;
  return state;
}

static int same(double x) {
  char a[64], b[64];
  int n = cs_fmt_g10(x, a);
  snprintf(b, sizeof b, "%.10g", x);
  if (strcmp(a, b) != 0 || n != (int)strlen(a)) {
    CHECK(0, "%a: cs_fmt_g10 gives '%s', printf '%s'", x, a, b);
    return 0;
  }
  return 1;
}

int main(void) {
  /* the values whose text is known */
  static const double known[] = {0.0, -0.0, 1, -1, 0.1, 1e-5, 1e-4, 9.9999999995e-5, 123456789, 1234567890,
                                 12345678901.0, 9999999999.5, 9999999999.4, 0.00012345678905, 1.5, 2.5,
                                 12345678905.0, 12345678915.0, 1e300, 1e-300, 5e-324, 1.7976931348623157e308,
                                 INFINITY, -INFINITY, NAN, 3.14159265358979, 6.02214076e23, 1.602176634e-19};
  int ok = 1;
  for (size_t i = 0; i < sizeof known / sizeof *known; i++) ok &= same(known[i]);
  CHECK(ok, "known values");
  char buf[64];
  cs_fmt_g10(12345678905.0, buf); /* a tie: printf rounds half to even */
  CHECK(strcmp(buf, "1.23456789e+10") == 0, "the tie 12345678905 -> %s", buf);
  /* random: bit patterns, every magnitude, short decimals (many ties) */
  long bad = 0, n = 3000000;
  for (long i = 0; i < n && bad < 5; i++) {
    uint64_t r = next();
    double x;
    if (i % 3 == 0) memcpy(&x, &r, sizeof x);
    else if (i % 3 == 1) x = ((double)(r >> 11) / 9007199254740992.0 - 0.5) * pow(10, (int)(next() % 80) - 40);
    else x = (double)(int64_t)(r % 100000000000ULL) / pow(10, (int)(next() % 14));
    bad += !same(x);
  }
  NOTE("%ld random doubles, %ld differ from printf", n, bad);
  CHECK(bad == 0, "random doubles");
  return check_done("test_numfmt");
}
