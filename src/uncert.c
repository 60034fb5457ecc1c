/* uncert.c - what the data say about the fitted parameters: the Jacobian
 * of the weighted residuals at the optimum (central differences, in
 * parallel), the standard errors s^2 (J^T J)^-1 and the parameters the
 * data do not determine. */
#include "optim_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cs_linalg.h"

csStatus cs_uncertainty(const csStudy *st, const double *ubest, int threads,
                            const volatile int *cancel, csOptimReport *rep, csError *err) {
  int n = st->nvars, N = cs_fit_count(&st->fit);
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
    csEvaluator e;
    int ok = cs_eval_init(&e, st, cancel);
#pragma omp for schedule(dynamic, 1)
    for (int k = 0; k < 2 * n + 1; k++) {
      if (!ok) { bad = 1; continue; }
      double u[CS_MAX_VARS], x[CS_MAX_VARS];
      memcpy(u, ubest, sizeof(double) * (size_t)n);
      int j = k / 2, sign = k % 2 ? 1 : -1;
      double h = 1e-4 * (cs_var_u(&st->var[j], st->var[j].hi) - cs_var_u(&st->var[j], st->var[j].lo));
      if (k < 2 * n) u[j] += sign * h;
      for (int i = 0; i < n; i++) x[i] = cs_var_x(&st->var[i], u[i]);
      csOutcome o;
      cs_eval_at(&e, x, 0, &o, NULL);
      if (!o.ok) { bad = 1; continue; }
      if (k == 2 * n) memcpy(r0, e.res, sizeof(double) * (size_t)N);
      else
        for (int i = 0; i < N; i++) {
#pragma omp atomic
          J[(size_t)i * (size_t)n + (size_t)j] += sign * e.res[i] / (2 * h);
        }
    }
    cs_eval_free(&e);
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
    cs_sym_eigen(n, JtJ, V, lam);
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
      double su = sqrt(s2 * var), x = cs_var_x(&st->var[j], ubest[j]);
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

