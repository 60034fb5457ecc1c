/* rig.c - the classic LuGre single-mass experiments. */
#include "cs_rig.h"
#include "rig_impl.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "cs_friction.h"
#include "cs_integrate.h"
#include "cs_math.h"

typedef enum { DRIVE_FORCE, DRIVE_SPRING, DRIVE_VELOCITY } drive_kind;

typedef struct {
  const csRig *r;
  drive_kind kind;
  double (*input)(const void *ctx, double t); /* u(t) or v(t) */
  const void *ctx;
} rig_system;

/* derivatives of (x, v, z); the friction force and input go to *F, *u */
static void rig_f(const rig_system *s, double t, const double y[3],
                  double dy[3], double *F, double *u) {
  const csRig *r = s->r;
  double v = s->kind == DRIVE_VELOCITY ? s->input(s->ctx, t) : y[1];
  double in = s->kind == DRIVE_SPRING ? r->spring * (r->pull_speed * t - y[0])
              : s->kind == DRIVE_FORCE ? s->input(s->ctx, t) : 0.0;
  *F = cs_rig_rates(r, s->kind == DRIVE_VELOCITY, v, in, y, dy);
  *u = in;
}

/* the rig as a csOdeFn */
static int rig_ode(void *ctx, double t, const double *y, double *dy) {
  double F, u;
  rig_f(ctx, t, y, dy, &F, &u);
  return 0;
}

/* one RK4 step; returns the friction force and input at the step start */
static void rig_step(const rig_system *s, double t, double h, double y[3],
                     csRigSample *at_start) {
  double k1[3], k2[3], k3[3], k4[3], yt[3], F, u;
  double *const k[4] = {k1, k2, k3, k4};
  rig_f(s, t, y, k1, &F, &u);
  *at_start = (csRigSample){t, u, y[0],
                            s->kind == DRIVE_VELOCITY ? s->input(s->ctx, t) : y[1],
                            F, y[2]};
  cs_rk4(rig_ode, (void *)s, 3, t, h, y, k, yt);
}

double cs_rig_rates(const csRig *r, int imposed, double v, double u, const double *y, double *dy) {
  double zd, f = cs_lugre_eval(&r->lugre, CS_SIGMA1_CONSTANT, 1.0, v, y[2], &zd);
  dy[0] = v;
  dy[1] = imposed ? 0.0 : (u - f) / r->mass;
  dy[2] = zd;
  return f;
}

csStatus cs_rig_check_state(const csRig *r, const double *y, double t, const char *key, csError *err) {
  double bound = 2.0 * cs_lugre_gmax(&r->lugre) / r->lugre.sigma0;
  int bad = 0;
  for (int i = 0; i < 3; i++) bad |= !isfinite(y[i]);
  if (!bad && !(fabs(y[2]) <= bound)) bad = 2;
  if (!bad) return CS_OK;
  char what[200];
  if (bad == 2)
    snprintf(what, sizeof what, "its bristle state z = %.3g m is beyond twice its bound F_s/sigma0 = %.3g m", y[2],
             bound / 2);
  else
    snprintf(what, sizeof what, "a non-finite state");
  if (strcmp(key, "rig.dt") != 0)
    return cs_error_set(err, CS_ERR_DIVERGED, key, "the rig diverged at t = %g s: %s", t, what);
  /* the bristle's fastest rate while sliding is sigma0 |v| / F_c, RK4 is
   * stable to a step of about 2.8 over it */
  double vmax = fmax(fabs(y[1]), r->pull_speed), rate = r->lugre.sigma0 * fmax(vmax, r->lugre.v_s) /
                                                       fmax(r->lugre.mu_k, 1e-300);
  return cs_error_set(err, CS_ERR_DIVERGED, "rig.dt",
                      "the rig diverged at t = %g s (%s): rig.dt = %g s is too large for its bristle dynamics "
                      "(rig.sigma0 = %g N/m makes them as fast as %.3g 1/s here: RK4 needs rig.dt below about %.2g s)",
                      t, what, r->dt, r->lugre.sigma0, rate, 2.8 / rate);
}

static csStatus check_finite(const csRig *r, const double y[3], double t, csError *err) {
  return cs_rig_check_state(r, y, t, "rig.dt", err);
}

/* ---- presliding ---------------------------------------------------------- */

typedef struct { double a, tq; } tri_ctx;

static double tri_force(const void *ctx, double t) {
  const tri_ctx *c = ctx;
  double s = t / c->tq; /* quarters: 0..1 up, 1..3 down, 3..5 up, 5..7 down, 7..8 up */
  if (s <= 1) return c->a * s;
  if (s <= 3) return c->a * (2 - s);
  if (s <= 5) return c->a * (s - 4);
  if (s <= 7) return c->a * (6 - s);
  if (s <= 8) return c->a * (s - 8);
  return 0.0;
}

/* a sample writer's stop: CS_RIG_STOP_CANCEL is an interruption, anything
 * else a failed write */
static csStatus writer_stop(int stop, double t, csError *err) {
  if (stop == CS_RIG_STOP_CANCEL) return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted at t = %g s", t);
  return cs_error_set(err, CS_ERR_IO, "", "the rig writer failed");
}

csStatus cs_rig_presliding(const csRig *r, double ratio, double tq,
                           csRigSampleFn fn, void *user, int every,
                           double *xmax, double *closure, double *fpeak,
                           csError *err) {
  tri_ctx c = {ratio * r->lugre.mu_s, tq};
  rig_system s = {r, DRIVE_FORCE, tri_force, &c};
  double y[3] = {0, 0, 0}, x_at[2] = {0, 0};
  long n = lround(8.0 * tq / r->dt), q1 = lround(tq / r->dt),
       q5 = lround(5.0 * tq / r->dt);
  *xmax = *fpeak = 0.0;
  for (long i = 0; i <= n; i++) {
    csRigSample smp;
    double t = (double)i * r->dt;
    rig_step(&s, t, r->dt, y, &smp);
    if (i == q1) x_at[0] = smp.x;
    if (i == q5) x_at[1] = smp.x;
    *xmax = fmax(*xmax, fabs(smp.x));
    *fpeak = fmax(*fpeak, fabs(smp.F));
    int stop;
    if (fn && i % every == 0 && (stop = fn(user, &smp)) != 0) return writer_stop(stop, smp.t, err);
    if (check_finite(r, y, t, err)) return CS_ERR_DIVERGED;
  }
  *closure = fabs(x_at[1] - x_at[0]);
  return CS_OK;
}

/* ---- frictional lag -------------------------------------------------------- */

typedef struct { double v0, w; } lag_ctx;

static double lag_velocity(const void *ctx, double t) {
  const lag_ctx *c = ctx;
  return c->v0 * (cos(c->w * t) + CS_RIG_LAG_OFFSET);
}

csStatus cs_rig_lag(const csRig *r, double v0, double w, int periods,
                    csRigSampleFn fn, void *user, int every, double *area,
                    double *width, csError *err) {
  lag_ctx c = {v0, w};
  rig_system s = {r, DRIVE_VELOCITY, lag_velocity, &c};
  double period = 2.0 * CS_PI / w;
  long n = lround(periods * period / r->dt), last = lround((periods - 1) * period / r->dt);
  double y[3] = {0, 0, 0}, prevF = 0, prevv = 0;
  /* rising branch (first half of the last period: v falls, then rises) */
  enum { NB = 64 };
  double up[NB], down[NB];
  int hu[NB] = {0}, hd[NB] = {0};
  *area = 0.0;
  for (long i = 0; i <= n; i++) {
    csRigSample smp;
    double t = (double)i * r->dt;
    rig_step(&s, t, r->dt, y, &smp);
    if (i > last) {
      *area += 0.5 * (smp.F + prevF) * (smp.v - prevv);
      int b = (int)((smp.v / v0 - 0.5) / 2.0 * (NB - 1) + 0.5);
      if (b >= 0 && b < NB) {
        if (smp.v > prevv) { up[b] = smp.F; hu[b] = 1; }
        else { down[b] = smp.F; hd[b] = 1; }
      }
    }
    prevF = smp.F;
    prevv = smp.v;
    int stop;
    if (fn && i % every == 0 && (stop = fn(user, &smp)) != 0) return writer_stop(stop, smp.t, err);
    if (check_finite(r, y, t, err)) return CS_ERR_DIVERGED;
  }
  *area = fabs(*area);
  *width = 0.0;
  for (int b = 0; b < NB; b++)
    if (hu[b] && hd[b]) *width = fmax(*width, fabs(up[b] - down[b]));
  return CS_OK;
}

/* ---- stick-slip ------------------------------------------------------------- */

csStatus cs_rig_stickslip(const csRig *r, double duration, csRigSampleFn fn,
                          void *user, int every, double *stick_fraction,
                          int *slips, csError *err) {
  rig_system s = {r, DRIVE_SPRING, NULL, NULL};
  double y[3] = {0, 0, 0}, prevv = 0.0;
  long n = lround(duration / r->dt), stuck = 0, after = 0;
  int slipped = 0;
  *slips = 0;
  for (long i = 0; i <= n; i++) {
    csRigSample smp;
    double t = (double)i * r->dt;
    rig_step(&s, t, r->dt, y, &smp);
    if (smp.v > r->pull_speed && prevv <= r->pull_speed) {
      (*slips)++;
      slipped = 1;
    }
    if (slipped) {
      after++;
      if (fabs(smp.v) < 1e-3 * r->pull_speed) stuck++;
    }
    prevv = smp.v;
    int stop;
    if (fn && i % every == 0 && (stop = fn(user, &smp)) != 0) return writer_stop(stop, smp.t, err);
    if (check_finite(r, y, t, err)) return CS_ERR_DIVERGED;
  }
  *stick_fraction = after ? (double)stuck / (double)after : 0.0;
  return CS_OK;
}

/* ---- a chirp of the imposed velocity ------------------------------------------- */

typedef struct { double a0, a1, f0, f1, T; } chirp_ctx;

static double chirp_velocity(const void *ctx, double t) {
  const chirp_ctx *c = ctx;
  double a = c->a0 + (c->a1 - c->a0) * t / c->T;
  return a * sin(2.0 * CS_PI * (c->f0 * t + (c->f1 - c->f0) * t * t / (2.0 * c->T)));
}

csStatus cs_rig_chirp(const csRig *r, double duration, double a0, double a1, double f0, double f1,
                      csRigSampleFn fn, void *user, int every, csError *err) {
  chirp_ctx c = {a0, a1, f0, f1, duration};
  rig_system s = {r, DRIVE_VELOCITY, chirp_velocity, &c};
  double y[3] = {0, 0, 0};
  long n = lround(duration / r->dt);
  for (long i = 0; i <= n; i++) {
    csRigSample smp;
    double t = (double)i * r->dt;
    rig_step(&s, t, r->dt, y, &smp);
    int stop;
    if (fn && i % every == 0 && (stop = fn(user, &smp)) != 0) return writer_stop(stop, smp.t, err);
    if (check_finite(r, y, t, err)) return CS_ERR_DIVERGED;
  }
  return CS_OK;
}

/* ---- break-away ------------------------------------------------------------- */

typedef struct { double rate; } ramp_ctx;

static double ramp_force(const void *ctx, double t) {
  return ((const ramp_ctx *)ctx)->rate * t;
}

csStatus cs_rig_breakaway(const csRig *r, double rate, double *f_break, const volatile int *cancel,
                          csError *err) {
  ramp_ctx c = {rate};
  rig_system s = {r, DRIVE_FORCE, ramp_force, &c};
  double y[3] = {0, 0, 0};
  double tmax = 10.0 * r->lugre.mu_s / rate + 1.0;
  long n = lround(tmax / r->dt);
  *f_break = 0.0;
  for (long i = 0; i <= n; i++) {
    csRigSample smp;
    double t = (double)i * r->dt;
    rig_step(&s, t, r->dt, y, &smp);
    *f_break = fmax(*f_break, smp.F);
    if (smp.v > 10.0 * r->lugre.v_s) return CS_OK;
    if (check_finite(r, y, t, err)) return CS_ERR_DIVERGED;
    if (cancel && i % 1024 == 0 && *cancel) return writer_stop(CS_RIG_STOP_CANCEL, t, err);
  }
  return cs_error_set(err, CS_ERR_INVALID, "rig", "no break-away within %g s",
                      tmax);
}

/* ---- steady state ------------------------------------------------------------ */

typedef struct { double v; } const_ctx;

static double const_velocity(const void *ctx, double t) {
  (void)t;
  return ((const const_ctx *)ctx)->v;
}

csStatus cs_rig_steady(const csRig *r, double v, double *F, const volatile int *cancel, csError *err) {
  const_ctx c = {v};
  rig_system s = {r, DRIVE_VELOCITY, const_velocity, &c};
  double y[3] = {0, 0, 0};
  /* the bristle settles with rate sigma0 |v| / g(v): hold 40 time constants */
  double rate = r->lugre.sigma0 * fabs(v) / cs_lugre_g(&r->lugre, v);
  long n = lround(40.0 / rate / r->dt) + 10;
  csRigSample smp = {0};
  for (long i = 0; i <= n; i++) {
    rig_step(&s, (double)i * r->dt, r->dt, y, &smp);
    if (check_finite(r, y, (double)i * r->dt, err)) return CS_ERR_DIVERGED;
    if (cancel && i % 1024 == 0 && *cancel) return writer_stop(CS_RIG_STOP_CANCEL, (double)i * r->dt, err);
  }
  *F = smp.F;
  return isfinite(*F) ? CS_OK : cs_error_set(err, CS_ERR_DIVERGED, "rig.dt", "the steady friction at v = %g m/s is not finite", v);
}

