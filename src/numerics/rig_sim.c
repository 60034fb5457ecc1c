/* rig_sim.c - the single-mass rig driven as a measured record (fits): the
 * velocity or displacement imposed, the mass pulled through a spring or
 * driven by a measured force; integrated by GSL's explicit Prince-Dormand
 * 8(9) pair (error-controlled; a run that turns stiff goes to CVODE), by
 * CVODE (BDF with a dense 3 x 3 Newton matrix, error-controlled) or by
 * RK4, outputs at the samples. */
#include "cs_rig.h"
#include "rig_impl.h"
#include "sun_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "cs_friction.h"
#include "cs_integrate.h"


/* the state y = (x, v, z); v is an input (not a state) when imposed */
enum { RX, RV, RZ, NSTATE };

struct csRigSim {
  SUNContext ctx;
  void *mem;                 /* CVODE memory (created by the first CVODE run) */
  N_Vector y, atol;
  SUNMatrix A;
  SUNLinearSolver ls;
  gsl_odeiv2_step *step;     /* the explicit pair (made by its first run) */
  gsl_odeiv2_evolve *evolve;
  gsl_odeiv2_control *control; /* its error test, for the tolerances in ctol */
  double ctol[NSTATE + 1];
  /* the run in progress */
  const csRig *r;
  const csRigDrive *d;
  const double *vin;         /* the imposed velocity at the samples */
  double *vbuf;              /* its buffer for a displacement drive */
  int nvbuf;
  int k;                     /* the sample interval last used */
  char msg[256];             /* CVODE's last error message */
  csSunMsg sunmsg;           /* where SUNDIALS puts it: msg */
  const volatile int *cancel;/* non-zero: stop at the next sample */
};

void cs_rig_sim_set_cancel(csRigSim *s, const volatile int *flag) { s->cancel = flag; }

static csStatus rig_cancelled(const csRigSim *s, double t, csError *err) {
  if (s->cancel && *s->cancel) return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted at t = %g s", t);
  return CS_OK;
}

csRigSim *cs_rig_sim_create(void) {
  gsl_set_error_handler_off(); /* GSL reports by status codes, never aborts */
  return calloc(1, sizeof(csRigSim));
}

void cs_rig_sim_free(csRigSim *s) {
  if (!s) return;
  if (s->mem) CVodeFree(&s->mem);
  if (s->ls) SUNLinSolFree(s->ls);
  if (s->A) SUNMatDestroy(s->A);
  if (s->y) N_VDestroy(s->y);
  if (s->atol) N_VDestroy(s->atol);
  if (s->ctx) SUNContext_Free(&s->ctx);
  if (s->evolve) gsl_odeiv2_evolve_free(s->evolve);
  if (s->control) gsl_odeiv2_control_free(s->control);
  if (s->step) gsl_odeiv2_step_free(s->step);
  free(s->vbuf);
  free(s);
}

/* ---- the drive -------------------------------------------------------------------- */

/* the value of samples f at t: a cubic through them (Hermite, with the
 * slopes of the neighbours: continuous with its rate), held outside */
static double slope(const csRigDrive *d, const double *f, int k) {
  int a = k > 0 ? k - 1 : k, b = k + 1 < d->n ? k + 1 : k;
  return (f[b] - f[a]) / (d->t[b] - d->t[a]);
}

/* the sample interval [t[k], t[k+1]) that holds t, t[0] <= t < t[n-1] */
static int interval(csRigSim *s, double t) {
  const csRigDrive *d = s->d;
  int k = s->k;
  while (k > 0 && d->t[k] > t) k--;
  while (k + 2 < d->n && d->t[k + 1] <= t) k++;
  return s->k = k;
}

static double sampled(csRigSim *s, const double *f, double t) {
  const csRigDrive *d = s->d;
  int n = d->n;
  if (n == 1 || t <= d->t[0]) return f[0];
  if (t >= d->t[n - 1]) return f[n - 1];
  int k = interval(s, t);
  double h = d->t[k + 1] - d->t[k], a = (t - d->t[k]) / h, a2 = a * a, a3 = a2 * a;
  return (2 * a3 - 3 * a2 + 1) * f[k] + (a3 - 2 * a2 + a) * h * slope(d, f, k) + (-2 * a3 + 3 * a2) * f[k + 1] +
         (a3 - a2) * h * slope(d, f, k + 1);
}

/* the rate of that cubic at t: at a sample its slope there (central
 * differences inside, one-sided at the ends), zero outside the samples */
static double sampled_rate(csRigSim *s, const double *f, double t) {
  const csRigDrive *d = s->d;
  int n = d->n;
  if (n == 1 || t < d->t[0] || t > d->t[n - 1]) return 0.0;
  if (t == d->t[n - 1]) return slope(d, f, n - 1);
  int k = interval(s, t);
  double h = d->t[k + 1] - d->t[k], a = (t - d->t[k]) / h, a2 = a * a;
  return (6 * a2 - 6 * a) * (f[k] - f[k + 1]) / h + (3 * a2 - 4 * a + 1) * slope(d, f, k) +
         (3 * a2 - 2 * a) * slope(d, f, k + 1);
}

static int imposed(const csRigDrive *d) { return d->experiment == CS_RIG_IMPOSED_V || d->experiment == CS_RIG_IMPOSED_X; }

/* the applied force at t (spring or measured) and the velocity */
static void inputs(csRigSim *s, double t, const double *y, double *u, double *v) {
  const csRig *r = s->r;
  const csRigDrive *d = s->d;
  *v = imposed(d) ? sampled(s, s->vin, t) : y[RV];
  if (d->experiment == CS_RIG_PULLED) *u = r->spring * (r->pull_speed * t - y[RX]);
  else if (d->experiment == CS_RIG_FORCED) *u = sampled(s, d->in, t);
  else *u = 0.0;
}

/* dy/dt; the friction force into *F */
static void rig_rates(csRigSim *s, double t, const double *y, double *dy, double *F, double *u) {
  double v;
  inputs(s, t, y, u, &v);
  *F = cs_rig_rates(s->r, imposed(s->d), v, *u, y, dy);
}

/* the outputs of the state y at t */
static void outputs(csRigSim *s, double t, const double *y, double *out) {
  double dy[NSTATE], F, u, v, uu;
  rig_rates(s, t, y, dy, &F, &u);
  inputs(s, t, y, &uu, &v);
  out[CS_RIG_F] = F;
  if (s->d->inertia && imposed(s->d)) out[CS_RIG_F] += s->r->mass * sampled_rate(s, s->vin, t);
  out[CS_RIG_X] = y[RX];
  out[CS_RIG_V] = v;
  out[CS_RIG_U] = u;
}

static csStatus check_state(const csRig *r, const double *y, double t, const char *key, csError *err) {
  return cs_rig_check_state(r, y, t, key, err);
}

/* the next event of a run with the samples before k and the outputs before
 * j taken: its time, whether it is a sample, whether an output (an output
 * at a sample's time is one event); 0 when none is left: the run ends at
 * its last output (the samples after it change none; a fit's horizon
 * stage asks for the first part of a record only) */
static int next_event(const csRigDrive *d, int k, int j, double *te, int *sample, int *output) {
  int nout = d->nout > 0 ? d->nout : d->n;
  const double *to = d->nout > 0 ? d->tout : d->t;
  if (j >= nout) return 0;
  double ts = k < d->n ? d->t[k] : INFINITY, tj = to[j];
  *te = ts < tj ? ts : tj;
  *sample = ts == *te;
  *output = tj == *te;
  return 1;
}

/* ---- RK4 at rig.dt, several steps per sample interval ------------------------------ */

static int rk4_f(void *ctx, double t, const double *y, double *dy) {
  double F, u;
  rig_rates(ctx, t, y, dy, &F, &u);
  return 0;
}

static csStatus run_rk4(csRigSim *s, double t0, double *y, double (*out)[CS_RIG_NOUT], csError *err) {
  const csRigDrive *d = s->d;
  const csRig *r = s->r;
  double t = t0, te;
  int k = 0, j = 0, sample, output;
  while (next_event(d, k, j, &te, &sample, &output)) {
    double span = te - t;
    long steps = (long)ceil(span / r->dt - 1e-9);
    if (steps < 1) steps = span > 0 ? 1 : 0;
    double h = steps ? span / (double)steps : 0.0;
    for (long i = 0; i < steps; i++) {
      double k1[NSTATE], k2[NSTATE], k3[NSTATE], k4[NSTATE], yt[NSTATE];
      double *const kk[4] = {k1, k2, k3, k4};
      rk4_f(s, t + (double)i * h, y, k1);
      cs_rk4(rk4_f, s, NSTATE, t + (double)i * h, h, y, kk, yt);
    }
    t = te;
    csStatus st = check_state(r, y, t, "rig.dt", err);
    if (st == CS_OK) st = rig_cancelled(s, t, err);
    if (st != CS_OK) return st;
    if (output) outputs(s, t, y, out[j++]);
    k += sample;
  }
  return CS_OK;
}

/* ---- CVODE --------------------------------------------------------------------------- */

static int cv_f(sunrealtype t, N_Vector yv, N_Vector dyv, void *user) {
  double F, u;
  const double *y = N_VGetArrayPointer(yv);
  double *dy = N_VGetArrayPointer(dyv);
  rig_rates(user, t, y, dy, &F, &u);
  for (int i = 0; i < NSTATE; i++)
    if (!isfinite(dy[i])) return 1; /* recoverable: a smaller step */
  return 0;
}

/* CVODE's memory, made the first time */
static int cv_create(csRigSim *s) {
  if (s->mem) return 0;
  s->sunmsg = (csSunMsg){s->msg, sizeof s->msg};
  if (cs_sun_context(&s->ctx, &s->sunmsg) != 0) return -1;
  s->y = N_VNew_Serial(NSTATE, s->ctx);
  s->atol = N_VNew_Serial(NSTATE, s->ctx);
  s->A = s->y ? SUNDenseMatrix(NSTATE, NSTATE, s->ctx) : NULL;
  s->ls = s->A ? SUNLinSol_Dense(s->y, s->A, s->ctx) : NULL;
  s->mem = CVodeCreate(CV_BDF, s->ctx);
  if (!s->y || !s->atol || !s->ls || !s->mem) return -1;
  N_VConst(0.0, s->y);
  int f = CVodeInit(s->mem, cv_f, 0.0, s->y);
  if (f == CV_SUCCESS) f = CVodeSetLinearSolver(s->mem, s->ls, s->A);
  if (f == CV_SUCCESS) f = cs_sun_cvode_errors(s->mem, &s->sunmsg);
  return f == CV_SUCCESS ? 0 : -1;
}

static csStatus run_cvode(csRigSim *s, double t0, double *y, double (*out)[CS_RIG_NOUT], csError *err) {
  const csRig *r = s->r;
  const csRigDrive *d = s->d;
  if (cv_create(s) != 0) return cs_error_set(err, CS_ERR_NOMEM, "rig.integrator", "CVODE could not be set up");
  double *a = N_VGetArrayPointer(s->atol), *yy = N_VGetArrayPointer(s->y);
  a[RX] = a[RV] = r->atol;
  a[RZ] = r->rtol * (cs_lugre_gmax(&r->lugre) > 0 ? cs_lugre_gmax(&r->lugre) / r->lugre.sigma0 : 1.0);
  memcpy(yy, y, sizeof(double) * NSTATE);
  double tmax = d->t[d->n - 1], span = tmax - t0;
  int f = CVodeReInit(s->mem, t0, s->y);
  if (f == CV_SUCCESS) f = CVodeSetUserData(s->mem, s);
  if (f == CV_SUCCESS) f = CVodeSVtolerances(s->mem, r->rtol, s->atol);
  if (f == CV_SUCCESS) f = CVodeSetMaxNumSteps(s->mem, 100000000);
  if (f == CV_SUCCESS) f = CVodeSetMaxStep(s->mem, span > 0 ? span / 20 : 1.0);
  if (f == CV_SUCCESS && span > 0) f = CVodeSetStopTime(s->mem, tmax);
  if (f != CV_SUCCESS) return cs_error_set(err, CS_ERR_ARG, "rig.integrator", "CVODE could not be set up (flag %d)", f);
  double t = t0, te;
  int sampled_input = imposed(d) || d->experiment == CS_RIG_FORCED;
  int k = 0, j = 0, sample, output;
  while (next_event(d, k, j, &te, &sample, &output)) {
    if (te > t) {
      sunrealtype tr;
      /* a sampled input is one cubic per interval: no step spans two (an
       * implicit step sees its input only at its end, and a step across a
       * sample sees no kink of the cubics either); an output between
       * samples is interpolated, the steps are the same */
      f = sampled_input ? CVodeSetStopTime(s->mem, d->t[k]) : CV_SUCCESS;
      if (f == CV_SUCCESS) f = CVode(s->mem, te, s->y, &tr, CV_NORMAL);
      if (f < 0)
        return cs_error_set(err, CS_ERR_TOLERANCE, "rig.rtol",
                            "CVODE gave up on the rig at t = %g s (flag %d: %s): rig.rtol = %g, rig.atol = %g cannot be "
                            "met", (double)tr, f, s->msg[0] ? s->msg : "no message", r->rtol, r->atol);
      t = te;
    }
    csStatus st = check_state(r, yy, t, "rig.rtol", err);
    if (st == CS_OK) st = rig_cancelled(s, t, err);
    if (st != CS_OK) return st;
    if (output) outputs(s, t, yy, out[j++]);
    k += sample;
  }
  return CS_OK;
}

/* ---- Prince-Dormand 8(9), explicit (GSL) ------------------------------------------ */

/* a run of the pair that takes more than RK8_STIFF_STEPS steps per event
 * (sample or output) on average, after its first RK8_STIFF_FREE, has turned
 * stiff (its steps are held by stability, not accuracy): CVODE's BDF then
 * runs it from the start, which costs less there (an explicit step is
 * about half a BDF step's work) */
#define RK8_STIFF_STEPS 10
#define RK8_STIFF_FREE 1000

static int rk8_f(double t, const double y[], double dy[], void *ctx) {
  double F, u;
  rig_rates(ctx, t, y, dy, &F, &u);
  for (int i = 0; i < NSTATE; i++)
    if (!isfinite(dy[i])) return GSL_EBADFUNC;
  return GSL_SUCCESS;
}

/* CS_OK, CS_ERR_CANCELLED, or CS_ERR_TOLERANCE when the pair gave up (a
 * failed step, a non-finite rate, a state the rig refuses, or stiffness):
 * the caller runs CVODE from the start */
static csStatus run_rk8(csRigSim *s, double t0, double *y, double (*out)[CS_RIG_NOUT], csError *err) {
  const csRig *r = s->r;
  const csRigDrive *d = s->d;
  if (!s->step) s->step = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, NSTATE);
  if (!s->evolve) s->evolve = gsl_odeiv2_evolve_alloc(NSTATE);
  /* the tolerances of CVODE's run: rtol |y_i| + atol_i, z's atol scaled to
   * its bound (GSL's test is on the largest component, CVODE's an RMS) */
  double scale[NSTATE] = {r->atol, r->atol, r->rtol * (cs_lugre_gmax(&r->lugre) > 0 ? cs_lugre_gmax(&r->lugre) / r->lugre.sigma0 : 1.0)};
  if (s->control && (s->ctol[0] != r->rtol || memcmp(s->ctol + 1, scale, sizeof scale) != 0)) {
    gsl_odeiv2_control_free(s->control); /* made again only when the tolerances change */
    s->control = NULL;
  }
  if (!s->control) {
    s->control = gsl_odeiv2_control_scaled_new(1.0, r->rtol, 1.0, 0.0, scale, NSTATE);
    s->ctol[0] = r->rtol;
    memcpy(s->ctol + 1, scale, sizeof scale);
  }
  gsl_odeiv2_control *c = s->control;
  if (!s->step || !s->evolve || !c) return cs_error_set(err, CS_ERR_NOMEM, "rig.integrator", "out of memory");
  gsl_odeiv2_step_reset(s->step);
  gsl_odeiv2_evolve_reset(s->evolve);
  gsl_odeiv2_system sys = {rk8_f, NULL, NSTATE, s};
  double tmax = d->t[d->n - 1], span = tmax - t0;
  double hmax = span > 0 ? span / 20 : 1.0, h = fmin(1e-6, hmax), t = t0, te;
  long steps = 0, events = 0;
  int k = 0, j = 0, sample, output;
  csStatus st = CS_OK;
  while (st == CS_OK && next_event(d, k, j, &te, &sample, &output)) {
    while (t < te) {
      if (h > hmax) h = hmax;
      int f = gsl_odeiv2_evolve_apply(s->evolve, c, s->step, &sys, &t, te, &h, y);
      if (f != GSL_SUCCESS || ++steps > RK8_STIFF_FREE + RK8_STIFF_STEPS * events) {
        st = cs_error_set(err, CS_ERR_TOLERANCE, "rig.rtol", "the explicit pair gave up at t = %g s", t);
        break;
      }
    }
    if (st != CS_OK) break;
    t = te;
    events++;
    csError e2;
    if (check_state(r, y, t, "rig.rtol", &e2) != CS_OK) {
      st = cs_error_set(err, CS_ERR_TOLERANCE, "rig.rtol", "the explicit pair left the rig's states at t = %g s", t);
      break;
    }
    st = rig_cancelled(s, t, err);
    if (st != CS_OK) break;
    if (output) outputs(s, t, y, out[j++]);
    k += sample;
  }
  return st;
}

/* ---- a run ---------------------------------------------------------------------------- */

/* the imposed velocity at the samples: given, or from the displacement by
 * central differences */
static csStatus imposed_velocity(csRigSim *s, csError *err) {
  const csRigDrive *d = s->d;
  if (d->experiment == CS_RIG_IMPOSED_V) {
    s->vin = d->in;
    return CS_OK;
  }
  if (d->experiment != CS_RIG_IMPOSED_X) return CS_OK;
  if (s->nvbuf < d->n) {
    double *b = realloc(s->vbuf, sizeof(double) * (size_t)d->n);
    if (!b) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    s->vbuf = b;
    s->nvbuf = d->n;
  }
  for (int k = 0; k < d->n; k++) {
    int a = k > 0 ? k - 1 : k, b = k + 1 < d->n ? k + 1 : k;
    s->vbuf[k] = a == b ? 0.0 : (d->in[b] - d->in[a]) / (d->t[b] - d->t[a]);
  }
  s->vin = s->vbuf;
  return CS_OK;
}

csStatus cs_rig_run(csRigSim *s, const csRig *r, const csRigDrive *d, double (*out)[CS_RIG_NOUT], csError *err) {
  if (d->n < 1) return cs_error_set(err, CS_ERR_ARG, "", "a rig run needs samples");
  s->r = r;
  s->d = d;
  s->k = 0;
  s->msg[0] = '\0';
  csStatus st = imposed_velocity(s, err);
  if (st != CS_OK) return st;
  /* at rest with relaxed bristles: from t = 0 for the spring pull, else at
   * the first sample */
  double t0 = d->experiment == CS_RIG_PULLED && !d->from_state ? fmin(0.0, d->t[0]) : d->t[0];
  for (int j = 0; j < d->nout; j++)
    if (!(d->tout[j] >= (j ? d->tout[j - 1] : t0) && d->tout[j] <= d->t[d->n - 1]) || (j && d->tout[j] == d->tout[j - 1]))
      return cs_error_set(err, CS_ERR_ARG, "", "a rig run's output times increase within its samples (t = %g s)",
                          d->tout[j]);
  double y[NSTATE] = {d->experiment == CS_RIG_IMPOSED_X ? d->in[0] : 0.0, 0.0, 0.0};
  if (d->from_state) memcpy(y, d->y0, sizeof y);
  if (r->integrator == CS_RIG_RK4) return run_rk4(s, t0, y, out, err);
  if (r->integrator == CS_RIG_RK8PD) {
    double y0[NSTATE];
    memcpy(y0, y, sizeof y0);
    csStatus st8 = run_rk8(s, t0, y, out, err);
    if (st8 != CS_ERR_TOLERANCE) return st8;
    memcpy(y, y0, sizeof y0); /* stiff, or refused: BDF from the start */
    s->k = 0;
  }
  return run_cvode(s, t0, y, out, err);
}
