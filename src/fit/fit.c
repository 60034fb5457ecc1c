/* fit.c - the residuals of a fit's measured records at a point: each
 * record's model with the variables, the crane simulated and interpolated
 * onto the measurement times, or the rig driven as measured; the fit
 * vector; many points at once over threads and MPI ranks. */
#include "cs_fit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cs_friction.h"
#include "cs_mpi.h"
#include "cs_rig.h"
#include "cs_sim.h"
#include "cs_timeseries.h"

/* ---- the layout ---------------------------------------------------------------- */

void cs_fit_noise_init(csFitNoise *n, const csStudy *st) {
  memset(n, 0, sizeof *n);
  for (int r = 0; r < st->nrecords; r++)
    for (int c = 0; c < st->record[r].nch; c++) n->sigma[r][c] = st->record[r].ch[c].noise;
}

static int fitted(const csRecord *r) { return r->role == CS_ROLE_FIT; }

int cs_fit_size(const csStudy *st) {
  int n = 0;
  for (int r = 0; r < st->nrecords; r++)
    if (fitted(&st->record[r])) n += st->record[r].nres;
  return n;
}

int cs_fit_offset(const csStudy *st, int r) {
  if (!fitted(&st->record[r])) return -1;
  int n = 0;
  for (int k = 0; k < r; k++)
    if (fitted(&st->record[k])) n += st->record[k].nres;
  return n;
}

double cs_fit_scale(const csStudy *st, int r) {
  const csRecord *rec = &st->record[r];
  return sqrt(rec->weight / rec->nres);
}

double cs_fit_change(const csStudy *st, const double *R1, const double *R0) {
  double ss = 0;
  for (int r = 0; r < st->nrecords; r++) {
    int off = cs_fit_offset(st, r);
    double a = cs_fit_scale(st, r);
    if (off < 0 || !(a > 0)) continue;
    for (int k = off; k < off + st->record[r].nres; k++) {
      double d = (R1[k] - R0[k]) / a;
      ss += d * d;
    }
  }
  return sqrt(ss);
}

/* ---- one thread's work ---------------------------------------------------------- */

/* a simulated time series of a crane record's channels */
typedef struct {
  double *t;                 /* s, sample times */
  double *v;                 /* samples x channels */
  int n, cap, nch;
  const int *col;            /* the time-series column of each channel */
} series;

struct csFitWork {
  const csStudy *st;
  const csFitNoise *noise;
  const volatile int *cancel;
  csModel m;                 /* the model of the record evaluated */
  csSim *sim;                /* crane runs, on m (made by the first) */
  csRigSim *rig;             /* rig runs (made by the first) */
  series ser;
  int col[CS_MAX_CHANNELS];
  double (*out)[CS_RIG_NOUT];/* a rig record's outputs at every window row */
  int nrow_cap;
  /* each record's last simulated values and the point they are of: a
   * point evaluated again (the best point's residuals, its files) is not
   * simulated again; forgotten when the work is bound to a study */
  double *memo[CS_MAX_RECORDS];
  size_t memo_cap[CS_MAX_RECORDS];
  double memo_x[CS_MAX_RECORDS][CS_MAX_VARS];
  int memo_ok[CS_MAX_RECORDS];
};

csFitWork *cs_fit_work_create(const csStudy *st, const csFitNoise *noise, const volatile int *cancel) {
  csFitWork *w = calloc(1, sizeof *w);
  if (!w) return NULL;
  w->st = st;
  w->noise = noise;
  w->cancel = cancel;
  for (int r = 0; r < st->nrecords; r++)
    if (st->record[r].nrows > w->nrow_cap) w->nrow_cap = st->record[r].nrows;
  w->out = malloc(sizeof *w->out * (size_t)w->nrow_cap);
  if (!w->out) {
    cs_fit_work_free(w);
    return NULL;
  }
  return w;
}

void cs_fit_work_bind(csFitWork *w, const csStudy *st) {
  w->st = st; /* (the same study may come back with other tolerances) */
  memset(w->memo_ok, 0, sizeof w->memo_ok);
}

void cs_fit_work_free(csFitWork *w) {
  if (!w) return;
  cs_sim_free(w->sim);
  cs_rig_sim_free(w->rig);
  free(w->ser.t);
  free(w->ser.v);
  free(w->out);
  for (int r = 0; r < CS_MAX_RECORDS; r++) free(w->memo[r]);
  free(w);
}

/* ---- the crane ------------------------------------------------------------------- */

/* the sampler of a crane record: its channels at every sample */
static int collect(void *user, const csModel *m, const csData *d) {
  series *s = user;
  if (s->n == s->cap) {
    int cap = s->cap ? 2 * s->cap : 1024;
    double *t = realloc(s->t, sizeof(double) * (size_t)cap);
    if (t) s->t = t;
    double *v = t ? realloc(s->v, sizeof(double) * (size_t)cap * CS_MAX_CHANNELS) : NULL;
    if (!v) return 1;
    s->v = v;
    s->cap = cap;
  }
  double all[CS_TS_COUNT];
  cs_ts_values(m, d, all);
  s->t[s->n] = d->t;
  for (int c = 0; c < s->nch; c++) s->v[s->n * s->nch + c] = all[s->col[c]];
  s->n++;
  return 0;
}

/* linear interpolation of channel c of a series at t */
static double interp(const series *s, int c, double t) {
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

/* the crane record rec on w->m: the simulated channels at every window row
 * into sim (row-major, NaN where the data are missing) */
static csStatus crane_values(csFitWork *w, const csRecord *rec, double *sim, csError *err) {
  if (!w->sim && !(w->sim = cs_sim_create(&w->m))) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  for (int c = 0; c < rec->nch; c++) w->col[c] = rec->ch[c].sim;
  w->ser.n = 0; /* the buffers grow to the longest record, once */
  w->ser.nch = rec->nch;
  w->ser.col = w->col;
  cs_sim_set_sampler(w->sim, collect, &w->ser);
  cs_sim_set_cancel(w->sim, w->cancel);
  csStatus s = cs_sim_run(w->sim, err);
  if (s != CS_OK) return s;
  for (int i = 0, k = 0; i < rec->nrows; i++)
    for (int c = 0; c < rec->nch; c++, k++) sim[k] = interp(&w->ser, c, rec->t[i]);
  return CS_OK;
}

/* ---- the rig ---------------------------------------------------------------------- */

/* the rig record rec on w->m.rig: its channels at every window row (the
 * rig driven by the record's input samples, its outputs at the window's
 * times: every channel at its own file's) */
static csStatus rig_values(csFitWork *w, const csRecord *rec, double *sim, csError *err) {
  const csRig *rig = &w->m.rig;
  const csRecordKindInfo *k = cs_record_kind(rec->kind);
  if (k->experiment < 0) { /* the steady curve, in closed form */
    for (int i = 0; i < rec->nrows; i++) sim[i] = cs_lugre_steady(&rig->lugre, rec->t[i]);
    return CS_OK;
  }
  if (!w->rig && !(w->rig = cs_rig_sim_create())) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  cs_rig_sim_set_cancel(w->rig, w->cancel);
  csRigDrive d = {.experiment = k->experiment, .n = rec->ndrive, .t = rec->tdrive, .in = rec->drive,
                  .nout = rec->nrows, .tout = rec->t, .inertia = rec->inertia};
  csStatus s = cs_rig_run(w->rig, rig, &d, w->out, err);
  if (s != CS_OK) return s;
  for (int i = 0, j = 0; i < rec->nrows; i++)
    for (int c = 0; c < rec->nch; c++, j++) sim[j] = w->out[i][rec->ch[c].sim];
  return CS_OK;
}

/* ---- residuals --------------------------------------------------------------------- */

csStatus cs_fit_record(csFitWork *w, int r, const double *x, double *rho, double *sim, csError *err) {
  const csRecord *rec = &w->st->record[r];
  csStatus s = cs_study_record_model(w->st, r, x, &w->m, err);
  if (s != CS_OK) return s;
  size_t nall = (size_t)rec->nrows * (size_t)rec->nch, nx = sizeof(double) * (size_t)w->st->nvars;
  double *all = malloc(sizeof(double) * (nall ? nall : 1));
  if (!all) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  if (w->memo_ok[r] && memcmp(w->memo_x[r], x, nx) == 0) { /* this point again: the same simulation */
    memcpy(all, w->memo[r], sizeof(double) * nall);
  } else {
    w->memo_ok[r] = 0;
    s = rec->kind == CS_REC_CRANE ? crane_values(w, rec, all, err) : rig_values(w, rec, all, err);
    if (s == CS_OK && w->memo_cap[r] < nall) {
      double *b = realloc(w->memo[r], sizeof(double) * nall);
      if (b) w->memo[r] = b, w->memo_cap[r] = nall;
    }
    if (s == CS_OK && w->memo_cap[r] >= nall) {
      memcpy(w->memo[r], all, sizeof(double) * nall);
      memcpy(w->memo_x[r], x, nx);
      w->memo_ok[r] = 1;
    }
  }
  for (int i = 0, k = 0, j = 0; s == CS_OK && i < rec->nrows; i++)
    for (int c = 0; c < rec->nch; c++, k++) {
      double data = cs_record_value(rec, c, i);
      if (isnan(data)) continue; /* a missing sample counts for nothing */
      double sigma = w->noise->sigma[r][c];
      if (!isfinite(all[k])) {
        s = cs_error_set(err, CS_ERR_DIVERGED, "", "record %s: the simulated %s is not finite at t = %g s", rec->name,
                         rec->ch[c].name, rec->t[i] + rec->t_origin);
        break;
      }
      rho[j] = isfinite(sigma) ? (all[k] - data) / sigma : 0.0;
      if (sim) sim[j] = all[k];
      j++;
    }
  free(all);
  if (s != CS_OK && err && err->msg[0] && !strstr(err->msg, "record ")) {
    char msg[sizeof err->msg];
    snprintf(msg, sizeof msg, "%s", err->msg);
    snprintf(err->msg, sizeof err->msg, "record %.40s: %.400s", rec->name, msg);
  }
  return s;
}

csStatus cs_fit_vector(csFitWork *w, const double *x, double *R, csError *err) {
  const csStudy *st = w->st;
  for (int r = 0; r < st->nrecords; r++) {
    int off = cs_fit_offset(st, r);
    if (off < 0) continue;
    csStatus s = cs_fit_record(w, r, x, R + off, NULL, err);
    if (s != CS_OK) return s;
    double a = cs_fit_scale(st, r);
    for (int k = 0; k < st->record[r].nres; k++) R[off + k] *= a;
  }
  return CS_OK;
}

/* ---- many points at once ------------------------------------------------------------- */

void cs_fit_batch(csFitWork *const *works, int threads, int P, const double (*x)[CS_MAX_VARS], double *R, int *ok,
                  char (*reason)[300]) {
  const csStudy *st = works[0]->st;
  int nfit = 0, fit[CS_MAX_RECORDS], N = cs_fit_size(st);
  for (int r = 0; r < st->nrecords; r++)
    if (fitted(&st->record[r])) fit[nfit++] = r;
  int jobs = P * nfit, rank = cs_mpi_rank(), ranks = cs_mpi_size();
  int *jok = calloc((size_t)(jobs ? jobs : 1), sizeof(int));
  char (*why)[300] = calloc((size_t)(jobs ? jobs : 1), sizeof *why);
  size_t *off = malloc(sizeof(size_t) * (size_t)(jobs ? jobs : 1)), *len = malloc(sizeof(size_t) * (size_t)(jobs ? jobs : 1));
  if (!jok || !why || !off || !len) {
    for (int p = 0; p < P; p++) ok[p] = 0;
    free(jok), free(why), free(off), free(len);
    return;
  }
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int j = 0; j < jobs; j++) {
    if (j % ranks != rank) continue;
#ifdef _OPENMP
    csFitWork *w = works[omp_get_thread_num()];
#else
    csFitWork *w = works[0];
#endif
    int p = j / nfit, r = fit[j % nfit], o = cs_fit_offset(st, r);
    csError e;
    cs_error_clear(&e);
    double *Rr = R + (size_t)p * (size_t)N + (size_t)o;
    jok[j] = cs_fit_record(w, r, x[p], Rr, NULL, &e) == CS_OK;
    if (jok[j]) {
      double a = cs_fit_scale(st, r);
      for (int k = 0; k < st->record[r].nres; k++) Rr[k] *= a;
    } else {
      cs_error_format(&e, why[j], sizeof why[j]);
    }
  }
  if (ranks > 1) { /* every rank gets every job's results */
    for (int j = 0; j < jobs; j++) {
      int p = j / nfit, r = fit[j % nfit];
      off[j] = sizeof(double) * ((size_t)p * (size_t)N + (size_t)cs_fit_offset(st, r));
      len[j] = sizeof(double) * (size_t)st->record[r].nres;
    }
    cs_mpi_share_jobs(R, off, len, jobs);
    for (int j = 0; j < jobs; j++) off[j] = sizeof(int) * (size_t)j, len[j] = sizeof(int);
    cs_mpi_share_jobs(jok, off, len, jobs);
    for (int j = 0; j < jobs; j++) off[j] = sizeof why[0] * (size_t)j, len[j] = sizeof why[0];
    cs_mpi_share_jobs(why, off, len, jobs);
  }
  for (int p = 0; p < P; p++) {
    ok[p] = 1;
    for (int k = 0; k < nfit && ok[p]; k++)
      if (!jok[p * nfit + k]) {
        ok[p] = 0;
        if (reason) snprintf(reason[p], sizeof reason[p], "%s", why[p * nfit + k]);
      }
  }
  free(jok), free(why), free(off), free(len);
}
