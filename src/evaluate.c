/* evaluate.c - one evaluation of a tune or fit at a point: the model
 * there, the simulation and its metrics (a tune) or the residuals (a fit),
 * the objective and the constraints. */
#include "optim_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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
  if (st->kindc != CS_KIND_FIT) return 1;
  e->fit = cs_fit_work_create(st, noise, cancel);
  return e->fit != NULL;
}

void cs_eval_free(csEvaluator *e) {
  cs_sim_free(e->sim);
  cs_fit_work_free(e->fit);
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
  } else if ((s = cs_study_point_model(st, x, &e->m, &err)) == CS_OK) {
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
