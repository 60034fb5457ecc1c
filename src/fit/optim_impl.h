/* optim_impl.h - what the parts of the optimiser share (optim.c: the
 * starts, NLopt and the run; evaluate.c: one evaluation; lsq.c: least
 * squares; uncert.c: the uncertainty; optim_out.c: the files).  The fit's
 * residuals are cs_fit.h's.  Not a public header. */
#ifndef CS_OPTIM_IMPL_H
#define CS_OPTIM_IMPL_H

#include <stdio.h>

#include "cs_files.h"
#include "cs_fit.h"
#include "cs_metrics.h"
#include "cs_optim.h"
#include "cs_results.h"

/* ---- the search space: u = x, or log10 x for a log variable ---------------- */

double cs_var_u(const csVariable *v, double x);
/* x from u, clamped to [lo, hi] (rounding at the bounds) */
double cs_var_x(const csVariable *v, double u);

/* ---- one evaluation ----------------------------------------------------------- */

/* what one thread needs to evaluate points: its own model and buffers */
typedef struct {
  const csStudy *st;
  csModel m;                 /* the model of the point evaluated (tune) */
  struct csSim *sim;         /* its simulation, made once and re-run on m
                                (the integrator re-initialised, not made anew) */
  csFitWork *fit;            /* a fit's records (fit) */
  const volatile int *cancel;
  int scenario;              /* a tune with [scenarios], plain evaluations:
                                -1 (cs_eval_init's) the base model itself,
                                k >= 0 scenario k */
  double *scen_metric;       /* nscen x CS_METRIC_COUNT: the metrics of
                                every scenario of the last evaluation */
  int threads;               /* threads over a tune's scenarios (1: one
                                after another; cs_eval_set_threads) */
  int ranks;                 /* 1: the scenarios over the MPI ranks too
                                (every rank evaluates the same points) */
  struct csEvalSlot *slot;   /* threads > 1: each thread's model and
                                simulation */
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

/* starts = auto after start k (outs[0..k] have run): 1 when no more are
 * drawn (a start fits to the noise, two agree, or the two after the
 * first ended CS_STARTS_FAR times above it), the reason into note */
int cs_starts_enough(const csStudy *st, const csStartOutcome *outs, int k, char *note, size_t n);

/* the evaluations of all starts together, for the progress line (changed
 * inside critical(cs_optim_progress) only) */
#define CS_TALLY_REASONS 16
typedef struct {
  int evals, failed;
  double best;
  double t0;                 /* s, wall clock at the start */
  /* the failures by reason (numbers in the text ignored), an example each */
  int nreasons;
  int reason_count[CS_TALLY_REASONS];
  char reason[CS_TALLY_REASONS][300];
  int hist_failed;           /* history parts that could not be written */
  char hist_why[600];        /* the first one's path and the system's reason */
} csTally;

/* the most frequent reason of failure in the tally (NULL: none), its count */
const char *cs_tally_top_reason(const csTally *a, int *count);

/* the phase of an evaluation, in history.csv */
enum {
  CS_PHASE_SEARCH = 1,       /* a start's search */
  CS_PHASE_POLISH = 2,       /* the local polish after a global algorithm */
  CS_PHASE_JACOBIAN = 3,     /* a column of a Jacobian (least squares) */
  CS_PHASE_AGAIN = 4,        /* the search again after the noise changed */
  CS_PHASE_AGAIN_POLISH = 5, /* its polish */
  CS_PHASE_HORIZON = 6       /* a fit over the first part of the records
                                (optimize.horizons): not the whole objective */
};

/* where an evaluation is recorded: its start's outcome and history, and
 * the tally */
typedef struct {
  const csStudy *st;
  const csOptimOptions *opt;
  csOut *hist;               /* this search's part of the history, or NULL */
  int start, phase;
  csStartOutcome *out;
  csTally *all;
  int threads;               /* threads of one evaluation (a tune's
                                scenarios); 0 or 1: one */
  int ranks;                 /* 1: every rank runs this search in lockstep
                                and a tune's scenarios go over the ranks */
} csLogger;

/* record one evaluation at u (the search space) = x (the units) */
void cs_log_eval(csLogger *lg, const double *u, const double *x, const csOutcome *o);

/* an NLopt search from u0 (the algorithm, then its polish), phases phase0
 * and phase0 + 1, the outcome into lg->out (optim.c) */
void cs_nlopt_search(csLogger *lg, const double *u0, int phase0, const csFitNoise *noise);

/* 1 on success, 0 when out of memory; a fit's residuals divide by noise */
int cs_eval_init(csEvaluator *e, const csStudy *st, const csFitNoise *noise, const volatile int *cancel);
void cs_eval_free(csEvaluator *e);
/* a tune's scenarios on `threads` threads (and over the MPI ranks when
 * ranks, every rank then evaluating the same points); the numbers do not
 * depend on either */
void cs_eval_set_threads(csEvaluator *e, int threads, int ranks);

/* evaluate at x (the parameters' units); a tune (or a fit with plain =
 * 1) simulates and takes the metrics, writing the time series to ts_path
 * when it is not NULL; a fit computes its residuals.  A failure scores
 * CS_OPTIM_PENALTY and violates every constraint.  A tune with
 * [scenarios] runs every scenario (plain = 0): each term aggregates its
 * metric over them (cs_aggregate), each constraint is its worst
 * scenario's, o->metric the mean over them and e->scen_metric each's; a
 * failed scenario fails the point.  With plain = 1 it runs the one model
 * e->scenario says. */
void cs_eval_at(csEvaluator *e, const double *x, int plain, csOutcome *o, const char *ts_path);

/* a term's aggregate of v[n] (reordered): mean, max or the q-quantile
 * (R's type 7) */
double cs_aggregate(int agg, double q, double *v, int n);

/* ---- least squares (lsq.c) ------------------------------------------------------- */

typedef struct {
  const csStudy *st;
  csFitWork *const *works;   /* one per thread */
  int threads;
  int maxeval;               /* evaluations allowed (iterations x (n + 1)) */
  double xtol, ftol;         /* GSL's step and objective tests */
  int phase;                 /* logged with every evaluation of the search */
  int robust;                /* 1: soft-L1 residuals (the start-up phase) */
  /* every evaluation (a point with all its fit records), as it happens */
  void (*log)(void *ctx, int phase, const double *x, double f, int ok, const char *reason);
  void *log_ctx;
  const volatile int *cancel;
  int iterations;            /* out: GSL's iterations */
  int polish_next;           /* 1: a polish follows, so a crawl after a curved step ends the search (lsq.c) */
} csLsq;

/* one least-squares search from u (the search space, overwritten by the
 * end point, *f its objective); returns GSL's status, its text in why */
int cs_lsq_search(csLsq *l, double *u, double *f, char *why, size_t nwhy);

/* ---- a fit's search and conclusion (optim_fit.c) --------------------------------- */

/* the integrator's tolerance of a least-squares fit, chosen with the
 * difference step at the start x0: the forward-difference columns at the
 * records' tolerances against 100 times tighter.  When they move by more
 * than 10 %, a tolerance the study does not set is tightened 100-fold (up
 * to twice) and the copy of the study with it returned (the works bound to
 * it; free() it after the fit), with a note; a tolerance the study sets is
 * kept, and the note says it is too coarse and what it needs.  Tolerances
 * of 1e-9 and below are not checked (the rig's default is 1e-10).  NULL:
 * the study as it is (note says why, or is empty). */
typedef struct csTolStudy csTolStudy;
csTolStudy *cs_fit_tolerance(const csStudy *st, csFitWork *const *works, int threads, const double *x0, char *note,
                             size_t nnote);
static inline const csStudy *cs_tol_study(const csTolStudy *t) { return (const csStudy *)t; }
/* whether the study sets a fit record's tolerance itself (sim.rtol or
 * rig.rtol off their defaults): then the fit never changes it */
int cs_fit_tolerance_pinned(const csStudy *st);

/* one least-squares search from u (overwritten by the best point, *f its
 * objective), logged with phase; returns GSL's status */
int cs_fit_lsq(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works, int threads, csLogger *lg,
               double *u, double *f);

/* starts = auto: a start's end (u, *f, in and out) polished as the
 * conclusion polishes the best point (Gauss-Newton steps on the
 * central-difference Jacobian, curved steps, at most POLISH), logged to
 * lg's history part with the polish's phase, before more starts are drawn:
 * a search that stalls in the curved valley of a spring pull's slips
 * often ends short of the noise that its polish reaches (measured in
 * docs/benchmarks.md); 1 when the polish moved it */
int cs_fit_polish_start(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works, int threads,
                        csLogger *lg, csTally *all, double *u, double *f);

/* after the starts (every rank, rep shared): the noise of the channels
 * estimated from the data re-estimated from the residuals and the search
 * repeated from the optimum while it changes by more than 30 % (twice at
 * most), then the residuals of every record and the uncertainty; rank 0
 * writes best.csv, optimum.ini, residuals.csv, fit.csv, fit.md.  *parts
 * is the number of history parts (the re-searches add theirs). */
csStatus cs_fit_conclude(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works, int threads,
                         csFitNoise *noise, csTally *all, csOptimReport *rep, int *parts, csError *err);

/* the one verdict of a fit (rep->fit.verdict, verdict_text) from what it
 * found, with the most frequent reason of failure in the tally */
void cs_fit_verdict(const csStudy *st, csOptimReport *rep, const csTally *all);
/* the verdict as one word for tables: converged, not_converged, failed */
const char *cs_fit_verdict_word(int verdict);

/* ---- the uncertainty and the residuals at the optimum (uncert.c) ---------------- */

/* the residuals of every record (fit and validate) at x into rep->fit:
 * RMS per channel, mean rho^2 per record; 1 when every fit record ran */
int cs_fit_residual_report(const csStudy *st, csFitWork *w, const csFitNoise *noise, const double *x,
                           csOptimReport *rep);

/* the Jacobian at the optimum ubest (the search space; central
 * differences, all columns as one batch), the standard errors, the
 * correlations, what the data do not determine, and whether a
 * Gauss-Newton step is left, into rep->fit */
csStatus cs_uncertainty(const csStudy *st, csFitWork *const *works, int threads, const double *ubest,
                        csOptimReport *rep, csError *err);

/* ---- the files (optim_out.c) ---------------------------------------------------- */
/* scenarios.csv of a tune with [scenarios]: every metric of every scenario
 * at the start and at the optimum (evaluated again with e) */
csStatus cs_write_scenarios(const csStudy *st, csEvaluator *e, const double *x_start, const double *x_best,
                            const char *dir, csError *err);

/* the header of history.csv (and of each start's part) */
void cs_history_header(FILE *f, const csStudy *st);
/* one evaluation as a line of the history */
void cs_history_line(FILE *f, const csStudy *st, int start, int phase, int eval, const double *x,
                     const csOutcome *o, int feasible);
/* history.csv from the starts' parts: committed (written whole under a
 * temporary name, every write checked, synced and renamed; one part is
 * renamed) before the parts are removed; a part missing is skipped, one that
 * cannot be read fails the merge and every part stays */
csStatus cs_history_merge(const csStudy *st, const char *dir, int starts, csError *err);
/* start k's part of the history, written atomically like every output
 * (its header first); NULL, and the first failure noted in all, when it
 * cannot be opened */
csOut *cs_history_part_open(const csStudy *st, const char *dir, int k, csTally *all);
/* commit the part (into place under its name) or note why not in all; frees it */
void cs_history_part_close(csOut *o, csTally *all);
/* the path of start k's part of the history */
void cs_history_part(const char *dir, int k, char *buf, size_t n);

/* best.csv, optimum.ini, compare.csv and .md */
csStatus cs_write_best(const csStudy *st, const csOptimReport *rep, const char *dir, csError *err);
csStatus cs_write_optimum(const csStudy *st, const double *x, const char *dir, csError *err);
csStatus cs_write_compare(const csStudy *st, const csOutcome *a, const csOutcome *b, const char *dir,
                          csError *err);
/* residuals.csv (every record at the optimum), fit.csv and fit.md */
csStatus cs_write_fit(const csStudy *st, csFitWork *w, const double *xbest, const csOptimReport *rep,
                      const char *dir, csError *err);
/* manifest.ini of an optimisation */
csStatus cs_write_optim_manifest(csResults *res, const csStudy *st, const csOptimReport *rep, csStatus s,
                                 const csError *why, int last, csError *err);

#endif
