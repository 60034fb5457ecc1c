/* evaluate.c - one evaluation of a tune or fit at a point: the model
 * there, the simulation and its metrics (a tune) or the residuals (a fit),
 * the objective and the constraints. */
#include "optim_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cs_sensitivity.h"
#include "cs_sim.h"
#include "cs_timeseries.h"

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
  if (st->kindc == CS_KIND_TUNE && st->nscen > 0) {
    e->scen_metric = malloc(sizeof(double) * (size_t)st->nscen * CS_METRIC_COUNT);
    return e->scen_metric != NULL;
  }
  if (st->kindc != CS_KIND_FIT) return 1;
  e->fit = cs_fit_work_create(st, noise, cancel);
  return e->fit != NULL;
}

void cs_eval_free(csEvaluator *e) {
  cs_sim_free(e->sim);
  cs_fit_work_free(e->fit);
  free(e->scen_metric);
  memset(e, 0, sizeof *e);
}

/* a simulation of e->m (the evaluator's one csSim, run again): its
 * metrics, and its time series into ts_path */
static csStatus simulate(csEvaluator *e, csOutcome *o, const char *ts_path, csError *err) {
  if (!e->sim && !(e->sim = cs_sim_create(&e->m))) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  csSim *sim = e->sim;
  csTsWriter *w = ts_path ? cs_ts_open(ts_path, err) : NULL;
  cs_sim_set_sampler(sim, w ? cs_ts_sample : NULL, w);
  cs_sim_set_cancel(sim, e->cancel);
  csStatus s = cs_sim_run(sim, err);
  const csMetrics *mt = cs_sim_metrics(sim);
  for (int i = 0; i < CS_METRIC_COUNT; i++) o->metric[i] = cs_metric_value(mt, i);
  if (w) cs_ts_close(w, 1, NULL);
  return s;
}

/* the weighted sum of metrics and the scaled constraint values of a tune */
static csStatus tune_objective(const csStudy *st, csOutcome *o, csError *err) {
  for (int k = 0; k < st->nterms; k++) o->f += st->term[k].weight * o->metric[st->term[k].metric];
  for (int k = 0; k < st->ncons; k++) {
    const csConstraint *c = &st->con[k];
    double v = o->metric[c->metric], scale = fabs(c->limit) > 0 ? fabs(c->limit) : 1.0;
    o->c[k] = (c->upper ? v - c->limit : c->limit - v) / scale;
  }
  if (!isfinite(o->f)) return cs_error_set(err, CS_ERR_INVALID, "", "a metric of the objective does not apply");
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

/* a tune over its scenarios: every scenario's simulation, the terms'
 * aggregates, the worst case of each constraint, the mean metrics */
static csStatus tune_scenarios(csEvaluator *e, const double *x, csOutcome *o, csError *err) {
  const csStudy *st = e->st;
  int n = st->nscen;
  for (int k = 0; k < n; k++) {
    csOutcome ok;
    memset(&ok, 0, sizeof ok);
    csStatus s = cs_study_scenario_model(st, k, x, &e->m, err);
    if (s == CS_OK) s = simulate(e, &ok, NULL, err);
    if (s != CS_OK) {
      char msg[600];
      snprintf(msg, sizeof msg, "scenario %d: %s", k, err ? err->msg : "");
      if (err) snprintf(err->msg, sizeof err->msg, "%.500s", msg);
      return s;
    }
    memcpy(e->scen_metric + (size_t)k * CS_METRIC_COUNT, ok.metric, sizeof ok.metric);
  }
  double *v = malloc(sizeof(double) * (size_t)n);
  if (!v) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    for (int k = 0; k < n; k++) v[k] = e->scen_metric[(size_t)k * CS_METRIC_COUNT + i];
    o->metric[i] = cs_aggregate(CS_AGG_MEAN, 0, v, n);
  }
  o->f = 0;
  for (int t = 0; t < st->nterms; t++) {
    const csTerm *tm = &st->term[t];
    for (int k = 0; k < n; k++) v[k] = e->scen_metric[(size_t)k * CS_METRIC_COUNT + tm->metric];
    o->f += tm->weight * cs_aggregate(tm->agg, tm->q, v, n);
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
  free(v);
  if (!isfinite(o->f)) return cs_error_set(err, CS_ERR_INVALID, "", "a metric of the objective does not apply");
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
  if (st->kindc == CS_KIND_FIT && !plain) {
    s = fit_objective(e, x, o, &err);
  } else if (st->kindc == CS_KIND_TUNE && st->nscen > 0 && !plain) {
    s = tune_scenarios(e, x, o, &err);
  } else if ((s = st->kindc == CS_KIND_TUNE && e->scenario >= 0 ? cs_study_scenario_model(st, e->scenario, x, &e->m, &err)
                                                                 : cs_study_point_model(st, x, &e->m, &err)) == CS_OK) {
    s = simulate(e, o, ts_path, &err);
    if (s == CS_OK && !plain) s = tune_objective(st, o, &err);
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
