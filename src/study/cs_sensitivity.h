/* cs_sensitivity.h - designs and estimators of global sensitivity and
 * uncertainty: Saltelli's design on GSL's Sobol sequence, first-order
 * (Saltelli 2010) and total (Jansen 1999) indices with bootstrap
 * intervals, Morris trajectories and elementary effects, the quantiles of
 * the input distributions, and multivariate normal draws.  Numbers only:
 * nothing here prints, reads a file or exits. */
#ifndef CS_SENSITIVITY_H
#define CS_SENSITIVITY_H

#include "cs_status.h"

/* ---- input distributions: a table of kinds ------------------------------ */

typedef enum {
  CS_DIST_UNIFORM,     /* range(lo, hi) */
  CS_DIST_LOGUNIFORM,  /* logrange(lo, hi) */
  CS_DIST_NORMAL,      /* normal(mean, sd) */
  CS_DIST_LOGNORMAL,   /* lognormal(median, factor): factor = the geometric sd */
  CS_DIST_TRIANGULAR,  /* triangular(lo, mode, hi) */
  CS_DIST_COUNT
} csDistKind;

typedef struct {
  const char *name;    /* the function of the study file */
  int nargs;           /* its arguments, in the parameter's unit */
  int bounded;         /* 1: a finite support (a Morris grid can use it) */
  const char *usage;   /* "range(a, b)" */
} csDistInfo;

/* the row of kind k, or of the function name (NULL: none) */
const csDistInfo *cs_dist_info(int k);
const csDistInfo *cs_dist_find(const char *name, int *kind);

/* the arguments are valid for the kind: NULL, or why not */
const char *cs_dist_check(int kind, const double *arg);

/* the u-quantile (u in (0, 1); 0 and 1 too for bounded kinds) */
double cs_dist_quantile(int kind, const double *arg, double u);

/* ---- Sobol indices ------------------------------------------------------- */

/* Saltelli's design for k inputs (k <= CS_SOBOL_MAX_K): n samples of
 * k + 2 unit-cube points each, sample j at rows j (k+2) + c: c = 0 the
 * point of A, c = 1 that of B, c = 2 + i A with column i from B.  A and B
 * are the first and last k dimensions of GSL's Sobol sequence (its first
 * point, all zeros, skipped).  u: n (k+2) x k values, row-major. */
enum { CS_SOBOL_MAX_K = 20 };
csStatus cs_sobol_design(int n, int k, double *u, csError *err);

typedef struct {
  double s1, s1_lo, s1_hi;   /* first order and its bootstrap 95 % interval */
  double st, st_lo, st_hi;   /* total */
} csSobolIndex;

/* the indices of one output y[n (k+2)] (the design's order): a sample with
 * a non-finite value among its k + 2 is left out; *used = samples kept;
 * nboot bootstrap resamples of the samples (seeded: the same every time);
 * variance 0 or fewer than 2 samples: NaN indices.  idx[k]. */
csStatus cs_sobol_indices(int n, int k, const double *y, int nboot, unsigned long long seed,
                          csSobolIndex *idx, int *used, csError *err);

/* ---- Morris screening ------------------------------------------------------ */

/* r trajectories of k + 1 points on the grid of p levels {0, 1/(p-1), ..,
 * 1} (p even, >= 2), step Delta = p / (2 (p - 1)): trajectory t at rows
 * t (k+1) + c; between rows c and c + 1 exactly one input moves, by
 * +-Delta.  Each input starts at a uniformly drawn level and moves up when
 * it can, else down, so the pairs an input moves between are uniform over
 * the grid's pairs and the other inputs uniform over its levels.  u: r (k+1)
 * x k values, row-major. */
csStatus cs_morris_design(int r, int k, int p, unsigned long long seed, double *u, csError *err);

typedef struct {
  double mu, mu_star, sigma; /* mean, mean |.|, sd of the elementary effects */
  double se_mu_star;         /* sd of |EE| / sqrt(count) */
  int count;                 /* effects it rests on */
} csMorrisEffect;

/* elementary effects (in unit-cube steps: dy / (+-Delta)) of y[r (k+1)]
 * over the design u; an effect with a non-finite end is left out.  eff[k]. */
csStatus cs_morris_effects(int r, int k, const double *u, const double *y, csMorrisEffect *eff,
                           csError *err);

/* ---- correlated normal draws --------------------------------------------------- */

/* x[n x k] = mean + L z with L L' = diag(sd) corr diag(sd) (corr: k x k,
 * row-major) and z standard normal: random (lhs = 0) or a Latin hypercube
 * on each z (lhs = 1), from seed.  A covariance that is not positive
 * definite fails. */
csStatus cs_mvn_draws(int n, int k, const double *mean, const double *sd, const double *corr, int lhs,
                      unsigned long long seed, double *x, csError *err);

/* ---- summaries ------------------------------------------------------------------ */

/* the q-quantile (0..1, linear between order statistics: R's type 7) of
 * v[n] sorted in place; NaN when n = 0 */
double cs_quantile_sorted(const double *v, int n, double q);
void cs_sort(double *v, int n);

#endif
