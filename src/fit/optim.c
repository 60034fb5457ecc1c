/* optim.c - tune and fit studies: the start points, one search per start
 * (NLopt, in parallel over threads and MPI ranks; or least squares, whose
 * Jacobian columns are the parallel work), the choice of the best start,
 * and the run that ties them to the files. */
#include "optim_impl.h"

#include <errno.h>
#include <math.h>
#include <nlopt.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cs_files.h"
#include "cs_mpi.h"
#include "init_impl.h"
#include "cs_results.h"
#include "cs_rng.h"
#include "cs_sys.h"

/* the bytes kept free for the last words (manifest.ini, report.md) */
#define OPTIM_RESERVE ((size_t)16 << 10)

#define FEASIBLE 1e-6 /* largest scaled constraint violation counted as met */

/* ---- every evaluation: the start's best, its history line, the progress ---- */

static double violation(const csStudy *st, const csOutcome *o) {
  double v = 0;
  for (int k = 0; k < st->ncons; k++) v = fmax(v, o->c[k]);
  return v;
}

/* keep u when it is this start's best: feasible first, then the smaller
 * objective (or the smaller violation) */
static void keep_best(csStartOutcome *b, int n, const double *u, const csOutcome *o, double viol) {
  int better = !b->have_best || (viol <= FEASIBLE && (b->best_viol > FEASIBLE || o->f < b->best_f)) ||
               (viol > FEASIBLE && b->best_viol > FEASIBLE && viol < b->best_viol);
  if (!o->ok || !better) return;
  b->have_best = 1;
  b->best_f = o->f;
  b->best_viol = viol;
  memcpy(b->best_u, u, sizeof(double) * (size_t)n);
}

/* two reasons of failure are the same when they differ only in their numbers */
static const char *skip_number(const char *s) {
  while ((*s >= '0' && *s <= '9') || *s == '.' || ((*s == 'e' || *s == '-' || *s == '+') && s[1] >= '0' && s[1] <= '9'))
    s++;
  return s;
}

static int same_reason(const char *a, const char *b) {
  for (;;) {
    if (*a >= '0' && *a <= '9' && *b >= '0' && *b <= '9') {
      a = skip_number(a);
      b = skip_number(b);
      continue;
    }
    if (*a != *b) return 0;
    if (!*a) return 1;
    a++, b++;
  }
}

static void tally_reason(csTally *a, const char *why) {
  int k = 0;
  while (k < a->nreasons && !same_reason(a->reason[k], why)) k++;
  if (k == a->nreasons) {
    if (k == CS_TALLY_REASONS) return; /* the rarest ones are not kept */
    snprintf(a->reason[k], sizeof a->reason[k], "%s", why);
    a->reason_count[k] = 0;
    a->nreasons++;
  }
  a->reason_count[k]++;
}

const char *cs_tally_top_reason(const csTally *a, int *count) {
  int best = -1;
  for (int k = 0; k < a->nreasons; k++)
    if (best < 0 || a->reason_count[k] > a->reason_count[best]) best = k;
  *count = best >= 0 ? a->reason_count[best] : 0;
  return best >= 0 ? a->reason[best] : NULL;
}

void cs_log_eval(csLogger *lg, const double *u, const double *x, const csOutcome *o) {
  const csStudy *st = lg->st;
  double viol = violation(st, o);
  lg->out->evals++;
  if (!o->ok) lg->out->failed++;
  keep_best(lg->out, st->nvars, u, o, viol);
  if (lg->hist) { /* flushed: the part's temporary file shows the search as it goes */
    cs_history_line(lg->hist->f, st, lg->start, lg->phase, lg->out->evals, x, o, viol <= FEASIBLE);
    if (fflush(lg->hist->f) != 0 && !lg->hist->errnum) lg->hist->errnum = errno; /* the reason for its commit */
  }
#pragma omp critical(cs_optim_progress)
  {
    csTally *a = lg->all;
    a->evals++;
    if (!o->ok) a->failed++;
    if (!o->ok) tally_reason(a, o->reason[0] ? o->reason : "no reason given");
    if (o->ok && viol <= FEASIBLE && o->f < a->best && lg->phase != CS_PHASE_HORIZON) a->best = o->f;
    const csOptimOptions *opt = lg->opt;
    if (opt->progress && cs_mpi_rank() == 0)
      opt->progress(opt->progress_user, a->evals, a->failed, a->best, cs_wall_clock() - a->t0);
  }
}

/* ---- NLopt: one start, with a cache shared by objective and constraints ---- */

typedef struct {
  csEvaluator ev;
  csLogger log;
  double cache_u[CS_MAX_VARS];
  int cached;
  csOutcome last;
  nlopt_opt o;               /* the run of this phase */
  double t0;                 /* when it began (lockstep: optimize.maxtime) */
} nl_ctx;

/* 1 when the search stops before evaluating at u: interrupted, or (a
 * search in lockstep over the ranks, r->ev.ranks) when rank 0 says so, for
 * an interruption or optimize.maxtime there, so that every rank makes the
 * same evaluations and stops at the same one */
static int nl_stop(nl_ctx *r, const double *u) {
  const csStudy *st = r->ev.st;
  int stop = r->log.opt->cancel && *r->log.opt->cancel;
  if (!r->ev.ranks) return stop;
  if (r->cached && memcmp(u, r->cache_u, sizeof(double) * (size_t)st->nvars) == 0) return 0; /* no evaluation */
  stop |= st->opt.maxtime > 0 && cs_wall_clock() - r->t0 > st->opt.maxtime;
  if (!cs_mpi_go(!stop)) {
    if (r->o) nlopt_force_stop(r->o);
    return 1;
  }
  return 0;
}

/* the outcome at u (the search space), evaluated once per point */
static const csOutcome *at_u(nl_ctx *r, const double *u) {
  const csStudy *st = r->ev.st;
  int n = st->nvars;
  if (r->cached && memcmp(u, r->cache_u, sizeof(double) * (size_t)n) == 0) return &r->last;
  double x[CS_MAX_VARS];
  for (int k = 0; k < n; k++) x[k] = cs_var_x(&st->var[k], u[k]);
  cs_eval_at(&r->ev, x, 0, &r->last, NULL);
  memcpy(r->cache_u, u, sizeof(double) * (size_t)n);
  r->cached = 1;
  cs_log_eval(&r->log, u, x, &r->last);
  return &r->last;
}

static double nl_objective(unsigned n, const double *u, double *grad, void *data) {
  (void)n;
  (void)grad;
  nl_ctx *r = data;
  if (nl_stop(r, u)) return CS_OPTIM_PENALTY;
  return at_u(r, u)->f;
}

typedef struct { nl_ctx *r; int k; } con_ref;

static double nl_constraint(unsigned n, const double *u, double *grad, void *data) {
  (void)n;
  (void)grad;
  const con_ref *c = data;
  if (nl_stop(c->r, u)) return CS_OPTIM_PENALTY;
  return at_u(c->r, u)->c[c->k];
}

/* one NLopt run of `algorithm` from u; returns NLopt's result */
static int nl_phase(nl_ctx *r, int algorithm, double *u) {
  const csStudy *st = r->ev.st;
  int n = st->nvars;
  nlopt_opt o = nlopt_create((nlopt_algorithm)algorithm, (unsigned)n);
  if (!o) return NLOPT_FAILURE;
  double lo[CS_MAX_VARS], hi[CS_MAX_VARS], fval;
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
  r->o = o;
  r->t0 = cs_wall_clock();
  if (st->opt.maxtime > 0 && !r->ev.ranks) nlopt_set_maxtime(o, st->opt.maxtime); /* lockstep: nl_stop */
  nlopt_set_xtol_rel(o, st->opt.xtol_rel);
  nlopt_set_ftol_rel(o, st->opt.ftol_rel);
  /* a first step of a tenth of each range */
  double dx[CS_MAX_VARS];
  for (int k = 0; k < n; k++) dx[k] = 0.1 * (hi[k] - lo[k]);
  nlopt_set_initial_step(o, dx);
  int res = nlopt_optimize(o, u, &fval);
  r->o = NULL;
  nlopt_destroy(o);
  return res;
}

void cs_nlopt_search(csLogger *lg, const double *u0, int phase0, const csFitNoise *noise) {
  const csStudy *st = lg->st;
  nl_ctx r;
  memset(&r, 0, sizeof r);
  r.log = *lg;
  if (!cs_eval_init(&r.ev, st, noise, lg->opt->cancel)) return;
  cs_eval_set_threads(&r.ev, lg->threads, lg->ranks);
  double u[CS_MAX_VARS];
  memcpy(u, u0, sizeof u);
  r.log.phase = phase0;
  lg->out->result = nl_phase(&r, st->opt.algorithm, u);
  if (st->opt.local >= 0 && lg->out->have_best) {
    memcpy(u, lg->out->best_u, sizeof u);
    r.log.phase = phase0 + 1;
    r.cached = 0;
    lg->out->result = nl_phase(&r, st->opt.local, u);
  }
  cs_eval_free(&r.ev);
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

/* a fit's first start from its data (optimize.init, init.c): u0 and
 * rep->x_start; auto takes it when a fit record simulates the rig's mass */
csStatus cs_fit_data_start(const csStudy *st, double *x, double *x_curve, int threads, char *note, size_t n,
                           int *sigma1_cycles, csError *err) {
  note[0] = '\0';
  if (sigma1_cycles) *sigma1_cycles = 0;
  for (int k = 0; k < st->nvars; k++) x[k] = st->var[k].start;
  if (x_curve) memcpy(x_curve, x, sizeof(double) * (size_t)st->nvars);
  int want = st->kind == CS_KIND_FIT && st->opt.init == CS_INIT_INVERSE;
  for (int r = 0; r < st->nrecords && st->kind == CS_KIND_FIT && st->opt.init == CS_INIT_AUTO; r++) {
    const csRecord *rec = &st->record[r];
    want |= rec->role == CS_ROLE_FIT && rec->kind != CS_REC_CRANE;
  }
  return want ? cs_fit_inverse_start(st, x, x_curve, threads, note, n, sigma1_cycles, err) : CS_OK;
}

/* the objectives at the given start, at x (the data's) and at y (the
 * data's before its refinements; NULL: none, f[2] = inf) */
static void three_objectives(const csStudy *st, csFitWork *const *works, int threads, const double *x,
                             const double *y, double f[3]) {
  int N = cs_fit_size(st);
  int P = y ? 3 : 2;
  double pts[3][CS_MAX_VARS], *R = malloc(sizeof(double) * (size_t)N * 3);
  int ok[3] = {0, 0, 0};
  for (int k = 0; k < st->nvars; k++) pts[0][k] = st->var[k].start, pts[1][k] = x[k], pts[2][k] = y ? y[k] : x[k];
  f[0] = f[1] = f[2] = INFINITY;
  if (!R) return;
  cs_fit_batch(works, threads, P, (const double (*)[CS_MAX_VARS])pts, R, ok, NULL);
  for (int p = 0; p < P; p++) {
    double a = 0;
    for (int i = 0; ok[p] && i < N; i++) a += R[(size_t)p * N + i] * R[(size_t)p * N + i];
    if (ok[p] && isfinite(a)) f[p] = a;
  }
  free(R);
}

/* sigma1, which no equation error gives: the best of a log grid over its
 * range with the others at the data's start (one batch of simulations) */
#define SIGMA1_GRID 9
static void sigma1_scan(const csStudy *st, csFitWork *const *works, int threads, double *x, char *note, size_t n) {
  int j = -1;
  for (int k = 0; k < st->nvars; k++)
    if (strcmp(st->var[k].param->name, "rig.sigma1") == 0) j = k;
  int mass = 0; /* only where the mass is simulated: an imposed motion sees sigma1 from any start */
  for (int r = 0; r < st->nrecords; r++)
    mass |= st->record[r].role == CS_ROLE_FIT &&
            (st->record[r].kind == CS_REC_RIG_SPRING || st->record[r].kind == CS_REC_RIG_FORCE);
  if (j < 0 || !mass) return;
  const csVariable *v = &st->var[j];
  int N = cs_fit_size(st);
  /* the grid and the data's own value (the last point): the scan only improves it */
  double pts[SIGMA1_GRID + 1][CS_MAX_VARS], *R = malloc(sizeof(double) * (size_t)N * (SIGMA1_GRID + 1));
  int ok[SIGMA1_GRID + 1];
  if (!R) return;
  double lo = cs_var_u(v, v->lo), hi = cs_var_u(v, v->hi), best = INFINITY, at = x[j];
  for (int g = 0; g <= SIGMA1_GRID; g++) {
    memcpy(pts[g], x, sizeof(double) * (size_t)st->nvars);
    if (g < SIGMA1_GRID) pts[g][j] = cs_var_x(v, lo + (hi - lo) * (g + 0.5) / SIGMA1_GRID);
  }
  cs_fit_batch(works, threads, SIGMA1_GRID + 1, (const double (*)[CS_MAX_VARS])pts, R, ok, NULL);
  for (int g = 0; g <= SIGMA1_GRID; g++) {
    double a = 0;
    for (int i = 0; ok[g] && i < N; i++) a += R[(size_t)g * N + i] * R[(size_t)g * N + i];
    if (ok[g] && a < best) best = a, at = pts[g][j];
  }
  free(R);
  if (!isfinite(best) || at == x[j]) return;
  x[j] = at;
  size_t len = strlen(note);
  snprintf(note + len, n - len, " rig.sigma1 %.4g (the best of %d over its range)", at, SIGMA1_GRID);
}

static csStatus data_start(const csStudy *st, csOptimReport *rep, csFitWork *const *works, int threads, double *u0,
                           csError *err) {
  double x[CS_MAX_VARS], y[CS_MAX_VARS], f[3];
  int sigma1_cycles = 0;
  csStatus s = cs_fit_data_start(st, x, y, threads, rep->init_note, sizeof rep->init_note, &sigma1_cycles, err);
  if (s != CS_OK || !rep->init_note[0]) return s;
  int refined = memcmp(x, y, sizeof(double) * (size_t)st->nvars) != 0;
  /* (the ringing, or the cycles shot with sigma1 free, gave sigma1 better
   * than any grid: the grid's objective is the whole record's, as rugged
   * in sigma1 as in sigma0) */
  if (!sigma1_cycles) sigma1_scan(st, works, threads, x, rep->init_note, sizeof rep->init_note);
  /* the safest of three: a data start the records follow less well than
   * the given one is not taken (an equation error, or cycles shot from
   * their own starts, only guess the output error), nor a refinement that
   * they follow less well than the curve's estimate it began from */
  three_objectives(st, works, threads, x, refined ? y : NULL, f);
  size_t len = strlen(rep->init_note);
  if (refined && f[2] < f[1]) {
    memcpy(x, y, sizeof x);
    len += (size_t)snprintf(rep->init_note + len, sizeof rep->init_note - len,
                            "; the refinements not taken (objective %.4g after them, %.4g before)", f[1], f[2]);
    f[1] = f[2];
  }
  if (!(f[1] <= f[0])) {
    snprintf(rep->init_note + len, sizeof rep->init_note - len,
             "; not taken: the objective there is %.4g, at the given start %.4g", f[1], f[0]);
    return CS_OK;
  }
  snprintf(rep->init_note + len, sizeof rep->init_note - len, "; objective %.4g there, %.4g at the given start", f[1],
           f[0]);
  rep->have_init = 1;
  for (int k = 0; k < st->nvars; k++) {
    rep->x_start[k] = x[k];
    u0[k] = cs_var_u(&st->var[k], x[k]);
  }
  return CS_OK;
}

/* the best start: feasible, then the smallest objective, then the lowest
 * index; -1 when no start has a point */
static int best_start(const csStartOutcome *outs, int K) {
  int best = -1;
  for (int k = 0; k < K; k++) {
    const csStartOutcome *r = &outs[k];
    if (!r->have_best) continue;
    if (best < 0) {
      best = k;
      continue;
    }
    const csStartOutcome *b = &outs[best];
    int rf = r->best_viol <= FEASIBLE, bf = b->best_viol <= FEASIBLE;
    if ((rf && !bf) || (rf == bf && (rf ? r->best_f < b->best_f : r->best_viol < b->best_viol))) best = k;
  }
  return best;
}

/* stochastic NLopt algorithms (the global ones) share NLopt's one random
 * generator: their starts run one after the other, on rank 0 */
static int stochastic(const csStudy *st) {
  if (st->opt.lsq) return 0;
  const char *aname = nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm);
  return aname && aname[0] == 'G';
}

/* the start's part of the history (rank 0 writes it; a worker rank its own
 * copy in its scratch folder for NLopt, none for least squares or a search
 * run on every rank in lockstep) */
static csOut *open_part(const csStudy *st, const char *dir, int k, csTally *all, int lockstep) {
  if ((st->opt.lsq || lockstep) && cs_mpi_rank() > 0) return NULL;
  return cs_history_part_open(st, dir, k, all);
}

/* a tune with scenarios on several ranks runs each start on every rank in
 * lockstep, its scenarios spread over the ranks and threads */
static int lockstep(const csStudy *st) { return !st->opt.lsq && st->nscen > 1 && cs_mpi_size() > 1; }

/* NLopt: every start this rank owns (start k on rank k mod ranks) on its
 * threads; the threads a start does not need go to its scenarios (a tune
 * with [scenarios]); lockstep: every start on every rank, one at a time */
static void nlopt_starts(const csStudy *st, const csOptimOptions *opt, csStartOutcome *outs, csTally *all,
                         const double (*u0)[CS_MAX_VARS], int threads, const csFitNoise *noise, const char *dir) {
  int K = st->opt.starts, rank = cs_mpi_rank(), nranks = cs_mpi_size();
  int serial = stochastic(st), lock = lockstep(st), mine = 0;
  for (int k = 0; k < K; k++) mine += lock || (serial ? 0 : k % nranks) == rank;
  int team = serial || lock ? 1 : mine < threads ? (mine > 0 ? mine : 1) : threads;
  int per = st->nscen > 1 ? threads / team : 1;
#ifdef _OPENMP
  int levels = omp_get_max_active_levels();
  if (per > 1 && levels < 2) omp_set_max_active_levels(2);
#endif
#pragma omp parallel for schedule(dynamic, 1) num_threads(team)
  for (int k = 0; k < K; k++) {
    if (!lock && (serial ? 0 : k % nranks) != rank) continue;
    csLogger lg = {st, opt, open_part(st, dir, k, all, lock), k, CS_PHASE_SEARCH, &outs[k], all, per, lock};
    cs_nlopt_search(&lg, u0[k], 1, noise); /* searched also when its history cannot be written: that is said */
    cs_history_part_close(lg.hist, all);
  }
#ifdef _OPENMP
  omp_set_max_active_levels(levels);
#endif
}

/* starts = auto: 1 when starts a and b agree (CS_STARTS_AGREE_F, _U) */
static int starts_agree(const csStudy *st, const csStartOutcome *a, const csStartOutcome *b) {
  if (!a->have_best || !b->have_best || !(fabs(a->best_f - b->best_f) < CS_STARTS_AGREE_F)) return 0;
  for (int k = 0; k < st->nvars; k++) {
    const csVariable *v = &st->var[k];
    double range = cs_var_u(v, v->hi) - cs_var_u(v, v->lo);
    if (!(fabs(a->best_u[k] - b->best_u[k]) <= CS_STARTS_AGREE_U * range)) return 0;
  }
  return 1;
}

/* the objective at the noise: the fitted records' weights */
static double fit_weight(const csStudy *st) {
  double w = 0;
  for (int r = 0; r < st->nrecords; r++)
    if (st->record[r].role == CS_ROLE_FIT) w += st->record[r].weight;
  return w;
}

/* starts = auto after start k (outs[0..k]): 1 to stop, the reason into note (optim_impl.h) */
int cs_starts_enough(const csStudy *st, const csStartOutcome *outs, int k, char *note, size_t n) {
  double w = fit_weight(st);
  /* any start that fits to the noise: the first (no other can do
   * better), or a later one after the first stopped at a local minimum
   * (measured: crane suite truth 2 ran 6 starts, 70 minutes, because
   * only the first was asked) */
  if (outs[k].have_best && outs[k].best_f <= CS_STARTS_NOISE_FIT * w) {
    char which[32] = "the first start";
    if (k > 0) snprintf(which, sizeof which, "start %d", k + 1);
    snprintf(note, n, "starts = auto: %s fits to the noise (objective %.4g, records' weights %.4g): no other start "
             "can do better", which, outs[k].best_f, w);
    return 1;
  }
  for (int j = 0; j < k; j++)
    if (starts_agree(st, &outs[j], &outs[k])) {
      snprintf(note, n, "starts = auto: starts %d and %d agree (objectives %.6g and %.6g, every variable within %g of "
               "its range)", j + 1, k + 1, outs[j].best_f, outs[k].best_f, CS_STARTS_AGREE_U);
      return 1;
    }
  /* the later starts (Latin hypercube points over the bounds) all ended
   * orders of magnitude above a first near the noise: the data's basin is
   * far narrower than the box they are drawn from, and more of them are
   * spent in vain (measured: set b truths 6 and 14, 7 such starts of
   * about 370 evaluations each, none below 1e6, the first at 56 and
   * 1175 before its polish, at the noise after it); a first far from the
   * noise may be a local minimum that a later start leaves (set c truth
   * 15: its fifth start reached the truth) */
  int far = k >= CS_STARTS_FAR_N && outs[0].have_best && outs[0].best_f <= CS_STARTS_FAR_FIT * w;
  for (int j = 1; far && j <= k; j++) far = !outs[j].have_best || outs[j].best_f > CS_STARTS_FAR * outs[0].best_f;
  if (far) {
    snprintf(note, n, "starts = auto: the %d starts after the first all ended more than %g times above its objective "
             "(%.4g): the data's basin is far narrower than the bounds the starts are drawn from, so no more are "
             "drawn; the first start's end is reported (narrower bounds or a start closer to the truth would let "
             "more starts test it)", k, CS_STARTS_FAR, outs[0].best_f);
    return 1;
  }
  if (k + 1 == st->opt.starts)
    snprintf(note, n, "starts = auto: no two of %d starts agreed (within %g of the objective and %g of each "
             "variable's range): the best is reported, the search may have missed a better minimum", k + 1,
             CS_STARTS_AGREE_F, CS_STARTS_AGREE_U);
  return 0;
}

/* least squares: the starts one after another on every rank (the same
 * numbers everywhere), the work of each spread over threads and ranks;
 * starts = auto stops when cs_starts_enough says; *ran: the starts run */
static void lsq_starts(const csStudy *st, const csOptimOptions *opt, csStartOutcome *outs, csTally *all,
                       const double (*u0)[CS_MAX_VARS], csFitWork *const *works, int threads, const char *dir,
                       int *ran, char *note, size_t nnote) {
  *ran = 0;
  for (int k = 0; k < st->opt.starts; k++) {
    if (opt->cancel && *opt->cancel) break;
    *ran = k + 1;
    csLogger lg = {st, opt, open_part(st, dir, k, all, 0), k, CS_PHASE_SEARCH, &outs[k], all, 1, 0};
    double u[CS_MAX_VARS], f;
    memcpy(u, u0[k], sizeof u);
    outs[k].result = cs_fit_lsq(st, opt, works, threads, &lg, u, &f);
    /* the first start polished before more are drawn, where it ended
     * short of the noise (measured: set b truths 4, 6 and 14 each drew two
     * Latin hypercube starts that ended far above it, and then the polish
     * of the first start's end reached the noise) */
    if (st->opt.starts_auto && k == 0 && st->opt.starts > 1 && outs[0].have_best &&
        !(outs[0].best_f <= CS_STARTS_NOISE_FIT * fit_weight(st)) && !(opt->cancel && *opt->cancel)) {
      double fp = outs[0].best_f, up[CS_MAX_VARS];
      memcpy(up, outs[0].best_u, sizeof up);
      if (cs_fit_polish_start(st, opt, works, threads, &lg, all, up, &fp))
        outs[0].best_f = fp, memcpy(outs[0].best_u, up, sizeof up);
    }
    cs_history_part_close(lg.hist, all);
    if (st->opt.starts_auto && cs_starts_enough(st, outs, k, note, nnote)) break;
  }
}

/* ---- the folder ---------------------------------------------------------------- */

/* rank 0: a new folder (or --overwrite), locked (one writer at a time);
 * the others: a scratch folder for their starts' histories.  Rank 0's
 * verdict goes to every rank. */
static csStatus prepare_folder(const csStudy *st, const csOptimOptions *opt, csOptimReport *rep, csResults *res,
                               csError *err) {
  cs_results_dir(rep->dir, sizeof rep->dir, opt->out, st->name);
  csStatus s = CS_OK;
  if (cs_mpi_rank() == 0) {
    /* new, or this study's own (rewritten), or --overwrite */
    csResultsSpec spec = {cs_study_kind(st->kind)->name, st->name, 0, opt->overwrite, OPTIM_RESERVE};
    s = cs_results_open(res, rep->dir, &spec, err);
    if (s == CS_OK && (s = cs_write_optim_manifest(res, st, rep, CS_OK, NULL, 0, err)) != CS_OK)
      cs_results_release(res);
  }
  if (!cs_mpi_go(s == CS_OK)) return cs_mpi_rank() == 0 ? s : CS_ERR_CANCELLED;
  if (cs_mpi_rank() > 0 && cs_mpi_scratch(rep->dir, sizeof rep->dir) != 0)
    return cs_error_set(err, CS_ERR_IO, "TMPDIR", "rank %d: no scratch folder", cs_mpi_rank());
  return CS_OK;
}

/* ---- after the search ------------------------------------------------------------ */

/* the start and the optimum of a tune once more (their time series,
 * metrics and the comparison); best.csv, optimum.ini (rank 0) */
static csStatus tune_files(const csStudy *st, const csOptimOptions *opt, csOptimReport *rep, csError *err) {
  csEvaluator e;
  if (!cs_eval_init(&e, st, NULL, opt->cancel)) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  csOutcome a, b;
  char pa[1100], pb[1100];
  snprintf(pa, sizeof pa, "%s/start_timeseries.csv", rep->dir);
  snprintf(pb, sizeof pb, "%s/best_timeseries.csv", rep->dir);
  cs_eval_at(&e, rep->x_start, 0, &a, NULL);
  rep->f_start = a.f;
  cs_eval_at(&e, rep->x_start, 1, &a, pa);
  cs_eval_at(&e, rep->x_best, 1, &b, pb);
  a.f = rep->f_start;
  b.f = rep->f_best;
  csStatus s = st->nscen > 0 ? cs_write_scenarios(st, &e, rep->x_start, rep->x_best, rep->dir, err) : CS_OK;
  cs_eval_free(&e);
  if (s == CS_OK) s = cs_write_compare(st, &a, &b, rep->dir, err);
  if (s == CS_OK) s = cs_write_best(st, rep, rep->dir, err);
  if (s == CS_OK) s = cs_write_optimum(st, rep->x_best, rep->dir, err);
  return s;
}

/* the counts of the starts and the best one (rank 0 has every start's) */
static int conclude_starts(const csStudy *st, const csStartOutcome *outs, csOptimReport *rep) {
  int K = rep->starts_run;
  rep->evals = rep->failed = 0;
  for (int k = 0; k < K; k++) {
    rep->evals += outs[k].evals;
    rep->failed += outs[k].failed;
  }
  int best = best_start(outs, K);
  rep->best_start = best;
  rep->nlopt_result = best >= 0 ? outs[best].result : 0;
  if (!rep->have_init)
    for (int k = 0; k < st->nvars; k++) rep->x_start[k] = st->var[k].start;
  rep->have_best = best >= 0;
  if (best >= 0) {
    for (int k = 0; k < st->nvars; k++) rep->x_best[k] = cs_var_x(&st->var[k], outs[best].best_u[k]);
    rep->f_best = outs[best].best_f;
    rep->feasible = outs[best].best_viol <= FEASIBLE;
  }
  return best;
}

/* the threads' fit works (a fit only) */
static csFitWork **make_works(const csStudy *st, int threads, const csFitNoise *noise, const volatile int *cancel) {
  csFitWork **w = calloc((size_t)threads, sizeof *w);
  for (int t = 0; w && t < threads; t++)
    if (!(w[t] = cs_fit_work_create(st, noise, cancel))) {
      for (int q = 0; q < t; q++) cs_fit_work_free(w[q]);
      free(w);
      return NULL;
    }
  return w;
}

static void free_works(csFitWork **w, int threads) {
  for (int t = 0; w && t < threads; t++) cs_fit_work_free(w[t]);
  free(w);
}

/* least squares: the integrator's tolerance with the difference step at
 * the first start (cs_fit_tolerance), said before the search */
static csTolStudy *choose_tolerance(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works,
                                    const double *u0, csOptimReport *rep) {
  double x0[CS_MAX_VARS];
  for (int k = 0; k < st->nvars; k++) x0[k] = cs_var_x(&st->var[k], u0[k]);
  csTolStudy *tuned = cs_fit_tolerance(st, works, rep->threads, x0, rep->tol_note, sizeof rep->tol_note);
  rep->tol_coarse = !tuned && rep->tol_note[0];
  if (rep->tol_note[0] && opt->notice && cs_mpi_rank() == 0) opt->notice(opt->progress_user, rep->tol_note);
  return tuned;
}

/* a run that ends before its search: rank 0 writes the manifest with the
 * reason, another rank removes its scratch folder */
static csStatus abandon(csResults *res, const csStudy *st, csOptimReport *rep, csStatus s, csError *err, int lead) {
  if (lead) cs_write_optim_manifest(res, st, rep, s, err, 1, NULL);
  else cs_mpi_scratch_remove(rep->dir);
  return s;
}

/* rank 0 after the starts: no best start is an interruption or a failure
 * (with the most frequent reason and, for a fit, its verdict) */
static csStatus judge_starts(const csStudy *st, const csOptimOptions *opt, csOptimReport *rep, const csTally *all,
                             int best, csError *err) {
  if (best >= 0) return CS_OK;
  if (opt->cancel && *opt->cancel)
    return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted after %d evaluations, none of them done", all->evals);
  int count;
  const char *top = cs_tally_top_reason(all, &count);
  csStatus s = cs_error_set(err, CS_ERR_INVALID, "", "every evaluation failed (%d); the most frequent reason (%d): %.400s",
                            all->evals, count, top ? top : "none recorded");
  if (st->kind == CS_KIND_FIT) cs_fit_verdict(st, rep, all);
  return s;
}

/* rank 0: history.csv from the starts' parts, merged only when every one
 * is whole (a history.csv is every evaluation or is not there); what
 * became of it in rep->history; a missing one is the run's error when it
 * had none */
static csStatus history_file(const csStudy *st, csOptimReport *rep, const csTally *all, int parts, int lost,
                             csStatus s, csError *err) {
  csError he;
  cs_error_clear(&he);
  if (all->hist_failed)
    cs_error_set(&he, CS_ERR_IO, "", "%d part%s of the history could not be written (the first: %.500s)",
                 all->hist_failed, all->hist_failed > 1 ? "s" : "", all->hist_why);
  else if (lost)
    cs_error_set(&he, CS_ERR_IO, "", "the history of %d start%s on other ranks did not arrive", lost,
                 lost > 1 ? "s" : "");
  else
    cs_history_merge(st, rep->dir, parts, &he);
  if (he.code == CS_OK) {
    snprintf(rep->history, sizeof rep->history, "history.csv, every evaluation");
    return s;
  }
  char why[600];
  cs_error_format(&he, why, sizeof why);
  snprintf(rep->history, sizeof rep->history, "no history.csv: %.500s; the parts written whole are "
           "history_startNNN.csv", why);
  if (s == CS_OK) *err = he, s = CS_ERR_IO;
  return s;
}

/* a fit's conclusion on every rank: rank 0's outcome to all (each keeps
 * its folder name), then the noise, the uncertainty (shared work) and the
 * files (rank 0) */
static csStatus fit_conclusion(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works,
                               csFitNoise *noise, csTally *all, csOptimReport *rep, int *parts, csStatus s,
                               csError *err) {
  char dir[sizeof rep->dir];
  memcpy(dir, rep->dir, sizeof dir);
  size_t off = 0, len = sizeof *rep;
  cs_mpi_share_jobs(rep, &off, &len, 1);
  memcpy(rep->dir, dir, sizeof dir);
  if (cs_mpi_go(s == CS_OK)) s = cs_fit_conclude(st, opt, works, rep->threads, noise, all, rep, parts, err);
  return s;
}

csStatus cs_optim_run(const csStudy *st, const csOptimOptions *opt, csOptimReport *rep, csError *err) {
  double t_begin = cs_wall_clock();
  int lead = cs_mpi_rank() == 0; /* rank 0 owns the folder and reports */
  memset(rep, 0, sizeof *rep);
  csResults res;
  memset(&res, 0, sizeof res);
  res.lock.fd = -1;
  csStatus s = prepare_folder(st, opt, rep, &res, err);
  if (s != CS_OK) {
    if (!lead) memset(rep, 0, sizeof *rep);
    return !lead && s == CS_ERR_CANCELLED ? CS_OK : s;
  }
  int K = st->opt.starts, fit = st->kind == CS_KIND_FIT;
  rep->threads = cs_thread_count(opt->threads);
  rep->tol_pinned = fit && cs_fit_tolerance_pinned(st);
  double (*u0)[CS_MAX_VARS] = malloc(sizeof *u0 * (size_t)K);
  int *perm = malloc(sizeof(int) * (size_t)K);
  csStartOutcome *outs = calloc((size_t)K, sizeof *outs);
  csFitNoise *noise = malloc(sizeof *noise);
  csFitWork **works = fit && noise ? (cs_fit_noise_init(noise, st), make_works(st, rep->threads, noise, opt->cancel))
                                   : NULL;
  if (!u0 || !perm || !outs || !noise || (fit && !works))
    s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  if (s == CS_OK) start_points(st, K, u0, perm);
  if (s == CS_OK && fit) s = data_start(st, rep, works, rep->threads, u0[0], err);
  if (s != CS_OK) {
    free(u0), free(perm), free(outs), free(noise), free_works(works, rep->threads);
    return abandon(&res, st, rep, s, err, lead);
  }
  csTolStudy *tuned = fit && st->opt.lsq ? choose_tolerance(st, opt, works, u0[0], rep) : NULL;
  if (tuned) st = cs_tol_study(tuned);
  nlopt_srand((unsigned long)(st->seed ? st->seed : 1));
  csTally all = {.best = INFINITY, .t0 = cs_wall_clock()};
  const double (*U0)[CS_MAX_VARS] = (const double (*)[CS_MAX_VARS])u0;
  rep->starts_run = K;
  if (st->opt.lsq)
    lsq_starts(st, opt, outs, &all, U0, works, rep->threads, rep->dir, &rep->starts_run, rep->starts_note,
               sizeof rep->starts_note);
  else nlopt_starts(st, opt, outs, &all, U0, rep->threads, noise, rep->dir);
  int lost = 0;
  if (cs_mpi_size() > 1 && !st->opt.lsq && !lockstep(st)) /* the starts of the other ranks go to rank 0 */
    lost = cs_mpi_gather_starts(outs, sizeof *outs, K, stochastic(st), rep->dir, "history_start%03d.csv");
  int best = lead ? conclude_starts(st, outs, rep) : -1, parts = rep->starts_run;
  int start_evals = rep->evals, local_evals = all.evals;
  if (lead) s = judge_starts(st, opt, rep, &all, best, err);
  if (fit) s = fit_conclusion(st, opt, works, noise, &all, rep, &parts, s, err);
  else if (s == CS_OK && lead) s = tune_files(st, opt, rep, err);
  if (lead) s = history_file(st, rep, &all, parts, lost, s, err);
  rep->evals = start_evals + all.evals - local_evals; /* the starts of all ranks, and the conclusion */
  rep->search_evals = start_evals;
  free(u0), free(perm), free(outs), free(noise);
  free_works(works, rep->threads);
  if (!lead) { /* done: rank 0 reports */
    free(tuned);
    cs_mpi_scratch_remove(rep->dir);
    memset(rep, 0, sizeof *rep);
    return CS_OK;
  }
  rep->wall = cs_wall_clock() - t_begin; /* the start from the data and the tolerance check too */
  if (s == CS_OK && opt->cancel && *opt->cancel) s = cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted");
  csError merr;
  cs_write_optim_manifest(&res, st, rep, s, err, 1, &merr);
  free(tuned); /* st may be the tuned study: freed only once nothing reads it */
  return s;
}
