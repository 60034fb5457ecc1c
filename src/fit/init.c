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

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cs_friction.h"
#include "cs_rig.h"

/* the Gaussian's standard deviation of the smoothing, s, and the kernel's
 * half-width in standard deviations */
#define INV_SMOOTH_S 0.01
/* shooting: a stick phase of at least this many samples, at most this many
 * cycles, the integrator's tolerance (no tighter than the records'), the
 * difference step in the logarithms, the iterations, a failed cycle's residuals */
#define INV_SHOOT_MIN_STICK 20
#define INV_SHOOT_SEGMENTS 8
#define INV_SHOOT_RTOL 1e-8
#define INV_SHOOT_STEP 1e-4
#define INV_SHOOT_ITER 40
#define INV_SHOOT_FAILED 1e8
/* the cycles with their start states free: the integrator's tolerances
 * (rig.atol this times x's noise), the states' difference step in noise
 * units */
#define INV_FREE_RTOL 1e-12
#define INV_FREE_ATOL 1e-7
#define INV_FREE_STEP 0.1
/* ... taken when the cycles from their measured starts are further from
 * the data than this (RMS, noise units): nearer, nothing is left to gain */
#define INV_FREE_ABOVE 1.5
/* ... and at most this many iterations (each n + 3 cycles simulations) */
#define INV_FREE_ITER 20
/* the ringing after each re-stick of a spring pull (ring_fit): its end
 * where |v| passes this fraction of the record's largest speed (a slip
 * begins), the first window this many presliding periods 2 pi sqrt(m /
 * sigma0), each next one twice as long, at most this many windows, and at
 * most this many iterations in each */
#define INV_RING_END 0.02
#define INV_RING_PERIODS 2.0
#define INV_RING_WINDOWS 8
#define INV_RING_ITER 20
/* ... and the growth stops at a window whose RMS residual rises by more
 * than this factor over the last one's, or passes INV_FREE_ABOVE */
#define INV_RING_RISE 1.1
/* ... and it is taken only when the first window's damping ratio (sigma1
 * + sigma2) / (2 sqrt(sigma0 m)) is below this: a ringing of more than
 * about 3 periods */
#define INV_RING_ZETA 0.05
/* the ringing's period from the measured motion (ring_period): the
 * autocorrelation, pooled over the re-sticks, of the motion less a cubic
 * over windows of this many periods (the creep is no cubic over longer
 * ones, measured), the period taken again from its own windows at most
 * this many times, until it moves by less than a sample; taken when its
 * autocorrelation peak is at least this */
#define INV_PERIOD_WINDOW 8.0
#define INV_PERIOD_ITER 5
#define INV_PERIOD_PEAK 0.1
/* ... and when the mean F / F_s at the re-sticks, which its bilinear
 * correction takes, is below this (the correction grows without bound
 * towards 1) */
#define INV_PERIOD_RMAX 0.9
/* the cycles' simulations on at most this many threads */
#define INV_SHOOT_SLOTS 8
/* the scale of a cycle's force extremes in their residuals, relative */
#define INV_FEATURE_REL 1e-4
/* the profile over v_s of a spring pull (vs_profile): points per decade,
 * decades either side of the curve's estimate, the features' iterations */
#define INV_GRID_VS 3
#define INV_GRID_VS_SPAN 2.0
#define INV_GRID_ITER 4
#define INV_GRID_GOLDEN 4
#define INV_KERNEL_SIGMAS 3.0
/* sliding: |v| above this fraction of the record's largest speed */
#define INV_SLIDE 0.01
/* sticking: |v| below this fraction */
#define INV_STICK 0.002
/* a stick-slip cycle: its slip reaches this fraction of the largest speed */
#define INV_BREAK_SLIP 0.25
/* the curve is fitted to at most this many sliding samples */
#define INV_CURVE_SAMPLES 1000
/* the v_s grid: points per decade */
#define INV_VS_PER_DECADE 12
/* the law along imposed motion: the velocity's change in one substep of
 * the bristle state at most this many v_s, at most this many substeps
 * in a sample interval */
#define DYN_SUBSTEP_VS 0.2
#define DYN_SUBSTEPS 16
/* ... and the iterations of its fine pass (from the coarse pass's end) */
#define DYN_FINE_ITER 30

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

/* the robust fit at one v_s: its residual scale (inf: none), the curve
 * into out; the samples (va, y) shared, the rest one thread's own */
typedef struct {
  int np, fixed;
  double fs_fixed;
  const double *va;
  const gsl_vector *y;
  gsl_matrix *X, *cov;
  gsl_vector *yy, *c;
  gsl_multifit_robust_workspace *w;
} curve_ctx;

static void curve_free(curve_ctx *k) {
  if (k->X) gsl_matrix_free(k->X);
  if (k->cov) gsl_matrix_free(k->cov);
  if (k->yy) gsl_vector_free(k->yy);
  if (k->c) gsl_vector_free(k->c);
  if (k->w) gsl_multifit_robust_free(k->w);
  k->X = k->cov = NULL, k->yy = k->c = NULL, k->w = NULL;
}

/* F_s free: (F_c, F_s - F_c, sigma2); fixed: (F_c, sigma2) of
 * F sgn(v) - F_s e = F_c (1 - e) + sigma2 |v|; 0, or -1 (no memory) */
static int curve_alloc(curve_ctx *k) {
  size_t P = k->fixed ? 2 : 3;
  k->X = gsl_matrix_alloc((size_t)k->np, P), k->cov = gsl_matrix_alloc(P, P);
  k->yy = gsl_vector_alloc((size_t)k->np), k->c = gsl_vector_alloc(P);
  k->w = gsl_multifit_robust_alloc(gsl_multifit_robust_bisquare, (size_t)k->np, P);
  if (k->X && k->cov && k->yy && k->c && k->w) return 0;
  curve_free(k);
  return -1;
}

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

int cs_inv_stribeck(const csInvSamples *s, double vs_lo, double vs_hi, double fs_fixed, int threads, double out[4]) {
  gsl_set_error_handler_off(); /* GSL reports by status codes, never aborts */
  int m = 0;
  for (int i = 0; i < s->n; i++) m += isfinite(s->v[i]) && s->v[i] != 0.0;
  if (m < 10 || !(vs_lo > 0) || !(vs_hi >= vs_lo)) return -1;
  /* at most INV_CURVE_SAMPLES samples, evenly taken (the robust regression
   * is iterated at every v_s tried) */
  int stride = m > INV_CURVE_SAMPLES ? (m + INV_CURVE_SAMPLES - 1) / INV_CURVE_SAMPLES : 1, p = 0;
  int np = (m + stride - 1) / stride;
  gsl_vector *y = gsl_vector_alloc((size_t)np);
  double *va = malloc(sizeof(double) * (size_t)np);
  double lv = log(vs_lo), span = log(vs_hi / vs_lo);
  int G = (int)ceil(span / log(10.0) * INV_VS_PER_DECADE);
  if (G < 1 || !(span > 0)) G = span > 0 ? 1 : 0;
  double *fg = malloc(sizeof(double) * (size_t)(G + 1)), (*og)[4] = malloc(sizeof *og * (size_t)(G + 1));
  int status = !y || !va || !fg || !og ? -1 : 0;
  for (int i = 0, q = 0; !status && i < s->n; i++) {
    if (!(isfinite(s->v[i]) && s->v[i] != 0.0)) continue;
    if (q++ % stride) continue;
    va[p] = fabs(s->v[i]);
    gsl_vector_set(y, (size_t)p, copysign(1.0, s->v[i]) * s->F[i]);
    p++;
  }
  const curve_ctx shared = {np, isfinite(fs_fixed), fs_fixed, va, y, NULL, NULL, NULL, NULL, NULL};
  /* a log grid of v_s (its points on the threads, the best the first of
   * the lowest: the same whatever the thread count) */
  int failed = 0;
#pragma omp parallel num_threads(threads > 1 ? threads : 1) if (!status && G >= 8 && threads > 1)
  {
    curve_ctx k = shared;
    int ok = !status && curve_alloc(&k) == 0;
#pragma omp for schedule(static)
    for (int g = 0; g <= G; g++) fg[g] = ok ? curve_at(&k, exp(G > 0 ? lv + span * g / G : lv), og[g]) : INFINITY;
    if (!ok && !status) {
#pragma omp atomic write
      failed = 1;
    }
    curve_free(&k);
  }
  if (failed) status = -1;
  double best = INFINITY, cur[4];
  int gbest = -1;
  for (int g = 0; !status && g <= G; g++)
    if (fg[g] < best) best = fg[g], gbest = g, memcpy(out, og[g], sizeof og[g]);
  /* then golden sections between the best point's neighbours, each
   * interior point evaluated once */
  curve_ctx k = shared;
  if (!status && gbest >= 0 && span > 0 && curve_alloc(&k) == 0) {
    const double gr = 0.5 * (sqrt(5.0) - 1.0);
    double a = lv + span * (gbest > 0 ? gbest - 1 : 0) / G, b = lv + span * (gbest < G ? gbest + 1 : G) / G;
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a), f1 = NAN, f2 = NAN;
    int have1 = 0, have2 = 0;
    for (int it = 0; it < 25 && b - a > 1e-4; it++) {
      if (!have1) {
        f1 = curve_at(&k, exp(x1), cur);
        if (f1 < best) best = f1, memcpy(out, cur, sizeof cur);
      }
      if (!have2) {
        f2 = curve_at(&k, exp(x2), cur);
        if (f2 < best) best = f2, memcpy(out, cur, sizeof cur);
      }
      if (f1 < f2) b = x2, x2 = x1, f2 = f1, have2 = 1, x1 = b - gr * (b - a), have1 = 0;
      else a = x1, x1 = x2, f1 = f2, have1 = 1, x2 = a + gr * (b - a), have2 = 0;
    }
    curve_free(&k);
  }
  gsl_vector_free(y);
  free(va), free(fg), free(og);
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

/* ---- the dynamic equation error: the LuGre law along the measured motion ---------- */

void cs_inv_tracks_free(csInvTracks *k) {
  free(k->t), free(k->v), free(k->F), free(k->first);
  memset(k, 0, sizeof *k);
}

int cs_inv_track_add(csInvTracks *k, const double *t, const double *v, const double *F, int n) {
  int m = 0;
  for (int i = 0; i < n; i++) m += isfinite(t[i]) && isfinite(v[i]) && isfinite(F[i]);
  if (m < 8) return 0;
  if (k->n + m > k->cap) {
    int cap = 2 * (k->n + m);
    double *a = realloc(k->t, sizeof(double) * (size_t)cap);
    if (a) k->t = a;
    double *b = realloc(k->v, sizeof(double) * (size_t)cap);
    if (b) k->v = b;
    double *c = realloc(k->F, sizeof(double) * (size_t)cap);
    if (c) k->F = c;
    if (!a || !b || !c) return -1;
    k->cap = cap;
  }
  int *f = realloc(k->first, sizeof(int) * (size_t)(k->ntrack + 2));
  if (!f) return -1;
  k->first = f;
  k->first[k->ntrack] = k->n;
  for (int i = 0; i < n; i++)
    if (isfinite(t[i]) && isfinite(v[i]) && isfinite(F[i])) k->t[k->n] = t[i], k->v[k->n] = v[i], k->F[k->n++] = F[i];
  k->first[++k->ntrack] = k->n;
  return 0;
}

/* theta's search coordinates: each fitted parameter q in its bounds as
 * lo + (hi - lo)(1 + sin y)/2, of its logarithm (sigma2 as it is: it may
 * be 0), so that no step leaves the bounds and none is clamped flat (a
 * clamped parameter has no slope, and the search stalls at its bound) */
typedef struct {
  const csInvTracks *k;
  int fit[6], np, idx[6];
  double theta[6], lo[6], hi[6];
  double *slope;         /* k->n: the imposed velocity's slope at each sample */
  int fine;              /* substeps (else the interval's mean velocity held) */
  int threads;           /* the Jacobian's columns on this many */
  double h_df;           /* its difference step (GSL's parameter) */
  gsl_vector *pf, *ff;   /* the last residuals dyn_f gave (ff) and where (pf) */
} dyn_ctx;

static int dyn_log(int q) { return q != 2; }
static double dyn_lo(const dyn_ctx *c, int q) { return dyn_log(q) ? log(c->lo[q]) : c->lo[q]; }
static double dyn_hi(const dyn_ctx *c, int q) { return dyn_log(q) ? log(c->hi[q]) : c->hi[q]; }

static void dyn_theta(const dyn_ctx *c, const gsl_vector *p, double th[6]) {
  memcpy(th, c->theta, sizeof c->theta);
  for (int j = 0; j < c->np; j++) {
    int q = c->idx[j];
    double a = dyn_lo(c, q), b = dyn_hi(c, q), u = a + (b - a) * 0.5 * (1.0 + sin(gsl_vector_get(p, (size_t)j)));
    th[q] = dyn_log(q) ? exp(u) : u;
    th[q] = fmin(fmax(th[q], c->lo[q]), c->hi[q]); /* rounding */
  }
}

/* theta's fitted parameters into search coordinates, strictly inside */
static void dyn_coords(const dyn_ctx *c, const double theta[6], gsl_vector *p) {
  for (int j = 0; j < c->np; j++) {
    int q = c->idx[j];
    double a = dyn_lo(c, q), b = dyn_hi(c, q), u = dyn_log(q) ? log(theta[q]) : theta[q];
    double s = b > a ? (u - a) / (b - a) : 0.5;
    s = fmin(fmax(s, 1e-6), 1 - 1e-6);
    gsl_vector_set(p, (size_t)j, asin(2 * s - 1));
  }
}

static double stribeck(const double th[6], double v) {
  double r = v / th[5];
  return th[3] + (th[4] - th[3]) * exp(-r * r);
}

static void dyn_res(const dyn_ctx *c, const gsl_vector *p, gsl_vector *res) {
  const csInvTracks *k = c->k;
  double th[6];
  dyn_theta(c, p, th);
  for (int r = 0; r < k->ntrack; r++) {
    double z = 0;
    for (int i = k->first[r]; i < k->first[r + 1]; i++) {
      double v = k->v[i], g = stribeck(th, v);
      double zdot = v - th[0] * fabs(v) * z / g;
      gsl_vector_set(res, (size_t)i, th[0] * z + th[1] * zdot + th[2] * v - k->F[i]);
      if (i + 1 == k->first[r + 1]) break;
      /* to the next sample in substeps, each with the velocity held at
       * its middle (on the cubic the simulation imposes: Hermite, the
       * slopes central differences): zdot = vm - a z is linear in z,
       * solved exactly; enough substeps that the velocity changes by at
       * most DYN_SUBSTEP_VS v_s in each (the Stribeck curve is steep there) */
      double h = k->t[i + 1] - k->t[i], dv = fabs(k->v[i + 1] - v);
      int m = c->fine && dv > DYN_SUBSTEP_VS * th[5] ? (int)fmin(ceil(dv / (DYN_SUBSTEP_VS * th[5])), DYN_SUBSTEPS) : 1;
      double d0 = h * c->slope[i], d1 = h * c->slope[i + 1], v1 = k->v[i + 1];
      for (int j = 0; j < m; j++) {
        double al = (j + 0.5) / m, a2 = al * al, a3 = a2 * al;
        double vm = !c->fine ? 0.5 * (v + v1)
                             : (2 * a3 - 3 * a2 + 1) * v + (a3 - 2 * a2 + al) * d0 + (-2 * a3 + 3 * a2) * v1 + (a3 - a2) * d1;
        double a = th[0] * fabs(vm) / stribeck(th, vm), hh = h / m;
        z = a * hh > 1e-9 ? vm / a + (z - vm / a) * exp(-a * hh) : z + vm * hh;
      }
    }
  }
}

/* the residuals at p, kept for the Jacobian there */
static int dyn_f(const gsl_vector *p, void *ctx, gsl_vector *res) {
  dyn_ctx *c = ctx;
  dyn_res(c, p, res);
  if (c->pf && c->ff) gsl_vector_memcpy(c->pf, p), gsl_vector_memcpy(c->ff, res);
  return GSL_SUCCESS;
}

/* GSL's forward differences (gsl_multifit_nlinear_df: a step of h_df |p_j|,
 * h_df where p_j is 0, the difference times the step's inverse), the same
 * to the bit, with the columns on c->threads: the base point's residuals
 * are dyn_f's last (GSL asks for the Jacobian where its last trial was
 * accepted), or taken again */
static int dyn_df(const gsl_vector *p, void *ctx, gsl_matrix *J) {
  dyn_ctx *c = ctx;
  size_t n = J->size1, P = p->size;
  gsl_vector *f0 = gsl_vector_alloc(n);
  if (!f0) return GSL_ENOMEM;
  if (c->pf && memcmp(c->pf->data, p->data, sizeof(double) * P) == 0 && p->stride == 1) gsl_vector_memcpy(f0, c->ff);
  else dyn_res(c, p, f0);
  int bad = 0;
#pragma omp parallel for num_threads(c->threads) schedule(static, 1) if (c->threads > 1) reduction(| : bad)
  for (int j = 0; j < (int)P; j++) {
    gsl_vector *q = gsl_vector_alloc(P), *fj = gsl_vector_alloc(n);
    if (!q || !fj) bad = 1;
    else {
      gsl_vector_memcpy(q, p);
      double xj = gsl_vector_get(p, (size_t)j), delta = c->h_df * fabs(xj);
      if (delta == 0.0) delta = c->h_df;
      gsl_vector_set(q, (size_t)j, xj + delta);
      dyn_res(c, q, fj);
      delta = 1.0 / delta;
      for (size_t i = 0; i < n; i++) gsl_matrix_set(J, i, (size_t)j, (gsl_vector_get(fj, i) - gsl_vector_get(f0, i)) * delta);
    }
    if (q) gsl_vector_free(q);
    if (fj) gsl_vector_free(fj);
  }
  gsl_vector_free(f0);
  return bad ? GSL_ENOMEM : GSL_SUCCESS;
}

int cs_inv_dynamic(const csInvTracks *k, const int fit[6], const double lo[6], const double hi[6], double theta[6],
                   int fine, int threads, double *rms) {
  gsl_set_error_handler_off();
  dyn_ctx c = {.k = k, .fine = fine, .threads = threads > 1 ? threads : 1};
  memcpy(c.fit, fit, sizeof c.fit), memcpy(c.theta, theta, sizeof c.theta);
  memcpy(c.lo, lo, sizeof c.lo), memcpy(c.hi, hi, sizeof c.hi);
  for (int q = 0; q < 6; q++) {
    if (!(theta[q] > 0 || (q == 2 && theta[q] >= 0))) return -1;
    if (dyn_log(q) && !(c.lo[q] > 0)) c.lo[q] = 1e-6 * theta[q]; /* a logarithm's bound */
    if (!(c.hi[q] >= c.lo[q])) c.hi[q] = c.lo[q];
    if (fit[q]) c.idx[c.np++] = q;
  }
  if (c.np == 0 || k->n < 4 * c.np) return -1;
  c.slope = malloc(sizeof(double) * (size_t)k->n);
  for (int r = 0; c.slope && r < k->ntrack; r++) /* central differences, one-sided at a track's ends */
    for (int i = k->first[r]; i < k->first[r + 1]; i++) {
      int a = i > k->first[r] ? i - 1 : i, b = i + 1 < k->first[r + 1] ? i + 1 : i;
      c.slope[i] = a == b || !(k->t[b] > k->t[a]) ? 0.0 : (k->v[b] - k->v[a]) / (k->t[b] - k->t[a]);
    }
  gsl_vector *p = gsl_vector_alloc((size_t)c.np);
  c.pf = gsl_vector_alloc((size_t)c.np), c.ff = gsl_vector_alloc((size_t)k->n);
  if (!c.pf || !c.ff) {
    if (c.pf) gsl_vector_free(c.pf);
    if (c.ff) gsl_vector_free(c.ff);
    c.pf = c.ff = NULL;
  }
  gsl_multifit_nlinear_fdf fdf = {.f = dyn_f, .df = dyn_df, .fvv = NULL, .n = (size_t)k->n, .p = (size_t)c.np,
                                  .params = &c};
  gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
  par.trs = gsl_multifit_nlinear_trs_lm;
  par.scale = gsl_multifit_nlinear_scale_more;
  c.h_df = par.h_df;
  gsl_multifit_nlinear_workspace *w =
      p && c.slope ? gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, (size_t)k->n, (size_t)c.np) : NULL;
  if (!w) {
    gsl_vector_free(p), free(c.slope);
    if (c.pf) gsl_vector_free(c.pf), gsl_vector_free(c.ff);
    return -1;
  }
  dyn_coords(&c, theta, p);
  int info = 0, status = gsl_multifit_nlinear_init(p, &fdf, w);
  double f0 = NAN, f1 = NAN;
  if (status == GSL_SUCCESS) {
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &f0);
    status = gsl_multifit_nlinear_driver(fine ? DYN_FINE_ITER : 200, 1e-10, 1e-10, 1e-12, NULL, NULL, &info, w);
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &f1);
  }
  int ok = (status == GSL_SUCCESS || status == GSL_EMAXITER || status == GSL_ENOPROG) && isfinite(f1) && f1 <= f0;
  if (ok) {
    dyn_theta(&c, gsl_multifit_nlinear_position(w), theta);
    *rms = sqrt(f1 / (double)k->n);
  }
  gsl_multifit_nlinear_free(w);
  gsl_vector_free(p), free(c.slope);
  if (c.pf) gsl_vector_free(c.pf), gsl_vector_free(c.ff);
  return ok ? 0 : -1;
}

/* ---- shooting: each cycle of a simulated mass from its measured start ----------- */

/* one cycle of a record that simulates the mass (a spring pull, a force
 * record): from the middle of a stick phase to the middle of the next, its
 * rows [i0, i1), its drive samples [k0, k1] (a force record's), and the
 * state measured at t0 (the friction force F0 = u - m a gives the bristles) */
typedef struct {
  const csRecord *rec;
  int i0, i1, k0, k1;
  int end;                     /* a ringing window's: its stick phase's end row */
  double t0, x0, v0, F0;
  double umax, umin;           /* a spring pull's: the spring force's largest
                                  (at breakaway), its smallest after (NAN: none) */
} shoot_seg;

typedef struct {
  shoot_seg *seg;
  int n, cap;
  /* the fit's work */
  int fit[6], np, idx[6], rows;
  int features;                /* 1: residuals of umax and umin, not of the samples */
  int maxiter;                 /* the fit's iterations (0: INV_SHOOT_ITER) */
  int free_states;             /* 1: each cycle's start state (x, v, z) is fitted
                                  too, 3 more search coordinates a cycle, in
                                  units of scale[] (from the measured one) */
  double scale[3];             /* x, v, z: one noise unit of x's effect */
  size_t *row0;                /* per cycle: its first residual */

  double theta[6], lo[6], hi[6];
  int threads;                 /* the cycles simulated on this many (at most INV_SHOOT_SLOTS) */
  int nslot;
  csRigSim *sim[INV_SHOOT_SLOTS];
  double (*out[INV_SHOOT_SLOTS])[CS_RIG_NOUT];
  int nout;
  double *noise;               /* per segment and channel: its noise */
  gsl_vector *pf, *ff;         /* the last residuals shoot_f gave (ff) and where (pf):
                                  the Jacobian's base point is GSL's last trial */
} shoot_list;

/* shoot_f's kept residuals dropped */
static void shoot_forget(shoot_list *L) {
  if (L->pf) gsl_vector_free(L->pf);
  if (L->ff) gsl_vector_free(L->ff);
  L->pf = L->ff = NULL;
}

/* the work of a fit freed, the cycles kept */
static void shoot_reset(shoot_list *L) {
  free(L->noise), free(L->row0);
  shoot_forget(L);
  for (int k = 0; k < INV_SHOOT_SLOTS; k++) {
    free(L->out[k]);
    if (L->sim[k]) cs_rig_sim_free(L->sim[k]);
    L->out[k] = NULL, L->sim[k] = NULL;
  }
  L->noise = NULL, L->row0 = NULL, L->nslot = 0;
}

static void shoot_free(shoot_list *L) {
  shoot_reset(L);
  free(L->seg);
  memset(L, 0, sizeof *L);
}

/* the slot (simulation and outputs) of the calling thread */
static int shoot_slot(void) {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/* the first row at or after t (rows increasing) */
static int row_at(const csRecord *rec, double t) {
  int a = 0, b = rec->nrows;
  while (a < b) {
    int m = (a + b) / 2;
    if (rec->t[m] < t) a = m + 1;
    else b = m;
  }
  return a;
}

/* a spring pull's cycle, rows [i0, i1): the spring force's largest value
 * and its smallest after it, from the simulated outputs (out) or else the
 * record's x or u channel */
static void cycle_extremes(const csRecord *rec, int i0, int i1, double (*out)[CS_RIG_NOUT], double *umax,
                           double *umin) {
  const csRig *rig = &rec->model->rig;
  int cx = -1, cu = -1;
  for (int c = 0; c < rec->nch; c++) {
    if (rec->ch[c].sim == CS_RIG_X) cx = c;
    if (rec->ch[c].sim == CS_RIG_U) cu = c;
  }
  *umax = *umin = NAN;
  int at = -1;
  for (int i = i0; i < i1; i++) {
    double u = out ? out[i - i0][CS_RIG_U]
               : cu >= 0 ? cs_record_value(rec, cu, i)
               : cx >= 0 ? rig->spring * (rig->pull_speed * rec->t[i] - cs_record_value(rec, cx, i)) : NAN;
    if (isnan(u)) continue;
    if (!(u <= *umax)) *umax = u, at = i, *umin = NAN;
    else if (at >= 0 && !(u >= *umin)) *umin = u;
  }
}

/* the cycles of one record from its smoothed motion (t, x, v and the
 * friction force F at m samples): the middles of its stick phases */
static int shoot_add(shoot_list *L, const csRecord *rec, const double *t, const double *x, const double *v,
                     const double *F, int m) {
  double vmax = 0;
  for (int i = 0; i < m; i++) vmax = fmax(vmax, fabs(v[i]));
  if (!(vmax > 0)) return 0;
  double prev = NAN, fastest = 0;
  int a = -1;
  for (int i = 0; i <= m; i++) {
    int stuck = i < m && fabs(v[i]) < INV_STICK * vmax;
    if (i < m) fastest = fmax(fastest, fabs(v[i]));
    if (stuck && a < 0) a = i;
    if (stuck || a < 0) continue;
    int mid = (a + i - 1) / 2, len = i - a;
    a = -1;
    if (len < INV_SHOOT_MIN_STICK) continue;
    /* a stick phase that the noise split (no slip since the last one's
     * middle) goes on: the cycle runs to the next one */
    if (isfinite(prev) && fastest < INV_BREAK_SLIP * vmax) continue;
    fastest = 0;
    if (isfinite(prev)) {
      if (L->n == L->cap) {
        int cap = L->cap ? 2 * L->cap : 16;
        shoot_seg *g = realloc(L->seg, sizeof *g * (size_t)cap);
        if (!g) return -1;
        L->seg = g, L->cap = cap;
      }
      shoot_seg *g = &L->seg[L->n];
      g->rec = rec;
      g->i0 = row_at(rec, t[(int)prev]), g->i1 = row_at(rec, t[mid]);
      g->t0 = rec->t[g->i0];
      int j = (int)prev;
      g->x0 = x[j], g->v0 = v[j], g->F0 = F[j];
      g->k0 = g->k1 = 0;
      if (rec->kind == CS_REC_RIG_FORCE) {
        int k = 0;
        while (k + 1 < rec->ndrive && rec->tdrive[k + 1] <= g->t0) k++;
        g->k0 = k;
        while (k + 1 < rec->ndrive && rec->tdrive[k] < rec->t[g->i1 - 1]) k++;
        g->k1 = k;
        g->t0 = rec->tdrive[g->k0];
      }
      g->umax = g->umin = NAN;
      if (rec->kind == CS_REC_RIG_SPRING) cycle_extremes(rec, g->i0, g->i1, NULL, &g->umax, &g->umin);
      if (g->i1 - g->i0 >= 8 && (rec->kind != CS_REC_RIG_FORCE || g->k1 > g->k0)) L->n++;
    }
    prev = mid;
  }
  return 0;
}

/* a spring pull's re-sticks from its smoothed motion (t, x, v and the
 * friction force F at m samples): each the start of a ringing window
 * [i0, end), to the next slip's start */
static int ring_add(shoot_list *L, const csRecord *rec, const double *t, const double *x, const double *v,
                    const double *F, int m) {
  double vmax = 0;
  for (int i = 0; i < m; i++) vmax = fmax(vmax, fabs(v[i]));
  if (!(vmax > 0)) return 0;
  double fastest = 0;
  for (int i = 1; i < m; i++) {
    fastest = fmax(fastest, fabs(v[i - 1]));
    if (!(fabs(v[i]) < INV_STICK * vmax && fastest >= INV_BREAK_SLIP * vmax)) continue;
    int j = i;
    while (j < m && fabs(v[j]) < INV_RING_END * vmax) j++;
    fastest = 0;
    if (j >= m) break; /* the record ends in it: no slip after to bound it */
    int i0 = row_at(rec, t[i]), end = row_at(rec, t[j]);
    if (end - i0 < 8) continue;
    if (L->n == L->cap) {
      int cap = L->cap ? 2 * L->cap : 16;
      shoot_seg *g = realloc(L->seg, sizeof *g * (size_t)cap);
      if (!g) return -1;
      L->seg = g, L->cap = cap;
    }
    shoot_seg *g = &L->seg[L->n++];
    memset(g, 0, sizeof *g);
    g->rec = rec, g->i0 = i0, g->i1 = g->end = end, g->t0 = rec->t[i0];
    g->x0 = x[i], g->v0 = v[i], g->F0 = F[i];
    g->umax = g->umin = NAN;
    i = j;
  }
  return 0;
}

static void shoot_theta(const shoot_list *L, const gsl_vector *p, double th[6]) {
  memcpy(th, L->theta, sizeof L->theta);
  for (int j = 0; j < L->np; j++) {
    int q = L->idx[j];
    double y = gsl_vector_get(p, (size_t)j);
    th[q] = fmin(fmax(q == 2 ? y : exp(y), L->lo[q]), L->hi[q]);
  }
}

/* cycle g's residuals (simulated - measured) / noise at theta (its start
 * state offset by p's coordinates for it when they are free) into res
 * from row r; a cycle that does not simulate stands as residuals of
 * INV_SHOOT_FAILED; the row after its last */
static size_t shoot_one(shoot_list *L, int g, const double th[6], const gsl_vector *p, gsl_vector *res, size_t r,
                        int slot) {
  const shoot_seg *sg = &L->seg[g];
  const csRecord *rec = sg->rec;
  csRig rig = rec->model->rig;
  rig.lugre.sigma0 = th[0], rig.lugre.sigma1 = th[1], rig.lugre.sigma2 = th[2];
  rig.lugre.mu_k = th[3], rig.lugre.mu_s = th[4], rig.lugre.v_s = th[5];
  /* on CVODE (BDF) at the tight tolerances below.  The explicit pair is
   * faster there (set (b) truth 0's start 15.0 s against 26.6 s), but the
   * cycles' last fit, with their start states free, then ends in another
   * local minimum on some records: set (c) truth 5's at 4.23 noise, sigma1
   * 32.1 (CVODE's 1.2 noise, 11.75; the truth 11.2), and that fit ended NOT
   * converged (sigma0 -6.8 %) where CVODE's converges */
  rig.integrator = CS_RIG_CVODE;
  double d[3] = {0, 0, 0};
  if (L->free_states) {
    /* the start states are fitted to the noise: the integrator's error
     * stays well below it (rates with |v| in them need the absolute
     * tolerance as much as the relative one) */
    rig.rtol = fmin(rig.rtol, INV_FREE_RTOL);
    rig.atol = fmin(rig.atol, INV_FREE_ATOL * L->scale[0]);
    for (int k = 0; k < 3; k++) d[k] = gsl_vector_get(p, (size_t)(L->np + 3 * g + k)) * L->scale[k];
  } else
    rig.rtol = fmax(rig.rtol, INV_SHOOT_RTOL);
  double zmax = 0.999 * cs_lugre_gmax(&rig.lugre) / th[0];
  double z0 = (sg->F0 - (th[1] + th[2]) * sg->v0) / th[0] + d[2];
  int nr = sg->i1 - sg->i0, forced = rec->kind == CS_REC_RIG_FORCE;
  csRigDrive dr = {.experiment = forced ? CS_RIG_FORCED : CS_RIG_PULLED,
                   .n = forced ? sg->k1 - sg->k0 + 1 : nr,
                   .t = forced ? rec->tdrive + sg->k0 : rec->t + sg->i0,
                   .in = forced ? rec->drive + sg->k0 : NULL,
                   .nout = forced ? nr : 0,
                   .tout = forced ? rec->t + sg->i0 : NULL,
                   .from_state = 1,
                   .y0 = {sg->x0 + d[0], sg->v0 + d[1], fmin(fmax(z0, -zmax), zmax)}};
  csError err;
  double (*out)[CS_RIG_NOUT] = L->out[slot];
  int ok = cs_rig_run(L->sim[slot], &rig, &dr, out, &err) == CS_OK;
  if (L->features) {
    double umax = NAN, umin = NAN, su = INV_FEATURE_REL * fabs(sg->umax);
    if (ok) cycle_extremes(rec, sg->i0, sg->i1, out, &umax, &umin);
    double e1 = (umax - sg->umax) / su, e2 = (umin - sg->umin) / su;
    gsl_vector_set(res, r++, ok && isfinite(e1) ? e1 : INV_SHOOT_FAILED);
    gsl_vector_set(res, r++, ok && isfinite(e2) ? e2 : INV_SHOOT_FAILED);
    return r;
  }
  for (int i = 0; i < nr; i++)
    for (int c = 0; c < rec->nch; c++) {
      double y = cs_record_value(rec, c, sg->i0 + i);
      if (isnan(y)) continue;
      double e = ok ? (out[i][rec->ch[c].sim] - y) / L->noise[(size_t)g * CS_MAX_CHANNELS + c] : INV_SHOOT_FAILED;
      gsl_vector_set(res, r++, isfinite(e) ? e : INV_SHOOT_FAILED);
    }
  return r;
}

/* the residuals of every cycle at theta (shoot_one), the cycles on the
 * slots' threads (each writes its own rows) */
static int shoot_f(const gsl_vector *p, void *ctx, gsl_vector *res) {
  shoot_list *L = ctx;
  double th[6];
  shoot_theta(L, p, th);
#pragma omp parallel for num_threads(L->nslot) schedule(dynamic) if (L->nslot > 1)
  for (int g = 0; g < L->n; g++) shoot_one(L, g, th, p, res, L->row0[g], shoot_slot());
  /* kept for the Jacobian at the same point (no memory: not kept) */
  if (!L->pf || L->pf->size != p->size || L->ff->size != res->size) {
    shoot_forget(L);
    L->pf = gsl_vector_alloc(p->size), L->ff = gsl_vector_alloc(res->size);
  }
  if (L->pf && L->ff) gsl_vector_memcpy(L->pf, p), gsl_vector_memcpy(L->ff, res);
  else shoot_forget(L);
  return GSL_SUCCESS;
}

/* forward differences in the search coordinates, steps the integrator's
 * error cannot swamp.  The base point's residuals are shoot_f's last when
 * they were taken there (GSL asks for the Jacobian where its last trial
 * was accepted; the simulations are the same to the bit), and the
 * parameters' columns run with the base point as one loop over (column,
 * cycle), so that a record of few cycles keeps every thread busy */
static int shoot_df(const gsl_vector *p, void *ctx, gsl_matrix *J) {
  shoot_list *L = ctx;
  size_t N = J->size1;
  int P = (int)p->size, bad = 0, np = L->np;
  gsl_vector *f0 = gsl_vector_alloc(N), *f1[INV_SHOOT_SLOTS] = {0}, *q[INV_SHOOT_SLOTS] = {0};
  gsl_vector *fc[6] = {0}, *qc[6] = {0};
  bad |= !f0;
  for (int k = 0; k < L->nslot; k++) {
    f1[k] = gsl_vector_alloc(N), q[k] = gsl_vector_alloc(p->size);
    bad |= !f1[k] || !q[k];
  }
  for (int j = 0; j < np; j++) {
    fc[j] = gsl_vector_alloc(N), qc[j] = gsl_vector_alloc(p->size);
    bad |= !fc[j] || !qc[j];
  }
  if (!bad) {
    int have0 = L->pf && L->pf->size == p->size && L->ff->size == N &&
                memcmp(L->pf->data, p->data, sizeof(double) * p->size) == 0 && p->stride == 1 && L->pf->stride == 1;
    if (have0) gsl_vector_memcpy(f0, L->ff);
    double th[6], thc[6][6], h[6];
    shoot_theta(L, p, th);
    for (int j = 0; j < np; j++) {
      gsl_vector_memcpy(qc[j], p);
      h[j] = L->idx[j] == 2 ? INV_SHOOT_STEP * fmax(fabs(gsl_vector_get(p, (size_t)j)), 1e-3 * L->hi[2])
                            : INV_SHOOT_STEP;
      gsl_vector_set(qc[j], (size_t)j, gsl_vector_get(p, (size_t)j) + h[j]);
      shoot_theta(L, qc[j], thc[j]);
    }
    /* task c * n + g: column c's (c = np: the base point's) cycle g; every
     * cycle moves in a parameter's column */
    int c0 = have0 ? 0 : -1, ntask = (np - c0) * L->n;
#pragma omp parallel for num_threads(L->nslot) schedule(dynamic) if (L->nslot > 1)
    for (int t = 0; t < ntask; t++) {
      int c = t / L->n + c0, g = t % L->n;
      if (c < 0) shoot_one(L, g, th, p, f0, L->row0[g], shoot_slot());
      else shoot_one(L, g, thc[c], qc[c], fc[c], L->row0[g], shoot_slot());
    }
    for (int j = 0; j < np; j++)
      for (size_t i = 0; i < N; i++)
        gsl_matrix_set(J, i, (size_t)j, (gsl_vector_get(fc[j], i) - gsl_vector_get(f0, i)) / h[j]);
    /* a cycle's start state moves that cycle alone: one simulation a column */
#pragma omp parallel for num_threads(L->nslot) schedule(dynamic) if (L->nslot > 1)
    for (int j = L->np; j < P; j++) {
      int k = shoot_slot(), g = (j - L->np) / 3;
      size_t a = L->row0[g], b = g + 1 < L->n ? L->row0[g + 1] : N;
      gsl_vector_memcpy(q[k], p);
      gsl_vector_set(q[k], (size_t)j, gsl_vector_get(p, (size_t)j) + INV_FREE_STEP);
      shoot_one(L, g, th, q[k], f1[k], a, k);
      for (size_t i = 0; i < N; i++)
        gsl_matrix_set(J, i, (size_t)j,
                       i >= a && i < b ? (gsl_vector_get(f1[k], i) - gsl_vector_get(f0, i)) / INV_FREE_STEP : 0.0);
    }
  }
  gsl_vector_free(f0);
  for (int k = 0; k < L->nslot; k++) gsl_vector_free(f1[k]), gsl_vector_free(q[k]);
  for (int j = 0; j < np; j++) gsl_vector_free(fc[j]), gsl_vector_free(qc[j]);
  return bad ? GSL_ENOMEM : GSL_SUCCESS;
}

/* the work of a fit or an evaluation at theta: 0, or -1 (no cycle, too few
 * samples, no memory) */
static int shoot_setup(shoot_list *L, const int fit[6], const double lo[6], const double hi[6], const double theta[6]) {
  shoot_reset(L);
  if (L->n == 0) return -1;
  /* at most INV_SHOOT_SEGMENTS cycles, evenly taken */
  if (L->n > INV_SHOOT_SEGMENTS) {
    for (int g = 0; g < INV_SHOOT_SEGMENTS; g++) L->seg[g] = L->seg[(int)((g + 0.5) * L->n / INV_SHOOT_SEGMENTS)];
    L->n = INV_SHOOT_SEGMENTS;
  }
  memcpy(L->fit, fit, sizeof L->fit), memcpy(L->theta, theta, sizeof L->theta);
  memcpy(L->lo, lo, sizeof L->lo), memcpy(L->hi, hi, sizeof L->hi);
  L->np = 0;
  for (int q = 0; q < 6; q++) {
    if (!(theta[q] > 0 || (q == 2 && theta[q] >= 0))) return -1;
    if (fit[q]) L->idx[L->np++] = q;
  }
  L->rows = 0, L->nout = 0;
  L->noise = malloc(sizeof(double) * (size_t)L->n * CS_MAX_CHANNELS);
  L->row0 = malloc(sizeof(size_t) * (size_t)L->n);
  if (!L->noise || !L->row0) return -1;
  for (int g = 0; g < L->n; g++) {
    const shoot_seg *sg = &L->seg[g];
    L->row0[g] = (size_t)(L->features ? 2 * g : L->rows);
    for (int c = 0; c < sg->rec->nch; c++) {
      double e = sg->rec->ch[c].noise > 0 ? sg->rec->ch[c].noise : cs_record_noise_estimate(sg->rec, c);
      L->noise[(size_t)g * CS_MAX_CHANNELS + c] = e > 0 && isfinite(e) ? e : 1.0;
      for (int i = sg->i0; i < sg->i1; i++) L->rows += !isnan(cs_record_value(sg->rec, c, i));
    }
    if (sg->i1 - sg->i0 > L->nout) L->nout = sg->i1 - sg->i0;
  }
  if (L->features) L->rows = 2 * L->n;
  /* one noise unit of x in each start coordinate: x itself, the bristles'
   * deflection z (the mass moves by about as much when it is off), and
   * v over the presliding oscillation's period (sqrt(sigma0 / m)) */
  double nx = INFINITY, nv = INFINITY;
  for (int c = 0; c < L->seg[0].rec->nch; c++) {
    double e = L->noise[c];
    if (L->seg[0].rec->ch[c].sim == CS_RIG_X) nx = fmin(nx, e);
    if (L->seg[0].rec->ch[c].sim == CS_RIG_V) nv = fmin(nv, e);
  }
  double w = sqrt(theta[0] / L->seg[0].rec->model->rig.mass);
  if (!isfinite(nx)) nx = isfinite(nv) ? nv / w : 1e-6;
  L->scale[0] = L->scale[2] = nx, L->scale[1] = isfinite(nv) ? fmin(nv, nx * w) : nx * w;
  L->nslot = L->threads > 1 ? (L->threads < INV_SHOOT_SLOTS ? L->threads : INV_SHOOT_SLOTS) : 1;
  for (int k = 0; k < L->nslot; k++) {
    L->out[k] = malloc(sizeof *L->out[k] * (size_t)L->nout);
    L->sim[k] = cs_rig_sim_create();
    if (!L->out[k] || !L->sim[k]) return -1;
  }
  if (L->np == 0 || L->rows < (L->features ? 1 : 4) * L->np) return -1;
  return 0;
}

/* the search coordinates of theta's fitted parameters into p */
static void shoot_coords(const shoot_list *L, const double theta[6], gsl_vector *p) {
  for (int j = 0; j < L->np; j++) {
    int q = L->idx[j];
    gsl_vector_set(p, (size_t)j, q == 2 ? theta[q] : log(theta[q]));
  }
}

/* the mean squared residual of the cycles' samples (noise units) at theta;
 * inf when it cannot be formed */
static double shoot_cost(shoot_list *L, const double lo[6], const double hi[6], const double theta[6]) {
  const int all[6] = {1, 1, 1, 1, 1, 1};
  L->features = 0, L->free_states = 0;
  if (shoot_setup(L, all, lo, hi, theta) != 0) return INFINITY;
  gsl_vector *p = gsl_vector_alloc((size_t)L->np), *r = gsl_vector_alloc((size_t)L->rows);
  double ss = INFINITY;
  if (p && r) {
    shoot_coords(L, theta, p);
    shoot_f(p, L, r);
    gsl_blas_ddot(r, r, &ss);
    ss /= (double)L->rows;
  }
  gsl_vector_free(p), gsl_vector_free(r);
  return isfinite(ss) ? ss : INFINITY;
}

/* the cycles fitted: theta in and out as cs_inv_dynamic's; *rms the RMS
 * residual in noise units; 0, or -1 (no cycle, no decrease, no memory) */
static int shoot_fit(shoot_list *L, const int fit[6], const double lo[6], const double hi[6], double theta[6],
                     double *rms) {
  gsl_set_error_handler_off();
  if (shoot_setup(L, fit, lo, hi, theta) != 0) return -1;
  size_t P = (size_t)L->np + (L->free_states ? 3 * (size_t)L->n : 0);
  if (L->rows < (int)P + 4) return -1;
  gsl_vector *p = gsl_vector_calloc(P);
  gsl_multifit_nlinear_fdf fdf = {.f = shoot_f, .df = shoot_df, .fvv = NULL, .n = (size_t)L->rows,
                                  .p = P, .params = L};
  gsl_multifit_nlinear_parameters par = gsl_multifit_nlinear_default_parameters();
  par.trs = gsl_multifit_nlinear_trs_lm;
  par.scale = gsl_multifit_nlinear_scale_more;
  gsl_multifit_nlinear_workspace *w =
      p ? gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &par, (size_t)L->rows, P) : NULL;
  if (!w) {
    gsl_vector_free(p);
    return -1;
  }
  shoot_coords(L, theta, p);
  int info = 0, status = gsl_multifit_nlinear_init(p, &fdf, w);
  double f0 = NAN, f1 = NAN;
  if (status == GSL_SUCCESS) {
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &f0);
    status = gsl_multifit_nlinear_driver(L->maxiter > 0 ? (size_t)L->maxiter : INV_SHOOT_ITER, 1e-8, 1e-8, 1e-10,
                                         NULL, NULL, &info, w);
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &f1);
  }
  int ok = (status == GSL_SUCCESS || status == GSL_EMAXITER) && isfinite(f1) && f1 < f0;
  if (ok) {
    shoot_theta(L, gsl_multifit_nlinear_position(w), theta);
    *rms = sqrt(f1 / (double)L->rows);
  }
  gsl_multifit_nlinear_free(w);
  gsl_vector_free(p);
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
static int record_samples(const csRecord *rec, csInvSamples *s, csInvTracks *tr, csInvTracks *mtr, shoot_list *sh,
                          shoot_list *ring) {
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
    got = !fail && m > 0 && cs_inv_add(s, v, F, NULL, m) == 0 && cs_inv_track_add(tr, t, v, F, m) == 0;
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
    /* a spring pull's measured motion, for the law along it (a candidate:
     * where the slips are slow, k/m and not a force step, the smoothed
     * acceleration gives the friction force; where the bristles are stiff
     * the noise of the differentiated velocity biases it); the ends, where
     * the smoothing is one-sided, left out */
    int e0 = 0, e1 = m;
    while (pull && e0 < m && t[e0] < t[0] + INV_KERNEL_SIGMAS * INV_SMOOTH_S) e0++;
    while (pull && e1 > e0 && t[e1 - 1] > t[m - 1] - INV_KERNEL_SIGMAS * INV_SMOOTH_S) e1--;
    if (got && pull && e1 - e0 >= 8 && cs_inv_track_add(mtr, t + e0, v + e0, F + e0, e1 - e0) != 0) fail = 1;
    /* the cycles, each simulated from its measured start */
    if (got && shoot_add(sh, rec, t, x, v, F, m) != 0) fail = 1;
    /* a spring pull's re-sticks, each ringing on the bristles */
    if (got && pull && ring_add(ring, rec, t, x, v, F, m) != 0) fail = 1;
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

/* one point of the profile: F_c and F_s of t solved from the features
 * (from t's own, else from theta's), the cycles' cost there (inf: none) */
static double profile_point(shoot_list *L, const int fitf[6], const double lo[6], const double hi[6],
                            const double theta[6], double t[6]) {
  double r;
  L->features = 1;
  int ok = shoot_fit(L, fitf, lo, hi, t, &r) == 0;
  L->features = 0;
  if (!ok) t[3] = theta[3], t[4] = theta[4];
  return ok ? shoot_cost(L, lo, hi, t) : INFINITY;
}

/* a spring pull's v_s, which the curve gives poorly when the slips cross
 * the Stribeck region fast.  Along the valley of (F_s, v_s) that keeps each
 * cycle's breakaway and re-stick, the whole record's objective has minima
 * far narrower than the estimates' errors (measured: F_s 0.03 % off the
 * truth ends at 55 times the noise), so the shooting needs a start near
 * the truth in v_s: a profile over v_s (INV_GRID_VS points per decade,
 * INV_GRID_VS_SPAN decades either side of the estimate, then
 * INV_GRID_GOLDEN golden sections about the best), F_c and F_s
 * solved from the features at each point (so that every point's slips
 * come when the data's do), the cycles' samples compared; theta (the
 * features' point) becomes the best point when it is better.  The points
 * tried, 0: none. */
static int vs_profile(shoot_list *L, const int fitf[6], const double lo[6], const double hi[6], double theta[6]) {
  if (!(lo[5] > 0) || !(hi[5] > lo[5])) return 0;
  double av = fmax(lo[5], theta[5] * pow(10.0, -INV_GRID_VS_SPAN));
  double bv = fmin(hi[5], theta[5] * pow(10.0, INV_GRID_VS_SPAN));
  int nv = bv > av ? (int)ceil(log10(bv / av) * INV_GRID_VS) + 1 : 1;
  if (nv <= 1) return 0;
  double best = shoot_cost(L, lo, hi, theta), top[6], t[6];
  memcpy(top, theta, sizeof top);
  memcpy(t, theta, sizeof t);
  L->maxiter = INV_GRID_ITER;
  int kbest = -1, tried = 0;
  for (int k = 0; k < nv; k++) { /* F_c and F_s warm along the profile */
    t[5] = av * pow(bv / av, (double)k / (nv - 1));
    double c = profile_point(L, fitf, lo, hi, theta, t);
    tried++;
    if (c < best) best = c, kbest = k, memcpy(top, t, sizeof top);
  }
  /* golden sections in log v_s between the best point's neighbours */
  if (kbest >= 0) {
    const double gr = 0.5 * (sqrt(5.0) - 1.0);
    double step = log(bv / av) / (nv - 1), a = log(top[5]) - (kbest > 0 ? step : 0),
           b = log(top[5]) + (kbest < nv - 1 ? step : 0), base[6];
    memcpy(base, top, sizeof base);
    for (int it = 0; it < INV_GRID_GOLDEN && b - a > 1e-3; it++) {
      double x1 = b - gr * (b - a), x2 = a + gr * (b - a), t1[6], t2[6];
      memcpy(t1, base, sizeof t1), memcpy(t2, base, sizeof t2);
      t1[5] = exp(x1), t2[5] = exp(x2);
      double c1 = profile_point(L, fitf, lo, hi, theta, t1), c2 = profile_point(L, fitf, lo, hi, theta, t2);
      tried += 2;
      if (c1 < best) best = c1, memcpy(top, t1, sizeof top);
      if (c2 < best) best = c2, memcpy(top, t2, sizeof top);
      if (c1 < c2) b = x2;
      else a = x1;
    }
  }
  L->maxiter = 0;
  shoot_reset(L);
  memcpy(theta, top, sizeof top);
  return tried;
}

/* the measured motion of a spring pull at row i (x, or x from the spring
 * force, or the velocity: the ringing is in each) */
static double ring_value(const csRecord *rec, int i) {
  int cx = channel_of(rec, CS_RIG_X), cu = channel_of(rec, CS_RIG_U), cv = channel_of(rec, CS_RIG_V);
  const csRig *rig = &rec->model->rig;
  if (cx >= 0) return cs_record_value(rec, cx, i);
  if (cu >= 0 && rig->spring > 0) return rig->pull_speed * rec->t[i] - cs_record_value(rec, cu, i) / rig->spring;
  return cv >= 0 ? cs_record_value(rec, cv, i) : NAN;
}

/* the autocorrelation of the ringing after the re-sticks of the records
 * sampled every dt (within 0.1 %), windows of w samples from each re-stick
 * less their cubic, pooled: its first peak after lag 2 (a sample's noise
 * correlates with nothing, a difference's with its neighbours) at *lag
 * (samples, a parabola through the peak) and its height *peak; 0, or -1
 * when there is none */
static int ring_acf(const shoot_list *R, double dt, int w, double *lag, double *peak) {
  int nlag = w / 2, got = 0, rc = -1;
  if (nlag < 8) return -1;
  double *acc = calloc((size_t)nlag, sizeof *acc), *r = malloc(sizeof(double) * (size_t)w);
  gsl_matrix *X = gsl_matrix_alloc((size_t)w, 4);
  gsl_vector *y = gsl_vector_alloc((size_t)w), *c = gsl_vector_alloc(4);
  gsl_matrix *cov = gsl_matrix_alloc(4, 4);
  gsl_multifit_linear_workspace *ws = gsl_multifit_linear_alloc((size_t)w, 4);
  if (!acc || !r || !X || !y || !c || !cov || !ws) goto out;
  for (int i = 0; i < w; i++) {
    double u = 2.0 * i / (w - 1) - 1.0;
    gsl_matrix_set(X, (size_t)i, 0, 1.0), gsl_matrix_set(X, (size_t)i, 1, u);
    gsl_matrix_set(X, (size_t)i, 2, u * u), gsl_matrix_set(X, (size_t)i, 3, u * u * u);
  }
  for (int g = 0; g < R->n; g++) {
    const shoot_seg *sg = &R->seg[g];
    const csRecord *rec = sg->rec;
    if (sg->i0 + w > sg->end || sg->i0 + w > rec->nrows) continue;
    double span = rec->t[sg->i0 + w - 1] - rec->t[sg->i0];
    if (!(fabs(span / ((w - 1) * dt) - 1.0) < 1e-3)) continue;
    int ok = 1;
    for (int i = 0; i < w && ok; i++) {
      double v = ring_value(rec, sg->i0 + i);
      ok = isfinite(v);
      gsl_vector_set(y, (size_t)i, v);
    }
    double chisq;
    if (!ok || gsl_multifit_linear(X, y, c, cov, &chisq, ws) != GSL_SUCCESS) continue;
    for (int i = 0; i < w; i++) {
      double u = gsl_matrix_get(X, (size_t)i, 1);
      r[i] = gsl_vector_get(y, (size_t)i) -
             (gsl_vector_get(c, 0) + u * (gsl_vector_get(c, 1) + u * (gsl_vector_get(c, 2) + u * gsl_vector_get(c, 3))));
    }
    for (int L = 0; L < nlag; L++) {
      double s = 0;
      for (int i = 0; i + L < w; i++) s += r[i] * r[i + L];
      acc[L] += s;
    }
    got++;
  }
  if (!got || !(acc[0] > 0)) goto out;
  int L = 2;
  while (L < nlag && acc[L] >= 0) L++;
  while (L + 1 < nlag && !(acc[L] > 0 && acc[L] > acc[L - 1] && acc[L] >= acc[L + 1])) L++;
  if (L + 1 >= nlag) goto out;
  double y0 = acc[L - 1], y1 = acc[L], y2 = acc[L + 1];
  *lag = L + 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
  *peak = y1 / acc[0];
  rc = 0;
out:
  free(acc), free(r);
  if (X) gsl_matrix_free(X);
  if (y) gsl_vector_free(y);
  if (c) gsl_vector_free(c);
  if (cov) gsl_matrix_free(cov);
  if (ws) gsl_multifit_linear_free(ws);
  return rc;
}

/* sigma0 from the measured period of the ringing after the re-sticks,
 * from sigma0's estimate s0 and F_s's fs: the period from windows of
 * INV_PERIOD_WINDOW periods (the first from s0), taken again from its own
 * until it holds, and the bilinear oscillator's (stiffness sigma0 (1 -+
 * r) each half, r = F / F_s at the re-sticks, the mean) period pi sqrt(m
 * / sigma0) (1 / sqrt(1 - r) + 1 / sqrt(1 + r)) solved for sigma0.
 * Measured on the first 14 truths of the suite (seed 2026): within 0.91-1.00
 * of the truth on every one with a damping ratio below 0.05, from windows
 * begun at 0.5-3 true periods.  *peak the autocorrelation's; 0, or -1
 * when the ringing gives no period */
static int ring_period(const shoot_list *R, double s0, double fs, double *sigma0, double *peak) {
  if (R->n == 0 || !(s0 > 0) || !(fs > 0)) return -1;
  const csRecord *rec = R->seg[0].rec;
  if (rec->nrows < 2) return -1;
  double m = rec->model->rig.mass, dt = (rec->t[rec->nrows - 1] - rec->t[0]) / (rec->nrows - 1);
  if (!(dt > 0) || !(m > 0)) return -1;
  double T = 2.0 * M_PI * sqrt(m / s0) / dt, lag = NAN, pk = NAN;
  int held = 0;
  for (int it = 0; it < INV_PERIOD_ITER && !held; it++) {
    double w = INV_PERIOD_WINDOW * T;
    if (!(w < 1e6) || ring_acf(R, dt, (int)w, &lag, &pk) != 0) return -1;
    held = fabs(lag - T) < 1.0, T = lag;
  }
  if (!held || !(pk >= INV_PERIOD_PEAK) || !(T >= 3.0)) return -1;
  /* r from the spring force at each re-stick (the friction force there,
   * F0, has the smoothed deceleration's error in it: truth 5's came out
   * at F_s, the spring's 0.78 of it) */
  double r = 0;
  for (int g = 0; g < R->n; g++) {
    const shoot_seg *sg = &R->seg[g];
    const csRig *rig = &sg->rec->model->rig;
    r += fabs(rig->spring * (rig->pull_speed * sg->t0 - sg->x0)) / fs;
  }
  r /= R->n;
  if (!(r < INV_PERIOD_RMAX)) return -1;
  double c = 0.5 * (1.0 / sqrt(1.0 - r) + 1.0 / sqrt(1.0 + r));
  *sigma0 = m * pow(2.0 * M_PI / (T * dt), 2) * c * c, *peak = pk;
  return 0;
}

/* sigma0 and sigma1 from the ringing of the bristles after each re-stick
 * of a spring pull.  Over the whole record the objective has minima in
 * sigma0 a few per cent apart (the ringing's phase after tens of periods,
 * which the creep after a re-stick stretches: its stiffness is sigma0 (1 -
 * F / F_s) while the mass creeps on, sigma0 (1 + F / F_s) when it swings
 * back), closer than the presliding stiffness's error, and a cycle from
 * its measured start has them too.  So the windows grow: INV_RING_PERIODS
 * presliding periods after each re-stick first, twice as long each next,
 * each fitted from the last with the start states free, to the next
 * slip's start or INV_RING_WINDOWS windows, or to a window the law no
 * longer follows.  F_s is fitted with them (the creep's stiffness above;
 * held at the breakaway's estimate, 0.2 % off, it biased sigma0 by 3 %,
 * measured); F_c, v_s and sigma2 stay (the creep is far slower than v_s).
 * theta's sigma0, sigma1 and F_s out, *rms and *span the last window's;
 * the windows fitted, 0: none */
static int ring_fit(shoot_list *R, const int fit[6], const double lo[6], const double hi[6], double theta[6],
                    double *rms, double *span) {
  if (R->n == 0 || !(fit[0] || fit[1]) || !(theta[0] > 0)) return 0;
  int fr[6] = {fit[0], fit[1], 0, 0, fit[4], 0}, done = 0, all = 0;
  double W = INV_RING_PERIODS * 2.0 * M_PI * sqrt(R->seg[0].rec->model->rig.mass / theta[0]), th[6];
  memcpy(th, theta, sizeof th);
  R->free_states = 1, R->maxiter = INV_RING_ITER;
  for (int w = 0; w < INV_RING_WINDOWS && !all; w++, W *= 2) {
    all = 1;
    for (int g = 0; g < R->n; g++) {
      shoot_seg *sg = &R->seg[g];
      int i1 = row_at(sg->rec, sg->t0 + W);
      if (i1 < sg->i0 + 8) i1 = sg->i0 + 8;
      if (i1 >= sg->end) i1 = sg->end;
      else all = 0;
      sg->i1 = i1;
    }
    double r = INFINITY, t1[6];
    memcpy(t1, th, sizeof t1);
    int okk = 0;
    if (w == 0 && fr[1] && lo[1] > 0) {
      /* the first window from each decade of sigma1 too: from a damping
       * far off the ringing's, the search stops short (a local minimum
       * with sigma0 at its bound, measured) */
      int k0 = (int)ceil(log10(lo[1]) - 1e-9), k1 = (int)floor(log10(hi[1]) + 1e-9);
      for (int k = k0 - 1; k <= k1; k++) {
        double tk[6], rk;
        memcpy(tk, th, sizeof tk);
        if (k >= k0) tk[1] = pow(10.0, k);
        if (shoot_fit(R, fr, lo, hi, tk, &rk) == 0 && rk < r) r = rk, memcpy(t1, tk, sizeof t1), okk = 1;
      }
      /* ... and from the best with sigma0 off by factors of sqrt 2 (the
       * presliding stiffness can be 2 times off; the window's phase
       * then slips by most of a period) */
      double best1 = t1[1];
      for (int k = -2; fr[0] && k <= 2 && okk; k++) {
        double tk[6], rk;
        memcpy(tk, th, sizeof tk);
        tk[1] = best1, tk[0] = th[0] * pow(M_SQRT2, k);
        if (k == 0 || !(tk[0] >= lo[0] && tk[0] <= hi[0])) continue;
        if (shoot_fit(R, fr, lo, hi, tk, &rk) == 0 && rk < r) r = rk, memcpy(t1, tk, sizeof t1);
      }
    } else
      okk = shoot_fit(R, fr, lo, hi, t1, &r) == 0;
    if (!okk) continue;
    /* a window the law no longer follows ends the growth: the creep
     * after the ringing depends on what stays fixed here */
    if (r > INV_FREE_ABOVE || (done && r > INV_RING_RISE * *rms)) break;
    /* a short ringing has no minima a few per cent apart, and its sigma0
     * and sigma1 lead the cycles below elsewhere than the given sigma1
     * does (measured: suite truth 0, damping ratio 0.26: its cycles with
     * free start states ended at 141 noise from there, 5.5 without) */
    if (!done && (t1[1] + t1[2]) / (2.0 * sqrt(t1[0] * R->seg[0].rec->model->rig.mass)) >= INV_RING_ZETA) break;
    memcpy(th, t1, sizeof th);
    done++, *rms = r, *span = W;
  }
  R->free_states = 0, R->maxiter = 0;
  shoot_reset(R);
  if (done) theta[0] = th[0], theta[1] = th[1], theta[4] = th[4];
  return done;
}

/* a spring pull's cycles from theta: F_c and F_s first from the spring
 * force's extremes in each cycle (breakaway, and where the slip stops),
 * which do not depend on when the slips happen; then v_s profiled
 * (vs_profile) where nothing better gives it (imposed motion's law does:
 * dyn).  theta in and out; the profile's points (0: none) */
static int features_profile(shoot_list *shoot, const int fit[6], const double lo[6], const double hi[6], int have_start,
                            int dyn, double theta[6]) {
  int springs = shoot->n > 0, fit1[6] = {0};
  for (int g = 0; g < shoot->n; g++) springs &= shoot->seg[g].rec->kind == CS_REC_RIG_SPRING && isfinite(shoot->seg[g].umin);
  fit1[3] = fit[3], fit1[4] = fit[4];
  if (!springs || !(fit1[3] || fit1[4]) || !have_start) return 0;
  double t0[6], r1;
  memcpy(t0, theta, sizeof t0);
  shoot->features = 1;
  if (shoot_fit(shoot, fit1, lo, hi, theta, &r1) != 0) memcpy(theta, t0, sizeof t0);
  shoot_reset(shoot);
  shoot->features = 0;
  return fit[5] && !dyn ? vs_profile(shoot, fit1, lo, hi, theta) : 0;
}

/* a spring pull's (or a force record's) cycles from th_in: features and
 * the v_s profile (features_profile), the ringing (ring_fit), the cycles
 * shot from their measured starts, then with their start states free;
 * th_out the end (th_in where the cycles could not be shot), *shot and
 * *rung whether they were; what was done into note (n); the cycles' last
 * RMS in noise units (inf: not shot) */
static double cycles_chain(shoot_list *shoot, shoot_list *ring, const int fit[6], const double lo[6],
                           const double hi[6], int have_start, int dyn, int nfit, const double th_in[6],
                           double th_out[6], int *shot, int *rung, char *note, size_t nnote) {
  double th1[6], rms = NAN;
  size_t len = 0;
  memcpy(th1, th_in, sizeof th1);
  memcpy(th_out, th_in, sizeof th1);
  int grid = features_profile(shoot, fit, lo, hi, have_start, dyn, th1);
  if (grid && len < nnote)
    len += (size_t)snprintf(note + len, nnote - len, "; a profile of %d points over rig.vs (F_c and F_s from the cycles' "
                            "breakaways and re-sticks at each, the cycles' samples compared): rig.vs %.4g", grid, th1[5]);
  /* sigma0 and sigma1 from the ringing after the re-sticks, where
   * nothing better gives them: imposed motion's law does */
  double rr = NAN, rw = NAN;
  *rung = have_start && !dyn && ring_fit(ring, fit, lo, hi, th1, &rr, &rw) > 0;
  if (*rung && len < nnote)
    len += (size_t)snprintf(note + len, nnote - len, "; the ringing after %d re-sticks in windows growing to %.3g s "
                            "(RMS %.3g noise): rig.sigma0 %.4g rig.sigma1 %.4g", ring->n, rw, rr, th1[0], th1[1]);
  /* the ringing's sigma0 and sigma1 then stay while the cycles are shot
   * (each slip, from F_s and v_s not yet right and a start state a few
   * noise units off, has minima of its own in them; measured: suite
   * truth 5's sigma0 went from 1.089e5 to 1.034e5 from the measured
   * starts, to 1.064e5 with sigma1 4.9 with the states free, the truth
   * 1.086e5 and 11.2) */
  int fitc[6];
  memcpy(fitc, fit, sizeof fitc);
  if (*rung) fitc[0] = fitc[1] = 0;
  *shot = have_start && nfit > 0 && shoot->n > 0 && shoot_fit(shoot, fitc, lo, hi, th1, &rms) == 0;
  if (*shot) {
    memcpy(th_out, th1, sizeof th1);
    if (len < nnote)
      len += (size_t)snprintf(note + len, nnote - len, "%s %d cycles shot from their measured starts (RMS %.3g noise)",
                              dyn ? ", then" : ";", shoot->n, rms);
  }
  /* then each cycle's start state fitted with the parameters: the
   * measured one is a smoothed estimate, and an error in it, a few noise
   * units, biases F_s and v_s by many standard errors (the slips' timing);
   * free, the cycles reach the noise near the whole record's optimum */
  double final = *shot ? rms : INFINITY;
  if (*shot && rms > INV_FREE_ABOVE) {
    double tf[6], rf;
    memcpy(tf, th_out, sizeof tf);
    shoot->free_states = 1, shoot->maxiter = INV_FREE_ITER;
    int freed = shoot_fit(shoot, fitc, lo, hi, tf, &rf) == 0;
    shoot->free_states = 0, shoot->maxiter = 0;
    shoot_reset(shoot);
    if (freed) {
      memcpy(th_out, tf, sizeof tf), final = rf;
      if (len < nnote)
        len += (size_t)snprintf(note + len, nnote - len, ", then with their start states fitted too (RMS %.3g noise)",
                                rf);
    }
  }
  return final;
}

/* the curve's estimate in x refined: the whole law along imposed motion
 * (tracks), or a simulated mass's cycles shot (shoot); what was done
 * appended to note (len of it so far); *sigma1_out whether sigma1 came
 * from the cycles (their ringing, or shot with it free); the note's new
 * length */
static size_t refine(const csStudy *st, double *x, const csInvTracks *tracks, const csInvTracks *mtracks,
                     shoot_list *shoot, shoot_list *ring, int have_curve,
                     int have_stiff, int records, int threads, char *note, size_t nnote, size_t len, int *sigma1_out) {
  static const char *names[6] = {"rig.sigma0", "rig.sigma1", "rig.sigma2", "rig.fc", "rig.fs", "rig.vs"};
  const csLuGre *L = &st->base->rig.lugre;
  shoot->threads = threads, ring->threads = threads;
  double th[6] = {L->sigma0, L->sigma1, L->sigma2, L->mu_k, L->mu_s, L->v_s}, lo[6], hi[6], rms = NAN;
  int fit[6], nfit = 0, jq[6];
  for (int q = 0; q < 6; q++) {
    jq[q] = var_index(st, names[q]);
    fit[q] = jq[q] >= 0;
    nfit += fit[q];
    if (fit[q]) th[q] = x[jq[q]], lo[q] = st->var[jq[q]].lo, hi[q] = st->var[jq[q]].hi;
    else lo[q] = hi[q] = th[q];
  }
  /* imposed motion and a spring pull's measured motion: the law along it
   * (an equation error, no simulation); a simulated mass: its cycles shot
   * from their measured starts */
  /* from the curve's estimate and from the given start, the better kept
   * (milliseconds each; a poor curve can lead the first into a local minimum) */
  int dyn = 0;
  if (nfit > 0 && tracks->ntrack > 0) {
    double tg[6], rg = INFINITY;
    memcpy(tg, th, sizeof tg);
    for (int q = 0; q < 6; q++)
      if (fit[q]) tg[q] = st->var[jq[q]].start;
    int a = 0, b = 0;
#pragma omp parallel sections num_threads(threads > 1 ? 2 : 1) if (have_curve && threads > 1)
    {
#pragma omp section
      a = have_curve && cs_inv_dynamic(tracks, fit, lo, hi, th, 0, 1, &rms) == 0;
#pragma omp section
      b = cs_inv_dynamic(tracks, fit, lo, hi, tg, 0, have_curve ? 1 : threads, &rg) == 0;
    }
    if (b && (!a || rg < rms)) memcpy(th, tg, sizeof tg), rms = rg;
    dyn = a || b;
    /* then the law on the cubic the simulation imposes, in substeps (the
     * mean velocity held over an interval biases sigma1 and sigma0 where
     * the velocity crosses the Stribeck region within one sample) */
    double tf[6], rf;
    memcpy(tf, th, sizeof tf);
    if (dyn && cs_inv_dynamic(tracks, fit, lo, hi, tf, 1, threads, &rf) == 0) memcpy(th, tf, sizeof tf), rms = rf;
  }
  if (dyn && len == 0)
    len += (size_t)snprintf(note, nnote, "the start from the data (inverse model over %d record%s):", records,
                            records > 1 ? "s" : "");
  if (dyn && len < nnote)
    len += (size_t)snprintf(note + len, nnote - len, "; the law along the imposed motion (RMS %.3g N)", rms);
  /* a spring pull's measured motion: the law along it, kept when its
   * cycles, shot, follow the data better than from what there is so far */
  int measured = 0;
  double th_curve[6];
  memcpy(th_curve, th, sizeof th_curve);
  if (nfit > 0 && mtracks->ntrack > 0 && shoot->n > 0 && (have_curve || have_stiff || dyn)) {
    double tm[6], rm, rf;
    memcpy(tm, th, sizeof tm);
    measured = cs_inv_dynamic(mtracks, fit, lo, hi, tm, 0, threads, &rm) == 0;
    if (measured && cs_inv_dynamic(mtracks, fit, lo, hi, tm, 1, threads, &rf) == 0) rm = rf;
    double c0 = measured ? shoot_cost(shoot, lo, hi, th) : INFINITY, c1 = measured ? shoot_cost(shoot, lo, hi, tm) : INFINITY;
    shoot_reset(shoot);
    measured = measured && c1 < c0;
    if (measured) {
      memcpy(th, tm, sizeof tm);
      if (len < nnote)
        len += (size_t)snprintf(note + len, nnote - len, "; the law along the measured motion (RMS %.3g N; its cycles "
                                "shot %.3g noise against %.3g before)", rm, sqrt(c1), sqrt(c0));
    }
  }
  /* the cycles from the law's estimate; where the measured motion's law
   * was taken over the curve's by their cycles before the profile (the
   * curve's v_s may be far off, at a bound), from the curve's too, the
   * one whose cycles end nearer the data kept (measured: suite truth 4,
   * damping ratio 0.56: from the law's, sigma2 1.7e-6, v_s 1.6e-4 and the
   * cycles at 49 noise; from the curve's, v_s 8.4e-4 and 1.07 noise, the
   * truth 7.4e-4) */
  char *na = malloc(nnote), *nb = NULL;
  double tha[6], thb[6], ra = INFINITY, rb = INFINITY;
  int shot = 0, rung = 0, shotb = 0, rungb = 0;
  if (na) {
    na[0] = '\0';
    ra = cycles_chain(shoot, ring, fit, lo, hi, have_curve || have_stiff, dyn, nfit, th, tha, &shot, &rung, na, nnote);
  }
  /* not where the law's cycles already end at the noise: nothing is left
   * to gain (measured: set (b) truths 12, 13, 18 at 0.98, 1.07, 1.00,
   * the curve's at 0.98, 2.8e5, 16.0) */
  if (measured && !dyn && !(shot && ra <= INV_FREE_ABOVE)) nb = malloc(nnote);
  if (nb) {
    nb[0] = '\0';
    rb = cycles_chain(shoot, ring, fit, lo, hi, 1, dyn, nfit, th_curve, thb, &shotb, &rungb, nb, nnote);
  }
  int other = nb && shotb && rb < ra;
  if (other) {
    memcpy(th, thb, sizeof th), measured = 0, shot = shotb, rung = rungb;
    if (len < nnote && isfinite(ra))
      len += (size_t)snprintf(note + len, nnote - len, ", but not kept: from the curve's estimate the cycles end %.3g "
                              "noise from the data, from the law's %.3g", rb, ra);
    else if (len < nnote)
      len += (size_t)snprintf(note + len, nnote - len, ", but not kept: from the curve's estimate the cycles end %.3g "
                              "noise from the data, from the law's they could not be shot", rb);
  } else if (na)
    memcpy(th, tha, sizeof th);
  const char *seg = other ? nb : na;
  if (seg && len < nnote) len += (size_t)snprintf(note + len, nnote - len, "%s", seg);
  free(na), free(nb);
  /* sigma1 from the data: the ringing's, or the cycles' shot with it free
   * (a grid over the whole record, rugged in sigma1 where the slips' timing
   * moves, second-guesses neither: on set (b) truth 16, with the cycles'
   * 49.4 against the truth's 45.2, a grid point of 35.9 came out lower by
   * chance on a build whose integrator differed in the last digits, and
   * the fit from there ended NOT converged) */
  *sigma1_out = shot && (rung || fit[1]);
  if ((dyn || measured || shot) && len < nnote) len += (size_t)snprintf(note + len, nnote - len, ":");
  for (int q = 0; q < 6 && (dyn || measured || shot); q++)
    if (fit[q]) {
      x[jq[q]] = clamp_to(&st->var[jq[q]], th[q]);
      if (len < nnote) len += (size_t)snprintf(note + len, nnote - len, " %s %.4g", names[q], x[jq[q]]);
    }
  return len;
}

csStatus cs_fit_inverse_start(const csStudy *st, double *x, double *x_curve, int threads, char *note, size_t nnote,
                              int *sigma1_cycles, csError *err) {
  note[0] = '\0';
  csInvSamples s;
  csInvTracks tracks, mtracks;
  shoot_list shoot, ring;
  memset(&s, 0, sizeof s);
  memset(&tracks, 0, sizeof tracks);
  memset(&mtracks, 0, sizeof mtracks);
  memset(&shoot, 0, sizeof shoot);
  memset(&ring, 0, sizeof ring);
  int records = 0, imposed = 0;
  for (int r = 0; r < st->nrecords; r++) {
    int g = record_samples(&st->record[r], &s, &tracks, &mtracks, &shoot, &ring);
    int k = st->record[r].kind;
    imposed += g > 0 && (k == CS_REC_RIG_STEADY || k == CS_REC_RIG_VELOCITY || k == CS_REC_RIG_DISPLACEMENT);
    if (g < 0) {
      cs_inv_samples_free(&s);
      cs_inv_tracks_free(&tracks);
      cs_inv_tracks_free(&mtracks);
      shoot_free(&shoot), shoot_free(&ring);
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
                   cs_inv_stribeck(&s, fmax(vs_lo, 1e-9), fmax(vs_hi, 1e-9), have_break ? fs_break : NAN, threads, curve) == 0;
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
    /* a spring pull's ringing after its re-sticks: sigma0 from its period
     * where the presliding stiffness is further off than the ringing's
     * scan reaches (ring_fit, x 0.5-2), so that the v_s profile, the
     * ringing and the cycles begin near it (measured: suite truth 10's
     * presliding stiffness 2.15e5, its period's 6.98e5, the truth 6.82e5);
     * not where imposed motion's law gives sigma0 */
    double sp;
    if (tracks.ntrack == 0 && ring.n > 0 &&
        ring_period(&ring, x[j0], have_curve ? curve[1] : fs_break, &sp, &(double){0}) == 0 &&
        (sp > 2.0 * x[j0] || sp < 0.5 * x[j0]) && sp >= st->var[j0].lo && sp <= st->var[j0].hi) {
      x[j0] = sp;
      if (len < nnote)
        len += (size_t)snprintf(note + len, nnote - len, ", then %.4g from the ringing's period after %d re-sticks",
                                sp, ring.n);
    }
  }
  if (have_break && (have_curve || have_stiff) && len < nnote)
    len += (size_t)snprintf(note + len, nnote - len, "; F_s from the breakaway of the stick-slip cycles");
  else if (have_curve && !whole && len < nnote)
    len += (size_t)snprintf(note + len, nnote - len, "; F_s at the given start's ratio to F_c, v_s as given");
  /* then the whole law along the measured motion, from there */
  if (x_curve) memcpy(x_curve, x, sizeof(double) * (size_t)st->nvars); /* before the refinements */
  int from_cycles = 0;
  refine(st, x, &tracks, &mtracks, &shoot, &ring, have_curve, have_stiff, records, threads, note, nnote, len,
         &from_cycles);
  if (sigma1_cycles) *sigma1_cycles = from_cycles;
  shoot_free(&shoot), shoot_free(&ring);
  cs_inv_tracks_free(&tracks);
  cs_inv_tracks_free(&mtracks);
  cs_inv_samples_free(&s);
  return CS_OK;
}
