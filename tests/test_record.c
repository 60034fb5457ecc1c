/* test_record.c - a fit's measured data (record.c): the noise estimated from
 * the data alone (cs_record_noise_estimate) against Gaussian noise of known
 * sigma on smooth signals, on an even clock, an uneven one and a steady
 * table in no order; and no spread (a straight line) giving 0. */
#include <math.h>

#include "check.h"
#include "cs_math.h"
#include "cs_record.h"
#include "cs_rng.h"

#define N 20001
#define SIGMA 0.01

#define NS 2001 /* a steady table's rows (it is sorted by insertion: short) */

/* the estimate's relative standard deviation, measured over 200 seeds of
 * each of these records: 1.44 to 1.49 / sqrt(n) (independent samples would
 * give the MAD's 1.17 / sqrt(n); the departures from the neighbours' line
 * are correlated).  The tolerance is five of them, 1.5 / sqrt(n) each: 5.3 %
 * for N rows, 17 % for NS; a wrong consistency constant (the MAD's 1.4826
 * of the normal law; 1.0 gives 0.674 sigma, -33 %) fails by far. */
static double tol(int n) { return 5 * 1.5 / sqrt((double)n); }

static double t[N], y[N];

/* a record of one channel: times (or speeds) t, values y */
static csRecord record_of(int kind, int n) {
  csRecord r = {0};
  r.kind = kind;
  r.nch = 1;
  r.nrows = n;
  r.t = t;
  r.val = y;
  return r;
}

static void expect_sigma(const char *what, int kind, int n) {
  csRecord r = record_of(kind, n);
  double s = cs_record_noise_estimate(&r, 0);
  NOTE("%s, %d rows: noise estimate %.6g for sigma %g (%+.2f %%, tolerance %.1f %%)", what, n, s, SIGMA,
       100 * (s / SIGMA - 1), 100 * tol(n));
  CHECK(fabs(s / SIGMA - 1) < tol(n), "%s, %d rows: noise estimate %.6g, expected %g within %.1f %%", what, n, s,
        SIGMA, 100 * tol(n));
}

int main(void) {
  unsigned long long seed = 26;

  /* an even 1 kHz clock, a 1 Hz sine of 0.5 plus the noise */
  for (int i = 0; i < N; i++) {
    t[i] = 1e-3 * i;
    y[i] = 0.5 * sin(2 * CS_PI * t[i]) + SIGMA * cs_rng_gauss(&seed);
  }
  expect_sigma("even clock", CS_REC_RIG_VELOCITY, N);

  /* an uneven clock (each sample up to 0.4 ms early or late): the
   * departure from the neighbours' line is scaled by sqrt(1 + a^2 + b^2) */
  for (int i = 0; i < N; i++) {
    t[i] = 1e-3 * i + 0.4e-3 * (2 * cs_rng_uniform(&seed) - 1);
    y[i] = 0.5 * sin(2 * CS_PI * t[i]) + SIGMA * cs_rng_gauss(&seed);
  }
  expect_sigma("uneven clock", CS_REC_RIG_VELOCITY, N);

  /* a steady table, speeds in no order: sorted by speed first */
  int perm[NS];
  cs_rng_shuffle(perm, NS, &seed);
  for (int i = 0; i < NS; i++) {
    double v = -0.1 + 0.2 * perm[i] / (NS - 1.0);
    t[i] = v;
    y[i] = tanh(v / 0.01) + 0.4 * v + SIGMA * cs_rng_gauss(&seed);
  }
  expect_sigma("steady table in no order", CS_REC_RIG_STEADY, NS);

  /* no noise on a straight line: no spread */
  for (int i = 0; i < N; i++) t[i] = 1e-3 * i, y[i] = 2.0 - 3.0 * t[i];
  csRecord r = record_of(CS_REC_RIG_VELOCITY, N);
  double s = cs_record_noise_estimate(&r, 0);
  CHECK(s < 1e-12, "a straight line without noise: estimate %g, expected 0", s);

  return check_done("test_record");
}
