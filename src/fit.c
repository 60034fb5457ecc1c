/* fit.c - the residuals of a fit: the measured record simulated (the crane
 * sampled and interpolated onto the measurement times, or the friction rig
 * driven as measured) and compared with its data. */
#include "optim_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cs_friction.h"
#include "cs_rig.h"
#include "cs_sim.h"
#include "cs_timeseries.h"

int cs_fit_in_window(const csFitSpec *f, int r) {
  if (f->t_col < 0) return 1;
  double t = cs_table_at(&f->data, r, f->t_col);
  return t >= f->t_start && t <= f->t_end;
}

int cs_fit_count(const csFitSpec *f) {
  int n = 0;
  for (int r = 0; r < f->data.nrows; r++) n += cs_fit_in_window(f, r);
  return n * f->nch;
}

int cs_fit_buffers(csEvaluator *e) {
  const csFitSpec *f = &e->st->fit;
  if (f->target != CS_FIT_CRANE) return 1;
  e->ser.cap = (int)(e->st->base->duration / e->st->base->output_dt) + 8;
  e->ser.nch = f->nch;
  e->ser.col = f->ch_sim;
  e->ser.t = malloc(sizeof(double) * (size_t)e->ser.cap);
  e->ser.v = malloc(sizeof(double) * (size_t)e->ser.cap * (size_t)f->nch);
  return e->ser.t && e->ser.v;
}

/* the sampler of a crane fit: the channels of every sample */
static int collect(void *user, const csModel *m, const csData *d) {
  csSeries *s = user;
  if (s->n == s->cap) return 1;
  double all[CS_TS_COUNT];
  cs_ts_values(m, d, all);
  s->t[s->n] = d->t;
  for (int c = 0; c < s->nch; c++) s->v[s->n * s->nch + c] = all[s->col[c]];
  s->n++;
  return 0;
}

/* linear interpolation of channel c of a series at t */
static double interp(const csSeries *s, int c, double t) {
  if (t <= s->t[0]) return s->v[c];
  if (t >= s->t[s->n - 1]) return s->v[(s->n - 1) * s->nch + c];
  int lo = 0, hi = s->n - 1;
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (s->t[mid] <= t) lo = mid;
    else hi = mid;
  }
  double a = (t - s->t[lo]) / (s->t[hi] - s->t[lo]);
  return s->v[lo * s->nch + c] * (1 - a) + s->v[hi * s->nch + c] * a;
}

/* the crane: simulate, then channel by channel at the measurement times */
static csStatus crane_residuals(csEvaluator *e, csError *err) {
  const csFitSpec *f = &e->st->fit;
  const csTable *D = &f->data;
  csSim *sim = cs_sim_create(&e->m);
  if (!sim) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  e->ser.n = 0;
  cs_sim_set_sampler(sim, collect, &e->ser);
  cs_sim_set_cancel(sim, e->cancel);
  csStatus s = cs_sim_run(sim, err);
  cs_sim_free(sim);
  if (s != CS_OK) return s;
  for (int r = 0, k = 0; r < D->nrows; r++) {
    if (!cs_fit_in_window(f, r)) continue;
    double t = cs_table_at(D, r, f->t_col);
    for (int c = 0; c < f->nch; c++, k++) {
      e->raw[k] = interp(&e->ser, c, t) - cs_table_at(D, r, f->ch_data[c]);
      e->res[k] = f->weight[c] * e->raw[k];
    }
  }
  return CS_OK;
}

/* the rig's velocity at the data rows: measured, or from the displacement
 * by central differences */
static void rig_velocity(const csFitSpec *f, double *t, double *v) {
  const csTable *D = &f->data;
  int n = D->nrows;
  for (int r = 0; r < n; r++) {
    t[r] = cs_table_at(D, r, f->t_col);
    if (f->target == CS_FIT_RIG_VELOCITY) {
      v[r] = cs_table_at(D, r, f->v_col);
    } else {
      int a = r > 0 ? r - 1 : r, b = r + 1 < n ? r + 1 : r;
      v[r] = (cs_table_at(D, b, f->x_col) - cs_table_at(D, a, f->x_col)) /
             (cs_table_at(D, b, f->t_col) - cs_table_at(D, a, f->t_col));
    }
  }
}

/* the rig: the steady state in closed form, a series by integration */
static csStatus rig_residuals(csEvaluator *e, csError *err) {
  const csFitSpec *f = &e->st->fit;
  const csTable *D = &f->data;
  const csRig *rig = &e->m.rig;
  int n = D->nrows;
  double *F = malloc(sizeof(double) * (size_t)n), *t = NULL, *v = NULL;
  csStatus s = F ? CS_OK : cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  if (s == CS_OK && f->target == CS_FIT_RIG_STEADY) {
    for (int r = 0; r < n; r++) F[r] = cs_lugre_steady(&rig->lugre, cs_table_at(D, r, f->v_col));
  } else if (s == CS_OK) {
    t = malloc(sizeof(double) * (size_t)n);
    v = malloc(sizeof(double) * (size_t)n);
    if (!t || !v) s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    if (s == CS_OK) rig_velocity(f, t, v);
    if (s == CS_OK) s = cs_rig_imposed(rig, n, t, v, F, err);
  }
  for (int r = 0, k = 0; s == CS_OK && r < n; r++) {
    if (!cs_fit_in_window(f, r)) continue;
    e->raw[k] = F[r] - cs_table_at(D, r, f->ch_data[0]);
    e->res[k] = f->weight[0] * e->raw[k];
    k++;
  }
  free(F);
  free(t);
  free(v);
  return s;
}

csStatus cs_fit_residuals(csEvaluator *e, csError *err) {
  return e->st->fit.target == CS_FIT_CRANE ? crane_residuals(e, err) : rig_residuals(e, err);
}
