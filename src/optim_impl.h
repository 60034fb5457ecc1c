/* optim_impl.h - what the parts of the optimiser share (optim.c: the
 * starts and NLopt; evaluate.c: one evaluation; fit.c: the residuals of the
 * measured records; uncert.c: the standard errors; optim_out.c: the
 * files).  Not a public header. */
#ifndef CS_OPTIM_IMPL_H
#define CS_OPTIM_IMPL_H

#include <stdio.h>

#include "cs_metrics.h"
#include "cs_optim.h"

/* ---- the search space: u = x, or log10 x for a log variable ---------------- */

double cs_var_u(const csVariable *v, double x);
/* x from u, clamped to [lo, hi] (rounding at the bounds) */
double cs_var_x(const csVariable *v, double u);

/* ---- one evaluation ----------------------------------------------------------- */

/* a simulated time series of the fit channels */
typedef struct {
  double *t;                 /* s, sample times */
  double *v;                 /* samples x channels */
  int n, cap, nch;
  const int *col;            /* the time-series column of each channel */
} csSeries;

/* what one thread needs to evaluate points: its own model and buffers */
typedef struct {
  const csStudy *st;
  csModel m;                 /* the model of the point evaluated */
  csSeries ser;              /* crane fits: the simulated channels */
  int nres;                  /* residuals of a fit */
  double *res;               /* weighted residuals w (sim - data) */
  double *raw;               /* sim - data */
  const volatile int *cancel;
} csEvaluator;

/* the outcome at a point: objective, constraints (<= 0 feasible), metrics */
typedef struct {
  double f;
  double c[CS_MAX_TERMS];
  double metric[CS_METRIC_COUNT];
  int ok;
  char reason[300];          /* why it failed, quotes replaced */
} csOutcome;

/* what rank 0 needs of an optimisation start that ran elsewhere */
typedef struct {
  int have_best, evals, failed, result;
  double best_f, best_viol, best_u[CS_MAX_VARS];
} csStartOutcome;

/* 1 on success, 0 when out of memory */
int cs_eval_init(csEvaluator *e, const csStudy *st, const volatile int *cancel);
void cs_eval_free(csEvaluator *e);

/* evaluate at x (the parameters' units); a tune (or a fit with plain =
 * 1) simulates and takes the metrics, writing the time series to ts_path
 * when it is not NULL; a fit computes its residuals.  A failure scores
 * CS_OPTIM_PENALTY and violates every constraint. */
void cs_eval_at(csEvaluator *e, const double *x, int plain, csOutcome *o, const char *ts_path);

/* ---- the fit's residuals (fit.c) ------------------------------------------------ */

/* the residuals of a fit in the data window */
int cs_fit_count(const csFitSpec *f);
/* 1 when row r of the data is inside the window */
int cs_fit_in_window(const csFitSpec *f, int r);
/* buffers for the simulated series of a crane fit; 1 on success */
int cs_fit_buffers(csEvaluator *e);
/* the residuals of the model in e->m into e->res and e->raw */
csStatus cs_fit_residuals(csEvaluator *e, csError *err);

/* ---- the standard errors (uncert.c) --------------------------------------------- */

/* standard errors and what the data determine at the optimum ubest (the
 * search space), from central differences of the residuals computed on
 * `threads` threads, into rep->std and rep->determined */
csStatus cs_uncertainty(const csStudy *st, const double *ubest, int threads,
                        const volatile int *cancel, csOptimReport *rep, csError *err);

/* ---- the files (optim_out.c) ---------------------------------------------------- */

/* the header of history.csv (and of each start's part) */
void cs_history_header(FILE *f, const csStudy *st);
/* one evaluation as a line of the history */
void cs_history_line(FILE *f, const csStudy *st, int start, int phase, int eval, const double *x,
                     const csOutcome *o, int feasible);
/* history.csv from the starts' parts (removed afterwards) */
csStatus cs_history_merge(const csStudy *st, const char *dir, int starts, csError *err);
/* the path of start k's part of the history */
void cs_history_part(const char *dir, int k, char *buf, size_t n);

/* best.csv, optimum.ini, compare.csv and .md */
csStatus cs_write_best(const csStudy *st, const csOptimReport *rep, const char *dir, csError *err);
csStatus cs_write_optimum(const csStudy *st, const double *x, const char *dir, csError *err);
csStatus cs_write_compare(const csStudy *st, const csOutcome *a, const csOutcome *b, const char *dir,
                          csError *err);
/* residuals.csv, fit.csv and fit.md at the optimum (rep->rms is filled) */
csStatus cs_write_fit(const csStudy *st, csEvaluator *e, const double *xbest, csOptimReport *rep,
                      const char *dir, csError *err);
/* manifest.ini of an optimisation */
csStatus cs_write_optim_manifest(const csStudy *st, const csOptimReport *rep, csStatus s, const char *dir,
                                 csError *err);

#endif
