/* optim.c - tune and fit studies with NLopt: the start points, one NLopt
 * run per start (in parallel over threads and MPI ranks), the choice of the
 * best start, and the run that ties them to the files. */
#include "optim_impl.h"

#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cs_files.h"
#include "cs_mpi.h"
#include "cs_results.h"
#include "cs_rng.h"
#include "cs_sys.h"

/* ---- one start: NLopt with a cache shared by objective and constraints ---- */

/* the evaluations of all starts together, for the progress line
 * (changed inside critical(cs_optim_progress) only) */
typedef struct {
  int evals, failed;
  double best;
  double t0;
} tally;

typedef struct {
  csEvaluator ev;
  csStartOutcome out;        /* what rank 0 needs of this start */
  int start, phase;
  double cache_u[CS_MAX_VARS];
  int cached;
  csOutcome last;
  FILE *hist;
  const csOptimOptions *opt;
  tally *all;
} run_ctx;

#define FEASIBLE 1e-6 /* largest scaled constraint violation counted as met */

static double violation(const csStudy *st, const csOutcome *o) {
  double v = 0;
  for (int k = 0; k < st->ncons; k++) v = fmax(v, o->c[k]);
  return v;
}

/* keep u when it is this start's best: feasible first, then the smaller
 * objective (or the smaller violation) */
static void keep_best(run_ctx *r, const double *u, const csOutcome *o, double viol) {
  csStartOutcome *b = &r->out;
  int better = !b->have_best || (viol <= FEASIBLE && (b->best_viol > FEASIBLE || o->f < b->best_f)) ||
               (viol > FEASIBLE && b->best_viol > FEASIBLE && viol < b->best_viol);
  if (!o->ok || !better) return;
  b->have_best = 1;
  b->best_f = o->f;
  b->best_viol = viol;
  memcpy(b->best_u, u, sizeof(double) * (size_t)r->ev.st->nvars);
}

static void count(run_ctx *r, const csOutcome *o, double viol) {
#pragma omp critical(cs_optim_progress)
  {
    tally *a = r->all;
    a->evals++;
    if (!o->ok) a->failed++;
    if (o->ok && viol <= FEASIBLE && o->f < a->best) a->best = o->f;
    if (r->opt->progress)
      r->opt->progress(r->opt->progress_user, a->evals, a->failed, a->best, cs_wall_clock() - a->t0);
  }
}

/* the outcome at u (the search space), evaluated once per point */
static const csOutcome *at_u(run_ctx *r, const double *u) {
  const csStudy *st = r->ev.st;
  int n = st->nvars;
  if (r->cached && memcmp(u, r->cache_u, sizeof(double) * (size_t)n) == 0) return &r->last;
  double x[CS_MAX_VARS];
  for (int k = 0; k < n; k++) x[k] = cs_var_x(&st->var[k], u[k]);
  cs_eval_at(&r->ev, x, 0, &r->last, NULL);
  memcpy(r->cache_u, u, sizeof(double) * (size_t)n);
  r->cached = 1;
  r->out.evals++;
  const csOutcome *o = &r->last;
  if (!o->ok) r->out.failed++;
  double viol = violation(st, o);
  keep_best(r, u, o, viol);
  cs_history_line(r->hist, st, r->start, r->phase, r->out.evals, x, o, viol <= FEASIBLE);
  fflush(r->hist);
  count(r, o, viol);
  return o;
}

static double nl_objective(unsigned n, const double *u, double *grad, void *data) {
  (void)n;
  (void)grad;
  run_ctx *r = data;
  if (r->opt->cancel && *r->opt->cancel) return CS_OPTIM_PENALTY;
  return at_u(r, u)->f;
}

typedef struct { run_ctx *r; int k; } con_ref;

static double nl_constraint(unsigned n, const double *u, double *grad, void *data) {
  (void)n;
  (void)grad;
  const con_ref *c = data;
  return at_u(c->r, u)->c[c->k];
}

/* one NLopt run of `algorithm` from u; returns NLopt's result */
static int phase(run_ctx *r, int algorithm, double *u, double *fval) {
  const csStudy *st = r->ev.st;
  int n = st->nvars;
  nlopt_opt o = nlopt_create((nlopt_algorithm)algorithm, (unsigned)n);
  if (!o) return NLOPT_FAILURE;
  double lo[CS_MAX_VARS], hi[CS_MAX_VARS];
  for (int k = 0; k < n; k++) {
    lo[k] = cs_var_u(&st->var[k], st->var[k].lo);
    hi[k] = cs_var_u(&st->var[k], st->var[k].hi);
  }
  nlopt_set_lower_bounds(o, lo);
  nlopt_set_upper_bounds(o, hi);
  nlopt_set_min_objective(o, nl_objective, r);
  con_ref refs[CS_MAX_TERMS];
  for (int k = 0; k < st->ncons; k++) {
    refs[k] = (con_ref){r, k};
    nlopt_add_inequality_constraint(o, nl_constraint, &refs[k], FEASIBLE);
  }
  nlopt_set_maxeval(o, st->opt.maxeval);
  if (st->opt.maxtime > 0) nlopt_set_maxtime(o, st->opt.maxtime);
  nlopt_set_xtol_rel(o, st->opt.xtol_rel);
  nlopt_set_ftol_rel(o, st->opt.ftol_rel);
  /* a first step of a tenth of each range */
  double dx[CS_MAX_VARS];
  for (int k = 0; k < n; k++) dx[k] = 0.1 * (hi[k] - lo[k]);
  nlopt_set_initial_step(o, dx);
  int res = nlopt_optimize(o, u, fval);
  nlopt_destroy(o);
  return res;
}

/* start k from u0: the algorithm, then the local polish from its best;
 * 0 when its history could not be written */
static int run_start(run_ctx *r, const csStudy *st, int k, const double *u0, const char *dir) {
  char hp[1100];
  cs_history_part(dir, k, hp, sizeof hp);
  r->start = k;
  r->hist = fopen(hp, "w");
  if (!r->hist || !cs_eval_init(&r->ev, st, r->opt->cancel)) {
    if (r->hist) fclose(r->hist);
    r->hist = NULL;
    return 0;
  }
  cs_history_header(r->hist, st);
  double u[CS_MAX_VARS], fval;
  memcpy(u, u0, sizeof u);
  r->phase = 1;
  r->out.result = phase(r, st->opt.algorithm, u, &fval);
  if (st->opt.local >= 0 && r->out.have_best) {
    memcpy(u, r->out.best_u, sizeof u);
    r->phase = 2;
    r->cached = 0;
    r->out.result = phase(r, st->opt.local, u, &fval);
  }
  int ok = !ferror(r->hist);
  fclose(r->hist);
  r->hist = NULL;
  return ok;
}

/* ---- the start points and the best start ------------------------------------ */

/* the given start, then K - 1 Latin hypercube points of the box */
static void start_points(const csStudy *st, int K, double (*u0)[CS_MAX_VARS], int *perm) {
  unsigned long long rng = st->seed ? st->seed : 1;
  for (int k = 0; k < st->nvars; k++) {
    const csVariable *v = &st->var[k];
    double lo = cs_var_u(v, v->lo), hi = cs_var_u(v, v->hi);
    u0[0][k] = cs_var_u(v, v->start);
    cs_rng_shuffle(perm, K - 1, &rng);
    for (int i = 1; i < K; i++) u0[i][k] = lo + (hi - lo) * (perm[i - 1] + 0.5) / (K - 1);
  }
}

/* the best start: feasible, then the smallest objective, then the lowest
 * index; -1 when no start has a point */
static int best_start(const run_ctx *ctx, int K) {
  int best = -1;
  for (int k = 0; k < K; k++) {
    const csStartOutcome *r = &ctx[k].out;
    if (!r->have_best) continue;
    if (best < 0) {
      best = k;
      continue;
    }
    const csStartOutcome *b = &ctx[best].out;
    int rf = r->best_viol <= FEASIBLE, bf = b->best_viol <= FEASIBLE;
    if ((rf && !bf) || (rf == bf && (rf ? r->best_f < b->best_f : r->best_viol < b->best_viol))) best = k;
  }
  return best;
}

/* stochastic NLopt algorithms (the global ones) share NLopt's one random
 * generator: their starts run one after the other, on rank 0 */
static int stochastic(const csStudy *st) {
  const char *aname = nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm);
  return aname && aname[0] == 'G';
}

/* every start this rank owns (start k on rank k mod ranks), on its threads;
 * 0 when a start could not write its history */
static int run_starts(const csStudy *st, const csOptimOptions *opt, run_ctx *ctx, const double (*u0)[CS_MAX_VARS],
                      int threads, const char *dir) {
  int K = st->opt.starts, rank = cs_mpi_rank(), nranks = cs_mpi_size(), ok = 1;
  int serial = stochastic(st);
#pragma omp parallel for schedule(dynamic, 1) num_threads(serial ? 1 : threads)
  for (int k = 0; k < K; k++) {
    if ((serial ? 0 : k % nranks) != rank) continue;
    if (!run_start(&ctx[k], st, k, u0[k], dir)) ok = 0;
  }
  return ok;
}

/* ---- the folder ---------------------------------------------------------------- */

/* rank 0: a new folder (or --overwrite); the others: a scratch folder for
 * their starts' histories.  Rank 0's verdict goes to every rank. */
static csStatus prepare_folder(const csStudy *st, const csOptimOptions *opt, csOptimReport *rep, csError *err) {
  cs_results_dir(rep->dir, sizeof rep->dir, opt->out, st->name);
  csStatus s = CS_OK;
  if (cs_mpi_rank() == 0) {
    char path[1100];
    struct stat sb;
    snprintf(path, sizeof path, "%s/history.csv", rep->dir);
    if (!opt->overwrite && stat(path, &sb) == 0)
      s = cs_error_set(err, CS_ERR_EXISTS, "--out", "%s holds an optimisation already: --out DIR writes elsewhere",
                       rep->dir);
    else
      s = cs_mkdir_p(rep->dir, err);
  }
  if (!cs_mpi_go(s == CS_OK)) return cs_mpi_rank() == 0 ? s : CS_ERR_CANCELLED;
  if (cs_mpi_rank() > 0 && cs_mpi_scratch(rep->dir, sizeof rep->dir) != 0)
    return cs_error_set(err, CS_ERR_IO, "TMPDIR", "rank %d: no scratch folder", cs_mpi_rank());
  return CS_OK;
}

/* ---- after the search: rank 0 alone ------------------------------------------------ */

/* the start and the optimum once more (their time series, metrics and the
 * comparison), best.csv, optimum.ini, and for a fit the uncertainty and its
 * files */
static csStatus finish(const csStudy *st, const csOptimOptions *opt, const run_ctx *best, csOptimReport *rep,
                       csError *err) {
  const char *dir = rep->dir;
  int n = st->nvars;
  for (int k = 0; k < n; k++) rep->x_best[k] = cs_var_x(&st->var[k], best->out.best_u[k]);
  rep->f_best = best->out.best_f;
  rep->feasible = best->out.best_viol <= FEASIBLE;
  csEvaluator e;
  if (!cs_eval_init(&e, st, opt->cancel)) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  csOutcome a, b;
  cs_eval_at(&e, rep->x_start, 0, &a, NULL);
  rep->f_start = a.f;
  csStatus s = CS_OK;
  if (!(st->kindc == CS_KIND_FIT && st->fit.target != CS_FIT_CRANE)) {
    char pa[1100], pb[1100];
    snprintf(pa, sizeof pa, "%s/start_timeseries.csv", dir);
    snprintf(pb, sizeof pb, "%s/best_timeseries.csv", dir);
    cs_eval_at(&e, rep->x_start, 1, &a, pa);
    cs_eval_at(&e, rep->x_best, 1, &b, pb);
    a.f = rep->f_start;
    b.f = rep->f_best;
    s = cs_write_compare(st, &a, &b, dir, err);
  }
  if (s == CS_OK) s = cs_write_best(st, rep, dir, err);
  if (s == CS_OK) s = cs_write_optimum(st, rep->x_best, dir, err);
  if (s == CS_OK && st->kindc == CS_KIND_FIT) {
    s = cs_uncertainty(st, best->out.best_u, rep->threads, opt->cancel, rep, err);
    if (s == CS_OK) s = cs_write_fit(st, &e, rep->x_best, rep, dir, err);
  }
  cs_eval_free(&e);
  return s;
}

/* the counts of the starts, and the outcome of the whole search */
static csStatus conclude(const csStudy *st, const run_ctx *ctx, int io_ok, csOptimReport *rep, csError *err) {
  int K = st->opt.starts;
  rep->evals = rep->failed = 0;
  for (int k = 0; k < K; k++) {
    rep->evals += ctx[k].out.evals;
    rep->failed += ctx[k].out.failed;
  }
  int best = best_start(ctx, K);
  rep->best_start = best;
  rep->nlopt_result = best >= 0 ? ctx[best].out.result : 0;
  for (int k = 0; k < st->nvars; k++) rep->x_start[k] = st->var[k].start;
  csStatus s = cs_history_merge(st, rep->dir, K, err);
  if (s == CS_OK && best < 0) s = cs_error_set(err, CS_ERR_INVALID, "", "every evaluation failed: see history.csv");
  if (s == CS_OK && !io_ok) s = cs_error_set(err, CS_ERR_IO, "", "a start could not write its history");
  return s;
}

csStatus cs_optim_run(const csStudy *st, const csOptimOptions *opt, csOptimReport *rep, csError *err) {
  memset(rep, 0, sizeof *rep);
  csStatus s = prepare_folder(st, opt, rep, err);
  if (s != CS_OK) {
    if (cs_mpi_rank() > 0) memset(rep, 0, sizeof *rep);
    return cs_mpi_rank() > 0 && s == CS_ERR_CANCELLED ? CS_OK : s;
  }
  int K = st->opt.starts;
  double (*u0)[CS_MAX_VARS] = malloc(sizeof *u0 * (size_t)K);
  int *perm = malloc(sizeof(int) * (size_t)K);
  run_ctx *ctx = calloc((size_t)K, sizeof *ctx);
  if (!u0 || !perm || !ctx) {
    free(u0);
    free(perm);
    free(ctx);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  start_points(st, K, u0, perm);
  rep->threads = cs_thread_count(opt->threads);
  nlopt_srand((unsigned long)(st->seed ? st->seed : 1));
  tally all = {0, 0, INFINITY, cs_wall_clock()};
  for (int k = 0; k < K; k++) {
    ctx[k].opt = opt;
    ctx[k].all = &all;
  }
  int io_ok = run_starts(st, opt, ctx, (const double (*)[CS_MAX_VARS])u0, rep->threads, rep->dir);
  if (cs_mpi_size() > 1) {
    /* the starts of the other ranks go to rank 0, which carries on alone */
    csStartOutcome *outs = malloc(sizeof *outs * (size_t)K);
    for (int k = 0; outs && k < K; k++) outs[k] = ctx[k].out;
    int lost = outs ? cs_mpi_gather_starts(outs, sizeof *outs, K, stochastic(st), rep->dir, "history_start%03d.csv") : K;
    for (int k = 0; outs && k < K; k++) ctx[k].out = outs[k];
    free(outs);
    if (lost) io_ok = 0;
  }
  if (cs_mpi_rank() == 0) {
    s = conclude(st, ctx, io_ok, rep, err);
    if (s == CS_OK) s = finish(st, opt, &ctx[rep->best_start], rep, err);
  }
  for (int k = 0; k < K; k++) cs_eval_free(&ctx[k].ev);
  free(ctx);
  free(u0);
  free(perm);
  if (cs_mpi_rank() > 0) { /* done: rank 0 reports */
    rmdir(rep->dir);
    memset(rep, 0, sizeof *rep);
    return CS_OK;
  }
  rep->wall = cs_wall_clock() - all.t0;
  csError merr;
  cs_write_optim_manifest(st, rep, s, rep->dir, &merr);
  if (s == CS_OK && opt->cancel && *opt->cancel) s = cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted");
  return s;
}
