/* stats.c - rank correlation. */
#include "cs_stats.h"

#include <math.h>
#include <stdlib.h>

/* ranks 1..n with ties averaged */
static void ranks(const double *v, int n, double *r) {
  for (int i = 0; i < n; i++) {
    int less = 0, equal = 0;
    for (int j = 0; j < n; j++) {
      less += v[j] < v[i];
      equal += v[j] == v[i];
    }
    r[i] = less + 0.5 * (equal + 1);
  }
}

/* Spearman's rank correlation; NaN when a side is constant */
double cs_spearman(const double *x, const double *y, int n) {
  double *rx = malloc(sizeof(double) * (size_t)n), *ry = malloc(sizeof(double) * (size_t)n);
  double sxy = 0, sxx = 0, syy = 0, mean = 0.5 * (n + 1);
  if (!rx || !ry) { free(rx); free(ry); return NAN; }
  ranks(x, n, rx);
  ranks(y, n, ry);
  for (int i = 0; i < n; i++) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  free(rx);
  free(ry);
  return sxx > 0 && syy > 0 ? sxy / sqrt(sxx * syy) : NAN;
}

