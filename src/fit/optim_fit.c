/* optim_fit.c - a fit's search and its conclusion: least squares logged
 * like any search; after the starts the noise of the channels estimated
 * from the data is re-estimated from the residuals (and the search repeated
 * from the optimum while it moves), then the residuals of every record, the
 * uncertainty, and the files. */
#include "optim_impl.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "cs_mpi.h"

/* a re-estimated noise that differs by more than this factor triggers a
 * search again, at most REWEIGHTS times */
#define NOISE_FACTOR 1.3
#define REWEIGHTS 2

/* ---- least squares, logged ------------------------------------------------------ */

typedef struct {
  csLogger *lg;
} lsq_log;

static void log_point(void *ctx, int phase, const double *x, double f, int ok, const char *reason) {
  csLogger *lg = ((lsq_log *)ctx)->lg;
  const csStudy *st = lg->st;
  double u[CS_MAX_VARS];
  for (int j = 0; j < st->nvars; j++) u[j] = cs_var_u(&st->var[j], x[j]);
  csOutcome o;
  memset(&o, 0, sizeof o);
  o.f = f;
  o.ok = ok;
  snprintf(o.reason, sizeof o.reason, "%s", reason);
  for (char *p = o.reason; *p; p++)
    if (*p == '"' || *p == '\n') *p = '\'';
  int keep = lg->phase;
  lg->phase = phase;
  if (phase == CS_PHASE_JACOBIAN || phase == CS_PHASE_HORIZON) { /* logged, never a candidate for the best */
    csStartOutcome save = *lg->out;
    cs_log_eval(lg, u, x, &o);
    save.evals = lg->out->evals, save.failed = lg->out->failed;
    *lg->out = save;
  } else {
    cs_log_eval(lg, u, x, &o);
  }
  lg->phase = keep;
}

static double objective_at(const csStudy *st, csFitWork *w, const double *u);

/* ---- horizons: the first part of every record ------------------------------------- */

/* the study st with every timed record cut to the first frac of its window
 * (at least one sample kept) and a crane record simulated
 * only that far: its objective is that of the first part of the records */
typedef struct {
  csStudy st;
  csRecord rec[CS_MAX_RECORDS];
  csModel model[CS_MAX_RECORDS];
} horizon_study;

static void horizon_cut(horizon_study *h, const csStudy *st, double frac) {
  h->st = *st;
  h->st.record = h->rec;
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *full = &st->record[r];
    csRecord *rec = &h->rec[r];
    *rec = *full;
    if (full->kind == CS_REC_RIG_STEADY) continue; /* no clock: the whole table */
    double cut = full->t[0] + frac * (full->t[full->nrows - 1] - full->t[0]);
    rec->nrows = rec->nres = 0;
    for (int c = 0; c < rec->nch; c++) rec->ch[c].missing = 0;
    do { /* the rows to the cut, and on while no sample is kept */
      for (int c = 0; c < rec->nch; c++) {
        int gone = isnan(cs_record_value(rec, c, rec->nrows));
        rec->ch[c].missing += gone;
        rec->nres += !gone;
      }
      rec->nrows++;
    } while (rec->nrows < full->nrows && (full->t[rec->nrows] <= cut || rec->nres == 0));
    if (full->kind != CS_REC_CRANE) continue; /* a rig run ends at its last output (rig_sim.c) */
    cs_model_copy(&h->model[r], full->model);
    double end = full->t[rec->nrows - 1] + full->model->output_dt;
    h->model[r].duration = rec->duration = fmin(full->duration, end);
    rec->model = &h->model[r];
  }
}

/* ---- least squares, in stages ----------------------------------------------------- */

/* the searches of one stage from u on study st (robust first when asked) */
static int lsq_stage(const csStudy *st, csLsq *l, int robust, double *u, double *f) {
  char why[200];
  l->st = st;
  if (robust) { /* soft-L1 residuals: a record far off (a stick-slip record
                 * whose slips come at other times, say) then weighs like |rho|,
                 * not rho^2, and does not drown the others */
    l->robust = 1;
    cs_lsq_search(l, u, f, why, sizeof why);
    l->robust = 0;
  }
  return cs_lsq_search(l, u, f, why, sizeof why);
}

int cs_fit_lsq(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works, int threads, csLogger *lg,
               double *u, double *f) {
  lsq_log ctx = {lg};
  double u_given[CS_MAX_VARS];
  memcpy(u_given, u, sizeof(double) * (size_t)st->nvars);
  csLsq l = {st, works, threads, st->opt.maxeval, st->opt.xtol_rel, st->opt.ftol_rel, lg->phase, 0,
             log_point, &ctx, opt->cancel, 0, 0};
  int nfit = 0;
  for (int r = 0; r < st->nrecords; r++) nfit += st->record[r].role == CS_ROLE_FIT;
  int start = lg->phase == CS_PHASE_SEARCH, robust = nfit > 1 && start;
  /* a start's horizons: the fit over the first part of the records, where
   * the model has had less time to drift from the data, then longer */
  horizon_study *h = start && st->opt.nhorizons > 0 ? malloc(sizeof *h) : NULL;
  for (int k = 0; h && k < st->opt.nhorizons && !(opt->cancel && *opt->cancel); k++, robust = 0) {
    horizon_cut(h, st, st->opt.horizon[k]);
    for (int t = 0; t < threads; t++) cs_fit_work_bind(works[t], &h->st);
    l.phase = CS_PHASE_HORIZON;
    l.maxeval = cs_lsq_stage_maxeval(st, 0, lg->start);
    lsq_stage(&h->st, &l, robust, u, f);
  }
  l.maxeval = cs_lsq_stage_maxeval(st, 1, lg->start);
  for (int t = 0; h && t < threads; t++) cs_fit_work_bind(works[t], st);
  /* the whole records from the better of the horizons' end and the given
   * start: a short span can lead where the whole records follow worse */
  if (h && !(opt->cancel && *opt->cancel)) {
    double fh = objective_at(st, works[0], u), fg = objective_at(st, works[0], u_given);
    if (fg < fh) memcpy(u, u_given, sizeof(double) * (size_t)st->nvars);
  }
  free(h);
  l.phase = lg->phase;
  /* the first start of starts = auto is polished before more are drawn
   * (optim.c's lsq_starts) */
  l.polish_next = start && lg->start == 0 && st->opt.starts_auto && st->opt.starts > 1;
  /* the end point is the best point of the search (LM never accepts a worse
   * one); when the horizons ended where the whole records do not simulate,
   * the whole records are searched from the given start instead */
  int status = lsq_stage(st, &l, robust, u, f);
  if (status == GSL_EDOM && st->opt.nhorizons > 0 && start) {
    memcpy(u, u_given, sizeof(double) * (size_t)st->nvars);
    status = lsq_stage(st, &l, nfit > 1, u, f);
  }
  return status;
}

/* ---- the integrator's tolerance against the difference step --------------------- */

/* the difference step of the search (lsq.c's LSQ_STEP) */
#define TOL_STEP 1e-4
/* a Jacobian whose columns move by more than this against a 100 times
 * tighter tolerance measures the integrator, not the parameters */
#define TOL_NOISE 0.1
#define TOL_TIGHTEN 100.0
#define TOL_CHECKED 1e-9

struct csTolStudy {
  csStudy st;
  csRecord rec[CS_MAX_RECORDS];
  csModel model[CS_MAX_RECORDS];
};

/* st with every record's adaptive tolerances (sim.rtol, sim.atol, rig.rtol,
 * rig.atol) times f */
static void tol_scaled(csTolStudy *h, const csStudy *st, double f) {
  h->st = *st;
  h->st.record = h->rec;
  for (int r = 0; r < st->nrecords; r++) {
    h->rec[r] = st->record[r];
    cs_model_copy(&h->model[r], st->record[r].model);
    h->model[r].rtol *= f, h->model[r].atol *= f;
    h->model[r].rig.rtol *= f, h->model[r].rig.atol *= f;
    h->rec[r].model = &h->model[r];
  }
}

/* the forward-difference points at x0 with each variable's step h (in u;
 * backward at the upper end) into x (n + 1 rows: x0 first) */
static void diff_points(const csStudy *st, const double *x0, const double *h, double (*x)[CS_MAX_VARS]) {
  for (int p = 0; p <= st->nvars; p++)
    for (int j = 0; j < st->nvars; j++) {
      const csVariable *v = &st->var[j];
      double u = cs_var_u(v, x0[j]), d = u + h[j] > cs_var_u(v, v->hi) ? -h[j] : h[j];
      x[p][j] = cs_var_x(v, p == j + 1 ? u + d : u);
    }
}

/* the largest relative change of a forward-difference column at x0 between
 * the tolerances of a and of b (inf when a point fails), each column with
 * the step the search takes (TOL_STEP of the range, or smaller where that
 * moves the residuals by more than CS_FIT_DIFF_MAX noise units) */
static double column_change(const csStudy *a, const csStudy *b, csFitWork *const *works, int threads,
                            const double *x0) {
  int n = a->nvars, N = cs_fit_size(a), P = n + 1;
  double (*x)[CS_MAX_VARS] = malloc(sizeof *x * (size_t)P), h[CS_MAX_VARS];
  double *R[2] = {malloc(sizeof(double) * (size_t)N * P), malloc(sizeof(double) * (size_t)N * P)};
  int *ok = malloc(sizeof(int) * (size_t)P * 2), good = x && R[0] && R[1] && ok;
  for (int j = 0; j < n; j++) h[j] = TOL_STEP * (cs_var_u(&a->var[j], a->var[j].hi) - cs_var_u(&a->var[j], a->var[j].lo));
  for (int k = 0; good && k < 2; k++) {
    const csStudy *s = k ? b : a;
    for (int t = 0; t < threads; t++) cs_fit_work_bind(works[t], s);
    for (int pass = 0; good && pass < (k ? 1 : 2); pass++) {
      diff_points(a, x0, h, x);
      cs_fit_batch(works, threads, P, (const double (*)[CS_MAX_VARS])x, R[k], ok + k * P, NULL);
      for (int p = 0; p < P; p++) good = good && ok[k * P + p];
      int shrunk = 0; /* the search's own steps (lsq.c) */
      for (int j = 0; good && k == 0 && pass == 0 && j < n; j++) {
        double moved = cs_fit_change(a, R[0] + (size_t)(j + 1) * N, R[0]);
        if (moved > CS_FIT_DIFF_MAX) h[j] *= CS_FIT_DIFF_TARGET / moved, shrunk = 1;
      }
      if (!shrunk) break;
    }
  }
  for (int t = 0; t < threads; t++) cs_fit_work_bind(works[t], a);
  double worst = good ? 0 : INFINITY;
  for (int j = 0; good && j < n; j++) {
    double d = 0, s = 0;
    for (int i = 0; i < N; i++) {
      double ca = R[0][(size_t)(j + 1) * N + i] - R[0][i], cb = R[1][(size_t)(j + 1) * N + i] - R[1][i];
      d += (ca - cb) * (ca - cb), s += cb * cb;
    }
    if (s > 0) worst = fmax(worst, sqrt(d / s));
  }
  free(x), free(R[0]), free(R[1]), free(ok);
  return worst;
}

/* whether a record's tolerance is the study's own (not the default) */
static int pinned(const csStudy *st, int crane) {
  csModel d;
  cs_model_default(&d);
  for (int r = 0; r < st->nrecords; r++) {
    const csModel *m = st->record[r].model;
    if (crane && st->record[r].kind == CS_REC_CRANE && m->rtol != d.rtol) return 1;
    if (!crane && st->record[r].kind != CS_REC_CRANE && m->rig.rtol != d.rig.rtol) return 1;
  }
  return 0;
}

/* the rig tolerance record r's data ask for: TOL_PER_NOISE of its finest
 * channel's noise over that channel's range (x measured to 1e-7 m over
 * 0.4 m asks for 2.5e-12: the Gauss-Newton steps there are standard errors
 * of 1e-7 of F_c, and the integrator's error must stay well below them);
 * inf when the record does not integrate the rig */
#define TOL_PER_NOISE 1e-5
static double rig_tolerance_needed(const csRecord *rec) {
  double need = INFINITY;
  if (rec->role != CS_ROLE_FIT || rec->kind == CS_REC_CRANE || rec->kind == CS_REC_RIG_STEADY ||
      rec->model->rig.integrator == CS_RIG_RK4)
    return need;
  for (int c = 0; c < rec->nch; c++) {
    double lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < rec->nrows; i++) {
      double y = cs_record_value(rec, c, i);
      if (isfinite(y)) lo = fmin(lo, y), hi = fmax(hi, y);
    }
    double e = rec->ch[c].noise > 0 ? rec->ch[c].noise : cs_record_noise_estimate(rec, c);
    if (e > 0 && isfinite(e) && hi > lo) need = fmin(need, TOL_PER_NOISE * e / (hi - lo));
  }
  return need;
}

/* a rig study whose records' data ask for finer tolerances than they have
 * (rig_tolerance_needed): the copy with each such record at the power of
 * ten below what it asks (not below TOL_FLOOR; the works bound to it), or
 * NULL with a note when the study sets its own; NULL and no note when the
 * records' tolerances will do */
#define TOL_FLOOR 1e-14
static csTolStudy *noise_tolerance(const csStudy *st, csFitWork *const *works, int threads, char *note, size_t nnote) {
  double tol[CS_MAX_RECORDS], now = NAN, to = NAN, need_min = INFINITY;
  int any = 0;
  for (int r = 0; r < st->nrecords; r++) {
    double need = rig_tolerance_needed(&st->record[r]), cur = st->record[r].model->rig.rtol;
    tol[r] = cur;
    if (!(need < cur)) continue;
    double t = fmax(pow(10.0, floor(log10(need))), TOL_FLOOR);
    if (!(t < cur)) continue;
    tol[r] = t, any = 1;
    if (!(need >= need_min)) need_min = need, now = cur, to = t;
  }
  if (!any) return NULL;
  if (pinned(st, 0)) { /* said (the columns' check may say more in its place) */
    snprintf(note, nnote, "rig.rtol = %g, set by the study, is coarse for these data: their finest channel's noise "
                          "over its range asks for %.2g (%g of it), or the search's steps measure the integrator; it "
                          "goes on at %g", now, need_min, TOL_PER_NOISE, now);
    return NULL;
  }
  csTolStudy *h = malloc(sizeof *h);
  if (!h) return NULL;
  tol_scaled(h, st, 1.0);
  for (int r = 0; r < st->nrecords; r++) {
    double f = tol[r] / st->record[r].model->rig.rtol;
    h->model[r].rig.rtol *= f, h->model[r].rig.atol *= f;
  }
  snprintf(note, nnote, "rig.rtol %g -> %g%s: the finest channel's noise over its range asks for %.2g (%g of it), or "
                        "the search's steps measure the integrator", now, to,
           st->nrecords > 1 ? " where the records ask for it" : "", need_min, TOL_PER_NOISE);
  for (int t = 0; t < threads; t++) cs_fit_work_bind(works[t], &h->st);
  return h;
}

csTolStudy *cs_fit_tolerance(const csStudy *st, csFitWork *const *works, int threads, const double *x0, char *note,
                             size_t nnote) {
  note[0] = '\0';
  int crane = 0, rig = 0;
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    if (rec->role != CS_ROLE_FIT) continue;
    /* tolerances at or below TOL_CHECKED are left alone: a check there costs
     * more than the fit (the rig's default, 1e-10, is one) */
    if (rec->kind == CS_REC_CRANE) crane |= rec->model->integrator != CS_INTEG_RK4 && rec->model->rtol > TOL_CHECKED;
    else
      rig |= rec->kind != CS_REC_RIG_STEADY && rec->model->rig.integrator != CS_RIG_RK4 &&
             rec->model->rig.rtol > TOL_CHECKED;
  }
  /* the tolerance the noise asks for (a pinned one it finds coarse: a note,
   * which the columns' check below replaces when it finds more) */
  csTolStudy *n = crane ? NULL : noise_tolerance(st, works, threads, note, nnote);
  if (n) return n;
  if (!crane && !rig) return NULL; /* fixed steps, or closed forms: nothing to choose */
  csTolStudy *h = malloc(sizeof *h), *tight = malloc(sizeof *tight);
  if (!h || !tight) {
    free(h), free(tight);
    return NULL;
  }
  const char *key = crane ? "sim.rtol" : "rig.rtol";
  double tol0 = crane ? st->record[0].model->rtol : st->record[0].model->rig.rtol;
  for (int r = 0; r < st->nrecords; r++)
    if ((st->record[r].kind == CS_REC_CRANE) == (crane != 0)) {
      tol0 = crane ? st->record[r].model->rtol : st->record[r].model->rig.rtol;
      break;
    }
  int fixed = pinned(st, crane != 0);
  double f = 1.0, change = 0;
  tol_scaled(h, st, 1.0);
  for (int k = 0; k < 3; k++) {
    tol_scaled(tight, st, f / TOL_TIGHTEN);
    change = column_change(&h->st, &tight->st, works, threads, x0);
    if (change <= TOL_NOISE || fixed) break;
    f /= TOL_TIGHTEN; /* tighten, and check the tighter one in turn */
    tol_scaled(h, st, f);
  }
  free(tight);
  for (int t = 0; t < threads; t++) cs_fit_work_bind(works[t], st); /* the study's own, unless tightened below */
  if (fixed && change > TOL_NOISE) {
    snprintf(note, nnote, "%s = %g, set by the study, is too coarse for a least-squares fit: the finite differences of "
                          "its simulations change by %.0f %% at a %g times tighter tolerance, so the Jacobian measures "
                          "the integrator, not the parameters; the fit needs %s <= %g (or leave it out and the fit "
                          "chooses it); it goes on at %g", key, tol0, 100 * fmin(change, 99.99), TOL_TIGHTEN, key,
             tol0 / TOL_TIGHTEN, tol0);
    free(h);
    return NULL;
  }
  if (f == 1.0) {
    free(h);
    return NULL;
  }
  snprintf(note, nnote, "%s %g -> %g: the finite differences of the simulations at %g measured the integrator (their "
                        "columns changed by more than %.0f %% at a tighter tolerance)%s", key, tol0, tol0 * f, tol0,
           100 * TOL_NOISE, change > TOL_NOISE ? "; still not settled at the tightest tried" : "");
  for (int t = 0; t < threads; t++) cs_fit_work_bind(works[t], &h->st);
  return h;
}

int cs_fit_tolerance_pinned(const csStudy *st) { return pinned(st, 1) || pinned(st, 0); }

/* the tolerances of a fit that ended flat (no decrease along a Gauss-Newton
 * step of more than UNC_CONVERGED standard errors: the simulations' error,
 * not the data, stops it) tightened TOL_TIGHTEN-fold for the polish, or as
 * far as TOL_FLOOR; the copy of st with them (the works bound to it; free()
 * it after the fit), or NULL when a record is at TOL_FLOOR already */
static csTolStudy *tighten_flat(const csStudy *st, csFitWork *const *works, int threads, csOptimReport *rep) {
  double f = 1.0 / TOL_TIGHTEN;
  for (int r = 0; r < st->nrecords; r++) {
    const csModel *m = st->record[r].model;
    if (st->record[r].role != CS_ROLE_FIT) continue;
    double tol = st->record[r].kind == CS_REC_CRANE ? m->rtol : m->rig.rtol;
    f = fmax(f, TOL_FLOOR / tol);
  }
  if (!(f < 0.99)) return NULL;
  csTolStudy *h = malloc(sizeof *h);
  if (!h) return NULL;
  tol_scaled(h, st, f);
  for (int t = 0; t < threads; t++) cs_fit_work_bind(works[t], &h->st);
  size_t len = strlen(rep->tol_note);
  snprintf(rep->tol_note + len, sizeof rep->tol_note - len,
           "%sthe final Gauss-Newton step did not lower the objective (the simulations' error), so the standard errors "
           "and the last steps are at %.3g times tighter tolerances", len ? "; " : "", 1.0 / f);
  return h;
}

/* tighten_flat's copy freed, the works bound to st again first */
static void release_tighter(csTolStudy *t, const csStudy *st, csFitWork *const *works, int threads) {
  if (!t) return;
  for (int k = 0; k < threads; k++) cs_fit_work_bind(works[k], st);
  free(t);
}

/* ---- the noise from the residuals ------------------------------------------------- */

/* channels whose noise came from the data get the noise their residuals
 * show (their RMS), when it is within a factor 2 of the data's estimate: a
 * larger misfit is the model's or the search's, not noise, and is left to
 * show in s^2; 1 when a noise changed by more than NOISE_FACTOR */
static int reestimate(const csStudy *st, const csFitReport *fr, csFitNoise *noise, int source[][CS_MAX_CHANNELS]) {
  int changed = 0;
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    if (rec->role != CS_ROLE_FIT || !fr->ok[r]) continue;
    for (int c = 0; c < rec->nch; c++) {
      if (source[r][c] != CS_NOISE_DATA && source[r][c] != CS_NOISE_RESIDUALS) continue;
      double rms = fr->rms[r][c], sigma = noise->sigma[r][c], data = rec->ch[c].noise;
      if (!(rms > 0) || !isfinite(rms) || !(sigma > 0) || rms > 2 * data || rms < 0.5 * data) continue;
      double ratio = rms / sigma;
      if (ratio > NOISE_FACTOR || ratio < 1 / NOISE_FACTOR) changed = 1;
      noise->sigma[r][c] = rms;
      source[r][c] = CS_NOISE_RESIDUALS;
    }
  }
  return changed;
}

/* the search again from the optimum with the new noise: a part of its own
 * in the history (rank 0) */
static void search_again(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works, int threads,
                         const csFitNoise *noise, csTally *all, csOptimReport *rep, int part) {
  double u[CS_MAX_VARS], f;
  for (int j = 0; j < st->nvars; j++) u[j] = cs_var_u(&st->var[j], rep->x_best[j]);
  csStartOutcome out;
  memset(&out, 0, sizeof out);
  csOut *hist = cs_mpi_rank() == 0 ? cs_history_part_open(st, rep->dir, part, all) : NULL;
  csLogger lg = {st, opt, hist, part, CS_PHASE_AGAIN, &out, all, 1, 0};
  if (st->opt.lsq) cs_fit_lsq(st, opt, works, threads, &lg, u, &f);
  else cs_nlopt_search(&lg, u, CS_PHASE_AGAIN, noise);
  cs_history_part_close(hist, all);
  if (out.have_best) {
    for (int j = 0; j < st->nvars; j++) rep->x_best[j] = cs_var_x(&st->var[j], out.best_u[j]);
    rep->f_best = out.best_f;
  }
}

/* the objective at u, or +inf when a record fails there */
static double objective_at(const csStudy *st, csFitWork *w, const double *u) {
  double x[CS_MAX_VARS];
  for (int j = 0; j < st->nvars; j++) x[j] = cs_var_x(&st->var[j], u[j]);
  int N = cs_fit_size(st);
  double *R = malloc(sizeof(double) * (size_t)N), f = INFINITY;
  csError e;
  if (R && cs_fit_vector(w, x, R, &e) == CS_OK) {
    f = 0;
    for (int i = 0; i < N; i++) f += R[i] * R[i];
  }
  free(R);
  return f;
}

/* a curved step: a narrow valley that bends (a spring pull's slips pin one
 * combination of F_s, sigma1 and v_s to 1e-11 of its value, and that
 * combination turns along the valley) rises across a straight
 * Gauss-Newton step long before the step's end, and the search crawls
 * along it in steps of a thousandth of its length.  The step's end (or a
 * half, a quarter of it) is a predictor; a short search from there
 * (CURVED_STEPS steps of n + 1 evaluations) is the corrector: it falls back
 * into the valley across its steep walls and keeps its place along it.  On
 * set (b)'s truth 2, from where the crawl had stopped 12 standard errors
 * short (sigma1 732.6 against 722.2), two such steps ended 0.3 of one
 * away.  The corrector's evaluations go to the history (phase polish);
 * 1 when it found a point below f0 (into u, *f) */
#define CURVED_STEPS 10
#define CURVED_TRIES 3
typedef struct {
  csOut *hist;        /* the polish's part of the history (rank 0), opened at the first curved step */
  csStartOutcome out;
  csLogger lg;
  lsq_log ctx;
  int part;
} curved_log;

static int curved_step(const csStudy *st, csFitWork *const *works, int threads, const csOptimOptions *opt,
                       curved_log *cl, csTally *all, csOptimReport *rep, int *parts, const double *ubest,
                       const double *gn, double f0, double *u, double *f) {
  if (!st->opt.lsq) return 0;
  if (!cl->lg.st) { /* the history part, once */
    memset(&cl->out, 0, sizeof cl->out);
    cl->part = (*parts)++;
    cl->hist = cs_mpi_rank() == 0 ? cs_history_part_open(st, rep->dir, cl->part, all) : NULL;
    cl->lg = (csLogger){st, opt, cl->hist, cl->part, CS_PHASE_POLISH, &cl->out, all, 1, 0};
    cl->ctx.lg = &cl->lg;
  }
  cl->lg.st = st; /* (a tighter copy of the study in the second polish) */
  double a = 1;
  for (int k = 0; k < CURVED_TRIES && !(opt->cancel && *opt->cancel); k++, a *= 0.5) {
    for (int j = 0; j < st->nvars; j++) {
      const csVariable *v = &st->var[j];
      u[j] = fmin(fmax(ubest[j] + a * gn[j], cs_var_u(v, v->lo)), cs_var_u(v, v->hi));
    }
    csLsq l = {st, works, threads, CURVED_STEPS * (st->nvars + 1), st->opt.xtol_rel, st->opt.ftol_rel,
               CS_PHASE_POLISH, 0, log_point, &cl->ctx, opt->cancel, 0, 0};
    char why[200];
    double fs;
    cs_lsq_search(&l, u, &fs, why, sizeof why);
    *f = objective_at(st, works[0], u);
    if (*f < f0) return 1;
  }
  return 0;
}

/* the uncertainty at ubest; while it finds a Gauss-Newton step left (on
 * the central-difference Jacobian, more accurate than the search's), take
 * it when it lowers the objective (halved up to three times), else a
 * curved step (curved_step), at most POLISH times: the verdict "converged"
 * is then that of the final point.  48: a spring pull's search ends in
 * the curved valley of the slips' timing, and each step along it gains
 * little (measured on the suite's set b: truth 17 at the noise with a
 * step of 2.6 SE left after 8, converged within 24; truth 14, starts = 1,
 * at objective 0.81 with F_s 18 SE off after 24, converged after 48, F_s
 * within 0.8 SE); a fit that converges sooner stops sooner */
#define POLISH 48
static csStatus polish(const csStudy *st, csFitWork *const *works, int threads, const csOptimOptions *opt,
                       curved_log *cl, csTally *all, csOptimReport *rep, int *parts, double *ubest, csError *err) {
  csFitReport *fr = &rep->fit;
  csStatus s = cs_uncertainty(st, works, threads, ubest, rep, err);
  double f0 = objective_at(st, works[0], ubest);
  for (int it = 0; it < POLISH && s == CS_OK && !fr->converged && !(opt->cancel && *opt->cancel); it++) {
    double u[CS_MAX_VARS], f = INFINITY, a = 1;
    for (int h = 0; h < 4 && !(f < f0); h++, a *= 0.5)
      for (int j = 0; j < st->nvars; j++) {
        const csVariable *v = &st->var[j];
        u[j] = fmin(fmax(ubest[j] + a * fr->gn[j], cs_var_u(v, v->lo)), cs_var_u(v, v->hi));
        if (j == st->nvars - 1) f = objective_at(st, works[0], u);
      }
    /* (a curved step only where a straight one would lower the objective
     * by more than about a unit of the noise: lsq.c's walk) */
    if (!(f < f0) && !(fr->step > CS_FIT_FLAT_STEP &&
                       curved_step(st, works, threads, opt, cl, all, rep, parts, ubest, fr->gn, f0, u, &f))) {
      fr->flat = 1; /* no better point along the step, nor past its bend: the verdict stands */
      break;
    }
    memcpy(ubest, u, sizeof u);
    f0 = f;
    for (int j = 0; j < st->nvars; j++) rep->x_best[j] = cs_var_x(&st->var[j], ubest[j]);
    rep->f_best = f;
    s = cs_uncertainty(st, works, threads, ubest, rep, err);
  }
  return s;
}

int cs_fit_polish_start(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works, int threads,
                        csLogger *lg, csTally *all, double *u, double *f) {
  csOptimReport *rep = calloc(1, sizeof *rep); /* scratch: the conclusion works out its own */
  if (!rep) return 0;
  for (int j = 0; j < st->nvars; j++) rep->x_best[j] = cs_var_x(&st->var[j], u[j]);
  rep->f_best = *f;
  curved_log cl;
  memset(&cl, 0, sizeof cl);
  cl.hist = lg->hist, cl.part = lg->start;
  cl.lg = *lg, cl.lg.phase = CS_PHASE_POLISH, cl.lg.out = &cl.out; /* the start's history part, not a new one */
  cl.ctx.lg = &cl.lg;
  double ub[CS_MAX_VARS];
  memcpy(ub, u, sizeof(double) * (size_t)st->nvars);
  int parts = 0;
  csError err;
  polish(st, works, threads, opt, &cl, all, rep, &parts, ub, &err);
  /* its evaluations are the start's (they were left out of the count:
   * set (b) truth 6 said 380 evaluations, its history 1095 rows) */
  lg->out->evals += cl.out.evals, lg->out->failed += cl.out.failed;
  int moved = rep->f_best < *f;
  if (moved) memcpy(u, ub, sizeof(double) * (size_t)st->nvars), *f = rep->f_best;
  free(rep);
  return moved;
}

/* ---- the verdict ------------------------------------------------------------------ */

/* objectives closer than this (relative) are the same: a search that ends
 * where it started has its start's objective only to the simulations'
 * own accuracy (the point round-trips through the search's coordinates,
 * and an adaptive integrator's steps move with the last bits: set (a)
 * truth 14's chirp, whose start from the data is its optimum, came back
 * 1.3e-8 above it, and was called failed at 1e-8) */
#define SAME_OBJECTIVE 1e-6
/* and points closer than this (relative, in every variable) are one */
#define SAME_POINT 1e-12

static int same_point(const csStudy *st, const csOptimReport *rep) {
  for (int j = 0; j < st->nvars; j++)
    if (!(fabs(rep->x_best[j] - rep->x_start[j]) <= SAME_POINT * fmax(fabs(rep->x_start[j]), DBL_MIN))) return 0;
  return 1;
}

/* s^2 above this at a stationary point: the residuals are more than 1.4
 * times the noise, which no noise explains; the data do not support the
 * point (a local minimum, or the model cannot follow the data) */
#define MISFIT_S2 2.0

/* the records whose mean squared residual is above MISFIT_S2, named */
static int misfit_records(const csStudy *st, const csFitReport *fr, char *buf, size_t n) {
  int m = 0;
  size_t len = 0;
  buf[0] = '\0';
  for (int r = 0; r < st->nrecords && len < n; r++) {
    const csRecord *rec = &st->record[r];
    if (rec->role != CS_ROLE_FIT || !fr->ok[r] || !(fr->chi2[r] > MISFIT_S2)) continue;
    len += (size_t)snprintf(buf + len, n - len, "%s%s %.3g", m ? ", " : "", rec->name, fr->chi2[r]);
    m++;
  }
  return m;
}

const char *cs_fit_verdict_word(int verdict) {
  return verdict == CS_FIT_CONVERGED ? "converged" : verdict == CS_FIT_FAILED ? "failed" : "not_converged";
}

/* "; the residuals of ... are coloured ..." for the channels whose lag-1
 * autocorrelation says they are mostly model error, appended to buf */
static void coloured_channels(const csStudy *st, const csFitReport *fr, char *buf, size_t n) {
  if (fr->ncoloured == 0 || n < 2) return;
  size_t len = (size_t)snprintf(buf, n, "; the residuals of");
  int m = 0;
  for (int r = 0; r < st->nrecords && len < n; r++)
    for (int c = 0; c < st->record[r].nch && len < n; c++)
      if (fr->acf1[r][c] > 0.5)
        len += (size_t)snprintf(buf + len, n - len, "%s %s.%s (lag-1 autocorrelation %.2f)", m++ ? "," : "",
                                st->record[r].name, st->record[r].ch[c].name, fr->acf1[r][c]);
  if (len < n)
    snprintf(buf + len, n - len, " are coloured, mostly model error rather than noise: the standard errors allow "
                                 "for it (Newey-West), and the model may lack what those channels show");
}

void cs_fit_verdict(const csStudy *st, csOptimReport *rep, const csTally *all) {
  csFitReport *fr = &rep->fit;
  char *t = fr->verdict_text;
  size_t n = sizeof fr->verdict_text;
  int count = 0;
  const char *top = all ? cs_tally_top_reason(all, &count) : NULL;
  rep->fail_count = count;
  snprintf(rep->fail_reason, sizeof rep->fail_reason, "%s", top ? top : "");
  if (!rep->have_best) {
    fr->verdict = CS_FIT_FAILED;
    snprintf(t, n, "failed: every evaluation failed; the most frequent reason (%d of %d): %.400s", count,
             all ? all->evals : 0, top ? top : "none recorded");
    return;
  }
  if (isfinite(rep->f_start) && rep->f_start < CS_OPTIM_PENALTY && rep->f_best > rep->f_start * (1 + SAME_OBJECTIVE) &&
      !same_point(st, rep)) {
    fr->verdict = CS_FIT_FAILED;
    snprintf(t, n, "failed: the best point found (objective %.6g) is worse than the start (%.6g)%s%.400s", rep->f_best,
             rep->f_start, top ? "; the most frequent failure: " : "", top ? top : "");
    return;
  }
  fr->verdict = CS_FIT_NOT_CONVERGED;
  if (rep->interrupted) {
    snprintf(t, n, "NOT converged: interrupted before the fit ended; the values are those of the best point so far, "
                   "without standard errors: run it again to finish");
    return;
  }
  if (!fr->have_jacobian) {
    if (fr->dof <= 0)
      snprintf(t, n, "NOT converged: as many parameters as residuals, so nothing can be said of the fit; add data");
    else
      snprintf(t, n, "NOT converged: the Jacobian at the end point could not be taken (%.400s); the values are "
                     "those of the best point, without standard errors: narrow the bounds away from where the "
                     "model fails, or tighten sim.rtol / rig.rtol", fr->jac_why[0] ? fr->jac_why : "a simulation failed");
    return;
  }
  /* a step within the standard errors along which the objective does not
   * decrease (halved three times): the end point is as close to the
   * minimum as the simulation's accuracy lets the search go, and closer
   * than the data can tell apart (a step of s standard errors lowers the
   * objective by about s^2 units of the noise, less than one here) */
  int within = !fr->converged && fr->flat && fr->step <= CS_FIT_FLAT_STEP;
  if (!fr->converged && !within) {
    snprintf(t, n, "NOT converged: a Gauss-Newton step from the end point moves %s by %.3g standard errors (of white "
                   "noise); no "
                   "standard errors are given: %s",
             fr->step_var >= 0 ? st->var[fr->step_var].param->name : "a parameter", fr->step,
             fr->flat ? "the objective does not decrease along the step, so the simulation is not accurate enough "
                        "for the search to go closer: tighten sim.rtol (a crane) or rig.rtol (a rig)"
                      : "search further (more starts, a larger maxeval), or start closer (init = inverse)");
    return;
  }
  char recs[400];
  if (fr->s2 > MISFIT_S2 && misfit_records(st, fr, recs, sizeof recs) > 0) {
    /* two starts that agree (starts = auto) make a local minimum unlikely */
    int agreed = strstr(rep->starts_note, " agree (") != NULL;
    int len = snprintf(t, n, "NOT converged to a point the data support: the search stopped where no step improves it, but "
                   "s^2 = %.3g (the residuals are %.2g times the noise; mean squared residual of %s): %s",
             fr->s2, sqrt(fr->s2), recs,
             agreed ? "two starts agree on it, so most likely a model that cannot follow these data, or a noise "
                      "given too small"
                    : "a local minimum (more starts, or a start closer to the truth) or a model that cannot follow "
                      "these data");
    coloured_channels(st, fr, t + len, n - (size_t)len);
    return;
  }
  fr->verdict = CS_FIT_CONVERGED;
  int len = snprintf(t, n, "converged: the Gauss-Newton step left is %.2g standard errors (of white noise)%s; s^2 = %.3g%s", fr->step,
                     within ? " and the objective does not decrease along it (the simulation's accuracy, within the "
                              "standard errors)" : "",
                     fr->s2, rep->tol_coarse ? " (but at a tolerance too coarse for its differences: see the note "
                                               "before the search)" : "");
  coloured_channels(st, fr, t + len, n - (size_t)len);
}

csStatus cs_fit_conclude(const csStudy *st, const csOptimOptions *opt, csFitWork *const *works, int threads,
                         csFitNoise *noise, csTally *all, csOptimReport *rep, int *parts, csError *err) {
  csFitReport *fr = &rep->fit;
  int source[CS_MAX_RECORDS][CS_MAX_CHANNELS];
  for (int r = 0; r < st->nrecords; r++)
    for (int c = 0; c < st->record[r].nch; c++) source[r][c] = st->record[r].ch[c].source;
  for (int k = 0; k <= REWEIGHTS; k++) {
    cs_fit_residual_report(st, works[0], noise, rep->x_best, rep);
    if (!reestimate(st, fr, noise, source) || k == REWEIGHTS || (opt->cancel && *opt->cancel)) break;
    search_again(st, opt, works, threads, noise, all, rep, (*parts)++);
    fr->reweighted++;
  }
  cs_fit_residual_report(st, works[0], noise, rep->x_best, rep);
  for (int r = 0; r < st->nrecords; r++)
    for (int c = 0; c < st->record[r].nch; c++) fr->source[r][c] = source[r][c];
  /* the objectives at the start and at the best point, with the final
   * noise (the two on the threads) */
  int N = cs_fit_size(st), ok2[2];
  double x2[2][CS_MAX_VARS], *R2 = malloc(sizeof(double) * 2 * (size_t)(N ? N : 1));
  if (!R2) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  memcpy(x2[0], rep->x_start, sizeof x2[0]), memcpy(x2[1], rep->x_best, sizeof x2[1]);
  cs_fit_batch(works, threads, 2, (const double (*)[CS_MAX_VARS])x2, R2, ok2, NULL);
  double f2[2] = {0, 0};
  for (int p = 0; p < 2; p++)
    for (int i = 0; ok2[p] && i < N; i++) f2[p] += R2[(size_t)p * N + i] * R2[(size_t)p * N + i];
  free(R2);
  rep->f_start = ok2[0] ? f2[0] : CS_OPTIM_PENALTY;
  if (ok2[1]) rep->f_best = f2[1];
  double ubest[CS_MAX_VARS], x_search[CS_MAX_VARS];
  for (int j = 0; j < st->nvars; j++) ubest[j] = cs_var_u(&st->var[j], rep->x_best[j]);
  memcpy(x_search, rep->x_best, sizeof x_search);
  /* interrupted: no Jacobian from simulations that stop at once */
  rep->interrupted = opt->cancel && *opt->cancel;
  curved_log cl;
  memset(&cl, 0, sizeof cl);
  csStatus s = rep->interrupted ? CS_OK : polish(st, works, threads, opt, &cl, all, rep, parts, ubest, err);
  csTolStudy *tighter = NULL;
  const csStudy *st0 = st; /* the works go back to it before the tighter copy is freed */
  if (s == CS_OK && !rep->interrupted && !(opt->cancel && *opt->cancel) && !fr->converged && fr->flat &&
      !rep->tol_pinned && (tighter = tighten_flat(st, works, threads, rep))) {
    st = cs_tol_study(tighter);
    fr->flat = 0;
    s = polish(st, works, threads, opt, &cl, all, rep, parts, ubest, err);
  }
  if (cl.lg.st) cs_history_part_close(cl.hist, all);
  /* a signal during the polish stops its simulations: interrupted, not a
   * Jacobian that failed */
  if (!rep->interrupted && opt->cancel && *opt->cancel) rep->interrupted = 1, s = CS_OK, cs_error_clear(err);
  if (rep->interrupted) fr->have_jacobian = 0;
  if (cs_mpi_rank() > 0) {
    release_tighter(tighter, st0, works, threads);
    return CS_OK;
  }
  if (s != CS_OK) { /* no standard errors, but the values stand */
    fr->have_jacobian = 0;
    cs_error_format(err, fr->jac_why, sizeof fr->jac_why);
    cs_error_clear(err);
    s = CS_OK;
  }
  /* the records' residuals at the point the polish ended on (they were
   * taken at the search's end, for the noise) */
  if (!rep->interrupted && memcmp(x_search, rep->x_best, sizeof x_search) != 0)
    cs_fit_residual_report(st, works[0], noise, rep->x_best, rep);
  cs_fit_verdict(st, rep, all);
  s = cs_write_best(st, rep, rep->dir, err);
  if (s == CS_OK) s = cs_write_optimum(st, rep->x_best, rep->dir, err);
  if (s == CS_OK) s = cs_write_fit(st, works[0], rep->x_best, rep, rep->dir, err);
  release_tighter(tighter, st0, works, threads);
  return s;
}
