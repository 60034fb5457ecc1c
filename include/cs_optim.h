/* cs_optim.h - optimisation with NLopt: kind = tune (driving functions or any
 * parameters against a weighted sum of metrics, with metric constraints) and
 * kind = fit (parameters against measured data, crane or friction rig).
 *
 * Variables are searched in [lo, hi] (log10 for `log` ones).  Each start is
 * an independent NLopt run; several starts run in parallel and the result is
 * the same whatever the thread count.  A simulation that fails scores the
 * penalty CS_OPTIM_PENALTY (and violates every constraint) and is recorded in
 * the history as failed; the search goes on.
 *
 * The results folder: history.csv (every evaluation, in start order),
 * best.csv, optimum.ini (a ready-to-run study of the optimum), compare.md and
 * compare.csv (all metrics at the start and at the optimum), start_ and
 * best_timeseries.csv, manifest.ini; a fit also writes fit.csv (values,
 * standard errors, which parameters the data determine), fit.md,
 * residuals.csv. */
#ifndef CS_OPTIM_H
#define CS_OPTIM_H

#include "cs_study.h"

#define CS_OPTIM_PENALTY 1e10

typedef void (*csOptimProgressFn)(void *user, int evals, int failed, double best,
                                  double elapsed);

typedef struct {
  int threads;                  /* 0: all cores */
  const char *out;              /* NULL: results/<study name> */
  int overwrite;                /* allow an existing non-empty folder */
  csOptimProgressFn progress;   /* serialised */
  void *progress_user;
  const volatile int *cancel;
} csOptimOptions;

typedef struct {
  char dir[1024];
  int evals, failed;            /* evaluations (all starts and phases) */
  int threads;
  double wall;                  /* s */
  double x_start[CS_MAX_VARS], x_best[CS_MAX_VARS];
  double f_start, f_best;       /* objective at the start and at the optimum */
  int feasible;                 /* the optimum meets every constraint */
  int best_start;
  int nlopt_result;             /* of the best start's last phase */
  /* fit */
  double rms[CS_MAX_CHANNELS];  /* RMS residual per channel (channel unit) */
  double std[CS_MAX_VARS];      /* standard error (parameter unit), NaN: none */
  int determined[CS_MAX_VARS];  /* 1: the data determine the parameter */
} csOptimReport;

csStatus cs_optim_run(const csStudy *st, const csOptimOptions *o, csOptimReport *rep,
                      csError *err);

#endif
