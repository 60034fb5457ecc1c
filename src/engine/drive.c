/* drive.c - driving functions of the drives. */
#include "cs_drive.h"

#include <math.h>

#include "cs_math.h"


/* one move: displacement and rate at t */
static void move_eval(const csMove *mv, double t, double *q, double *qd) {
  *q = *qd = 0.0;
  if (mv->kind == CS_MOVE_NONE || t <= mv->t0) return;
  if (mv->duration <= 0.0) { /* a step */
    *q = mv->delta;
    return;
  }
  double T = mv->duration, s = (t - mv->t0) / T;
  if (s >= 1.0) {
    *q = mv->delta;
    return;
  }
  if (mv->kind == CS_MOVE_QUINTIC) {
    double s2 = s * s;
    *q = mv->delta * s2 * s * (10.0 - 15.0 * s + 6.0 * s2);
    *qd = mv->delta / T * 30.0 * s2 * (1.0 - 2.0 * s + s2);
    return;
  }
  /* trapezoid: accelerate over r T, cruise, decelerate over r T */
  double r = mv->ramp, vmax = mv->delta / (T * (1.0 - r)), a = vmax / (r * T);
  double tau = t - mv->t0, ta = r * T;
  if (tau < ta) {
    *q = 0.5 * a * tau * tau;
    *qd = a * tau;
  } else if (tau <= T - ta) {
    *q = 0.5 * a * ta * ta + vmax * (tau - ta);
    *qd = vmax;
  } else {
    double rest = T - tau;
    *q = mv->delta - 0.5 * a * rest * rest;
    *qd = a * rest;
  }
}

/* the uniform cubic B-spline (support [-2, 2], integral 1) and its integral
 * from -2 to x */
static double bspline3(double x) {
  x = fabs(x);
  if (x >= 2.0) return 0.0;
  if (x >= 1.0) return (2.0 - x) * (2.0 - x) * (2.0 - x) / 6.0;
  return (4.0 - 6.0 * x * x + 3.0 * x * x * x) / 6.0;
}
static double bspline3_int(double x) {
  if (x <= -2.0) return 0.0;
  if (x >= 2.0) return 1.0;
  if (x > 0.0) return 1.0 - bspline3_int(-x);
  if (x <= -1.0) return (x + 2.0) * (x + 2.0) * (x + 2.0) * (x + 2.0) / 24.0;
  double x2 = x * x; /* -1 < x <= 0: 1/24 + the integral of (4 - 6x^2 - 3x^3)/6 from -1 */
  return 0.5 + (4.0 * x - 2.0 * x2 * x - 0.75 * x2 * x2) / 6.0;
}

/* the spline move: rate sum_k c_k B(t/h - (k + 2)), h = duration/(n + 3),
 * scaled to travel delta */
static void spline_eval(const csSpline *sp, double t, double *q, double *qd) {
  *q = *qd = 0.0;
  if (sp->n <= 0 || sp->delta == 0.0 || t <= sp->t0) return;
  if (t >= sp->t0 + sp->duration) {
    *q = sp->delta;
    return;
  }
  double h = sp->duration / (sp->n + 3), x = (t - sp->t0) / h, sc = 0.0, sq = 0.0, sv = 0.0;
  for (int k = 0; k < sp->n; k++) {
    sc += sp->c[k];
    sq += sp->c[k] * bspline3_int(x - (k + 2));
    sv += sp->c[k] * bspline3(x - (k + 2));
  }
  if (!(sc > 0.0)) return; /* refused by cs_model_finalize */
  *q = sp->delta * sq / sc;
  *qd = sp->delta * sv / (sc * h);
}

/* index k with t_k <= t < t_k+1 by bisection */
static int table_find(const csProfile *p, double t) {
  int lo = 0, hi = p->ntable - 1;
  while (hi - lo > 1) {
    int mid = (lo + hi) / 2;
    if (p->table[3 * mid] <= t) lo = mid;
    else hi = mid;
  }
  return lo;
}

/* the table at t: monotone cubic, held outside */
static void table_eval(const csProfile *p, double t, double *q, double *qdot) {
  const double *tab = p->table;
  int n = p->ntable;
  if (t <= tab[0] || n == 1) {
    *q = tab[1];
    *qdot = 0.0;
    return;
  }
  if (t >= tab[3 * (n - 1)]) {
    *q = tab[3 * (n - 1) + 1];
    *qdot = 0.0;
    return;
  }
  int k = table_find(p, t);
  const double *a = tab + 3 * k, *b = a + 3;
  double h = b[0] - a[0], s = (t - a[0]) / h;
  double y0 = a[1], y1 = b[1];
  double m0 = a[2] * h, m1 = b[2] * h;
  double s2 = s * s, s3 = s2 * s;
  *q = (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * m0 +
       (-2 * s3 + 3 * s2) * y1 + (s3 - s2) * m1;
  *qdot = ((6 * s2 - 6 * s) * y0 + (3 * s2 - 4 * s + 1) * m0 +
           (-6 * s2 + 6 * s) * y1 + (3 * s2 - 2 * s) * m1) / h;
}

/* the sum of the moves (and the spline move) at t, started from q0 */
static void moves_eval(const csProfile *p, double q0, double t, double *q, double *qdot) {
  double sq = q0, sqd = 0.0, a, b;
  for (int k = 0; k < CS_MAX_MOVES; k++) {
    move_eval(&p->move[k], t, &a, &b);
    sq += a;
    sqd += b;
  }
  spline_eval(&p->spline, t, &a, &b);
  sq += a;
  sqd += b;
  *q = sq;
  *qdot = sqd;
}

void cs_drive_eval(const csProfile *p, double t, double *q, double *qdot) {
  const csShaper *sh = &p->shaper;
  if (sh->nimp == 0) { /* unshaped: exactly as without shapers */
    if (p->ntable > 0) table_eval(p, t, q, qdot);
    else moves_eval(p, p->q0, t, q, qdot);
    return;
  }
  double sq = p->ntable > 0 ? 0.0 : p->q0, sqd = 0.0;
  for (int i = 0; i < sh->nimp; i++) {
    double a, b;
    if (p->ntable > 0) table_eval(p, t - sh->imp_t[i], &a, &b);
    else moves_eval(p, 0.0, t - sh->imp_t[i], &a, &b);
    sq += sh->imp_a[i] * a;
    sqd += sh->imp_a[i] * b;
  }
  *q = sq;
  *qdot = sqd;
}

int cs_shaper_impulses(int kind, double f, double zeta, double vtol, double *t,
                       double *a) {
  if (kind == CS_SHAPER_NONE || !(f > 0.0)) return 0;
  double rz = sqrt(1.0 - zeta * zeta);
  double Td = 1.0 / (f * rz), K = exp(-zeta * CS_PI / rz);
  t[0] = 0.0;
  t[1] = 0.5 * Td;
  t[2] = Td;
  if (kind == CS_SHAPER_ZV) {
    a[0] = 1.0 / (1.0 + K);
    a[1] = K / (1.0 + K);
    return 2;
  }
  if (kind == CS_SHAPER_ZVD) {
    double d = (1.0 + K) * (1.0 + K);
    a[0] = 1.0 / d;
    a[1] = 2.0 * K / d;
    a[2] = K * K / d;
    return 3;
  }
  a[0] = 0.25 * (1.0 + vtol);
  a[1] = 0.5 * (1.0 - vtol);
  a[2] = 0.25 * (1.0 + vtol);
  return 3;
}

double cs_drive_end(const csProfile *p) {
  double shift = p->shaper.nimp > 0 ? p->shaper.imp_t[p->shaper.nimp - 1] : 0.0;
  if (p->ntable > 0) return p->table[3 * (p->ntable - 1)] + shift;
  double e = 0.0;
  for (int k = 0; k < CS_MAX_MOVES; k++) {
    const csMove *mv = &p->move[k];
    if (mv->kind != CS_MOVE_NONE && mv->delta != 0.0)
      e = fmax(e, mv->t0 + fmax(mv->duration, 0.0));
  }
  if (p->spline.n > 0 && p->spline.delta != 0.0) e = fmax(e, p->spline.t0 + p->spline.duration);
  return e > 0.0 ? e + shift : e;
}

/* the secant slope of interval k of a table */
static double secant(const double *tab, int k) {
  return (tab[3 * (k + 1) + 1] - tab[3 * k + 1]) / (tab[3 * (k + 1)] - tab[3 * k]);
}

void cs_drive_table_slopes(int n, double *tab) {
  /* Fritsch-Carlson: harmonic-mean slopes, zero at extrema, zero at the
   * ends (the table starts and ends at rest) */
  for (int k = 0; k < n; k++) {
    double *m = &tab[3 * k + 2];
    if (k == 0 || k == n - 1) {
      *m = 0.0;
      continue;
    }
    double d0 = secant(tab, k - 1), d1 = secant(tab, k);
    if (d0 * d1 <= 0.0) {
      *m = 0.0;
    } else {
      double h0 = tab[3 * k] - tab[3 * (k - 1)], h1 = tab[3 * (k + 1)] - tab[3 * k];
      double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
      *m = (w1 + w2) / (w1 / d0 + w2 / d1);
    }
  }
}
