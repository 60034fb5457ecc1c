/* lsq.c - least squares for fits: GSL's trust-region Levenberg-Marquardt
 * (gsl_multifit_nlinear) on the fit vector, in the search space u (log10
 * for log variables) with the bounds kept by u = lo + (hi - lo)(1 + sin p)/2,
 * and the Jacobian by forward differences of whole simulations, its columns
 * computed in parallel (cs_fit_batch). */
#include "optim_impl.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_fit.h"

/* the step of a difference quotient: this fraction of the variable's range
 * in the search space */
#define LSQ_STEP 1e-4
/* batches of one Jacobian's columns at most: the first, then those whose
 * point failed (the other side) or moved the residuals too far (a smaller
 * step, CS_FIT_DIFF_MAX) */
#define LSQ_DIFF_PASSES 4

/* the search stops when the Gauss-Newton step left is below this many of
 * the standard errors its own Jacobian gives (the fit's conclusion then
 * checks the point with the full uncertainty): closer than that the data
 * cannot tell the points apart, and each further step costs n + 1
 * simulations */
#define LSQ_STOP_SE 0.05

/* a failed simulation (or one whose objective overflows) stands as the
 * residuals whose sum of squares is this many times the objective at the
 * search's start plus one per residual: more than any point the trust
 * region has accepted (it never accepts a rise), so the step that led there
 * is rejected and the region shrinks; never a position */
#define LSQ_FAILED_FACTOR 4.0

typedef struct {
  csLsq *l;
  int n, N;
  double lo[CS_MAX_VARS], hi[CS_MAX_VARS];
  double last_p[CS_MAX_VARS];  /* the point of the last residuals computed */
  double *last_R;
  int have_last;
  double (*pts)[CS_MAX_VARS];  /* points of a batch */
  double *R;                   /* their fit vectors */
  double *scale;               /* N: each residual's record scale sqrt(a_r) */
  int *ok;
  char (*why)[300];
  double f_start;              /* the objective at the search's start (inf: not yet) */
  double step[CS_MAX_VARS];    /* each variable's difference step in u (gsl_df) */
  gsl_multifit_nlinear_parameters par; /* GSL's, for a second workspace */
  int evals;                   /* evaluations so far */
} lsq_ctx;

/* u from p, and du/dp */
static double u_of(const lsq_ctx *c, int j, double p) {
  return c->lo[j] + (c->hi[j] - c->lo[j]) * 0.5 * (1.0 + sin(p));
}
static double du_dp(const lsq_ctx *c, int j, double p) { return (c->hi[j] - c->lo[j]) * 0.5 * cos(p); }

static void to_x(const lsq_ctx *c, const double *u, double *x) {
  for (int j = 0; j < c->n; j++) x[j] = cs_var_x(&c->l->st->var[j], u[j]);
}

/* the fit vectors at the points u (P of them) into c->R, logged */
static void evaluate(lsq_ctx *c, int P, const double (*u)[CS_MAX_VARS], int phase) {
  csLsq *l = c->l;
  c->evals += P;
  for (int k = 0; k < P; k++) to_x(c, u[k], c->pts[k]);
  cs_fit_batch(l->works, l->threads, P, (const double (*)[CS_MAX_VARS])c->pts, c->R, c->ok, c->why);
  for (int k = 0; k < P; k++) {
    double *R = c->R + (size_t)k * (size_t)c->N, f = 0;
    if (c->ok[k])
      for (int i = 0; i < c->N; i++) f += R[i] * R[i];
    if (c->ok[k] && !isfinite(f)) {
      c->ok[k] = 0;
      snprintf(c->why[k], sizeof c->why[k], "the objective overflows: residuals beyond %.0e noise", sqrt(DBL_MAX));
    }
    if (c->ok[k] && l->robust) /* soft L1: rho -> sign(rho) sqrt(2 (sqrt(1 + rho^2) - 1)) */
      for (int i = 0; i < c->N; i++) {
        double a = c->scale[i], rho = R[i] / a;
        R[i] = a * copysign(sqrt(2.0 * (sqrt(1.0 + rho * rho) - 1.0)), rho);
      }
    if (!c->ok[k]) { /* a rejected step, never a position (LSQ_FAILED_FACTOR) */
      double fail = (isfinite(c->f_start) ? LSQ_FAILED_FACTOR * c->f_start : 0.0) + (double)c->N;
      for (int i = 0; i < c->N; i++) R[i] = sqrt(fail / (double)c->N);
    }
    if (l->log) l->log(l->log_ctx, phase, c->pts[k], c->ok[k] ? f : CS_OPTIM_PENALTY, c->ok[k], c->ok[k] ? "" : c->why[k]);
  }
}

static int cancelled(const csLsq *l) { return l->cancel && *l->cancel; }

static int gsl_f(const gsl_vector *pv, void *data, gsl_vector *fv) {
  lsq_ctx *c = data;
  if (cancelled(c->l)) return GSL_EBADFUNC;
  double u[1][CS_MAX_VARS];
  for (int j = 0; j < c->n; j++) u[0][j] = u_of(c, j, gsl_vector_get(pv, (size_t)j));
  evaluate(c, 1, (const double (*)[CS_MAX_VARS])u, c->l->phase);
  if (c->ok[0] && !isfinite(c->f_start)) { /* the search's start: the scale of a failure */
    double f = 0;
    for (int i = 0; i < c->N; i++) f += c->R[i] * c->R[i];
    c->f_start = f;
  }
  for (int i = 0; i < c->N; i++) gsl_vector_set(fv, (size_t)i, c->R[i]);
  memcpy(c->last_R, c->R, sizeof(double) * (size_t)c->N);
  for (int j = 0; j < c->n; j++) c->last_p[j] = gsl_vector_get(pv, (size_t)j);
  c->have_last = 1;
  return GSL_SUCCESS;
}

/* the residuals at p: the last ones when p is where they were computed */
static const double *base_residuals(lsq_ctx *c, const gsl_vector *pv) {
  int same = c->have_last;
  for (int j = 0; same && j < c->n; j++) same = c->last_p[j] == gsl_vector_get(pv, (size_t)j);
  if (!same) {
    gsl_vector *f = gsl_vector_alloc((size_t)c->N);
    if (!f) return NULL;
    gsl_f(pv, c, f);
    gsl_vector_free(f);
  }
  return c->last_R;
}

/* the Jacobian d R / d p: forward differences in u (backward at the upper
 * end of the range), the n columns as one batch, each with its variable's
 * own step (c->step: CS_FIT_DIFF_MAX); a column whose point fails is taken
 * on the other side, and one that moves the residuals too far again with
 * a smaller step (further batches of those columns only); a column is
 * zero only when both sides fail */
static int gsl_df(const gsl_vector *pv, void *data, gsl_matrix *J) {
  lsq_ctx *c = data;
  if (cancelled(c->l)) return GSL_EBADFUNC;
  const double *R0 = base_residuals(c, pv);
  if (!R0) return GSL_ENOMEM;
  double u0[CS_MAX_VARS], h[CS_MAX_VARS], (*u)[CS_MAX_VARS] = malloc(sizeof *u * (size_t)c->n);
  double *R0c = malloc(sizeof(double) * (size_t)c->N);
  if (!u || !R0c) {
    free(u), free(R0c);
    return GSL_ENOMEM;
  }
  memcpy(R0c, R0, sizeof(double) * (size_t)c->N); /* the batches reuse the buffers */
  int col[CS_MAX_VARS], flipped[CS_MAX_VARS] = {0}, m = c->n;
  for (int j = 0; j < c->n; j++) {
    u0[j] = u_of(c, j, gsl_vector_get(pv, (size_t)j));
    h[j] = u0[j] + c->step[j] > c->hi[j] ? -c->step[j] : c->step[j];
    col[j] = j;
  }
  int phase = c->l->phase == CS_PHASE_HORIZON ? CS_PHASE_HORIZON : CS_PHASE_JACOBIAN;
  for (int pass = 0; m > 0 && pass < LSQ_DIFF_PASSES; pass++) {
    for (int k = 0; k < m; k++) {
      memcpy(u[k], u0, sizeof u0);
      u[k][col[k]] = u0[col[k]] + h[col[k]];
    }
    evaluate(c, m, (const double (*)[CS_MAX_VARS])u, phase);
    int again = 0;
    for (int k = 0; k < m; k++) {
      int j = col[k];
      const double *Rj = c->R + (size_t)k * (size_t)c->N;
      double range = c->hi[j] - c->lo[j], floor = CS_FIT_DIFF_FLOOR * range;
      double moved = c->ok[k] ? cs_fit_change(c->l->st, Rj, R0c) : 0;
      int last = pass + 1 == LSQ_DIFF_PASSES;
      if (!c->ok[k] && !flipped[j] && !last) { /* the other side */
        flipped[j] = 1, h[j] = -h[j];
        col[again++] = j;
        continue;
      }
      if (c->ok[k] && moved > CS_FIT_DIFF_MAX && fabs(h[j]) > floor && !last) { /* a secant: a smaller step */
        c->step[j] = fmax(fabs(h[j]) * CS_FIT_DIFF_TARGET / moved, floor);
        h[j] = copysign(c->step[j], h[j]);
        col[again++] = j;
        continue;
      }
      /* a column that moves the residuals little: a larger step next time
       * (at most the default), further from the integrator's error */
      if (c->ok[k] && moved < 0.1 * CS_FIT_DIFF_TARGET) c->step[j] = fmin(10 * c->step[j], LSQ_STEP * range);
      double s = du_dp(c, j, gsl_vector_get(pv, (size_t)j)) / h[j];
      for (int i = 0; i < c->N; i++) gsl_matrix_set(J, (size_t)i, (size_t)j, c->ok[k] ? (Rj[i] - R0c[i]) * s : 0.0);
    }
    m = again;
  }
  free(R0c);
  free(u);
  return GSL_SUCCESS;
}

/* the Gauss-Newton step at the search's point: in the standard errors its
 * Jacobian gives (se: max_j |delta_j| / sqrt(s^2 (J^T J)^-1_jj), s^2 =
 * min(|f|^2, W) / (N - n), W the objective of residuals at the noise (the
 * sum of the records' weights): far from the data the residuals are not
 * noise, and standard errors from them would call a step of many of the
 * noise's standard errors small), the step itself (d, in the search's
 * coordinates p) and D, the columns' norms (a step's length is |D d|);
 * J^T J scaled by D first (the step in standard errors does not change,
 * the rounding does: a spring pull's columns are 1e7 apart); se is inf
 * when J^T J is singular (a parameter the data do not see), and ok 0 when
 * d could not be taken */
typedef struct {
  double se;
  double d[CS_MAX_VARS], D[CS_MAX_VARS];
  int ok;
} gn_step;

static gn_step gauss_newton(gsl_multifit_nlinear_workspace *w, int n, int N, double W) {
  gn_step out = {INFINITY, {0}, {0}, 0};
  if (N <= n) return out;
  const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
  const gsl_vector *f = gsl_multifit_nlinear_residual(w);
  gsl_matrix *H = gsl_matrix_alloc((size_t)n, (size_t)n);
  gsl_vector *g = gsl_vector_alloc((size_t)n), *d = gsl_vector_alloc((size_t)n);
  double ff;
  if (H && g && d) {
    gsl_blas_dsyrk(CblasLower, CblasTrans, 1.0, J, 0.0, H);
    gsl_blas_dgemv(CblasTrans, -1.0, J, f, 0.0, g);
    double *D = out.D;
    int zero = 0;
    for (int i = 0; i < n; i++) {
      D[i] = sqrt(gsl_matrix_get(H, (size_t)i, (size_t)i));
      zero |= !(D[i] > 0);
    }
    for (int i = 0; i < n && !zero; i++) { /* both triangles (the factorisation reads the upper), scaled */
      gsl_vector_set(g, (size_t)i, gsl_vector_get(g, (size_t)i) / D[i]);
      for (int j = 0; j <= i; j++) {
        double v = gsl_matrix_get(H, (size_t)i, (size_t)j) / (D[i] * D[j]);
        gsl_matrix_set(H, (size_t)i, (size_t)j, v);
        gsl_matrix_set(H, (size_t)j, (size_t)i, v);
      }
    }
    gsl_blas_ddot(f, f, &ff);
    if (!zero && isfinite(ff) && gsl_linalg_cholesky_decomp1(H) == GSL_SUCCESS &&
        gsl_linalg_cholesky_solve(H, g, d) == GSL_SUCCESS && gsl_linalg_cholesky_invert(H) == GSL_SUCCESS) {
      double s2 = fmin(ff, W) / (double)(N - n);
      out.se = 0;
      out.ok = 1;
      for (int j = 0; j < n; j++) {
        double var = s2 * gsl_matrix_get(H, (size_t)j, (size_t)j), y = gsl_vector_get(d, (size_t)j);
        out.se = var > 0 && isfinite(var) ? fmax(out.se, fabs(y) / sqrt(var)) : INFINITY;
        out.d[j] = y / D[j];
        out.ok &= isfinite(out.d[j]);
      }
    }
  }
  if (H) gsl_matrix_free(H);
  if (g) gsl_vector_free(g);
  if (d) gsl_vector_free(d);
  return out;
}

/* |D (a - b)| */
static double scaled_norm(const gn_step *g, const gsl_vector *a, const double *b, int n) {
  double s = 0;
  for (int j = 0; j < n; j++) {
    double e = g->D[j] * (gsl_vector_get(a, (size_t)j) - b[j]);
    s += e * e;
  }
  return sqrt(s);
}

/* the search crawls when LSQ_CRAWL_ITERS accepted steps in a row are
 * shorter than LSQ_CRAWL_RATIO of the Gauss-Newton step at their start:
 * the trust region holds it to a fraction of the step that its linear
 * model proposes, because the valley bends away within the step (a spring
 * pull crawled for 800 evaluations so, a thousandth of the way at a time);
 * drive then returns LSQ_CRAWLING and the search takes a curved step */
#define LSQ_CRAWL_RATIO 0.1
#define LSQ_CRAWL_ITERS 5
#define LSQ_CRAWLING (-1000)

/* GSL's driver loop (its tests: xtol, gtol, ftol) with one more test first
 * unless the study asks for tighter tests than the defaults: the
 * Gauss-Newton step left below LSQ_STOP_SE standard errors; with crawl > 0,
 * LSQ_CRAWLING after that many crawling steps in a row (its Gauss-Newton
 * step into *gn) */
static int drive(gsl_multifit_nlinear_workspace *w, int maxiter, double xtol, double gtol, double ftol, int n, int N,
                 double W, int crawl, gn_step *gn, const volatile int *cancel) {
  int info = 0, status = GSL_CONTINUE, iter = 0, crawled = 0;
  int se_stop = xtol >= CS_OPT_XTOL_DEFAULT && ftol >= CS_OPT_FTOL_DEFAULT;
  gn_step now = gauss_newton(w, n, N, W);
  if (gn) *gn = now;
  if (se_stop && now.se < LSQ_STOP_SE) return GSL_SUCCESS; /* the start is the optimum */
  double p0[CS_MAX_VARS];
  while (status == GSL_CONTINUE && iter < maxiter) {
    const gsl_vector *p = gsl_multifit_nlinear_position(w);
    for (int j = 0; j < n; j++) p0[j] = gsl_vector_get(p, (size_t)j);
    gn_step before = now;
    status = gsl_multifit_nlinear_iterate(w);
    /* no step in the trust region lowers the objective (GSL gives up after
     * 15 rejected trials, its damping doubled at each): the search has
     * ended; going on only grows the damping until the steps overflow (on
     * the suite's spring pulls that spent up to 9 in 10 evaluations at
     * non-finite points, rejected one by one) */
    if (status == GSL_ENOPROG) {
      if (gn) *gn = before;
      return GSL_EMAXITER;
    }
    if (status != GSL_SUCCESS) return status;
    iter++;
    if (cancel && *cancel) return GSL_EBADFUNC;
    now = gauss_newton(w, n, N, W);
    if (gn) *gn = now;
    double se = se_stop ? now.se : INFINITY;
    if (se < LSQ_STOP_SE) return GSL_SUCCESS;
    if (crawl > 0 && before.ok) {
      double taken = scaled_norm(&before, gsl_multifit_nlinear_position(w), p0, n);
      double proposed = 0;
      for (int j = 0; j < n; j++) proposed += (before.D[j] * before.d[j]) * (before.D[j] * before.d[j]);
      crawled = taken < LSQ_CRAWL_RATIO * sqrt(proposed) ? crawled + 1 : 0;
      if (crawled >= crawl && now.ok) return LSQ_CRAWLING;
    }
    status = gsl_multifit_nlinear_test(xtol, gtol, ftol, &info, w);
    /* GSL's tests are relative to the values (xtol 1e-4 of them): a record
     * that determines F_c to 1e-7 of its value passes them with tens of
     * standard errors left; with the standard-error test on, they stop
     * the search only within CS_FIT_FLAT_STEP of them */
    if (status == GSL_SUCCESS && se_stop && se > CS_FIT_FLAT_STEP && isfinite(se)) status = GSL_CONTINUE;
  }
  return status == GSL_SUCCESS ? GSL_SUCCESS : GSL_EMAXITER;
}

/* a curved step from the point of *w along its Gauss-Newton step gn: the
 * step's end (or a half, a quarter of it) is a predictor, a short search
 * from there (LSQ_CURVED_STEPS steps) the corrector; 1 when the corrector
 * ends below the point, *w then its workspace (w2 the old one) */
#define LSQ_CURVED_STEPS 10
#define LSQ_CURVED_TRIES 3
static int curved(lsq_ctx *c, gsl_multifit_nlinear_workspace **w, gsl_multifit_nlinear_workspace **w2,
                  gsl_multifit_nlinear_fdf *fdf, const gn_step *gn, double W) {
  csLsq *l = c->l;
  double f0, f1;
  gsl_blas_ddot(gsl_multifit_nlinear_residual(*w), gsl_multifit_nlinear_residual(*w), &f0);
  gsl_vector *q = gsl_vector_alloc((size_t)c->n);
  if (!q) return 0;
  int took = 0;
  double a = 1;
  for (int k = 0; k < LSQ_CURVED_TRIES && !took && !cancelled(l); k++, a *= 0.5) {
    if (c->evals + (LSQ_CURVED_STEPS + 1) * (c->n + 1) > l->maxeval) break;
    for (int j = 0; j < c->n; j++)
      gsl_vector_set(q, (size_t)j, gsl_vector_get(gsl_multifit_nlinear_position(*w), (size_t)j) + a * gn->d[j]);
    if (gsl_multifit_nlinear_init(q, fdf, *w2) != GSL_SUCCESS) continue;
    int s = drive(*w2, LSQ_CURVED_STEPS, l->xtol, 1e-10, l->ftol, c->n, c->N, W, 0, NULL, l->cancel);
    if (s == GSL_EBADFUNC) break;
    gsl_blas_ddot(gsl_multifit_nlinear_residual(*w2), gsl_multifit_nlinear_residual(*w2), &f1);
    if (f1 < f0) {
      gsl_multifit_nlinear_workspace *t = *w;
      *w = *w2, *w2 = t, took = 1;
    }
  }
  gsl_vector_free(q);
  return took;
}

/* the search: drive, and where it crawls or stops with no step of its
 * trust region lowering the objective, a curved step and drive again from
 * there; a crawl that no curved step shortens goes on, watched for twice
 * as many steps before the next try.  (Measured on set (b) truth 2:
 * curved steps one after another, each from where the last corrector
 * ended, took 1,401 evaluations and stopped 1.4 standard errors short;
 * with the search's own steps between them, 689 and converged: the
 * corrector leaves the point near the valley's floor, not on it, and a
 * Gauss-Newton step from there is mostly the way back down) */
#define LSQ_CURVED_BEFORE_POLISH 1
static int walk(lsq_ctx *c, gsl_multifit_nlinear_workspace **w, gsl_multifit_nlinear_fdf *fdf, int maxiter,
                double W) {
  csLsq *l = c->l;
  gsl_multifit_nlinear_workspace *w2 = NULL;
  int crawl = LSQ_CRAWL_ITERS, status, curved_steps = 0;
  for (;;) {
    gn_step gn = {INFINITY, {0}, {0}, 0};
    int left = (l->maxeval - c->evals) / (c->n + 1);
    status = drive(*w, left < maxiter ? (left > 1 ? left : 1) : maxiter, l->xtol, 1e-10, l->ftol, c->n, c->N, W,
                   crawl, &gn, l->cancel);
    if ((status != LSQ_CRAWLING && status != GSL_EMAXITER) || !gn.ok || cancelled(l)) break;
    /* where a polish follows (the first start of starts = auto), a crawl
     * after LSQ_CURVED_BEFORE_POLISH curved steps ends the search: the
     * polish's steps, on central differences, go along the valley far
     * faster than the search's between curved steps (measured on set (b):
     * truth 6 crawled 150 steps, 1,241 evaluations, from objective 1,307
     * to 52.7, and the polish then took 190 to reach 0.28; ended here, the
     * truths 2, 6, 7 and 8 take 449, 380, 372 and 437 evaluations
     * against 1,290, 1,266, 1,296 and 1,052, the same values.  Ended at
     * the first crawl, before any curved step, truth 14's polish stopped
     * at F_s +9.6 %) */
    if (l->polish_next && status == LSQ_CRAWLING && curved_steps >= LSQ_CURVED_BEFORE_POLISH) break;
    if (c->evals + (LSQ_CURVED_STEPS + 1) * (c->n + 1) > l->maxeval) break; /* no budget left for one */
    if (!w2) w2 = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &c->par, (size_t)c->N, (size_t)c->n);
    if (!w2) break;
    /* a step of at most CS_FIT_FLAT_STEP standard errors lowers the
     * objective by about one unit of the noise at most: at the optimum of
     * a record whose objective the integrator rounds, no step of the trust
     * region lowers it, and no curved step will (fit_rig spent 150
     * evaluations on three) */
    if (gn.se > CS_FIT_FLAT_STEP && curved(c, w, &w2, fdf, &gn, W)) {
      curved_steps++;
      continue;
    }
    if (status != LSQ_CRAWLING) break; /* stopped, and no curved step lowers it either */
    crawl *= 2;
  }
  if (w2) gsl_multifit_nlinear_free(w2);
  return status == LSQ_CRAWLING ? GSL_EMAXITER : status;
}

int cs_lsq_search(csLsq *l, double *u, double *f, char *why, size_t nwhy) {
  const csStudy *st = l->st;
  lsq_ctx c;
  memset(&c, 0, sizeof c);
  c.l = l;
  c.f_start = INFINITY;
  c.n = st->nvars;
  c.N = cs_fit_size(st);
  gsl_set_error_handler_off(); /* GSL reports by status codes, never aborts */
  for (int j = 0; j < c.n; j++) {
    c.lo[j] = cs_var_u(&st->var[j], st->var[j].lo);
    c.hi[j] = cs_var_u(&st->var[j], st->var[j].hi);
    c.step[j] = LSQ_STEP * (c.hi[j] - c.lo[j]);
  }
  c.last_R = malloc(sizeof(double) * (size_t)c.N);
  c.pts = malloc(sizeof *c.pts * (size_t)c.n);
  c.R = malloc(sizeof(double) * (size_t)c.N * (size_t)c.n);
  c.ok = malloc(sizeof(int) * (size_t)c.n);
  c.why = malloc(sizeof *c.why * (size_t)c.n);
  c.scale = malloc(sizeof(double) * (size_t)c.N);
  for (int r = 0; c.scale && r < st->nrecords; r++) {
    int off = cs_fit_offset(st, r);
    for (int i = 0; off >= 0 && i < st->record[r].nres; i++) c.scale[off + i] = cs_fit_scale(st, r);
  }
  gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
  par.trs = gsl_multifit_nlinear_trs_lm;
  par.scale = gsl_multifit_nlinear_scale_more;
  par.solver = gsl_multifit_nlinear_solver_qr;
  c.par = par;
  gsl_multifit_nlinear_workspace *w =
      c.N >= c.n ? gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, (size_t)c.N, (size_t)c.n) : NULL;
  gsl_vector *p0 = gsl_vector_alloc((size_t)c.n);
  int status = GSL_ENOMEM;
  if (c.last_R && c.pts && c.R && c.ok && c.why && c.scale && w && p0) {
    for (int j = 0; j < c.n; j++) { /* strictly inside the bounds: sin p has a slope there */
      double s = (u[j] - c.lo[j]) / (c.hi[j] - c.lo[j]);
      s = fmin(fmax(s, 1e-6), 1 - 1e-6);
      gsl_vector_set(p0, (size_t)j, asin(2 * s - 1));
    }
    gsl_multifit_nlinear_fdf fdf = {gsl_f, gsl_df, NULL, (size_t)c.N, (size_t)c.n, &c, 0, 0, 0};
    /* maxeval in steps of n + 1 evaluations (the point and its difference
     * columns; a rejected trial costs one more): at least one step */
    int maxiter = l->maxeval / (c.n + 1) > 1 ? l->maxeval / (c.n + 1) : 1;
    status = gsl_multifit_nlinear_init(p0, &fdf, w);
    if (status == GSL_SUCCESS && !c.ok[0]) status = GSL_EDOM; /* no simulation at the start: nothing to descend from */
    double W = 0; /* the objective at the noise: the records' weights */
    for (int i = 0; i < c.N; i++) W += c.scale[i] * c.scale[i];
    if (status == GSL_SUCCESS) status = walk(&c, &w, &fdf, maxiter, W);
    const gsl_vector *p = gsl_multifit_nlinear_position(w);
    const gsl_vector *r = gsl_multifit_nlinear_residual(w);
    int moved = 0; /* no step taken: the start as given (u -> p -> u rounds) */
    for (int j = 0; j < c.n; j++) moved |= gsl_vector_get(p, (size_t)j) != gsl_vector_get(p0, (size_t)j);
    for (int j = 0; j < c.n && moved; j++) u[j] = u_of(&c, j, gsl_vector_get(p, (size_t)j));
    double ss;
    gsl_blas_ddot(r, r, &ss);
    *f = ss; /* (of the robust residuals in a robust search) */
    l->iterations = (int)gsl_multifit_nlinear_niter(w);
  }
  if (why)
    snprintf(why, nwhy, "%s", status == GSL_SUCCESS ? "converged (the Gauss-Newton step left, or GSL's tests)"
                              : status == GSL_EDOM  ? "the start point does not simulate"
                                                    : gsl_strerror(status));
  if (w) gsl_multifit_nlinear_free(w);
  if (p0) gsl_vector_free(p0);
  free(c.last_R);
  free(c.pts);
  free(c.R);
  free(c.ok);
  free(c.why);
  free(c.scale);
  return status;
}
