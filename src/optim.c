/* optim.c - tune and fit studies with NLopt. */
#include "cs_optim.h"

#include <math.h>
#include <nlopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef CS_MPI
#include <mpi.h>
#endif

#include "cs_friction.h"
#include "cs_linalg.h"
#include "cs_mpi.h"
#include "cs_output.h"
#include "cs_rig.h"
#include "cs_rng.h"
#include "cs_sim.h"

/* ---- search space: u = x, or log10 x ------------------------------------- */

static double to_u(const csVariable *v, double x) { return v->log ? log10(x) : x; }
static double to_x(const csVariable *v, double u) {
  double x = v->log ? pow(10.0, u) : u;
  return fmin(fmax(x, v->lo), v->hi); /* rounding at the bounds */
}

/* ---- one evaluation -------------------------------------------------------- */

typedef struct {
  double *t;            /* sample times */
  double *v;            /* samples x channels */
  int n, cap, nch;
  const int *col;       /* time-series columns */
} series;

static int collect(void *user, const csModel *m, const csData *d) {
  series *s = user;
  if (s->n == s->cap) return 1;
  double all[64];
  cs_ts_values(m, d, all);
  s->t[s->n] = d->t;
  for (int c = 0; c < s->nch; c++) s->v[s->n * s->nch + c] = all[s->col[c]];
  s->n++;
  return 0;
}

typedef struct {
  const csStudy *st;
  csModel *m;           /* this context's model */
  series ser;
  int nres;             /* residuals of a fit */
  double *res;          /* weighted residuals w (sim - data) */
  double *raw;          /* sim - data */
  const volatile int *cancel;
} evaluator;

/* the data rows inside the fit window */
static int in_window(const csFitSpec *f, int r) {
  if (f->t_col < 0) return 1;
  double t = f->data.v[r * f->data.ncols + f->t_col];
  return t >= f->t_start && t <= f->t_end;
}

static int count_residuals(const csFitSpec *f) {
  int n = 0;
  for (int r = 0; r < f->data.nrows; r++) n += in_window(f, r);
  return n * f->nch;
}

static int evaluator_init(evaluator *e, const csStudy *st, const volatile int *cancel) {
  memset(e, 0, sizeof *e);
  e->st = st;
  e->cancel = cancel;
  e->m = malloc(sizeof *e->m);
  if (!e->m) return 0;
  if (st->kindc == CS_KIND_FIT) {
    const csFitSpec *f = &st->fit;
    e->nres = count_residuals(f);
    e->res = malloc(sizeof(double) * (size_t)(e->nres + 1));
    e->raw = malloc(sizeof(double) * (size_t)(e->nres + 1));
    if (f->target == CS_FIT_CRANE) {
      e->ser.cap = (int)(st->base->duration / st->base->output_dt) + 8;
      e->ser.nch = f->nch;
      e->ser.col = f->ch_sim;
      e->ser.t = malloc(sizeof(double) * (size_t)e->ser.cap);
      e->ser.v = malloc(sizeof(double) * (size_t)e->ser.cap * (size_t)f->nch);
      if (!e->ser.t || !e->ser.v) return 0;
    }
    if (!e->res || !e->raw) return 0;
  }
  return 1;
}

static void evaluator_free(evaluator *e) {
  free(e->m);
  free(e->ser.t);
  free(e->ser.v);
  free(e->res);
  free(e->raw);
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

/* the fit's residuals of the model in e->m; CS_OK or the failure */
static csStatus fit_residuals(evaluator *e, csError *err) {
  const csFitSpec *f = &e->st->fit;
  const csTable *D = &f->data;
  int nc = D->ncols, k = 0;
  if (f->target == CS_FIT_CRANE) {
    csSim *sim = cs_sim_create(e->m);
    if (!sim) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    e->ser.n = 0;
    cs_sim_set_sampler(sim, collect, &e->ser);
    cs_sim_set_cancel(sim, e->cancel);
    csStatus s = cs_sim_run(sim, err);
    cs_sim_free(sim);
    if (s != CS_OK) return s;
    for (int r = 0; r < D->nrows; r++) {
      if (!in_window(f, r)) continue;
      double t = D->v[r * nc + f->t_col];
      for (int c = 0; c < f->nch; c++, k++) {
        e->raw[k] = interp(&e->ser, c, t) - D->v[r * nc + f->ch_data[c]];
        e->res[k] = f->weight[c] * e->raw[k];
      }
    }
    return CS_OK;
  }
  /* the rig: steady state in closed form, series by integration */
  const csRig *rig = &e->m->rig;
  int n = D->nrows;
  double *F = malloc(sizeof(double) * (size_t)n), *t = NULL, *v = NULL;
  csStatus s = F ? CS_OK : cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  if (s == CS_OK && f->target == CS_FIT_RIG_STEADY) {
    for (int r = 0; r < n; r++) F[r] = cs_lugre_steady(&rig->lugre, D->v[r * nc + f->v_col]);
  } else if (s == CS_OK) {
    t = malloc(sizeof(double) * (size_t)n);
    v = malloc(sizeof(double) * (size_t)n);
    if (!t || !v) s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    for (int r = 0; s == CS_OK && r < n; r++) {
      t[r] = D->v[r * nc + f->t_col];
      if (f->target == CS_FIT_RIG_VELOCITY) {
        v[r] = D->v[r * nc + f->v_col];
      } else { /* velocity from the displacement by central differences */
        int a = r > 0 ? r - 1 : r, b = r + 1 < n ? r + 1 : r;
        v[r] = (D->v[b * nc + f->x_col] - D->v[a * nc + f->x_col]) / (D->v[b * nc + f->t_col] - D->v[a * nc + f->t_col]);
      }
    }
    if (s == CS_OK) s = cs_rig_imposed(rig, n, t, v, F, err);
  }
  for (int r = 0; s == CS_OK && r < n; r++) {
    if (!in_window(f, r)) continue;
    e->raw[k] = F[r] - D->v[r * nc + f->ch_data[0]];
    e->res[k] = f->weight[0] * e->raw[k];
    k++;
  }
  free(F);
  free(t);
  free(v);
  return s;
}

/* evaluate at x: objective, constraint values c (<= 0 feasible), metrics */
typedef struct {
  double f;
  double c[CS_MAX_TERMS];
  double metric[CS_METRIC_COUNT];
  int ok;
  char reason[300];
} outcome;

static void evaluate(evaluator *e, const double *x, outcome *o, const char *ts_path) {
  const csStudy *st = e->st;
  csError err;
  cs_error_clear(&err);
  memset(o, 0, sizeof *o);
  csStatus s = cs_study_point_model(st, x, e->m, &err);
  if (s == CS_OK && st->kindc == CS_KIND_FIT) {
    s = fit_residuals(e, &err);
    if (s == CS_OK) {
      double ss = 0;
      for (int k = 0; k < e->nres; k++) ss += e->res[k] * e->res[k];
      o->f = e->nres ? ss / e->nres : 0.0;
    }
  } else if (s == CS_OK) {
    csSim *sim = cs_sim_create(e->m);
    csTsWriter *w = NULL;
    if (!sim) s = cs_error_set(&err, CS_ERR_NOMEM, "", "out of memory");
    if (s == CS_OK && ts_path && (w = cs_ts_open(ts_path, &err))) cs_sim_set_sampler(sim, cs_ts_sample, w);
    if (s == CS_OK) {
      cs_sim_set_cancel(sim, e->cancel);
      s = cs_sim_run(sim, &err);
      const csMetrics *mt = cs_sim_metrics(sim);
      for (int i = 0; i < CS_METRIC_COUNT; i++) o->metric[i] = cs_metric_value(mt, e->m, i);
    }
    if (w) cs_ts_close(w, 1, NULL);
    cs_sim_free(sim);
    if (s == CS_OK) {
      for (int k = 0; k < st->nterms; k++) o->f += st->term[k].weight * o->metric[st->term[k].metric];
      for (int k = 0; k < st->ncons; k++) {
        const csConstraint *c = &st->con[k];
        double v = o->metric[c->metric], scale = fabs(c->limit) > 0 ? fabs(c->limit) : 1.0;
        o->c[k] = (c->upper ? v - c->limit : c->limit - v) / scale;
      }
      if (!isfinite(o->f)) s = cs_error_set(&err, CS_ERR_INVALID, "", "a metric of the objective does not apply");
    }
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

/* ---- one start: NLopt with a cache shared by objective and constraints ---- */

typedef struct {
  evaluator ev;
  int start, phase, evals, failed, result;
  double cache_u[CS_MAX_VARS];
  int cached;
  outcome last;
  double best_f, best_viol, best_u[CS_MAX_VARS];
  int have_best;
  FILE *hist;
  double t0;
  const csOptimOptions *opt;
  int *global_evals, *global_failed;
  double *global_best;
} run_ctx;

static double violation(const csStudy *st, const outcome *o) {
  double v = 0;
  for (int k = 0; k < st->ncons; k++) v = fmax(v, o->c[k]);
  return v;
}

static const outcome *at_u(run_ctx *r, const double *u) {
  const csStudy *st = r->ev.st;
  int n = st->nvars;
  if (r->cached && memcmp(u, r->cache_u, sizeof(double) * (size_t)n) == 0) return &r->last;
  double x[CS_MAX_VARS];
  for (int k = 0; k < n; k++) x[k] = to_x(&st->var[k], u[k]);
  evaluate(&r->ev, x, &r->last, NULL);
  memcpy(r->cache_u, u, sizeof(double) * (size_t)n);
  r->cached = 1;
  r->evals++;
  const outcome *o = &r->last;
  if (!o->ok) r->failed++;
  /* the best: feasible first (1e-6 relative), then the smaller objective */
  double viol = violation(st, o);
  int better = !r->have_best || (viol <= 1e-6 && (r->best_viol > 1e-6 || o->f < r->best_f)) ||
               (viol > 1e-6 && r->best_viol > 1e-6 && viol < r->best_viol);
  if (o->ok && better) {
    r->have_best = 1;
    r->best_f = o->f;
    r->best_viol = viol;
    memcpy(r->best_u, u, sizeof(double) * (size_t)n);
  }
  /* the history line, as it goes */
  fprintf(r->hist, "%d,%d,%d", r->start, r->phase, r->evals);
  for (int k = 0; k < n; k++) fprintf(r->hist, ",%.10g", x[k]);
  fprintf(r->hist, ",%.10g", o->f);
  for (int k = 0; k < st->ncons; k++) fprintf(r->hist, ",%.10g", o->c[k]);
  fprintf(r->hist, ",%s,\"%s\"\n", o->ok ? (viol <= 1e-6 ? "ok" : "infeasible") : "failed", o->reason);
  fflush(r->hist);
#pragma omp critical(cs_optim_progress)
  {
    (*r->global_evals)++;
    if (!o->ok) (*r->global_failed)++;
    if (o->ok && viol <= 1e-6 && o->f < *r->global_best) *r->global_best = o->f;
    if (r->opt->progress)
      r->opt->progress(r->opt->progress_user, *r->global_evals, *r->global_failed, *r->global_best,
                       cs_wall_clock() - r->t0);
  }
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

static int phase(run_ctx *r, int algorithm, double *u, double *fval) {
  const csStudy *st = r->ev.st;
  int n = st->nvars;
  nlopt_opt o = nlopt_create((nlopt_algorithm)algorithm, (unsigned)n);
  if (!o) return NLOPT_FAILURE;
  double lo[CS_MAX_VARS], hi[CS_MAX_VARS];
  for (int k = 0; k < n; k++) {
    lo[k] = to_u(&st->var[k], st->var[k].lo);
    hi[k] = to_u(&st->var[k], st->var[k].hi);
  }
  nlopt_set_lower_bounds(o, lo);
  nlopt_set_upper_bounds(o, hi);
  nlopt_set_min_objective(o, nl_objective, r);
  con_ref refs[CS_MAX_TERMS];
  for (int k = 0; k < st->ncons; k++) {
    refs[k] = (con_ref){r, k};
    nlopt_add_inequality_constraint(o, nl_constraint, &refs[k], 1e-6);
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

/* ---- the Jacobian of the fit residuals and the standard errors ------------- */

/* eigen-decomposition of a symmetric n x n matrix (Jacobi rotations) */
static void jacobi_eigen(int n, double *a, double *vec, double *val) {
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) vec[i * n + j] = i == j;
  for (int sweep = 0; sweep < 100; sweep++) {
    double off = 0;
    for (int i = 0; i < n; i++)
      for (int j = i + 1; j < n; j++) off += a[i * n + j] * a[i * n + j];
    if (off < 1e-30) break;
    for (int p = 0; p < n; p++)
      for (int q = p + 1; q < n; q++) {
        if (fabs(a[p * n + q]) < 1e-300) continue;
        double th = 0.5 * (a[q * n + q] - a[p * n + p]) / a[p * n + q];
        double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1)), c = 1 / sqrt(t * t + 1), s = t * c;
        for (int k = 0; k < n; k++) {
          double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; k++) {
          double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; k++) {
          double vkp = vec[k * n + p], vkq = vec[k * n + q];
          vec[k * n + p] = c * vkp - s * vkq;
          vec[k * n + q] = s * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < n; i++) val[i] = a[i * n + i];
}

static csStatus uncertainty(const csStudy *st, const double *ubest, int threads,
                            const volatile int *cancel, csOptimReport *rep, csError *err) {
  int n = st->nvars, N = count_residuals(&st->fit);
  double *J = calloc((size_t)N * (size_t)n, sizeof(double)), *r0 = malloc(sizeof(double) * (size_t)(N + 1));
  int bad = 0;
  if (!J || !r0) {
    free(J);
    free(r0);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  /* central differences, a step of 1e-4 of each (scaled) range, in parallel */
#pragma omp parallel num_threads(threads)
  {
    evaluator e;
    int ok = evaluator_init(&e, st, cancel);
#pragma omp for schedule(dynamic, 1)
    for (int k = 0; k < 2 * n + 1; k++) {
      if (!ok) { bad = 1; continue; }
      double u[CS_MAX_VARS], x[CS_MAX_VARS];
      memcpy(u, ubest, sizeof(double) * (size_t)n);
      int j = k / 2, sign = k % 2 ? 1 : -1;
      double h = 1e-4 * (to_u(&st->var[j], st->var[j].hi) - to_u(&st->var[j], st->var[j].lo));
      if (k < 2 * n) u[j] += sign * h;
      for (int i = 0; i < n; i++) x[i] = to_x(&st->var[i], u[i]);
      outcome o;
      evaluate(&e, x, &o, NULL);
      if (!o.ok) { bad = 1; continue; }
      if (k == 2 * n) memcpy(r0, e.res, sizeof(double) * (size_t)N);
      else
        for (int i = 0; i < N; i++) {
#pragma omp atomic
          J[(size_t)i * (size_t)n + (size_t)j] += sign * e.res[i] / (2 * h);
        }
    }
    evaluator_free(&e);
  }
  for (int j = 0; j < n; j++) {
    rep->std[j] = NAN;
    rep->determined[j] = 0;
  }
  if (!bad && N > n) {
    double JtJ[CS_MAX_VARS * CS_MAX_VARS], V[CS_MAX_VARS * CS_MAX_VARS], lam[CS_MAX_VARS];
    double ss = 0;
    for (int i = 0; i < N; i++) ss += r0[i] * r0[i];
    double s2 = ss / (N - n);
    for (int a = 0; a < n; a++)
      for (int b = 0; b < n; b++) {
        double sum = 0;
        for (int i = 0; i < N; i++) sum += J[(size_t)i * n + a] * J[(size_t)i * n + b];
        JtJ[a * n + b] = sum;
      }
    jacobi_eigen(n, JtJ, V, lam);
    double lmax = 0;
    for (int i = 0; i < n; i++) lmax = fmax(lmax, lam[i]);
    /* the covariance from the well-determined directions; a parameter that
     * loads on a direction the data do not see is not determined */
    for (int j = 0; j < n; j++) {
      double var = 0, unseen = 0;
      for (int i = 0; i < n; i++) {
        double w = V[j * n + i] * V[j * n + i];
        if (lam[i] > 1e-10 * lmax && lam[i] > 0) var += w / lam[i];
        else unseen += w;
      }
      double su = sqrt(s2 * var), x = to_x(&st->var[j], ubest[j]);
      double sx = st->var[j].log ? x * log(10.0) * su : su;
      if (unseen > 1e-3) sx = INFINITY;
      rep->std[j] = sx;
      double scale = fabs(x) > 0 ? fabs(x) : st->var[j].hi - st->var[j].lo;
      rep->determined[j] = isfinite(sx) && sx < 0.5 * scale;
    }
  }
  free(J);
  free(r0);
  return CS_OK;
}

/* ---- outputs -------------------------------------------------------------- */

static void write_history_header(FILE *f, const csStudy *st) {
  fprintf(f, "start,phase,eval");
  for (int k = 0; k < st->nvars; k++) fprintf(f, ",%s", st->var[k].param->name);
  fprintf(f, ",objective");
  for (int k = 0; k < st->ncons; k++)
    fprintf(f, ",c_%s%s", cs_metric_info(st->con[k].metric)->name, st->con[k].upper ? "_max" : "_min");
  fprintf(f, ",status,reason\n");
}

/* a study file of the optimum: every parameter that differs from the
 * embedded default, ready for cranesim run */
static csStatus write_optimum(const csStudy *st, const double *x, const char *path, csError *err) {
  csModel *m = malloc(sizeof *m), *def = malloc(sizeof *def);
  csStatus s = m && def ? cs_study_point_model(st, x, m, err) : cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  FILE *f = s == CS_OK ? cs_file_begin(path, err) : NULL;
  if (s == CS_OK && !f) s = CS_ERR_IO;
  if (s == CS_OK) {
    cs_model_default(def);
    fprintf(f, "; the optimum of %s (kind = %s), written by cranesim: every parameter\n"
               "; that differs from the embedded default crane.\n", st->file, st->kind);
    for (int k = 0; k < cs_param_count(); k++) {
      const csParamInfo *p = cs_param_at(k);
      if (p->count > 1 || p->type == CS_PARAM_FILE || strchr(p->name, '.')) continue;
      if (cs_param_get(m, p) != cs_param_get(def, p)) {
        char v[64];
        cs_param_format(m, p, v, sizeof v);
        fprintf(f, "%s = %s\n", p->name, v);
      }
    }
    fprintf(f, "\n[study]\nname = %s_optimum\nkind = sweep\ndescription = the optimum of %s\n",
            st->name, st->name);
    char section[64] = "study";
    for (int k = 0; k < cs_param_count(); k++) {
      const csParamInfo *p = cs_param_at(k);
      const char *dot = strrchr(p->name, '.');
      if (p->count > 1 || p->type == CS_PARAM_FILE || !dot) continue;
      if (cs_param_get(m, p) == cs_param_get(def, p)) continue;
      char sec[64], v[64];
      snprintf(sec, sizeof sec, "%.*s", (int)(dot - p->name), p->name);
      if (strcmp(sec, section) != 0) {
        fprintf(f, "\n[%s]\n", sec);
        snprintf(section, sizeof section, "%s", sec);
      }
      cs_param_format(m, p, v, sizeof v);
      fprintf(f, "%s = %s\n", dot + 1, v);
    }
    for (int j = 0; j < CS_ND; j++)
      if (m->drive[j].ref.ntable > 0)
        fprintf(f, "\n; drive%d follows a table in the original study: copy its table line here\n", j + 2);
    s = cs_file_commit(f, path, err);
  }
  free(m);
  free(def);
  return s;
}

static csStatus write_compare(const csStudy *st, const outcome *a, const outcome *b,
                              const char *dir, csError *err) {
  char p1[600], p2[600];
  snprintf(p1, sizeof p1, "%s/compare.csv", dir);
  snprintf(p2, sizeof p2, "%s/compare.md", dir);
  FILE *f = cs_file_begin(p1, err), *md = f ? cs_file_begin(p2, err) : NULL;
  if (!f || !md) {
    if (f) fclose(f);
    return CS_ERR_IO;
  }
  fprintf(f, "metric,unit,start,optimum,abs_diff,rel_diff\n");
  fprintf(md, "# %s: the start against the optimum\n\n", st->name);
  if (!a->ok) fprintf(md, "The start failed: %s\n\n", a->reason);
  if (!b->ok) fprintf(md, "The optimum failed: %s\n\n", b->reason);
  fprintf(md, "| metric | unit | start | optimum | difference | relative |\n|---|---|---:|---:|---:|---:|\n");
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    double x = a->metric[i], y = b->metric[i];
    int ha = a->ok && isfinite(x), hb = b->ok && isfinite(y);
    fprintf(f, "%s,%s,", in->name, in->unit);
    fprintf(md, "| %s | %s |", in->name, in->unit);
    cs_write_pair_cells(f, md, ha, x, hb, y, 0);
  }
  csStatus s = cs_file_commit(f, p1, err), s2 = cs_file_commit(md, p2, err);
  return s != CS_OK ? s : s2;
}

static csStatus write_fit(const csStudy *st, evaluator *e, const double *xbest, csOptimReport *rep,
                          const char *dir, csError *err) {
  const csFitSpec *fs = &st->fit;
  char p[600];
  /* residuals over time at the optimum */
  outcome o;
  evaluate(e, xbest, &o, NULL);
  snprintf(p, sizeof p, "%s/residuals.csv", dir);
  FILE *f = cs_file_begin(p, err);
  if (!f) return CS_ERR_IO;
  fprintf(f, "%s", fs->t_col >= 0 ? "t" : "v");
  for (int c = 0; c < fs->nch; c++) fprintf(f, ",%s_data,%s_fit,%s_residual", fs->ch_name[c], fs->ch_name[c], fs->ch_name[c]);
  fprintf(f, "\n");
  int k = 0, rows = 0;
  double sq[CS_MAX_CHANNELS] = {0};
  const csTable *D = &fs->data;
  for (int r = 0; o.ok && r < D->nrows; r++) {
    if (!in_window(fs, r)) continue;
    fprintf(f, "%.10g", D->v[r * D->ncols + (fs->t_col >= 0 ? fs->t_col : fs->v_col)]);
    for (int c = 0; c < fs->nch; c++, k++) {
      double d = D->v[r * D->ncols + fs->ch_data[c]];
      fprintf(f, ",%.10g,%.10g,%.10g", d, d + e->raw[k], e->raw[k]);
      sq[c] += e->raw[k] * e->raw[k];
    }
    fprintf(f, "\n");
    rows++;
  }
  csStatus s = cs_file_commit(f, p, err);
  for (int c = 0; c < fs->nch; c++) rep->rms[c] = rows ? sqrt(sq[c] / rows) : NAN;
  /* fit.csv and fit.md */
  snprintf(p, sizeof p, "%s/fit.csv", dir);
  f = s == CS_OK ? cs_file_begin(p, err) : NULL;
  if (!f) return CS_ERR_IO;
  fprintf(f, "parameter,unit,value,std_error,rel_std_error,determined,start,lo,hi,log\n");
  for (int j = 0; j < st->nvars; j++) {
    const csVariable *v = &st->var[j];
    fprintf(f, "%s,%s,%.10g,", v->param->name, v->param->unit, xbest[j]);
    if (isfinite(rep->std[j])) fprintf(f, "%.6g,%.6g,", rep->std[j], xbest[j] != 0 ? rep->std[j] / fabs(xbest[j]) : 0);
    else fprintf(f, ",,");
    fprintf(f, "%s,%.10g,%.10g,%.10g,%d\n", rep->determined[j] ? "yes" : "no", v->start, v->lo, v->hi, v->log);
  }
  s = cs_file_commit(f, p, err);
  snprintf(p, sizeof p, "%s/fit.md", dir);
  FILE *md = s == CS_OK ? cs_file_begin(p, err) : NULL;
  if (!md) return CS_ERR_IO;
  fprintf(md, "# %s: fitted parameters\n\nData: %s (%d rows in the window, channels:", st->name,
          fs->data.file, rows);
  for (int c = 0; c < fs->nch; c++) fprintf(md, " %s", fs->ch_name[c]);
  fprintf(md, "). Standard errors from the Jacobian of the weighted residuals at the optimum, "
              "s^2 (J^T J)^-1 with s^2 = SSR / (N - p).\n\n");
  fprintf(md, "| parameter | unit | fitted | std. error | relative | determined by the data |\n|---|---|---:|---:|---:|---|\n");
  for (int j = 0; j < st->nvars; j++) {
    fprintf(md, "| %s | %s | %.6g | ", st->var[j].param->name, st->var[j].param->unit, xbest[j]);
    if (isfinite(rep->std[j])) fprintf(md, "%.3g | %.2g %% | ", rep->std[j], xbest[j] != 0 ? 100 * rep->std[j] / fabs(xbest[j]) : 0);
    else fprintf(md, "– | – | ");
    fprintf(md, "%s |\n", rep->determined[j] ? "yes" : "**no**: the data cannot determine it");
  }
  fprintf(md, "\n| channel | RMS residual | weight |\n|---|---:|---:|\n");
  for (int c = 0; c < fs->nch; c++) fprintf(md, "| %s | %.4g | %.4g |\n", fs->ch_name[c], rep->rms[c], fs->weight[c]);
  return cs_file_commit(md, p, err);
}

/* ---- across MPI ranks: the starts ---------------------------------------------
 * Every rank builds the same start points; start k runs on rank k mod ranks
 * with the rank's threads, and its outcome (best point, counts, history
 * file) goes to rank 0, which continues alone (history.csv, optimum,
 * uncertainty).  Each start is computed the same way on any rank. */
#ifdef CS_MPI

/* what rank 0 needs of a start run elsewhere */
typedef struct {
  int have_best, evals, failed, result;
  double best_f, best_viol, best_u[CS_MAX_VARS];
} start_outcome;

/* ranks > 0 send their starts, rank 0 receives them into ctx and dir;
 * returns the number of starts whose history could not be stored */
static int mpi_gather_starts(run_ctx *ctx, int K, int n, int stochastic, int rank, int nranks,
                             const char *dir, int *evals, int *failed) {
  int lost = 0;
  for (int k = 0; k < K; k++) {
    int owner = stochastic ? 0 : k % nranks;
    if (owner == 0) continue;
    char hp[700];
    snprintf(hp, sizeof hp, "%s/history_start%03d.csv", dir, k);
    if (rank == owner) {
      start_outcome o = {ctx[k].have_best, ctx[k].evals, ctx[k].failed, ctx[k].result,
                         ctx[k].best_f, ctx[k].best_viol, {0}};
      memcpy(o.best_u, ctx[k].best_u, sizeof(double) * (size_t)n);
      char *text = NULL;
      long len = 0;
      FILE *f = fopen(hp, "rb");
      if (f) {
        fseek(f, 0, SEEK_END);
        len = ftell(f);
        fseek(f, 0, SEEK_SET);
        text = malloc((size_t)len + 1);
        if (!text || fread(text, 1, (size_t)len, f) != (size_t)len) len = 0;
        fclose(f);
        remove(hp);
      }
      MPI_Send(&o, (int)sizeof o, MPI_BYTE, 0, 2 * k, MPI_COMM_WORLD);
      MPI_Send(text ? text : "", (int)len, MPI_BYTE, 0, 2 * k + 1, MPI_COMM_WORLD);
      free(text);
    } else if (rank == 0) {
      start_outcome o;
      MPI_Recv(&o, (int)sizeof o, MPI_BYTE, owner, 2 * k, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      MPI_Status ms;
      int len = 0;
      MPI_Probe(owner, 2 * k + 1, MPI_COMM_WORLD, &ms);
      MPI_Get_count(&ms, MPI_BYTE, &len);
      char *text = malloc((size_t)len + 1);
      MPI_Recv(text ? text : (char[1]){0}, text ? len : 0, MPI_BYTE, owner, 2 * k + 1,
               MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      run_ctx *r = &ctx[k];
      r->start = k;
      r->have_best = o.have_best;
      r->evals = o.evals;
      r->failed = o.failed;
      r->result = o.result;
      r->best_f = o.best_f;
      r->best_viol = o.best_viol;
      memcpy(r->best_u, o.best_u, sizeof(double) * (size_t)n);
      *evals += o.evals;
      *failed += o.failed;
      FILE *f = text && len > 0 ? fopen(hp, "wb") : NULL;
      if (!f || fwrite(text, 1, (size_t)len, f) != (size_t)len) lost++;
      if (f) fclose(f);
      free(text);
    }
  }
  return lost;
}
#endif

/* ---- the run ------------------------------------------------------------------- */

csStatus cs_optim_run(const csStudy *st, const csOptimOptions *opt, csOptimReport *rep,
                      csError *err) {
  memset(rep, 0, sizeof *rep);
  if (opt->out) snprintf(rep->dir, sizeof rep->dir, "%s", opt->out);
  else snprintf(rep->dir, sizeof rep->dir, "results/%s", st->name);
  const char *dir = rep->dir;
  struct stat sb;
  char path[600];
  int rank = cs_mpi_rank(), nranks = cs_mpi_size();
  csStatus s = CS_OK;
  if (rank == 0) { /* rank 0 owns the folder */
    snprintf(path, sizeof path, "%s/history.csv", dir);
    if (!opt->overwrite && stat(path, &sb) == 0)
      s = cs_error_set(err, CS_ERR_EXISTS, "--out", "%s holds an optimisation already: --out DIR writes elsewhere", dir);
    else
      s = cs_mkdir_p(dir, err);
  }
#ifdef CS_MPI
  if (nranks > 1) {
    int go = s == CS_OK;
    MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (!go) return rank == 0 ? s : CS_OK;
    if (rank > 0 && cs_mpi_scratch(rep->dir, sizeof rep->dir) != 0) {
      memset(rep, 0, sizeof *rep);
      s = cs_error_set(err, CS_ERR_IO, "TMPDIR", "rank %d: no scratch folder", rank);
    }
  }
#endif
  if (s != CS_OK) return s;
  int n = st->nvars, K = st->opt.starts;
  const char *aname = nlopt_algorithm_to_string((nlopt_algorithm)st->opt.algorithm);
  /* start points: the given one, then Latin hypercube points of the box */
  double (*u0)[CS_MAX_VARS] = malloc(sizeof *u0 * (size_t)K);
  if (!u0) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  unsigned long long rng = st->seed ? st->seed : 1;
  for (int k = 0; k < n; k++) {
    const csVariable *v = &st->var[k];
    double lo = to_u(v, v->lo), hi = to_u(v, v->hi);
    u0[0][k] = to_u(v, v->start);
    int *perm = malloc(sizeof(int) * (size_t)(K > 1 ? K - 1 : 1));
    for (int i = 0; i < K - 1; i++) perm[i] = i;
    for (int i = K - 2; i > 0; i--) {
      int j = (int)(cs_rng_next(&rng) % (unsigned long long)(i + 1)), t = perm[i];
      perm[i] = perm[j];
      perm[j] = t;
    }
    for (int i = 1; i < K; i++) u0[i][k] = lo + (hi - lo) * (perm[i - 1] + 0.5) / (K - 1);
    free(perm);
  }
#ifdef _OPENMP
  rep->threads = opt->threads > 0 ? opt->threads : omp_get_max_threads();
#else
  rep->threads = 1;
#endif
  /* stochastic NLopt algorithms use NLopt's one global generator: seed it and
   * run their starts one after the other */
  int stochastic = aname && aname[0] == 'G'; /* the global algorithms: run serially */
  nlopt_srand((unsigned long)(st->seed ? st->seed : 1));
  int nthreads = stochastic ? 1 : rep->threads;
  int evals = 0, failed = 0;
  double gbest = INFINITY, t0 = cs_wall_clock();
  run_ctx *ctx = calloc((size_t)K, sizeof *ctx);
  if (!ctx) { free(u0); return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory"); }
  int io_bad = 0;
  /* across MPI ranks: start k runs on rank k mod ranks (a stochastic
   * algorithm's starts all on rank 0: they share NLopt's generator) */
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (int k = 0; k < K; k++) {
    if ((stochastic ? 0 : k % nranks) != rank) continue;
    run_ctx *r = &ctx[k];
    r->start = k;
    r->opt = opt;
    r->t0 = t0;
    r->global_evals = &evals;
    r->global_failed = &failed;
    r->global_best = &gbest;
    char hp[600];
    snprintf(hp, sizeof hp, "%s/history_start%03d.csv", dir, k);
    r->hist = fopen(hp, "w");
    if (!r->hist || !evaluator_init(&r->ev, st, opt->cancel)) {
      io_bad = 1;
      continue;
    }
    write_history_header(r->hist, st);
    double u[CS_MAX_VARS], fval;
    memcpy(u, u0[k], sizeof u);
    r->phase = 1;
    r->result = phase(r, st->opt.algorithm, u, &fval);
    if (st->opt.local >= 0 && r->have_best) { /* the local polish */
      memcpy(u, r->best_u, sizeof u);
      r->phase = 2;
      r->cached = 0;
      r->result = phase(r, st->opt.local, u, &fval);
    }
    fclose(r->hist);
    r->hist = NULL;
  }
#ifdef CS_MPI
  if (nranks > 1) {
    int lost = mpi_gather_starts(ctx, K, n, stochastic, rank, nranks, rep->dir, &evals, &failed);
    if (rank > 0) { /* done: rank 0 reports */
      for (int k = 0; k < K; k++) evaluator_free(&ctx[k].ev);
      rmdir(rep->dir);
      free(ctx);
      free(u0);
      memset(rep, 0, sizeof *rep);
      return CS_OK;
    }
    if (lost) io_bad = 1;
  }
#endif
  /* the best start: feasible, then smallest objective, then lowest index */
  int best = -1;
  for (int k = 0; k < K; k++) {
    const run_ctx *r = &ctx[k];
    if (!r->have_best) continue;
    if (best < 0) { best = k; continue; }
    const run_ctx *b = &ctx[best];
    int rf = r->best_viol <= 1e-6, bf = b->best_viol <= 1e-6;
    if ((rf && !bf) || (rf == bf && (rf ? r->best_f < b->best_f : r->best_viol < b->best_viol))) best = k;
  }
  /* history.csv: the starts in order */
  snprintf(path, sizeof path, "%s/history.csv", dir);
  FILE *h = cs_file_begin(path, err);
  if (h) {
    write_history_header(h, st);
    for (int k = 0; k < K; k++) {
      char hp[600], line[4096];
      snprintf(hp, sizeof hp, "%s/history_start%03d.csv", dir, k);
      FILE *in = fopen(hp, "r");
      if (!in) continue;
      if (fgets(line, sizeof line, in))
        while (fgets(line, sizeof line, in)) fputs(line, h);
      fclose(in);
      remove(hp);
    }
    s = cs_file_commit(h, path, err);
  } else {
    s = CS_ERR_IO;
  }
  rep->evals = evals;
  rep->failed = failed;
  rep->best_start = best;
  rep->nlopt_result = best >= 0 ? ctx[best].result : 0;
  for (int k = 0; k < n; k++) rep->x_start[k] = st->var[k].start;
  if (s == CS_OK && best < 0) s = cs_error_set(err, CS_ERR_INVALID, "", "every evaluation failed: see history.csv");
  if (s == CS_OK && io_bad) s = cs_error_set(err, CS_ERR_IO, "", "a start could not write its history");
  if (s == CS_OK) {
    for (int k = 0; k < n; k++) rep->x_best[k] = to_x(&st->var[k], ctx[best].best_u[k]);
    rep->f_best = ctx[best].best_f;
    rep->feasible = ctx[best].best_viol <= 1e-6;
    /* the start and the optimum once more, with their time series */
    evaluator e;
    outcome a, b;
    if (!evaluator_init(&e, st, opt->cancel)) s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    if (s == CS_OK) {
      char pa[600], pb[600];
      snprintf(pa, sizeof pa, "%s/start_timeseries.csv", dir);
      snprintf(pb, sizeof pb, "%s/best_timeseries.csv", dir);
      int rig = st->kindc == CS_KIND_FIT && st->fit.target != CS_FIT_CRANE;
      evaluate(&e, rep->x_start, &a, NULL);
      rep->f_start = a.f;
      if (!rig) {
        /* the metrics and time series of a plain simulation of both */
        csStudy plain = *st;
        plain.kindc = CS_KIND_TUNE;
        plain.nterms = plain.ncons = 0;
        evaluator e2 = e;
        e2.st = &plain;
        evaluate(&e2, rep->x_start, &a, pa);
        evaluate(&e2, rep->x_best, &b, pb);
        a.f = rep->f_start;
        b.f = rep->f_best;
        s = write_compare(st, &a, &b, dir, err);
      }
      snprintf(path, sizeof path, "%s/best.csv", dir);
      FILE *f = s == CS_OK ? cs_file_begin(path, err) : NULL;
      if (f) {
        fprintf(f, "parameter,unit,start,optimum,lo,hi\n");
        for (int k = 0; k < n; k++)
          fprintf(f, "%s,%s,%.10g,%.10g,%.10g,%.10g\n", st->var[k].param->name, st->var[k].param->unit,
                  rep->x_start[k], rep->x_best[k], st->var[k].lo, st->var[k].hi);
        fprintf(f, "objective,-,%.10g,%.10g,,\n", rep->f_start, rep->f_best);
        s = cs_file_commit(f, path, err);
      } else if (s == CS_OK) {
        s = CS_ERR_IO;
      }
      snprintf(path, sizeof path, "%s/optimum.ini", dir);
      if (s == CS_OK) s = write_optimum(st, rep->x_best, path, err);
      if (s == CS_OK && st->kindc == CS_KIND_FIT) {
        s = uncertainty(st, ctx[best].best_u, rep->threads, opt->cancel, rep, err);
        if (s == CS_OK) s = write_fit(st, &e, rep->x_best, rep, dir, err);
      }
    }
    evaluator_free(&e);
  }
  for (int k = 0; k < K; k++) evaluator_free(&ctx[k].ev);
  free(ctx);
  free(u0);
  rep->wall = cs_wall_clock() - t0;
  /* manifest */
  char v[8][128];
  snprintf(v[0], sizeof v[0], "%.120s", st->file);
  snprintf(v[1], sizeof v[1], "%s", st->kind);
  snprintf(v[2], sizeof v[2], "%s%s%s", aname ? aname : "?",
           st->opt.local >= 0 ? " + " : "", st->opt.local >= 0 ? nlopt_algorithm_to_string((nlopt_algorithm)st->opt.local) : "");
  snprintf(v[3], sizeof v[3], "%d", rep->evals);
  snprintf(v[4], sizeof v[4], "%d", rep->failed);
  snprintf(v[5], sizeof v[5], "%d", rep->threads);
  snprintf(v[6], sizeof v[6], "%.3f", rep->wall);
  snprintf(v[7], sizeof v[7], "%s", s == CS_OK ? (rep->feasible ? "complete" : "complete, infeasible") : "failed");
  static const char *const keys[8] = {"study", "kind", "algorithm", "evaluations", "failed_evaluations",
                                      "threads", "wall_time_s", "state"};
  const char *vals[8] = {v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]};
  csError merr;
  cs_write_manifest(dir, 8, keys, vals, &merr);
  if (s == CS_OK && opt->cancel && *opt->cancel) s = cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted");
  return s;
}
