/* evaluate.c - one evaluation of a tune or fit at a point: the model
 * there, the simulation and its metrics (a tune) or the residuals (a fit),
 * the objective and the constraints. */
#include "optim_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cs_mpi.h"
#include "cs_sensitivity.h"
#include "cs_sim.h"
#include "cs_timeseries.h"

#ifdef _OPENMP
#include <omp.h>
#endif

/* one thread's part of an evaluation over a tune's scenarios: its own
 * model and simulation, and the first scenario that failed on it */
struct csEvalSlot {
  csModel m;
  struct csSim *sim;
  int failed;                /* the lowest failed scenario, or -1 */
  csError err;               /* its error */
};

double cs_var_u(const csVariable *v, double x) { return v->log ? log10(x) : x; }

double cs_var_x(const csVariable *v, double u) {
  double x = v->log ? pow(10.0, u) : u;
  return fmin(fmax(x, v->lo), v->hi); /* rounding at the bounds */
}

int cs_eval_init(csEvaluator *e, const csStudy *st, const csFitNoise *noise, const volatile int *cancel) {
  memset(e, 0, sizeof *e);
  e->st = st;
  e->cancel = cancel;
  e->scenario = -1;
  e->threads = 1;
  if (st->kind == CS_KIND_TUNE && st->nscen > 0) {
    e->scen_metric = malloc(sizeof(double) * (size_t)st->nscen * CS_METRIC_COUNT);
    return e->scen_metric != NULL;
  }
  if (st->kind != CS_KIND_FIT) return 1;
  e->fit = cs_fit_work_create(st, noise, cancel);
  return e->fit != NULL;
}

static void free_slots(csEvaluator *e) {
  for (int t = 0; e->slot && t < e->threads; t++) cs_sim_free(e->slot[t].sim);
  free(e->slot);
  e->slot = NULL;
}

void cs_eval_set_threads(csEvaluator *e, int threads, int ranks) {
  free_slots(e);
  e->threads = threads > 1 && e->st->kind == CS_KIND_TUNE && e->st->nscen > 1 ? threads : 1;
  e->ranks = ranks && cs_mpi_size() > 1;
  if (e->threads > 1 && !(e->slot = calloc((size_t)e->threads, sizeof *e->slot))) e->threads = 1;
}

void cs_eval_free(csEvaluator *e) {
  free_slots(e);
  cs_sim_free(e->sim);
  cs_fit_work_free(e->fit);
  free(e->scen_metric);
  memset(e, 0, sizeof *e);
}

/* a simulation of *m (by *simp, made on m once and run again): its
 * metrics, and its time series into ts_path */
static csStatus simulate_on(csModel *m, struct csSim **simp, const volatile int *cancel, csOutcome *o,
                            const char *ts_path, csError *err) {
  if (!*simp && !(*simp = cs_sim_create(m))) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  csSim *sim = *simp;
  csTsWriter *w = ts_path ? cs_ts_open(ts_path, err) : NULL;
  cs_sim_set_sampler(sim, w ? cs_ts_sample : NULL, w);
  cs_sim_set_cancel(sim, cancel);
  csStatus s = cs_sim_run(sim, err);
  const csMetrics *mt = cs_sim_metrics(sim);
  for (int i = 0; i < CS_METRIC_COUNT; i++) o->metric[i] = cs_metric_value(mt, i);
  if (w) cs_ts_close(w, 1, NULL);
  return s;
}

/* the evaluator's own model and simulation */
static csStatus simulate(csEvaluator *e, csOutcome *o, const char *ts_path, csError *err) {
  return simulate_on(&e->m, &e->sim, e->cancel, o, ts_path, err);
}

/* why the objective is not a number: the first term whose value (m[] the
 * metrics, or the terms' aggregates agg[] when not NULL) does not apply,
 * and for a metric of the residual window, that the run ended before it */
static csStatus not_applying(const csStudy *st, const double *m, const double *agg, double window, csError *err) {
  for (int k = 0; k < st->nterms; k++) {
    double v = agg ? agg[k] : m[st->term[k].metric];
    if (isfinite(v)) continue;
    const char *name = cs_metric_info(st->term[k].metric)->name;
    double end = m[CS_METRIC_t_drive_end] + window;
    if (m[CS_METRIC_t_end] < end && (strncmp(name, "residual_sway", 13) == 0 || strcmp(name, "settling_time") == 0))
      return cs_error_set(err, CS_ERR_INVALID, "sim.duration",
                          "%s does not apply: the run ends at %g s, before the residual window does (the drives "
                          "end at %g s, metrics.residual_window = %g s): sim.duration must be at least %g s here",
                          name, m[CS_METRIC_t_end], m[CS_METRIC_t_drive_end], window, end);
    return cs_error_set(err, CS_ERR_INVALID, "", "%s, a metric of the objective, does not apply", name);
  }
  return cs_error_set(err, CS_ERR_INVALID, "", "the objective is not a number");
}

/* the weighted sum of metrics and the scaled constraint values of a tune */
static csStatus tune_objective(const csStudy *st, const csModel *m, csOutcome *o, csError *err) {
  for (int k = 0; k < st->nterms; k++) o->f += st->term[k].weight * o->metric[st->term[k].metric];
  for (int k = 0; k < st->ncons; k++) {
    const csConstraint *c = &st->con[k];
    double v = o->metric[c->metric], scale = fabs(c->limit) > 0 ? fabs(c->limit) : 1.0;
    o->c[k] = (c->upper ? v - c->limit : c->limit - v) / scale;
  }
  if (!isfinite(o->f)) return not_applying(st, o->metric, NULL, m->residual_window, err);
  return CS_OK;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double cs_aggregate(int agg, double q, double *v, int n) {
  if (n <= 0) return NAN;
  if (agg == CS_AGG_MAX) {
    double m = v[0];
    for (int i = 1; i < n; i++) m = v[i] > m || isnan(v[i]) ? v[i] : m;
    return m;
  }
  if (agg == CS_AGG_QUANTILE) {
    for (int i = 0; i < n; i++)
      if (!isfinite(v[i])) return NAN;
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return cs_quantile_sorted(v, n, q);
  }
  double s = 0;
  for (int i = 0; i < n; i++) s += v[i];
  return s / n;
}

/* scenario k into the metrics of e->scen_metric, on model m and *sim */
static csStatus run_scenario(csEvaluator *e, int k, const double *x, csModel *m, struct csSim **sim, csError *err) {
  csOutcome ok;
  memset(&ok, 0, sizeof ok);
  csStatus s = cs_study_scenario_model(e->st, k, x, m, err);
  if (s == CS_OK) s = simulate_on(m, sim, e->cancel, &ok, NULL, err);
  if (s == CS_OK) memcpy(e->scen_metric + (size_t)k * CS_METRIC_COUNT, ok.metric, sizeof ok.metric);
  return s;
}

/* every scenario (over the threads and, with e->ranks, the MPI ranks):
 * the lowest failed one's status and error, whatever ran where */
static csStatus run_scenarios(csEvaluator *e, const double *x, int *failed, csError *err) {
  int n = e->st->nscen, rank = e->ranks ? cs_mpi_rank() : 0, ranks = e->ranks ? cs_mpi_size() : 1;
  *failed = -1;
  if (e->threads <= 1 && ranks == 1) { /* one after another, to the first failure */
    for (int k = 0; k < n; k++) {
      csStatus s = run_scenario(e, k, x, &e->m, &e->sim, err);
      if (s != CS_OK) return *failed = k, s;
    }
    return CS_OK;
  }
  int nt = e->threads > 1 ? e->threads : 1;
  for (int t = 0; t < nt && e->slot; t++) e->slot[t].failed = -1;
  int *st_k = calloc((size_t)n, sizeof(int)); /* each scenario's status (shared over ranks) */
  char (*why)[300] = ranks > 1 ? calloc((size_t)n, sizeof *why) : NULL;
  if (!st_k || (ranks > 1 && !why)) {
    free(st_k), free(why);
    return *failed = 0, cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt) if (nt > 1)
  for (int k = 0; k < n; k++) {
    if (k % ranks != rank) continue;
#ifdef _OPENMP
    int t = nt > 1 ? omp_get_thread_num() : 0;
#else
    int t = 0;
#endif
    csError ek;
    cs_error_clear(&ek);
    struct csEvalSlot *sl = e->slot ? &e->slot[t] : NULL;
    csStatus s = sl ? run_scenario(e, k, x, &sl->m, &sl->sim, &ek) : run_scenario(e, k, x, &e->m, &e->sim, &ek);
    st_k[k] = (int)s;
    if (s != CS_OK && why) cs_error_format(&ek, why[k], sizeof why[k]);
    if (s != CS_OK && sl && (sl->failed < 0 || k < sl->failed)) sl->failed = k, sl->err = ek;
    if (s != CS_OK && !sl && *failed < 0) *failed = k, *err = ek; /* one thread: k rises */
  }
  if (ranks > 1) { /* every rank gets every scenario's metrics and status */
    size_t *off = malloc(sizeof(size_t) * (size_t)n), *len = malloc(sizeof(size_t) * (size_t)n);
    if (off && len) {
      for (int k = 0; k < n; k++) off[k] = sizeof(double) * CS_METRIC_COUNT * (size_t)k, len[k] = sizeof(double) * CS_METRIC_COUNT;
      cs_mpi_share_jobs(e->scen_metric, off, len, n);
      for (int k = 0; k < n; k++) off[k] = sizeof(int) * (size_t)k, len[k] = sizeof(int);
      cs_mpi_share_jobs(st_k, off, len, n);
      for (int k = 0; k < n; k++) off[k] = sizeof why[0] * (size_t)k, len[k] = sizeof why[0];
      cs_mpi_share_jobs(why, off, len, n);
    }
    free(off), free(len);
  }
  csStatus s = CS_OK;
  for (int k = 0; k < n && s == CS_OK; k++)
    if (st_k[k] != CS_OK) {
      *failed = k;
      s = (csStatus)st_k[k];
      struct csEvalSlot *sl = NULL;
      for (int t = 0; e->slot && t < nt; t++)
        if (e->slot[t].failed == k) sl = &e->slot[t];
      if (sl) *err = sl->err;
      else if (why && (e->slot || k % ranks != rank)) cs_error_set(err, s, "", "%s", why[k]); /* on another rank */
    }
  free(st_k), free(why);
  return s;
}

/* a tune over its scenarios: every scenario's simulation, the terms'
 * aggregates, the worst case of each constraint, the mean metrics */
static csStatus tune_scenarios(csEvaluator *e, const double *x, csOutcome *o, csError *err) {
  const csStudy *st = e->st;
  int n = st->nscen, failed;
  csStatus s = run_scenarios(e, x, &failed, err);
  if (s != CS_OK) {
    char msg[600];
    snprintf(msg, sizeof msg, "scenario %d: %s", failed, err ? err->msg : "");
    if (err) snprintf(err->msg, sizeof err->msg, "%.500s", msg);
    return s;
  }
  double *v = malloc(sizeof(double) * (size_t)n);
  if (!v) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    for (int k = 0; k < n; k++) v[k] = e->scen_metric[(size_t)k * CS_METRIC_COUNT + i];
    o->metric[i] = cs_aggregate(CS_AGG_MEAN, 0, v, n);
  }
  o->f = 0;
  double agg[CS_MAX_TERMS];
  for (int t = 0; t < st->nterms; t++) {
    const csTerm *tm = &st->term[t];
    for (int k = 0; k < n; k++) v[k] = e->scen_metric[(size_t)k * CS_METRIC_COUNT + tm->metric];
    agg[t] = cs_aggregate(tm->agg, tm->q, v, n);
    o->f += tm->weight * agg[t];
  }
  for (int c = 0; c < st->ncons; c++) {
    const csConstraint *cn = &st->con[c];
    double scale = fabs(cn->limit) > 0 ? fabs(cn->limit) : 1.0;
    for (int k = 0; k < n; k++) {
      double m = e->scen_metric[(size_t)k * CS_METRIC_COUNT + cn->metric];
      v[k] = (cn->upper ? m - cn->limit : cn->limit - m) / scale;
    }
    o->c[c] = cs_aggregate(CS_AGG_MAX, 0, v, n);
  }
  if (!isfinite(o->f)) { /* the first scenario where a term does not apply */
    int bad = 0;
    for (int k = 0; k < n && !bad; k++)
      for (int t = 0; t < st->nterms && !bad; t++)
        if (!isfinite(e->scen_metric[(size_t)k * CS_METRIC_COUNT + st->term[t].metric])) bad = k + 1;
    const double *mk = e->scen_metric + (size_t)(bad ? bad - 1 : 0) * CS_METRIC_COUNT;
    csModel *m = &e->m;
    if (bad && cs_study_scenario_model(st, bad - 1, x, m, NULL) != CS_OK) m = st->base;
    s = not_applying(st, mk, bad ? NULL : agg, m->residual_window, err);
    if (bad && err) {
      char msg[600];
      snprintf(msg, sizeof msg, "scenario %d: %s", bad - 1, err->msg);
      snprintf(err->msg, sizeof err->msg, "%.500s", msg);
    }
    free(v);
    return s;
  }
  free(v);
  return CS_OK;
}

/* a fit's objective: the squared norm of its fit vector */
static csStatus fit_objective(csEvaluator *e, const double *x, csOutcome *o, csError *err) {
  int N = cs_fit_size(e->st);
  double *R = malloc(sizeof(double) * (size_t)(N ? N : 1));
  if (!R) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  csStatus s = cs_fit_vector(e->fit, x, R, err);
  double ss = 0;
  for (int k = 0; s == CS_OK && k < N; k++) ss += R[k] * R[k];
  o->f = ss;
  free(R);
  return s;
}

void cs_eval_at(csEvaluator *e, const double *x, int plain, csOutcome *o, const char *ts_path) {
  const csStudy *st = e->st;
  csError err;
  cs_error_clear(&err);
  memset(o, 0, sizeof *o);
  csStatus s = CS_OK;
  if (st->kind == CS_KIND_FIT && !plain) {
    s = fit_objective(e, x, o, &err);
  } else if (st->kind == CS_KIND_TUNE && st->nscen > 0 && !plain) {
    s = tune_scenarios(e, x, o, &err);
  } else if ((s = st->kind == CS_KIND_TUNE && e->scenario >= 0 ? cs_study_scenario_model(st, e->scenario, x, &e->m, &err)
                                                                 : cs_study_point_model(st, x, &e->m, &err)) == CS_OK) {
    s = simulate(e, o, ts_path, &err);
    if (s == CS_OK && !plain) s = tune_objective(st, &e->m, o, &err);
  }
  o->ok = s == CS_OK;
  if (!o->ok) {
    cs_error_format(&err, o->reason, sizeof o->reason);
    for (char *p = o->reason; *p; p++)
      if (*p == '"' || *p == '\n') *p = '\'';
    o->f = CS_OPTIM_PENALTY;
    for (int k = 0; k < st->ncons; k++) o->c[k] = CS_OPTIM_PENALTY;
  }
}
