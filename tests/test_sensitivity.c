/* test_sensitivity.c - the estimators outside the crane: Sobol indices and
 * Morris effects of the Ishigami function (a = 7, b = 0.1) against their
 * exact values, correlated normal draws against the covariance they come
 * from, the distributions' quantiles. */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "cs_math.h"
#include "cs_sensitivity.h"


/* Ishigami on [-pi, pi]^3 from the unit cube */
static double ishigami(const double *u) {
  double x1 = -CS_PI + 2 * CS_PI * u[0], x2 = -CS_PI + 2 * CS_PI * u[1], x3 = -CS_PI + 2 * CS_PI * u[2];
  return sin(x1) + 7 * sin(x2) * sin(x2) + 0.1 * pow(x3, 4) * sin(x1);
}

/* the indices at n samples; the widths of the intervals into w[6] */
static void sobol_at(int n, csSobolIndex *idx, double *w) {
  int k = 3, rows = n * (k + 2);
  double *u = malloc(sizeof(double) * (size_t)rows * k), *y = malloc(sizeof(double) * (size_t)rows);
  csError err;
  CHECK(cs_sobol_design(n, k, u, &err) == CS_OK, "sobol design: %s", err.msg);
  for (int r = 0; r < rows; r++) y[r] = ishigami(u + (size_t)r * k);
  int used = 0;
  CHECK(cs_sobol_indices(n, k, y, 1000, 42, idx, &used, &err) == CS_OK, "sobol indices: %s", err.msg);
  CHECK(used == n, "sobol rests on %d of %d samples", used, n);
  for (int i = 0; i < 3; i++) w[i] = idx[i].s1_hi - idx[i].s1_lo, w[3 + i] = idx[i].st_hi - idx[i].st_lo;
  free(u), free(y);
}

static void test_sobol(void) {
  /* exact: V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2 */
  double a = 7, b = 0.1, V = a * a / 8 + b * pow(CS_PI, 4) / 5 + b * b * pow(CS_PI, 8) / 18 + 0.5;
  double V1 = 0.5 * pow(1 + b * pow(CS_PI, 4) / 5, 2), V2 = a * a / 8, V13 = b * b * pow(CS_PI, 8) * (1.0 / 18 - 1.0 / 50);
  double S1[3] = {V1 / V, V2 / V, 0}, ST[3] = {(V1 + V13) / V, V2 / V, V13 / V};
  CHECK(fabs(S1[0] - 0.314) < 5e-4 && fabs(S1[1] - 0.442) < 5e-4 && fabs(ST[2] - 0.244) < 5e-4,
        "exact Ishigami indices %g %g %g", S1[0], S1[1], ST[2]);
  csSobolIndex idx[3], small[3];
  double w[6], ws[6];
  sobol_at(4096, idx, w);
  sobol_at(1024, small, ws);
  for (int i = 0; i < 3; i++) {
    NOTE("Ishigami N = 4096: S1[%d] = %.3f (95 %%: %.3f..%.3f, exact %.3f), ST[%d] = %.3f (%.3f..%.3f, exact %.3f)", i + 1,
         idx[i].s1, idx[i].s1_lo, idx[i].s1_hi, S1[i], i + 1, idx[i].st, idx[i].st_lo, idx[i].st_hi, ST[i]);
    CHECK(idx[i].s1_lo <= S1[i] && S1[i] <= idx[i].s1_hi, "S1[%d] = %g: exact %g outside %g..%g", i + 1, idx[i].s1,
          S1[i], idx[i].s1_lo, idx[i].s1_hi);
    CHECK(idx[i].st_lo <= ST[i] && ST[i] <= idx[i].st_hi, "ST[%d] = %g: exact %g outside %g..%g", i + 1, idx[i].st,
          ST[i], idx[i].st_lo, idx[i].st_hi);
    CHECK(fabs(idx[i].s1 - S1[i]) < 0.03 && fabs(idx[i].st - ST[i]) < 0.03, "index %d off: S1 %g, ST %g", i + 1,
          idx[i].s1, idx[i].st);
  }
  /* the intervals shrink as 1/sqrt(N): a quarter of the samples, twice the width */
  double ratio = 0;
  for (int j = 0; j < 6; j++) ratio += ws[j] / w[j] / 6;
  NOTE("interval widths N = 1024 over N = 4096: %.2f on average (1/sqrt(N): 2)", ratio);
  CHECK(ratio > 1.6 && ratio < 2.5, "interval widths shrink by %g from N = 1024 to 4096, not about 2", ratio);
  for (int j = 0; j < 6; j++) CHECK(ws[j] / w[j] > 1.3 && ws[j] / w[j] < 3.0, "width ratio %d: %g", j, ws[j] / w[j]);
  /* the design: row 2 + i of a sample is A with column i from B */
  {
    int n = 16, k = 4, bad = 0;
    double *u = malloc(sizeof(double) * (size_t)n * (k + 2) * k);
    csError err;
    cs_sobol_design(n, k, u, &err);
    for (int j = 0; j < n; j++)
      for (int i = 0; i < k; i++)
        for (int c = 0; c < k; c++) {
          const double *s = u + (size_t)j * (k + 2) * k, *ab = s + (size_t)(2 + i) * k;
          bad += ab[c] != (c == i ? s[k + c] : s[c]);
          bad += !(s[c] > 0 && s[c] < 1);
        }
    CHECK(bad == 0, "%d entries of the Saltelli design are not A with one column of B, inside (0, 1)", bad);
    free(u);
  }
  /* a failed case drops its whole sample */
  {
    int n = 64, k = 3, rows = n * (k + 2), used = 0;
    double *u = malloc(sizeof(double) * (size_t)rows * k), *y = malloc(sizeof(double) * (size_t)rows);
    csError err;
    cs_sobol_design(n, k, u, &err);
    for (int r = 0; r < rows; r++) y[r] = ishigami(u + (size_t)r * k);
    y[7] = NAN, y[3 * (k + 2) + 4] = NAN;
    cs_sobol_indices(n, k, y, 100, 1, idx, &used, &err);
    CHECK(used == n - 2, "two failed cases leave %d samples, not %d", used, n - 2);
    CHECK(isfinite(idx[0].s1) && isfinite(idx[2].st_hi), "indices without the failed samples are finite");
    free(u), free(y);
  }
}

/* E|EE_i| over the level grid by enumeration: every pair of levels Delta
 * apart for x_i, every level of the others */
static double morris_exact(int i, int p) {
  double sum = 0, d = (double)p / (2 * (p - 1));
  int cnt = 0, half = p / 2;
  for (int l = 0; l + half < p; l++)
    for (int a = 0; a < p; a++)
      for (int b = 0; b < p; b++) {
        double u0[3], u1[3];
        int o[2] = {a, b};
        for (int j = 0, q = 0; j < 3; j++) {
          if (j == i) u0[j] = (double)l / (p - 1), u1[j] = (double)(l + half) / (p - 1);
          else u0[j] = u1[j] = (double)o[q++] / (p - 1);
        }
        sum += fabs(ishigami(u1) - ishigami(u0)) / d;
        cnt++;
      }
  return sum / cnt;
}

static void test_morris(void) {
  int r = 2000, k = 3, p = 4, rows = r * (k + 1);
  double *u = malloc(sizeof(double) * (size_t)rows * k), *y = malloc(sizeof(double) * (size_t)rows);
  csError err;
  CHECK(cs_morris_design(r, k, p, 7, u, &err) == CS_OK, "morris design: %s", err.msg);
  for (int q = 0; q < rows; q++) y[q] = ishigami(u + (size_t)q * k);
  csMorrisEffect eff[3];
  CHECK(cs_morris_effects(r, k, u, y, eff, &err) == CS_OK, "morris effects: %s", err.msg);
  double want[3] = {7.70, 7.88, 6.25};
  for (int i = 0; i < 3; i++) {
    double ex = morris_exact(i, p);
    NOTE("Morris p = 4, r = %d: mu*[%d] = %.3f +- %.3f (exact over the grid %.3f), sigma %.3f", r, i + 1,
         eff[i].mu_star, eff[i].se_mu_star, ex, eff[i].sigma);
    CHECK(fabs(ex - want[i]) < 0.02, "exact mu*[%d] = %g, not about %g", i + 1, ex, want[i]);
    CHECK(fabs(eff[i].mu_star - ex) <= 4 * eff[i].se_mu_star + 1e-9, "mu*[%d] = %g, %g standard errors from %g", i + 1,
          eff[i].mu_star, fabs(eff[i].mu_star - ex) / eff[i].se_mu_star, ex);
    CHECK(eff[i].count == r, "mu*[%d] rests on %d effects", i + 1, eff[i].count);
  }
  /* each step moves one input by +-Delta, all on the grid */
  int bad = 0;
  for (int t = 0; t < r; t++)
    for (int c = 0; c < k; c++) {
      int moved = 0;
      for (int i = 0; i < k; i++) {
        double a = u[((size_t)t * (k + 1) + c) * k + i], b = u[((size_t)t * (k + 1) + c + 1) * k + i];
        if (a != b) moved++, bad += fabs(fabs(b - a) - 2.0 / 3.0) > 1e-12;
      }
      bad += moved != 1;
    }
  CHECK(bad == 0, "%d Morris steps are not one input by Delta", bad);
  free(u), free(y);
}

static void test_mvn(void) {
  int n = 10000, k = 3;
  double mean[3] = {0.12, 0.2, -3}, sd[3] = {0.004, 0.01, 0.5};
  double corr[9] = {1, -0.8, 0.3, -0.8, 1, 0.1, 0.3, 0.1, 1};
  double *x = malloc(sizeof(double) * (size_t)n * k);
  csError err;
  for (int lhs = 0; lhs < 2; lhs++) {
    CHECK(cs_mvn_draws(n, k, mean, sd, corr, lhs, 99, x, &err) == CS_OK, "mvn draws: %s", err.msg);
    double m[3] = {0}, s[3] = {0}, c[9] = {0};
    for (int p = 0; p < n; p++)
      for (int i = 0; i < k; i++) m[i] += x[p * k + i] / n;
    for (int p = 0; p < n; p++)
      for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++) c[i * k + j] += (x[p * k + i] - m[i]) * (x[p * k + j] - m[j]) / (n - 1);
    for (int i = 0; i < k; i++) s[i] = sqrt(c[i * k + i]);
    for (int i = 0; i < k; i++) {
      /* sampling error: the mean sd/sqrt(n), the sd sd/sqrt(2n); 4 of them */
      CHECK(fabs(m[i] - mean[i]) < 4 * sd[i] / sqrt(n), "%s: mean %d %g, want %g", lhs ? "lhs" : "random", i, m[i], mean[i]);
      CHECK(fabs(s[i] - sd[i]) < 4 * sd[i] / sqrt(2.0 * n), "%s: sd %d %g, want %g", lhs ? "lhs" : "random", i, s[i], sd[i]);
      for (int j = 0; j < i; j++) {
        double r = c[i * k + j] / (s[i] * s[j]), want = corr[i * k + j];
        CHECK(fabs(r - want) < 4 * (1 - want * want) / sqrt(n), "%s: corr %d,%d %g, want %g", lhs ? "lhs" : "random", i, j,
              r, want);
      }
    }
    if (lhs) NOTE("10000 lhs draws: means %.5g %.5g %.5g, sds %.4g %.4g %.4g", m[0], m[1], m[2], s[0], s[1], s[2]);
  }
  double bad[9] = {1, 1.2, 0, 1.2, 1, 0, 0, 0, 1};
  CHECK(cs_mvn_draws(10, 3, mean, sd, bad, 0, 1, x, &err) == CS_ERR_INVALID, "a correlation above 1 is refused");
  free(x);
}

static void test_dist(void) {
  int kind = -1;
  CHECK(cs_dist_find("triangular", &kind) && kind == CS_DIST_TRIANGULAR, "triangular in the table");
  CHECK(!cs_dist_find("gamma", NULL), "no gamma");
  double n[2] = {10, 2}, ln[2] = {100, 2}, tr[3] = {0, 1, 4}, r[2] = {1, 3};
  CHECK(fabs(cs_dist_quantile(CS_DIST_NORMAL, n, 0.975) - (10 + 2 * 1.959964)) < 1e-5, "normal quantile");
  CHECK(fabs(cs_dist_quantile(CS_DIST_LOGNORMAL, ln, 0.5) - 100) < 1e-9, "lognormal median");
  CHECK(fabs(cs_dist_quantile(CS_DIST_LOGNORMAL, ln, 0.841344746) - 200) < 1e-5, "lognormal: one geometric sd up");
  CHECK(fabs(cs_dist_quantile(CS_DIST_TRIANGULAR, tr, 0.25) - 1) < 1e-12, "triangular: the mode at F = 1/4");
  CHECK(fabs(cs_dist_quantile(CS_DIST_TRIANGULAR, tr, 1) - 4) < 1e-12, "triangular: hi");
  CHECK(fabs(cs_dist_quantile(CS_DIST_UNIFORM, r, 0.5) - 2) < 1e-12, "uniform");
  double bad[3] = {0, 5, 4};
  CHECK(cs_dist_check(CS_DIST_TRIANGULAR, bad) != NULL, "a mode beyond hi is refused");
  double v[5] = {5, 1, 4, 2, 3};
  cs_sort(v, 5);
  CHECK(cs_quantile_sorted(v, 5, 0.5) == 3 && fabs(cs_quantile_sorted(v, 5, 0.025) - 1.1) < 1e-12, "quantiles");
}

int main(void) {
  test_dist();
  test_sobol();
  test_morris();
  test_mvn();
  return check_done("test_sensitivity");
}
