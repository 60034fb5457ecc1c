/* uncert.c - what the data say about the fitted parameters: the residuals
 * of every record at the optimum; the Jacobian there (central differences
 * of whole simulations, in parallel); standard errors and correlations;
 * the directions the data do not see, with the combination they do
 * determine; and whether the search ended at the optimum at all.
 *
 * The estimate minimises sum_r a_r |rho_r|^2 (a_r = weight_r / n_r), so its
 * covariance is the sandwich s^2 H^+ M H^+ with H = sum_r a_r J_r^T J_r,
 * M = sum_r a_r^2 J_r^T J_r and s^2 = sum rho^2 / (n - p): s^2 (J^T J)^-1
 * for one record.  It is computed in relative coordinates (a change of
 * d x / x of each parameter), where a direction whose standard error
 * exceeds 50 % counts as one the data do not determine.
 *
 * Residuals that are coloured (a gear-mesh ripple, a model error that
 * drifts slowly) carry less information than their number says.  The
 * middle of the sandwich then gains the Newey-West (1987) terms of each
 * channel's serial correlation, sum_l w_l (G_l + G_l^T), G_l = sum_k g_k
 * g_(k-l)^T over the channel's samples in time order, g_k = J_k^T R_k, with
 * Bartlett weights w_l = 1 - l / (L + 1) and the bandwidth L of Andrews
 * (1991) for an AR(1) fitted to the channel's residuals.  A standard error
 * is never made smaller than its white-noise value by it. */
#include "optim_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_linalg.h"

#define UNC_STEP 1e-4      /* central differences: this fraction of the range */
#define UNC_PASSES 4       /* batches of the Jacobian's columns at most (CS_FIT_DIFF_MAX) */
#define UNC_UNSEEN 0.5     /* relative standard error of an undetermined direction */
#define UNC_CONVERGED 0.25 /* a Gauss-Newton step below this many standard errors */
#define UNC_COLOURED 0.5   /* a channel whose lag-1 autocorrelation is above this: mostly model error */

/* ---- the residuals at the optimum ---------------------------------------------------- */

int cs_fit_residual_report(const csStudy *st, csFitWork *w, const csFitNoise *noise, const double *x,
                           csOptimReport *rep) {
  csFitReport *fr = &rep->fit;
  int all = 1;
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    double *rho = malloc(sizeof(double) * (size_t)rec->nres), *sim = malloc(sizeof(double) * (size_t)rec->nres);
    csError e;
    cs_error_clear(&e);
    fr->ok[r] = rho && sim && cs_fit_record(w, r, x, rho, sim, &e) == CS_OK;
    if (!fr->ok[r]) cs_error_format(&e, fr->reason[r], sizeof fr->reason[r]);
    double sq[CS_MAX_CHANNELS] = {0}, chi = 0;
    int cnt[CS_MAX_CHANNELS] = {0};
    for (int i = 0, k = 0; fr->ok[r] && i < rec->nrows; i++)
      for (int c = 0; c < rec->nch; c++) {
        double d = cs_record_value(rec, c, i);
        if (isnan(d)) continue;
        sq[c] += (sim[k] - d) * (sim[k] - d);
        cnt[c]++;
        chi += rho[k] * rho[k];
        k++;
      }
    for (int c = 0; c < rec->nch; c++) {
      fr->rms[r][c] = fr->ok[r] && cnt[c] ? sqrt(sq[c] / cnt[c]) : NAN;
      fr->noise[r][c] = noise->sigma[r][c];
    }
    fr->chi2[r] = fr->ok[r] ? chi / rec->nres : NAN;
    if (!fr->ok[r] && rec->role == CS_ROLE_FIT) all = 0;
    free(rho);
    free(sim);
  }
  return all;
}

/* ---- the Jacobian -------------------------------------------------------------------- */

/* a parameter's unit of relative change: its value (a log variable), or
 * its value but at least a hundredth of its range (a linear one, which may
 * sit at zero) */
static double rel_scale(const csVariable *v, double u) {
  double x = cs_var_x(v, u);
  return v->log ? fabs(x) : fmax(fabs(x), 0.01 * (v->hi - v->lo));
}

/* the fit vector at ubest (R0) and the Jacobian dR/d(relative change)
 * (N x n, row-major) by central differences in the search space, each
 * variable's step UNC_STEP of its range or, for a column that moves the
 * residuals by more than CS_FIT_DIFF_MAX noise units (a secant, not a
 * slope), smaller until it moves them by about CS_FIT_DIFF_TARGET (further
 * batches of those columns; never below CS_FIT_DIFF_FLOOR of the range) */
static csStatus jacobian(const csStudy *st, csFitWork *const *works, int threads, const double *ubest, double *R0,
                         double *J, csError *err) {
  int n = st->nvars, N = cs_fit_size(st), P = 2 * n + 1;
  double (*x)[CS_MAX_VARS] = malloc(sizeof *x * (size_t)P), *R = malloc(sizeof(double) * (size_t)P * (size_t)N);
  double up[CS_MAX_VARS], um[CS_MAX_VARS], h[CS_MAX_VARS];
  int *ok = malloc(sizeof(int) * (size_t)P), col[CS_MAX_VARS], m = n;
  char (*why)[300] = malloc(sizeof *why * (size_t)P);
  if (!x || !R || !ok || !why) {
    free(x), free(R), free(ok), free(why);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  for (int j = 0; j < n; j++) {
    const csVariable *v = &st->var[j];
    h[j] = UNC_STEP * (cs_var_u(v, v->hi) - cs_var_u(v, v->lo));
    col[j] = j;
  }
  csStatus s = CS_OK;
  for (int pass = 0; m > 0 && s == CS_OK && pass < UNC_PASSES; pass++) {
    int c0 = pass == 0, Q = c0 + 2 * m; /* the optimum itself in the first batch */
    for (int p = 0; p < Q; p++)
      for (int j = 0; j < n; j++) x[p][j] = cs_var_x(&st->var[j], ubest[j]);
    for (int k = 0; k < m; k++) {
      int j = col[k];
      const csVariable *v = &st->var[j];
      up[j] = fmin(ubest[j] + h[j], cs_var_u(v, v->hi));
      um[j] = fmax(ubest[j] - h[j], cs_var_u(v, v->lo));
      x[c0 + 2 * k][j] = cs_var_x(v, up[j]);
      x[c0 + 2 * k + 1][j] = cs_var_x(v, um[j]);
    }
    cs_fit_batch(works, threads, Q, (const double (*)[CS_MAX_VARS])x, R, ok, why);
    if (c0 && !ok[0]) {
      s = cs_error_set(err, CS_ERR_INVALID, "", "the optimum itself no longer simulates: %.400s", why[0]);
      break;
    }
    if (c0) memcpy(R0, R, sizeof(double) * (size_t)N);
    int again = 0;
    for (int k = 0; k < m && s == CS_OK; k++) {
      int j = col[k];
      const csVariable *v = &st->var[j];
      const double *Rp = R + (size_t)(c0 + 2 * k) * N, *Rm = R + (size_t)(c0 + 2 * k + 1) * N;
      int okp = ok[c0 + 2 * k], okm = ok[c0 + 2 * k + 1];
      /* a side that fails leaves a one-sided difference from the optimum;
       * both sides failing leave no column */
      if (!okp && !okm) {
        s = cs_error_set(err, CS_ERR_INVALID, v->param->name, "the Jacobian at the optimum failed on both sides of %s: %.400s",
                         v->param->name, why[c0 + 2 * k]);
        break;
      }
      double a = up[j], b = um[j];
      if (!okp) Rp = R0, a = ubest[j];
      if (!okm) Rm = R0, b = ubest[j];
      double moved = cs_fit_change(st, Rp, Rm) * h[j] / (a - b), floor = CS_FIT_DIFF_FLOOR * (cs_var_u(v, v->hi) - cs_var_u(v, v->lo));
      if (moved > CS_FIT_DIFF_MAX && h[j] > floor && pass + 1 < UNC_PASSES) {
        h[j] = fmax(h[j] * CS_FIT_DIFF_TARGET / moved, floor);
        col[again++] = j;
        continue;
      }
      /* d u / d (relative change): 1 / ln 10 for a log variable, its scale for a linear one */
      double rel = v->log ? 1.0 / log(10.0) : rel_scale(v, ubest[j]);
      for (int i = 0; i < N; i++) J[(size_t)i * n + j] = (Rp[i] - Rm[i]) / (a - b) * rel;
    }
    m = again;
  }
  free(x), free(R), free(ok), free(why);
  return s;
}

/* ---- the covariance ------------------------------------------------------------------- */

/* H = J^T J and M = sum_r a_r (J_r^T J_r) of the scaled vector (a_r = weight_r / n_r) */
static void normal_matrices(const csStudy *st, const double *J, int n, double *H, double *M) {
  memset(H, 0, sizeof(double) * (size_t)n * n);
  memset(M, 0, sizeof(double) * (size_t)n * n);
  for (int r = 0; r < st->nrecords; r++) {
    int off = cs_fit_offset(st, r);
    if (off < 0) continue;
    double a = st->record[r].weight / st->record[r].nres;
    for (int i = off; i < off + st->record[r].nres; i++)
      for (int p = 0; p < n; p++)
        for (int q = 0; q < n; q++) {
          double v = J[(size_t)i * n + p] * J[(size_t)i * n + q];
          H[p * n + q] += v;
          M[p * n + q] += a * v;
        }
  }
}

/* the sum of squared unscaled residuals of the fit records */
static double sum_rho2(const csStudy *st, const double *R0) {
  double ss = 0;
  for (int r = 0; r < st->nrecords; r++) {
    int off = cs_fit_offset(st, r);
    if (off < 0) continue;
    double a = st->record[r].weight / st->record[r].nres;
    for (int i = off; i < off + st->record[r].nres; i++) ss += a > 0 ? R0[i] * R0[i] / a : 0;
  }
  return ss;
}

/* ---- serial correlation (Newey-West) ------------------------------------------------- */

/* the indices in record r's residuals of channel c's samples, in time
 * order (the layout of cs_fit_record: row-major, sample then channel, the
 * missing samples left out); returns their count */
static int channel_sequence(const csRecord *rec, int c, int *idx) {
  int m = 0;
  for (int i = 0, k = 0; i < rec->nrows; i++)
    for (int q = 0; q < rec->nch; q++) {
      if (isnan(cs_record_value(rec, q, i))) continue;
      if (q == c) idx[m++] = k;
      k++;
    }
  return m;
}

/* the Bartlett bandwidth of Andrews (1991) for m samples whose lag-1
 * autocorrelation is rho (an AR(1)): 1.1447 (alpha m)^(1/3) */
static int andrews_lag(double rho, int m) {
  rho = fmin(fmax(rho, -0.97), 0.97);
  double alpha = 4 * rho * rho / ((1 - rho) * (1 - rho) * (1 + rho) * (1 + rho));
  int L = (int)ceil(1.1447 * cbrt(alpha * m));
  return L < m / 4 ? L : m / 4;
}

/* S += the serial terms of every channel of every fit record (N x n
 * Jacobian J of the scaled vector, R0 its residuals); each channel's lag-1
 * autocorrelation, bandwidth and long-run variance factor into fr */
static csStatus serial_terms(const csStudy *st, const double *J, const double *R0, int n, double *S, csFitReport *fr,
                             csError *err) {
  int maxres = 0;
  for (int r = 0; r < st->nrecords; r++) maxres = st->record[r].nres > maxres ? st->record[r].nres : maxres;
  int *idx = malloc(sizeof(int) * (size_t)(maxres > 0 ? maxres : 1));
  double *g = malloc(sizeof(double) * (size_t)(maxres > 0 ? maxres : 1) * (size_t)n);
  if (!idx || !g) {
    free(idx), free(g);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  fr->ncoloured = 0;
  for (int r = 0; r < st->nrecords; r++) {
    const csRecord *rec = &st->record[r];
    int off = cs_fit_offset(st, r);
    for (int c = 0; c < rec->nch; c++) {
      fr->acf1[r][c] = NAN, fr->nw_lag[r][c] = 0, fr->nw_factor[r][c] = NAN;
      if (off < 0) continue;
      int m = channel_sequence(rec, c, idx);
      if (m < 8) continue;
      double s0 = 0, s1 = 0, mean = 0;
      for (int k = 0; k < m; k++) mean += R0[off + idx[k]];
      mean /= m;
      for (int k = 0; k < m; k++) {
        double a = R0[off + idx[k]] - mean;
        s0 += a * a;
        if (k) s1 += a * (R0[off + idx[k - 1]] - mean);
      }
      double rho = s0 > 0 ? s1 / s0 : 0;
      int L = andrews_lag(rho, m);
      fr->acf1[r][c] = rho;
      fr->nw_lag[r][c] = L;
      fr->ncoloured += rho > UNC_COLOURED;
      /* the channel's scores and its long-run variance */
      double lr = 0, v0 = 0;
      for (int k = 0; k < m; k++) {
        double Rk = R0[off + idx[k]];
        v0 += Rk * Rk;
        for (int p = 0; p < n; p++) g[(size_t)k * n + p] = J[(size_t)(off + idx[k]) * n + p] * Rk;
      }
      for (int l = 1; l <= L; l++) {
        double w = 1.0 - (double)l / (L + 1), acc = 0;
        for (int k = l; k < m; k++) {
          acc += R0[off + idx[k]] * R0[off + idx[k - l]];
          const double *gk = g + (size_t)k * n, *gl = g + (size_t)(k - l) * n;
          for (int p = 0; p < n; p++)
            for (int q = 0; q < n; q++) S[p * n + q] += w * (gk[p] * gl[q] + gl[p] * gk[q]);
        }
        lr += 2 * w * acc;
      }
      fr->nw_factor[r][c] = v0 > 0 ? fmax((v0 + lr) / v0, 0.0) : NAN;
    }
  }
  free(idx), free(g);
  return CS_OK;
}

typedef struct {
  int n;
  double V[CS_MAX_VARS * CS_MAX_VARS], lam[CS_MAX_VARS]; /* the directions (columns, unit length in the
                                                            variables) of the eigenvectors of H scaled by
                                                            its diagonal, and their eigenvalues */
  int seen[CS_MAX_VARS];                                 /* direction k is determined */
  double Hp[CS_MAX_VARS * CS_MAX_VARS];                  /* H^+ over the determined directions */
  double C[CS_MAX_VARS * CS_MAX_VARS];                   /* the covariance, relative */
  double se_factor[CS_MAX_VARS];                         /* sqrt(C_jj) over its white-noise value */
  double Cu[CS_MAX_VARS * CS_MAX_VARS];                  /* the covariance of white noise at s^2 = 1 */
} decomposition;

/* H^+ A H^+ into C */
static void sandwich(const decomposition *d, const double *A, double *C) {
  int n = d->n;
  double T[CS_MAX_VARS * CS_MAX_VARS];
  for (int p = 0; p < n; p++)
    for (int q = 0; q < n; q++) {
      double v = 0;
      for (int k = 0; k < n; k++) v += d->Hp[p * n + k] * A[k * n + q];
      T[p * n + q] = v;
    }
  for (int p = 0; p < n; p++)
    for (int q = 0; q < n; q++) {
      double v = 0;
      for (int k = 0; k < n; k++) v += T[p * n + k] * d->Hp[k * n + q];
      C[p * n + q] = v;
    }
}

/* S: the serial terms (NULL: none, white residuals).  H is decomposed
 * scaled by its diagonal (D^-1 H D^-1, D = sqrt(diag H)): a spring pull
 * determines F_c to 1e-7 of its value and sigma1 to 1e-3, eigenvalues
 * 1e15 apart, and unscaled the small ones fell below the cut that keeps
 * rounding out of H^+ */
static void decompose(const double *H, const double *M, const double *S, double s2, int n, decomposition *d) {
  double A[CS_MAX_VARS * CS_MAX_VARS], D[CS_MAX_VARS], Vs[CS_MAX_VARS * CS_MAX_VARS];
  for (int p = 0; p < n; p++) D[p] = H[p * n + p] > 0 ? sqrt(H[p * n + p]) : 1.0;
  for (int p = 0; p < n; p++)
    for (int q = 0; q < n; q++) A[p * n + q] = H[p * n + q] / (D[p] * D[q]);
  d->n = n;
  cs_sym_eigen(n, A, Vs, d->lam);
  double lmax = 0;
  for (int k = 0; k < n; k++) lmax = fmax(lmax, d->lam[k]);
  for (int k = 0; k < n; k++) {
    /* the standard error along direction k (scaled): s sqrt(v^T M_s v) /
     * lambda; a move of it is D^-1 v in the variables (relative), whose
     * length decides whether the data see the direction */
    double vm = 0, len = 0;
    for (int p = 0; p < n; p++)
      for (int q = 0; q < n; q++) vm += Vs[p * n + k] * M[p * n + q] / (D[p] * D[q]) * Vs[q * n + k];
    for (int p = 0; p < n; p++) len += Vs[p * n + k] * Vs[p * n + k] / (D[p] * D[p]);
    len = sqrt(len);
    double sd = d->lam[k] > 1e-12 * lmax && d->lam[k] > 0 ? sqrt(s2 * fmax(vm, 0)) / d->lam[k] : INFINITY;
    d->seen[k] = sd * len <= UNC_UNSEEN;
    for (int p = 0; p < n; p++) d->V[p * n + k] = len > 0 ? Vs[p * n + k] / D[p] / len : Vs[p * n + k];
  }
  for (int p = 0; p < n; p++)
    for (int q = 0; q < n; q++) {
      double v = 0;
      for (int k = 0; k < n; k++)
        if (d->seen[k]) v += Vs[p * n + k] * Vs[q * n + k] / d->lam[k];
      d->Hp[p * n + q] = v / (D[p] * D[q]);
    }
  double W[CS_MAX_VARS * CS_MAX_VARS], B[CS_MAX_VARS * CS_MAX_VARS], Cw[CS_MAX_VARS * CS_MAX_VARS];
  sandwich(d, M, d->Cu);
  for (int k = 0; k < n * n; k++) W[k] = s2 * M[k];
  sandwich(d, W, Cw);
  for (int k = 0; k < n * n; k++) B[k] = W[k] + (S ? S[k] : 0.0);
  sandwich(d, B, d->C);
  /* never below the white-noise variance: where the serial terms would
   * shrink a variance (a negative autocorrelation, or sampling noise in
   * them), the white one is kept and the covariances scaled with it */
  double f[CS_MAX_VARS];
  for (int j = 0; j < n; j++) {
    double cw = Cw[j * n + j], c = d->C[j * n + j];
    f[j] = cw > 0 && c > 0 ? sqrt(fmax(c / cw, 1.0)) / sqrt(c / cw) : 1.0;
    d->se_factor[j] = cw > 0 && c > 0 ? sqrt(fmax(c / cw, 1.0)) : 1.0;
  }
  for (int p = 0; p < n; p++)
    for (int q = 0; q < n; q++) d->C[p * n + q] *= f[p] * f[q];
}

/* ---- what is reported ----------------------------------------------------------------- */

/* an exponent for a reader: 1, 2, 1/2, or the number */
static void exponent(char *buf, size_t n, double e) {
  double a = fabs(e);
  if (fabs(a - 1) < 0.15) buf[0] = '\0';
  else if (fabs(a - 2) < 0.2) snprintf(buf, n, "^2");
  else if (fabs(a - 0.5) < 0.08) snprintf(buf, n, "^(1/2)");
  else snprintf(buf, n, "^%.2g", a);
}

/* the direction k the data do not see: in words */
static void describe_unseen(const csStudy *st, const decomposition *d, int k, char *buf, size_t size) {
  int n = d->n, idx[CS_MAX_VARS], m = 0;
  for (int j = 0; j < n; j++)
    if (fabs(d->V[j * n + k]) > 0.25) idx[m++] = j;
  if (m == 0) { /* spread over every variable: name the largest */
    int j = 0;
    for (int q = 1; q < n; q++)
      if (fabs(d->V[q * n + k]) > fabs(d->V[j * n + k])) j = q;
    idx[m++] = j;
  }
  if (m == 1) {
    snprintf(buf, size, "%s is not determined by the data", st->var[idx[0]].param->name);
  } else if (m == 2) {
    /* x_i^a x_j^b stays along the direction v: a = v_j, b = -v_i */
    int i = idx[0], j = idx[1];
    double a = d->V[j * n + k], b = -d->V[i * n + k], s = fmax(fabs(a), fabs(b));
    a /= s, b /= s;
    if (a < 0) a = -a, b = -b;
    char ea[16], eb[16];
    exponent(ea, sizeof ea, a);
    exponent(eb, sizeof eb, b);
    snprintf(buf, size, "%s and %s are not determined apart: only %s%s%s%s%s is", st->var[i].param->name,
             st->var[j].param->name, st->var[i].param->name, ea, b < 0 ? "/" : "*", st->var[j].param->name, eb);
  } else {
    int len = snprintf(buf, size, "only a combination of");
    for (int q = 0; q < m && len < (int)size; q++)
      len += snprintf(buf + len, size - (size_t)len, "%s %s", q ? (q + 1 == m ? " and" : ",") : "", st->var[idx[q]].param->name);
    if (len < (int)size) snprintf(buf + len, size - (size_t)len, " is determined (they move together along a direction the data do not see)");
  }
}

/* per parameter: standard error, determined, correlations, at a bound */
static void per_parameter(const csStudy *st, const decomposition *d, const double *ubest, csFitReport *fr) {
  int n = d->n;
  for (int j = 0; j < n; j++) {
    const csVariable *v = &st->var[j];
    double unseen = 0;
    for (int k = 0; k < n; k++)
      if (!d->seen[k]) unseen += d->V[j * n + k] * d->V[j * n + k];
    double scale = rel_scale(v, ubest[j]), xj = fabs(cs_var_x(v, ubest[j]));
    double sx = unseen > 0.1 ? INFINITY : scale * sqrt(fmax(d->C[j * n + j], 0));
    fr->std[j] = sx;
    fr->determined[j] = isfinite(sx) && sx < 0.5 * fmax(xj, scale);
    double lo = cs_var_u(v, v->lo), hi = cs_var_u(v, v->hi);
    fr->at_bound[j] = ubest[j] - lo < 1e-6 * (hi - lo) || hi - ubest[j] < 1e-6 * (hi - lo);
  }
  for (int p = 0; p < n; p++)
    for (int q = 0; q < n; q++) {
      double a = d->C[p * n + p], b = d->C[q * n + q];
      fr->corr[p][q] = fr->determined[p] && fr->determined[q] && a > 0 && b > 0 ? d->C[p * n + q] / sqrt(a * b) : NAN;
    }
}

/* the Gauss-Newton step from the optimum, in standard errors: the search
 * has converged when no determined parameter would move by 0.25 of its own
 * (a parameter on a bound that the step pushes outward does not count).
 * The standard errors of this test are those of white noise with s^2 at
 * most 1, as the search's own test (lsq.c): a step of s of them lowers
 * the objective by about s^2 units of the noise.  The reported ones (C)
 * are larger where the residuals are coloured or above the noise, and
 * near a minimum that is the misfit still left: set (b) truth 14 stopped
 * at s^2 7.3, 0.2 standard errors from the truth by C (Newey-West factor
 * 161, lag-1 autocorrelation 0.91), where the objective is 0.63 */
#define UNC_TEST_S2 1.0
static void convergence(const csStudy *st, const double *ubest, const decomposition *d, const double *J,
                        const double *R0, int N, csFitReport *fr) {
  int n = d->n;
  double g[CS_MAX_VARS] = {0}, step[CS_MAX_VARS];
  for (int i = 0; i < N; i++)
    for (int j = 0; j < n; j++) g[j] += J[(size_t)i * n + j] * R0[i];
  for (int p = 0; p < n; p++) {
    step[p] = 0;
    for (int q = 0; q < n; q++) step[p] -= d->Hp[p * n + q] * g[q];
  }
  fr->step = 0;
  fr->step_var = -1;
  for (int j = 0; j < n; j++) /* relative change -> the search space */
    fr->gn[j] = st->var[j].log ? step[j] / log(10.0) : step[j] * rel_scale(&st->var[j], ubest[j]);
  double s2 = fmin(fr->s2, UNC_TEST_S2);
  for (int j = 0; j < n; j++) {
    double se = sqrt(fmax(s2 * d->Cu[j * n + j], 0));
    if (!fr->determined[j] || !(se > 0)) continue;
    if (fr->at_bound[j]) continue; /* a constrained optimum */
    double r = fabs(step[j]) / se;
    if (r > fr->step) fr->step = r, fr->step_var = j;
  }
  fr->converged = fr->step <= UNC_CONVERGED;
}

csStatus cs_uncertainty(const csStudy *st, csFitWork *const *works, int threads, const double *ubest,
                        csOptimReport *rep, csError *err) {
  csFitReport *fr = &rep->fit;
  int n = st->nvars, N = cs_fit_size(st);
  for (int j = 0; j < n; j++) fr->std[j] = NAN, fr->determined[j] = 0;
  fr->nres = N;
  fr->dof = N - n;
  if (fr->dof <= 0) return CS_OK; /* as many parameters as residuals: nothing to say */
  double *J = malloc(sizeof(double) * (size_t)N * n), *R0 = malloc(sizeof(double) * (size_t)N);
  if (!J || !R0) {
    free(J), free(R0);
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  csStatus s = jacobian(st, works, threads, ubest, R0, J, err);
  if (s == CS_OK) {
    double H[CS_MAX_VARS * CS_MAX_VARS], M[CS_MAX_VARS * CS_MAX_VARS];
    normal_matrices(st, J, n, H, M);
    fr->s2 = sum_rho2(st, R0) / fr->dof;
    double S[CS_MAX_VARS * CS_MAX_VARS] = {0};
    s = serial_terms(st, J, R0, n, S, fr, err);
    decomposition d;
    decompose(H, M, S, fr->s2, n, &d);
    for (int j = 0; j < n; j++) fr->se_factor[j] = d.se_factor[j];
    per_parameter(st, &d, ubest, fr);
    convergence(st, ubest, &d, J, R0, N, fr);
    fr->ncombo = 0;
    for (int k = 0; k < n && fr->ncombo < 4; k++)
      if (!d.seen[k]) describe_unseen(st, &d, k, fr->combo[fr->ncombo++], sizeof fr->combo[0]);
    fr->have_jacobian = 1;
  }
  free(J), free(R0);
  return s;
}
