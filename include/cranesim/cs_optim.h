/* cs_optim.h - optimisation: kind = tune (driving functions or any
 * parameters against a weighted sum of metrics, with metric constraints,
 * NLopt) and kind = fit (parameters against measured records of the crane
 * or the friction rig: least squares by default, or NLopt).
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
  /* a notice before the search (the tolerance chosen, or too coarse); may be NULL */
  void (*notice)(void *user, const char *text);
  const volatile int *cancel;
} csOptimOptions;

/* a fit's one verdict (csFitReport.verdict) */
enum {
  CS_FIT_CONVERGED = 1,      /* at an optimum the data support: standard errors hold */
  CS_FIT_NOT_CONVERGED,      /* values, but no standard errors: verdict_text says why and what to do */
  CS_FIT_FAILED              /* no result: every evaluation failed, or the best point is worse than the start */
};
/* converged also when the Gauss-Newton step left is above 0.25 standard
 * errors but at most this many and the objective does not decrease along
 * it (csFitReport.flat): the simulation's accuracy, inside the errors */
#define CS_FIT_FLAT_STEP 1.0

/* what a fit found besides the values */
typedef struct {
  /* the residuals of every record at the optimum */
  int ok[CS_MAX_RECORDS];                        /* the record ran there */
  char reason[CS_MAX_RECORDS][200];              /* why not */
  double rms[CS_MAX_RECORDS][CS_MAX_CHANNELS];   /* RMS of simulated - measured, the channel's unit */
  double noise[CS_MAX_RECORDS][CS_MAX_CHANNELS]; /* the noise the residuals were divided by */
  int source[CS_MAX_RECORDS][CS_MAX_CHANNELS];   /* csNoiseSource */
  double chi2[CS_MAX_RECORDS];                   /* mean rho^2 of each record (1: at its noise) */
  int reweighted;                                /* searches again with the noise from the residuals */
  /* the uncertainty at the optimum */
  int have_jacobian;         /* the Jacobian could be taken */
  int converged;             /* a Gauss-Newton step from the optimum moves no
                                parameter by more than 0.25 standard errors */
  double step;               /* the largest such step, in standard errors */
  double gn[CS_MAX_VARS];    /* that step in the search space (log10 for log
                                variables) */
  int step_var;              /* of this variable (-1: none) */
  int flat;                  /* the objective did not decrease along that step:
                                the simulation's accuracy limits the search */
  double s2;                 /* mean rho^2 of the fit records per degree of freedom */
  int nres, dof;             /* residuals of the fit records, nres - variables */
  double std[CS_MAX_VARS];   /* standard error in the parameter's unit; INFINITY:
                                not determined, NAN: not computed */
  double corr[CS_MAX_VARS][CS_MAX_VARS]; /* correlations of the estimates */
  int determined[CS_MAX_VARS];/* 1: the data determine the parameter */
  int at_bound[CS_MAX_VARS]; /* 1: it ended on a bound of its range */
  int ncombo;
  char combo[4][300];        /* what the data do determine of the others */
  char jac_why[300];         /* why the Jacobian could not be taken */
  /* serial correlation of the residuals at the optimum (Newey-West) */
  double acf1[CS_MAX_RECORDS][CS_MAX_CHANNELS];     /* lag-1 autocorrelation of each channel's residuals */
  int nw_lag[CS_MAX_RECORDS][CS_MAX_CHANNELS];      /* its Bartlett bandwidth (lags) */
  double nw_factor[CS_MAX_RECORDS][CS_MAX_CHANNELS];/* long-run over plain variance of its residuals (n / n_eff) */
  double se_factor[CS_MAX_VARS];                    /* each standard error over its white-noise value */
  int ncoloured;                                    /* channels whose residuals are mostly model error */
  /* the verdict, with its reason and what to do, in one sentence or two */
  int verdict;               /* CS_FIT_* */
  char verdict_text[900];
} csFitReport;

typedef struct {
  char dir[1024];
  int evals, failed;            /* evaluations (all starts and phases) */
  int search_evals;             /* of them, the starts' searches (the rest: the
                                   conclusion, standard errors and verdict) */
  int threads;
  double wall;                  /* s */
  double x_start[CS_MAX_VARS], x_best[CS_MAX_VARS];
  double f_start, f_best;       /* objective at the start and at the optimum */
  int feasible;                 /* the optimum meets every constraint */
  int best_start;
  int starts_run;               /* the starts that ran (starts = auto: until two agreed) */
  int interrupted;              /* a fit stopped by a signal before its end */
  char starts_note[400];        /* starts = auto: why it stopped */
  int nlopt_result;             /* of the best start's last phase */
  int have_best;                /* some evaluation succeeded: x_best, f_best hold */
  int have_init;                /* the first start came from the data (optimize.init) */
  char init_note[1200];         /* what that start is, for the reader */
  char tol_note[600];           /* the integrator's tolerance chosen for the
                                   differences, or why the study's is too coarse */
  int tol_coarse;               /* the study's tolerance is too coarse for them */
  int tol_pinned;               /* the study sets its tolerances: the fit keeps them */
  int fail_count;               /* evaluations that failed with the most frequent reason */
  char fail_reason[300];        /* that reason (one example of it) */
  char history[700];            /* what the history is: "history.csv" or why
                                   it stayed in parts (manifest.ini says it) */
  csFitReport fit;              /* a fit: residuals and uncertainty */
} csOptimReport;

/* a fit's first start (optimize.init): the variables' starts into x, and
 * where the data give them (init = inverse, or auto with a rig record)
 * the inverse model's estimate, said in note (empty: the given start);
 * x_curve (NULL: not wanted) the estimate before its refinements (the
 * law along imposed motion, the shot cycles), x itself when none ran;
 * on `threads` threads (the same estimate on any count); *sigma1_cycles
 * (NULL: not wanted) 1 when rig.sigma1 came from the data's cycles (the
 * ringing after a spring pull's re-sticks, rig.sigma0 with it, or the
 * cycles shot with rig.sigma1 free), else 0 */
csStatus cs_fit_data_start(const csStudy *st, double *x, double *x_curve, int threads, char *note, size_t n,
                           int *sigma1_cycles, csError *err);

csStatus cs_optim_run(const csStudy *st, const csOptimOptions *o, csOptimReport *rep,
                      csError *err);

#endif
