/* sensitivity.c - the estimators of global sensitivity and uncertainty:
 * the input distributions (one table of kinds), Saltelli's design on GSL's
 * Sobol sequence with the Saltelli (2010) first-order and Jansen (1999)
 * total indices and their bootstrap intervals, Morris trajectories and
 * elementary effects, correlated normal draws, quantiles.  No printing,
 * no files, no exit: errors come back as csError. */
#include "cs_sensitivity.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_qrng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cs_linalg.h"
#include "cs_rng.h"

/* ---- distributions ---------------------------------------------------------- */

static const csDistInfo DIST[CS_DIST_COUNT] = {
    [CS_DIST_UNIFORM] = {"range", 2, 1, "range(a, b)"},
    [CS_DIST_LOGUNIFORM] = {"logrange", 2, 1, "logrange(a, b)"},
    [CS_DIST_NORMAL] = {"normal", 2, 0, "normal(mean, sd)"},
    [CS_DIST_LOGNORMAL] = {"lognormal", 2, 0, "lognormal(median, factor)"},
    [CS_DIST_TRIANGULAR] = {"triangular", 3, 1, "triangular(lo, mode, hi)"},
};

const csDistInfo *cs_dist_info(int k) { return k >= 0 && k < CS_DIST_COUNT ? &DIST[k] : NULL; }

const csDistInfo *cs_dist_find(const char *name, int *kind) {
  for (int k = 0; k < CS_DIST_COUNT; k++)
    if (strcmp(DIST[k].name, name) == 0) {
      if (kind) *kind = k;
      return &DIST[k];
    }
  return NULL;
}

const char *cs_dist_check(int kind, const double *a) {
  switch (kind) {
  case CS_DIST_UNIFORM: return a[1] > a[0] ? NULL : "empty range: need a < b";
  case CS_DIST_LOGUNIFORM:
    if (!(a[0] > 0 && a[1] > 0)) return "a log scale needs positive bounds";
    return a[1] > a[0] ? NULL : "empty range: need a < b";
  case CS_DIST_NORMAL: return a[1] > 0 ? NULL : "the standard deviation must be > 0";
  case CS_DIST_LOGNORMAL:
    if (!(a[0] > 0)) return "the median of a lognormal must be > 0";
    return a[1] > 1 ? NULL : "the factor (geometric standard deviation) must be > 1";
  case CS_DIST_TRIANGULAR:
    if (!(a[2] > a[0])) return "empty range: need lo < hi";
    return a[1] >= a[0] && a[1] <= a[2] ? NULL : "the mode must lie in [lo, hi]";
  default: return "unknown distribution";
  }
}

double cs_dist_quantile(int kind, const double *a, double u) {
  switch (kind) {
  case CS_DIST_UNIFORM: return a[0] + (a[1] - a[0]) * u;
  case CS_DIST_LOGUNIFORM: return a[0] * pow(a[1] / a[0], u);
  case CS_DIST_NORMAL: return a[0] + a[1] * gsl_cdf_ugaussian_Pinv(u);
  case CS_DIST_LOGNORMAL: return a[0] * exp(log(a[1]) * gsl_cdf_ugaussian_Pinv(u));
  case CS_DIST_TRIANGULAR: {
    double lo = a[0], m = a[1], hi = a[2], c = (m - lo) / (hi - lo);
    return u < c ? lo + sqrt(u * (hi - lo) * (m - lo)) : hi - sqrt((1 - u) * (hi - lo) * (hi - m));
  }
  default: return NAN;
  }
}

/* ---- Sobol indices ---------------------------------------------------------------- */

csStatus cs_sobol_design(int n, int k, double *u, csError *err) {
  if (n < 1 || k < 1 || k > CS_SOBOL_MAX_K)
    return cs_error_set(err, CS_ERR_ARG, "", "a Sobol design needs n >= 1 and 1 to %d inputs", CS_SOBOL_MAX_K);
  gsl_qrng *q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)(2 * k));
  if (!q) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  double x[2 * CS_SOBOL_MAX_K];
  gsl_qrng_get(q, x); /* the first point is all zeros */
  for (int j = 0; j < n; j++) {
    gsl_qrng_get(q, x);
    double *row = u + (size_t)j * (size_t)(k + 2) * (size_t)k;
    for (int c = 0; c < k + 2; c++)
      for (int i = 0; i < k; i++) {
        int fromB = c == 1 || (c >= 2 && c - 2 == i);
        row[(size_t)c * k + i] = x[fromB ? k + i : i];
      }
  }
  gsl_qrng_free(q);
  return CS_OK;
}

/* S1 and ST of every input over the samples pick[0..m-1] */
static void sobol_point(int k, const double *y, const int *pick, int m, double *s1, double *st) {
  double mean = 0, var = 0;
  for (int t = 0; t < m; t++) {
    const double *r = y + (size_t)pick[t] * (k + 2);
    mean += r[0] + r[1];
  }
  mean /= 2.0 * m;
  for (int t = 0; t < m; t++) {
    const double *r = y + (size_t)pick[t] * (k + 2);
    var += (r[0] - mean) * (r[0] - mean) + (r[1] - mean) * (r[1] - mean);
  }
  var /= 2.0 * m - 1.0;
  for (int i = 0; i < k; i++) {
    double a = 0, b = 0;
    for (int t = 0; t < m; t++) {
      const double *r = y + (size_t)pick[t] * (k + 2);
      double fa = r[0], fb = r[1], fab = r[2 + i];
      a += (fb - mean) * (fab - fa);      /* Saltelli et al. (2010), f(B) centred */
      b += 0.5 * (fa - fab) * (fa - fab); /* Jansen (1999) */
    }
    s1[i] = var > 0 ? a / m / var : NAN;
    st[i] = var > 0 ? b / m / var : NAN;
  }
}

csStatus cs_sobol_indices(int n, int k, const double *y, int nboot, unsigned long long seed,
                          csSobolIndex *idx, int *used, csError *err) {
  if (n < 1 || k < 1 || k > CS_SOBOL_MAX_K) return cs_error_set(err, CS_ERR_ARG, "", "bad Sobol design size");
  int *ok = malloc(sizeof(int) * (size_t)n), *pick = malloc(sizeof(int) * (size_t)n);
  double *bs1 = malloc(sizeof(double) * (size_t)(nboot > 0 ? nboot : 1) * k);
  double *bst = malloc(sizeof(double) * (size_t)(nboot > 0 ? nboot : 1) * k);
  if (!ok || !pick || !bs1 || !bst) {
    free(ok), free(pick), free(bs1), free(bst);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  int m = 0;
  for (int j = 0; j < n; j++) {
    int fine = 1;
    for (int c = 0; c < k + 2; c++) fine &= isfinite(y[(size_t)j * (k + 2) + c]) != 0;
    if (fine) ok[m++] = j;
  }
  *used = m;
  double s1[CS_SOBOL_MAX_K], st[CS_SOBOL_MAX_K];
  for (int i = 0; i < k; i++) idx[i] = (csSobolIndex){NAN, NAN, NAN, NAN, NAN, NAN};
  if (m >= 2) {
    sobol_point(k, y, ok, m, s1, st);
    unsigned long long rng = seed;
    for (int b = 0; b < nboot; b++) {
      for (int t = 0; t < m; t++) pick[t] = ok[cs_rng_next(&rng) % (unsigned long long)m];
      sobol_point(k, y, pick, m, bs1 + (size_t)b * k, bst + (size_t)b * k);
    }
    double *col = malloc(sizeof(double) * (size_t)(nboot > 0 ? nboot : 1));
    for (int i = 0; col && i < k; i++) {
      idx[i].s1 = s1[i];
      idx[i].st = st[i];
      if (nboot < 2 || !isfinite(s1[i])) continue;
      for (int w = 0; w < 2; w++) {
        const double *src = w ? bst : bs1;
        for (int b = 0; b < nboot; b++) col[b] = src[(size_t)b * k + i];
        cs_sort(col, nboot);
        double lo = cs_quantile_sorted(col, nboot, 0.025), hi = cs_quantile_sorted(col, nboot, 0.975);
        if (w) idx[i].st_lo = lo, idx[i].st_hi = hi;
        else idx[i].s1_lo = lo, idx[i].s1_hi = hi;
      }
    }
    if (!col) {
      free(ok), free(pick), free(bs1), free(bst);
      return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    }
    free(col);
  }
  free(ok), free(pick), free(bs1), free(bst);
  return CS_OK;
}

/* ---- Morris ----------------------------------------------------------------------------- */

csStatus cs_morris_design(int r, int k, int p, unsigned long long seed, double *u, csError *err) {
  if (r < 1 || k < 1 || k > 64 || p < 2 || p % 2)
    return cs_error_set(err, CS_ERR_ARG, "", "a Morris design needs r >= 1, 1 to 64 inputs and an even p >= 2");
  unsigned long long rng = seed;
  int level[64], order[64], half = p / 2;
  for (int t = 0; t < r; t++) {
    for (int i = 0; i < k; i++) level[i] = (int)(cs_rng_next(&rng) % (unsigned long long)p);
    cs_rng_shuffle(order, k, &rng);
    double *rows = u + (size_t)t * (k + 1) * k;
    for (int c = 0; c <= k; c++) {
      if (c > 0) {
        int i = order[c - 1];
        level[i] += level[i] + half <= p - 1 ? half : -half;
      }
      for (int i = 0; i < k; i++) rows[(size_t)c * k + i] = (double)level[i] / (p - 1);
    }
  }
  return CS_OK;
}

csStatus cs_morris_effects(int r, int k, const double *u, const double *y, csMorrisEffect *eff, csError *err) {
  if (r < 1 || k < 1) return cs_error_set(err, CS_ERR_ARG, "", "bad Morris design size");
  double *ee = malloc(sizeof(double) * (size_t)r * k);
  int *cnt = calloc((size_t)k, sizeof(int));
  if (!ee || !cnt) {
    free(ee), free(cnt);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  for (int t = 0; t < r; t++) {
    const double *rows = u + (size_t)t * (k + 1) * k, *yt = y + (size_t)t * (k + 1);
    for (int c = 0; c < k; c++) {
      int moved = -1;
      for (int i = 0; i < k; i++)
        if (rows[(size_t)(c + 1) * k + i] != rows[(size_t)c * k + i]) moved = i;
      if (moved < 0 || !isfinite(yt[c]) || !isfinite(yt[c + 1])) continue;
      double d = rows[(size_t)(c + 1) * k + moved] - rows[(size_t)c * k + moved];
      ee[(size_t)moved * r + cnt[moved]++] = (yt[c + 1] - yt[c]) / d;
    }
  }
  for (int i = 0; i < k; i++) {
    int n = cnt[i];
    double s = 0, sa = 0, ss = 0, ssa = 0;
    for (int q = 0; q < n; q++) s += ee[(size_t)i * r + q], sa += fabs(ee[(size_t)i * r + q]);
    double mu = n ? s / n : NAN, mus = n ? sa / n : NAN;
    for (int q = 0; q < n; q++) {
      double e = ee[(size_t)i * r + q];
      ss += (e - mu) * (e - mu);
      ssa += (fabs(e) - mus) * (fabs(e) - mus);
    }
    eff[i].mu = mu;
    eff[i].mu_star = mus;
    eff[i].sigma = n > 1 ? sqrt(ss / (n - 1)) : NAN;
    eff[i].se_mu_star = n > 1 ? sqrt(ssa / (n - 1)) / sqrt((double)n) : NAN;
    eff[i].count = n;
  }
  free(ee), free(cnt);
  return CS_OK;
}

/* ---- correlated normal draws ---------------------------------------------------------------- */

csStatus cs_mvn_draws(int n, int k, const double *mean, const double *sd, const double *corr, int lhs,
                      unsigned long long seed, double *x, csError *err) {
  if (n < 1 || k < 1 || k > 16) return cs_error_set(err, CS_ERR_ARG, "", "normal draws need n >= 1 and 1 to 16 inputs");
  double cov[256], l[256], dinv[16];
  for (int i = 0; i < k; i++)
    for (int j = 0; j < k; j++) cov[i * k + j] = sd[i] * sd[j] * (i == j ? 1.0 : corr[i * k + j]);
  int bad = cs_chol(k, cov, l, dinv);
  if (bad)
    return cs_error_set(err, CS_ERR_INVALID, "", "the covariance is not positive definite (pivot %d)", bad);
  double *z = malloc(sizeof(double) * (size_t)n * k);
  int *perm = malloc(sizeof(int) * (size_t)n);
  if (!z || !perm) {
    free(z), free(perm);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  unsigned long long rng = seed;
  for (int i = 0; i < k; i++) {
    if (lhs) cs_rng_shuffle(perm, n, &rng);
    for (int p = 0; p < n; p++) {
      double g;
      if (lhs) g = gsl_cdf_ugaussian_Pinv((perm[p] + cs_rng_uniform(&rng)) / n);
      else g = cs_rng_gauss(&rng);
      z[(size_t)p * k + i] = g;
    }
  }
  for (int p = 0; p < n; p++)
    for (int i = 0; i < k; i++) {
      double v = mean[i];
      for (int j = 0; j <= i; j++) v += l[i * k + j] * z[(size_t)p * k + j];
      x[(size_t)p * k + i] = v;
    }
  free(z), free(perm);
  return CS_OK;
}

/* ---- summaries ------------------------------------------------------------------------------ */

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

void cs_sort(double *v, int n) {
  if (n > 1) qsort(v, (size_t)n, sizeof *v, cmp_double);
}

double cs_quantile_sorted(const double *v, int n, double q) {
  if (n <= 0) return NAN;
  double h = (n - 1) * q;
  int lo = (int)floor(h);
  if (lo >= n - 1) return v[n - 1];
  if (lo < 0) return v[0];
  return v[lo] + (h - lo) * (v[lo + 1] - v[lo]);
}
