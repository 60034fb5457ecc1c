/* integrate.c - classical RK4 with a fixed step (any system, and the
 * crane's) and the adaptive Dormand-Prince 5(4) pair with error control. */
#include "cs_integrate.h"

#include <math.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_friction.h"

int cs_rk4(csOdeFn f, void *ctx, int n, double t, double h, double *y,
           double *const k[4], double *ytmp) {
  int rc;
  for (int i = 0; i < n; i++) ytmp[i] = y[i] + 0.5 * h * k[0][i];
  if ((rc = f(ctx, t + 0.5 * h, ytmp, k[1])) != 0) return rc;
  for (int i = 0; i < n; i++) ytmp[i] = y[i] + 0.5 * h * k[1][i];
  if ((rc = f(ctx, t + 0.5 * h, ytmp, k[2])) != 0) return rc;
  for (int i = 0; i < n; i++) ytmp[i] = y[i] + h * k[2][i];
  if ((rc = f(ctx, t + h, ytmp, k[3])) != 0) return rc;
  for (int i = 0; i < n; i++) y[i] += h / 6.0 * (k[0][i] + 2.0 * (k[1][i] + k[2][i]) + k[3][i]);
  return 0;
}

/* the crane as a csOdeFn */
typedef struct {
  const csModel *m;
  csData *d;
} crane_ode;

static int crane_f(void *ctx, double t, const double *y, double *ydot) {
  crane_ode *c = ctx;
  return cs_rhs(c->m, c->d, t, y, ydot);
}

int cs_rk4_advance(const csModel *m, csData *d, double dt) {
  crane_ode c = {m, d};
  double *const k[4] = {d->stage[0], d->stage[1], d->stage[2], d->stage[3]};
  int rc = cs_rk4(crane_f, &c, CS_NY, d->t, dt, d->y, k, d->ytmp);
  if (rc == 0) d->t += dt;
  return rc;
}

int cs_rk4_step(const csModel *m, csData *d, double dt) {
  int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
  if (rc != 0) return rc;
  return cs_rk4_advance(m, d, dt);
}

void cs_integ_atol(const csModel *m, double atol[CS_NY]) {
  for (int i = 0; i < 2 * CS_NQ; i++) atol[i] = m->atol;
  for (int f = 0; f < CS_NF; f++) {
    const csLuGre *p = &m->face[f];
    double g = cs_lugre_gmax(p), scale = p->sigma0 > 0.0 && g > 0.0 ? g / p->sigma0 : 1.0;
    atol[2 * CS_NQ + f] = m->rtol * scale;
  }
}

/* the Dormand-Prince tableau (Dormand and Prince 1980; Hairer, Norsett and
 * Wanner, Solving ODEs I, table 5.2): nodes, stage weights, the fifth-order
 * weights (= last row, first same as last) and the error weights b - b^ */
static const double DP_C[7] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0};
static const double DP_A[7][6] = {
    {0},
    {1.0 / 5},
    {3.0 / 40, 9.0 / 40},
    {44.0 / 45, -56.0 / 15, 32.0 / 9},
    {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
    {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
    {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
static const double DP_E[7] = {71.0 / 57600,  0.0,         -71.0 / 16695,
                               71.0 / 1920,   -17253.0 / 339200,
                               22.0 / 525,    -1.0 / 40};

/* weights of the continuous extension (Shampine's dense output of DOPRI5) */
static const double DP_D[7] = {-12715105075.0 / 11282082432.0, 0.0,
                               87487479700.0 / 32700410799.0,
                               -10690763975.0 / 1880347072.0,
                               701980252875.0 / 199316789632.0,
                               -1453857185.0 / 822651844.0,
                               69997945.0 / 29380423.0};

/* stages 2..7 of a trial step h from (d->t, d->y) with stage[0] = f(t, y);
 * the result in d->ynew, f(ynew) in stage[6] */
static int dp_stages(const csModel *m, csData *d, double h) {
  for (int s = 1; s < 7; s++) {
    double *yt = s < 6 ? d->ytmp : d->ynew;
    for (int i = 0; i < CS_NY; i++) {
      double acc = 0.0;
      for (int k = 0; k < s; k++) acc += DP_A[s][k] * d->stage[k][i];
      yt[i] = d->y[i] + h * acc;
    }
    int rc = cs_rhs(m, d, d->t + DP_C[s] * h, yt, d->stage[s]);
    if (rc != 0) return rc;
  }
  return 0;
}

/* keep the continuous extension of the step h just taken, then move y */
static void dp_accept(csData *d, double h) {
  for (int i = 0; i < CS_NY; i++) {
    double dy = d->ynew[i] - d->y[i], b = h * d->stage[0][i] - dy, e = 0.0;
    for (int k = 0; k < 7; k++) e += DP_D[k] * d->stage[k][i];
    d->dense[0][i] = d->y[i];
    d->dense[1][i] = dy;
    d->dense[2][i] = b;
    d->dense[3][i] = dy - h * d->stage[6][i] - b;
    d->dense[4][i] = h * e;
  }
  d->dense_t0 = d->t;
  d->dense_h = h;
  memcpy(d->y, d->ynew, sizeof d->y);
}

void cs_dopri5_dense(const csData *d, double t, double *y) {
  double th = (t - d->dense_t0) / d->dense_h, th1 = 1.0 - th;
  for (int i = 0; i < CS_NY; i++)
    y[i] = d->dense[0][i] +
           th * (d->dense[1][i] +
                 th1 * (d->dense[2][i] + th * (d->dense[3][i] + th1 * d->dense[4][i])));
}

int cs_dopri5_step(const csModel *m, csData *d, double h) {
  int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
  if (rc == 0) rc = dp_stages(m, d, h);
  if (rc != 0) return rc;
  dp_accept(d, h);
  d->t += h;
  return 0;
}

int cs_dopri5_advance(const csModel *m, csData *d, const double atol[CS_NY],
                      double t_end, double *h, long *nrhs) {
  const double safety = 0.9, grow_max = 5.0, shrink_min = 0.2;
  double hmax = fmin(m->hmax, t_end - d->t), hwant = fmin(*h, m->hmax);
  int rejected = 0;
  for (;;) {
    double hmin = 1e-14 * (1.0 + fabs(d->t));
    double step = fmin(hwant, hmax);
    int last = step >= t_end - d->t - hmin;
    if (last) step = t_end - d->t;
    if (step < hmin) return CS_STEP_TOO_SMALL;

    int rc = dp_stages(m, d, step);
    *nrhs += 6;
    if (rc != 0) { /* a stage left the model's range: retry smaller */
      hwant = 0.25 * step;
      rejected = 1;
      continue;
    }
    /* weighted RMS norm of the local error estimate */
    double sum = 0.0;
    for (int i = 0; i < CS_NY; i++) {
      double e = 0.0;
      for (int k = 0; k < 7; k++) e += DP_E[k] * d->stage[k][i];
      double sc = atol[i] + m->rtol * fmax(fabs(d->y[i]), fabs(d->ynew[i]));
      e = step * e / sc;
      sum += e * e;
    }
    double err = sqrt(sum / CS_NY);
    if (!(err <= 1.0)) {
      double f = isfinite(err) ? fmax(shrink_min, safety * pow(err, -0.2)) : shrink_min;
      hwant = step * f;
      rejected = 1;
      continue;
    }
    /* accepted: the next step grows (not after a rejection) and keeps the
     * size asked for when this one was only cut to land on t_end */
    double f = err > 0.0 ? safety * pow(err, -0.2) : grow_max;
    f = fmin(grow_max, fmax(shrink_min, f));
    if (rejected) f = fmin(f, 1.0);
    double next = step * f;
    if (last && next < hwant) next = hwant;
    *h = fmin(next, m->hmax);
    dp_accept(d, step);
    memcpy(d->stage[0], d->stage[6], sizeof d->stage[0]);
    d->t = last ? t_end : d->t + step;
    return 0;
  }
}
