/* init.c - a fit's start from the data (optimize.init = inverse): the
 * equation-error estimate of the DIDIM scheme (Janot, Gautier, Brunot
 * 2019), taken before the output-error least squares.
 *
 * The measured motion of each rig record is smoothed and differentiated by
 * Gaussian kernels whose moments are made exact (GSL's Gaussian filter
 * does not make its second-derivative kernel sum to zero, which biases the
 * acceleration by x / h^2), the friction force is formed from the equations of
 * motion (k (v_d t - x) - m a for a spring pull, u - m a for a force
 * record, the measured force less m a for imposed motion, the table itself
 * for a steady record), and the steady Stribeck curve
 *   F sgn(v) = F_c + (F_s - F_c) exp(-(v / v_s)^2) + sigma2 |v|
 * is fitted to the sliding samples: for each v_s of a log grid the curve is
 * linear in (F_c, F_s - F_c, sigma2), fitted robustly (GSL's bisquare
 * regression, which sets aside the transients of the bristles at each
 * reversal); the v_s with the smallest robust residual scale wins.  sigma0
 * is the presliding stiffness dF/dx over the first half of each stick
 * phase.  Nothing here simulates: it costs a few milliseconds. */
#include "init_impl.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* the Gaussian's standard deviation of the smoothing, s, and the kernel's
 * half-width in standard deviations */
#define INV_SMOOTH_S 0.01
#define INV_KERNEL_SIGMAS 3.0
/* sliding: |v| above this fraction of the record's largest speed */
#define INV_SLIDE 0.01
/* sticking: |v| below this fraction */
#define INV_STICK 0.002
/* a stick-slip cycle: its slip reaches this fraction of the largest speed */
#define INV_BREAK_SLIP 0.25
/* the curve is fitted to at most this many sliding samples */
#define INV_CURVE_SAMPLES 3000
/* the v_s grid: points per decade */
#define INV_VS_PER_DECADE 12

/* ---- smoothing and differentiation ------------------------------------------------ */

/* the smoothing kernels over -H..H (w0[j], w1[j], w2[j] for j in -H..H):
 * Gaussian weights of sig samples times low polynomials whose moments
 * make a parabola's value, a cubic's slope and a parabola's curvature
 * exact (a Savitzky-Golay filter with Gaussian weights) */
static void make_kernels(int H, double sig, double *w0, double *w1, double *w2) {
  double S[7] = {0};                   /* moments sum j^k g(j) */
  for (int j = -H; j <= H; j++) {
    double g = exp(-0.5 * j * j / (sig * sig)), p = 1;
    for (int q = 0; q < 7; q++, p *= j) S[q] += p * g;
  }
  /* w0 = (A + B j^2) g: sum w0 = 1, sum w0 j^2 = 0 (a parabola kept);
   * w1 = (C j + D j^3) g: sum w1 j = 1, sum w1 j^3 = 0 (a cubic's slope);
   * w2 = (j^2 - c) g scaled: sum w2 = 0, sum w2 j^2 = 2 (a parabola's curvature) */
  double d0 = S[0] * S[4] - S[2] * S[2], d1 = S[2] * S[6] - S[4] * S[4];
  double A = S[4] / d0, B = -S[2] / d0, C = S[6] / d1, D = -S[4] / d1, c = S[2] / S[0];
  double m2 = 0;
  for (int j = -H; j <= H; j++) {
    double g = exp(-0.5 * j * j / (sig * sig)), jj = (double)j * j;
    w0[j] = (A + B * jj) * g;
    w1[j] = (C * j + D * jj * j) * g;
    w2[j] = (jj - c) * g;
    m2 += w2[j] * jj;
  }
  for (int j = -H; j <= H; j++) w2[j] *= 2.0 / m2;
}

int cs_smooth_derivatives(const double *t, const double *y, int n, double width, double *y0, double *y1,
                          double *y2) {
  if (n < 8 || !(t[n - 1] > t[0])) return -1;
  double h = (t[n - 1] - t[0]) / (n - 1);
  int uniform = 1;
  for (int i = 1; i < n && uniform; i++) uniform = fabs(t[i] - t[i - 1] - h) < 1e-6 * h;
  /* the kernels over +-H samples of a Gaussian of sig samples */
  double sig = fmax(width / h, 1.0);
  int H = (int)ceil(INV_KERNEL_SIGMAS * sig);
  if (2 * H + 1 > n) H = (n - 1) / 2;
  double *w = malloc(sizeof(double) * (size_t)(3 * (2 * H + 1))), *u = malloc(sizeof(double) * (size_t)n);
  if (!w || !u) {
    free(w), free(u);
    return -1;
  }
  double *w0 = w + H, *w1 = w + 3 * H + 1, *w2 = w + 5 * H + 2;
  make_kernels(H, sig, w0, w1, w2);
  /* the samples on the uniform grid of the span (linear between them when uneven) */
  for (int i = 0, k = 0; i < n; i++) {
    double ti = t[0] + i * h;
    if (uniform) {
      u[i] = y[i];
      continue;
    }
    while (k + 2 < n && t[k + 1] < ti) k++;
    double a = (ti - t[k]) / (t[k + 1] - t[k]);
    u[i] = y[k] + fmin(fmax(a, 0.0), 1.0) * (y[k + 1] - y[k]);
  }
  double *dst[3] = {y0, y1, y2}, *ker[3] = {w0, w1, w2};
  for (int order = 0; order < 3; order++) {
    if (!dst[order]) continue;
    double scale = order == 0 ? 1.0 : order == 1 ? 1.0 / h : 1.0 / (h * h);
    for (int i = 0; i < n; i++) {
      /* at the ends the window is shifted inside (the same exact moments) */
      int ic = i < H ? H : i > n - 1 - H ? n - 1 - H : i;
      double acc = 0;
      for (int j = -H; j <= H; j++) acc += ker[order][j] * u[ic + j];
      if (order == 0 && ic != i) { /* the smoothed value extrapolated by the slope and curvature there */
        double sl = 0, d2 = 0, e = i - ic;
        for (int j = -H; j <= H; j++) sl += w1[j] * u[ic + j], d2 += w2[j] * u[ic + j];
        acc += sl * e + 0.5 * d2 * e * e;
      } else if (order == 1 && ic != i) {
        double d2 = 0;
        for (int j = -H; j <= H; j++) d2 += w2[j] * u[ic + j];
        acc += d2 * (i - ic);
      }
      dst[order][i] = acc * scale;
    }
    if (!uniform) { /* back onto the samples' own times */
      double *g = malloc(sizeof(double) * (size_t)n);
      if (!g) {
        free(w), free(u);
        return -1;
      }
      memcpy(g, dst[order], sizeof(double) * (size_t)n);
      for (int i = 0; i < n; i++) {
        double pos = (t[i] - t[0]) / h;
        int k = (int)floor(pos);
        if (k >= n - 1) k = n - 2;
        double a = pos - k;
        dst[order][i] = (1 - a) * g[k] + a * g[k + 1];
      }
      free(g);
    }
  }
  free(w), free(u);
  return 0;
}

/* ---- the samples ---------------------------------------------------------------- */

void cs_inv_samples_free(csInvSamples *s) {
  free(s->v), free(s->F), free(s->x), free(s->run), free(s->rec), free(s->speed);
  memset(s, 0, sizeof *s);
}

static int grow(csInvSamples *s, int extra) {
  if (s->n + extra <= s->cap) return 0;
  int cap = (s->n + extra) * 2;
  double *v = realloc(s->v, sizeof(double) * (size_t)cap);
  if (v) s->v = v;
  double *F = realloc(s->F, sizeof(double) * (size_t)cap);
  if (F) s->F = F;
  double *x = realloc(s->x, sizeof(double) * (size_t)cap);
  if (x) s->x = x;
  int *run = realloc(s->run, sizeof(int) * (size_t)cap);
  if (run) s->run = run;
  int *rec = realloc(s->rec, sizeof(int) * (size_t)cap);
  if (rec) s->rec = rec;
  double *sp = realloc(s->speed, sizeof(double) * (size_t)cap);
  if (sp) s->speed = sp;
  if (!v || !F || !x || !run || !rec || !sp) return -1;
  s->cap = cap;
  return 0;
}

int cs_inv_add(csInvSamples *s, const double *v, const double *F, const double *x, int n) {
  if (n <= 0) return 0;
  if (grow(s, n)) return -1;
  double vmax = 0;
  for (int i = 0; i < n; i++) vmax = fmax(vmax, fabs(v[i]));
  if (!(vmax > 0)) return 0;
  int run = -1, stuck = 0;
  for (int i = 0; i < n; i++) {
    if (!isfinite(v[i]) || !isfinite(F[i])) continue;
    int k = s->n++;
    s->F[k] = F[i];
    s->x[k] = x ? x[i] : NAN;
    s->run[k] = -1;
    s->rec[k] = s->nrec;
    s->speed[k] = fabs(v[i]) / vmax;
    /* slide or stick, relative to this record's largest speed */
    s->v[k] = fabs(v[i]) > INV_SLIDE * vmax ? v[i] : fabs(v[i]) < INV_STICK * vmax ? 0.0 : NAN;
    if (x && s->v[k] == 0.0) {
      if (!stuck) run = s->nruns++;
      s->run[k] = run;
      stuck = 1;
    } else {
      stuck = 0;
    }
  }
  s->nrec++;
  return 0;
}

/* ---- the Stribeck curve ---------------------------------------------------------- */

/* the robust fit at one v_s: its residual scale (inf: none), the curve into out */
typedef struct {
  int np, fixed;
  double fs_fixed, *va;
  gsl_matrix *X, *cov;
  gsl_vector *y, *yy, *c;
  gsl_multifit_robust_workspace *w;
} curve_ctx;

static double curve_at(curve_ctx *k, double vs, double out[4]) {
  for (int i = 0; i < k->np; i++) {
    double r = k->va[i] / vs, e = exp(-r * r);
    if (k->fixed) {
      gsl_matrix_set(k->X, (size_t)i, 0, 1.0 - e);
      gsl_matrix_set(k->X, (size_t)i, 1, k->va[i]);
      gsl_vector_set(k->yy, (size_t)i, gsl_vector_get(k->y, (size_t)i) - k->fs_fixed * e);
    } else {
      gsl_matrix_set(k->X, (size_t)i, 0, 1.0);
      gsl_matrix_set(k->X, (size_t)i, 1, e);
      gsl_matrix_set(k->X, (size_t)i, 2, k->va[i]);
    }
  }
  int f = gsl_multifit_robust(k->X, k->fixed ? k->yy : k->y, k->c, k->cov, k->w);
  if (f != GSL_SUCCESS && f != GSL_EMAXITER) return INFINITY;
  gsl_multifit_robust_stats stats = gsl_multifit_robust_statistics(k->w);
  double fc = gsl_vector_get(k->c, 0), fs = k->fixed ? k->fs_fixed : fc + gsl_vector_get(k->c, 1);
  double s2 = gsl_vector_get(k->c, k->fixed ? 1 : 2);
  if (!(fc > 0) || !(fs > 0) || !isfinite(stats.sigma)) return INFINITY;
  out[0] = fc, out[1] = fs, out[2] = vs, out[3] = s2;
  return stats.sigma;
}

int cs_inv_stribeck(const csInvSamples *s, double vs_lo, double vs_hi, double fs_fixed, double out[4]) {
  gsl_set_error_handler_off(); /* GSL reports by status codes, never aborts */
  int m = 0;
  for (int i = 0; i < s->n; i++) m += isfinite(s->v[i]) && s->v[i] != 0.0;
  if (m < 10 || !(vs_lo > 0) || !(vs_hi >= vs_lo)) return -1;
  /* at most INV_CURVE_SAMPLES samples, evenly taken (the robust regression
   * is iterated at every v_s tried) */
  int stride = m > INV_CURVE_SAMPLES ? (m + INV_CURVE_SAMPLES - 1) / INV_CURVE_SAMPLES : 1, p = 0;
  curve_ctx k = {(m + stride - 1) / stride, isfinite(fs_fixed), fs_fixed, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
  /* F_s free: (F_c, F_s - F_c, sigma2); fixed: (F_c, sigma2) of
   * F sgn(v) - F_s e = F_c (1 - e) + sigma2 |v| */
  size_t P = k.fixed ? 2 : 3;
  k.X = gsl_matrix_alloc((size_t)k.np, P), k.cov = gsl_matrix_alloc(P, P);
  k.y = gsl_vector_alloc((size_t)k.np), k.yy = gsl_vector_alloc((size_t)k.np), k.c = gsl_vector_alloc(P);
  k.w = gsl_multifit_robust_alloc(gsl_multifit_robust_bisquare, (size_t)k.np, P);
  k.va = malloc(sizeof(double) * (size_t)k.np);
  int status = !k.X || !k.cov || !k.y || !k.yy || !k.c || !k.w || !k.va ? -1 : 0;
  for (int i = 0, q = 0; !status && i < s->n; i++) {
    if (!(isfinite(s->v[i]) && s->v[i] != 0.0)) continue;
    if (q++ % stride) continue;
    k.va[p] = fabs(s->v[i]);
    gsl_vector_set(k.y, (size_t)p, copysign(1.0, s->v[i]) * s->F[i]);
    p++;
  }
  /* a log grid of v_s, then golden sections between the best point's neighbours */
  double best = INFINITY, cur[4], lv = log(vs_lo), span = log(vs_hi / vs_lo);
  int G = (int)ceil(span / log(10.0) * INV_VS_PER_DECADE), gbest = -1;
  if (G < 1) G = 1;
  for (int g = 0; !status && g <= G && (span > 0 || g == 0); g++) {
    double f = curve_at(&k, exp(lv + span * g / G), cur);
    if (f < best) best = f, gbest = g, memcpy(out, cur, sizeof cur);
  }
  if (!status && gbest >= 0 && span > 0) {
    const double gr = 0.5 * (sqrt(5.0) - 1.0);
    double a = lv + span * (gbest > 0 ? gbest - 1 : 0) / G, b = lv + span * (gbest < G ? gbest + 1 : G) / G;
    for (int it = 0; it < 25 && b - a > 1e-4; it++) {
      double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
      double f1 = curve_at(&k, exp(x1), cur);
      if (f1 < best) best = f1, memcpy(out, cur, sizeof cur);
      double f2 = curve_at(&k, exp(x2), cur);
      if (f2 < best) best = f2, memcpy(out, cur, sizeof cur);
      if (f1 < f2) b = x2;
      else a = x1;
    }
  }
  gsl_matrix_free(k.X), gsl_matrix_free(k.cov), gsl_vector_free(k.y), gsl_vector_free(k.yy), gsl_vector_free(k.c);
  if (k.w) gsl_multifit_robust_free(k.w);
  free(k.va);
  return status || !isfinite(best) ? -1 : 0;
}

/* ---- the stick phases: breakaway and presliding stiffness ----------------------- */

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* the stick runs of s, each [first, end) with at least `min` samples, into
 * a[], b[]; their count */
static int stick_runs(const csInvSamples *s, int min, int *a, int *b) {
  int nr = 0;
  for (int i = 0; i < s->n;) {
    int r = s->run[i], j = i + 1;
    if (r < 0) {
      i++;
      continue;
    }
    while (j < s->n && s->run[j] == r) j++;
    if (j - i >= min) a[nr] = i, b[nr] = j, nr++;
    i = j;
  }
  return nr;
}

int cs_inv_breakaway(const csInvSamples *s, double *fs) {
  int *a = malloc(sizeof(int) * (size_t)(s->nruns + 1)), *b = malloc(sizeof(int) * (size_t)(s->nruns + 1));
  double *f = malloc(sizeof(double) * (size_t)(s->nruns + 1));
  int nr = a && b && f ? stick_runs(s, 10, a, b) : 0, m = 0;
  /* a stick-slip cycle, from a stick phase to the next one of the same
   * record: its largest |F| is the load that broke the mass away (the
   * friction falls towards F_c once it slides) */
  for (int k = 0; k + 1 < nr; k++) {
    if (s->rec[a[k]] != s->rec[a[k + 1]]) continue;
    double top = 0, fastest = 0;
    for (int i = a[k]; i < a[k + 1]; i++) {
      top = fmax(top, fabs(s->F[i]));
      fastest = fmax(fastest, s->speed[i]);
    }
    if (fastest > INV_BREAK_SLIP) f[m++] = top; /* a slip, not a creep */
  }
  int ok = m > 0;
  if (ok) *fs = median(f, m);
  free(a), free(b), free(f);
  return ok ? 0 : -1;
}

int cs_inv_stiffness(const csInvSamples *s, double fs, double *sigma0) {
  int *a = malloc(sizeof(int) * (size_t)(s->nruns + 1)), *b = malloc(sizeof(int) * (size_t)(s->nruns + 1));
  double *g = malloc(sizeof(double) * (size_t)(s->nruns + 1));
  int nr = a && b && g && fs > 0 ? stick_runs(s, 20, a, b) : 0, m = 0;
  /* while stuck, v ~ 0 and g(v) ~ F_s: dz/dx = 1 - sigma0 z / F_s, so
   * F = sigma0 z goes from F_p to F_q over x_p .. x_q with
   * sigma0 (x_q - x_p) = F_s ln((F_s - F_p) / (F_s - F_q)) (loading in +x;
   * mirrored for -x); p and q at 10 % and 60 % of the run */
  for (int k = 0; k < nr; k++) {
    int p = a[k] + (b[k] - a[k]) / 10, q = a[k] + 6 * (b[k] - a[k]) / 10;
    double dir = s->x[q] >= s->x[p] ? 1.0 : -1.0;
    double Fp = dir * s->F[p], Fq = dir * s->F[q], dx = dir * (s->x[q] - s->x[p]);
    if (!(dx > 0) || !(Fq > Fp) || !(Fq < fs)) continue;
    double v = fs * log((fs - Fp) / (fs - Fq)) / dx;
    if (v > 0 && isfinite(v)) g[m++] = v;
  }
  int ok = m > 0;
  if (ok) *sigma0 = median(g, m);
  free(a), free(b), free(g);
  return ok ? 0 : -1;
}

/* ---- the records ---------------------------------------------------------------- */

/* linear interpolation of (tt, yy) (n samples, increasing) at t, held outside */
static double at_time(const double *tt, const double *yy, int n, double t, int *k) {
  if (t <= tt[0]) return yy[0];
  if (t >= tt[n - 1]) return yy[n - 1];
  while (*k > 0 && tt[*k] > t) (*k)--;
  while (*k + 2 < n && tt[*k + 1] <= t) (*k)++;
  double a = (t - tt[*k]) / (tt[*k + 1] - tt[*k]);
  return yy[*k] + a * (yy[*k + 1] - yy[*k]);
}

static int channel_of(const csRecord *rec, int sim) {
  for (int c = 0; c < rec->nch; c++)
    if (rec->ch[c].sim == sim) return c;
  return -1;
}

/* the present samples of channel c: their times and values; their count */
static int channel_samples(const csRecord *rec, int c, double *t, double *y) {
  int m = 0;
  for (int i = 0; i < rec->nrows; i++) {
    double v = cs_record_value(rec, c, i);
    if (isnan(v)) continue;
    t[m] = rec->t[i], y[m] = v;
    m++;
  }
  return m;
}

/* one record's friction samples into s: 1 when it gave some, 0 when its
 * kind or channels give none, -1 when out of memory */
static int record_samples(const csRecord *rec, csInvSamples *s) {
  const csRecordKindInfo *ki = cs_record_kind(rec->kind);
  if (!ki || rec->kind == CS_REC_CRANE || rec->role != CS_ROLE_FIT) return 0;
  const csRig *rig = &rec->model->rig;
  int n = rec->nrows > rec->ndrive ? rec->nrows : rec->ndrive;
  double *t = malloc(sizeof(double) * (size_t)(n + 1)), *y = malloc(sizeof(double) * (size_t)(n + 1));
  double *x = malloc(sizeof(double) * (size_t)(n + 1)), *v = malloc(sizeof(double) * (size_t)(n + 1));
  double *a = malloc(sizeof(double) * (size_t)(n + 1)), *F = malloc(sizeof(double) * (size_t)(n + 1));
  double *dv = malloc(sizeof(double) * (size_t)(n + 1));
  int got = 0, fail = !t || !y || !x || !v || !a || !F || !dv;
  int cF = channel_of(rec, CS_RIG_F), cx = channel_of(rec, CS_RIG_X), cv = channel_of(rec, CS_RIG_V);
  int cu = channel_of(rec, CS_RIG_U), m = 0, k = 0;
  if (!fail && rec->kind == CS_REC_RIG_STEADY && cF >= 0) {
    m = channel_samples(rec, cF, t, F); /* t holds the speeds */
    got = m > 0 && cs_inv_add(s, t, F, NULL, m) == 0;
  } else if (!fail && (rec->kind == CS_REC_RIG_VELOCITY || rec->kind == CS_REC_RIG_DISPLACEMENT) && cF >= 0 &&
             rec->ndrive >= 8) {
    /* the imposed velocity (and its rate) on the drive's samples, at the force's times */
    if (rec->kind == CS_REC_RIG_VELOCITY) {
      memcpy(dv, rec->drive, sizeof(double) * (size_t)rec->ndrive);
      fail = cs_smooth_derivatives(rec->tdrive, rec->drive, rec->ndrive, INV_SMOOTH_S, NULL, a, NULL) != 0;
    } else {
      fail = cs_smooth_derivatives(rec->tdrive, rec->drive, rec->ndrive, INV_SMOOTH_S, NULL, dv, a) != 0;
    }
    m = channel_samples(rec, cF, t, F);
    for (int i = 0; !fail && i < m; i++) {
      int k2 = k;
      v[i] = at_time(rec->tdrive, dv, rec->ndrive, t[i], &k);
      if (rec->inertia) F[i] -= rig->mass * at_time(rec->tdrive, a, rec->ndrive, t[i], &k2);
    }
    got = !fail && m > 0 && cs_inv_add(s, v, F, NULL, m) == 0;
  } else if (!fail && (rec->kind == CS_REC_RIG_SPRING || rec->kind == CS_REC_RIG_FORCE)) {
    /* the mass's motion: x measured, or v (x its integral), or for a
     * spring pull the spring force u (x = v_d t - u / k) */
    int pull = rec->kind == CS_REC_RIG_SPRING;
    if (cx >= 0) m = channel_samples(rec, cx, t, y);
    else if (cv >= 0) m = channel_samples(rec, cv, t, y);
    else if (pull && cu >= 0 && rig->spring > 0) {
      m = channel_samples(rec, cu, t, y);
      for (int i = 0; i < m; i++) y[i] = rig->pull_speed * t[i] - y[i] / rig->spring;
    }
    if (m >= 8 && (cx >= 0 || cv < 0)) {
      fail = cs_smooth_derivatives(t, y, m, INV_SMOOTH_S, x, v, a) != 0;
    } else if (m >= 8) { /* v measured: x by the trapezoid rule from 0 */
      fail = cs_smooth_derivatives(t, y, m, INV_SMOOTH_S, v, a, NULL) != 0;
      x[0] = 0;
      for (int i = 1; !fail && i < m; i++) x[i] = x[i - 1] + 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
    }
    for (int i = 0; !fail && i < m; i++) {
      double u = pull ? rig->spring * (rig->pull_speed * t[i] - x[i])
                      : (rec->ndrive > 0 ? at_time(rec->tdrive, rec->drive, rec->ndrive, t[i], &k) : NAN);
      F[i] = u - rig->mass * a[i];
    }
    /* only a spring pull's stick phases are the classic slow loading to
     * breakaway: a force record's mass creeps along the Stribeck curve's
     * falling branch and breaks away below F_s */
    got = !fail && m >= 8 && cs_inv_add(s, v, F, pull ? x : NULL, m) == 0;
  }
  free(t), free(y), free(x), free(v), free(a), free(F), free(dv);
  return fail ? -1 : got;
}

static int var_index(const csStudy *st, const char *name) {
  for (int j = 0; j < st->nvars; j++)
    if (strcmp(st->var[j].param->name, name) == 0) return j;
  return -1;
}

static double clamp_to(const csVariable *v, double x) { return fmin(fmax(x, v->lo), v->hi); }

csStatus cs_fit_inverse_start(const csStudy *st, double *x, char *note, size_t nnote, csError *err) {
  note[0] = '\0';
  csInvSamples s;
  memset(&s, 0, sizeof s);
  int records = 0, imposed = 0;
  for (int r = 0; r < st->nrecords; r++) {
    int g = record_samples(&st->record[r], &s);
    int k = st->record[r].kind;
    imposed += g > 0 && (k == CS_REC_RIG_STEADY || k == CS_REC_RIG_VELOCITY || k == CS_REC_RIG_DISPLACEMENT);
    if (g < 0) {
      cs_inv_samples_free(&s);
      return cs_error_set(err, CS_ERR_NOMEM, "optimize.init", "out of memory");
    }
    records += g;
  }
  int jc = var_index(st, "rig.fc"), js = var_index(st, "rig.fs"), jv = var_index(st, "rig.vs");
  int j2 = var_index(st, "rig.sigma2"), j0 = var_index(st, "rig.sigma0");
  double curve[4], fs_break = NAN;
  int have_break = records > 0 && cs_inv_breakaway(&s, &fs_break) == 0;
  double vs_lo = jv >= 0 ? st->var[jv].lo : st->base->rig.lugre.v_s;
  double vs_hi = jv >= 0 ? st->var[jv].hi : st->base->rig.lugre.v_s;
  int have_curve = records > 0 && (jc >= 0 || js >= 0 || jv >= 0 || j2 >= 0) &&
                   cs_inv_stribeck(&s, fmax(vs_lo, 1e-9), fmax(vs_hi, 1e-9), have_break ? fs_break : NAN, curve) == 0;
  /* what the curve can be trusted for: all of it with a breakaway (F_s) or
   * imposed speeds swept through the Stribeck region; from force records
   * alone F_c and sigma2 only (their slides cross the region too fast),
   * F_s keeping the given start's ratio to F_c and v_s its given start */
  int whole = have_break || imposed > 0;
  if (have_curve && !whole) {
    double ratio = jc >= 0 && js >= 0 && st->var[jc].start > 0 ? st->var[js].start / st->var[jc].start : NAN;
    curve[1] = isfinite(ratio) ? ratio * curve[0] : NAN;
    curve[2] = NAN;
  }
  double sigma0 = NAN;
  int have_stiff = records > 0 && j0 >= 0 && cs_inv_stiffness(&s, have_curve ? curve[1] : fs_break, &sigma0) == 0;
  size_t len = 0;
  if (have_curve || have_stiff)
    len += (size_t)snprintf(note, nnote, "the start from the data (inverse model over %d record%s):", records,
                            records > 1 ? "s" : "");
  const int jj[4] = {jc, js, jv, j2};
  for (int q = 0; q < 4 && have_curve; q++)
    if (jj[q] >= 0 && isfinite(curve[q])) {
      x[jj[q]] = clamp_to(&st->var[jj[q]], curve[q]);
      if (len < nnote)
        len += (size_t)snprintf(note + len, nnote - len, " %s %.4g", st->var[jj[q]].param->name, x[jj[q]]);
    }
  if (have_stiff) {
    x[j0] = clamp_to(&st->var[j0], sigma0);
    if (len < nnote) len += (size_t)snprintf(note + len, nnote - len, " rig.sigma0 %.4g (presliding)", x[j0]);
  }
  if (have_break && (have_curve || have_stiff) && len < nnote)
    len += (size_t)snprintf(note + len, nnote - len, "; F_s from the breakaway of the stick-slip cycles");
  else if (have_curve && !whole && len < nnote)
    len += (size_t)snprintf(note + len, nnote - len, "; F_s at the given start's ratio to F_c, v_s as given");
  cs_inv_samples_free(&s);
  return CS_OK;
}
