/* sim.c - the time loop of each integrator (rk4, dopri5, cvode): initial
 * state, steps, checks, metrics and sampling. */
#include "cs_sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <string.h>

#include "cs_cvode.h"
#include "cs_dyn.h"
#include "cs_friction.h"
#include "cs_integrate.h"

struct csSim {
  const csModel *m;   /* shared, read-only */
  csData *d;          /* this run's state */
  csMetrics metrics;
  csSampleFn sampler;
  void *user;
  const volatile int *cancel;
  csProgressTimeFn progress;
  void *progress_user;
  int state_only;     /* the sampler reads only d->t and d->y */
  csCvode *cv;        /* CVODE memory, created by the first cvode run */
  long rhs_calls;     /* right-hand sides of the last run */
  long steps;         /* integrator steps of the last run */
  /* the fastest spring or damper of the model at the start (friction
   * aside): what an explicit step too large fails on first */
  double fast_rate;   /* 1/s */
  char fast_key[48];  /* its parameter */
  char fast_what[160];/* in words */
};

csSim *cs_sim_create(const csModel *m) {
  csSim *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->m = m;
  s->d = cs_data_create(m);
  if (!s->d) {
    free(s);
    return NULL;
  }
  cs_metrics_init(&s->metrics, m);
  return s;
}

void cs_sim_set_sampler(csSim *s, csSampleFn fn, void *user) {
  s->sampler = fn;
  s->user = user;
  s->state_only = 0;
}

void cs_sim_set_state_sampler(csSim *s, csSampleFn fn, void *user) {
  cs_sim_set_sampler(s, fn, user);
  s->state_only = 1;
}

void cs_sim_set_cancel(csSim *s, const volatile int *flag) { s->cancel = flag; }

void cs_sim_set_progress(csSim *s, csProgressTimeFn fn, void *user) {
  s->progress = fn;
  s->progress_user = user;
}

const csMetrics *cs_sim_metrics(const csSim *s) { return &s->metrics; }
const csData *cs_sim_data(const csSim *s) { return s->d; }
long cs_sim_rhs_calls(const csSim *s) { return s->rhs_calls; }
long cs_sim_steps(const csSim *s) { return s->steps; }

void cs_sim_free(csSim *s) {
  if (!s) return;
  cs_cvode_free(s->cv);
  cs_data_free(s->d);
  free(s);
}

/* the setting that decides the accuracy of the integrator in use */
static const char *step_key(const csModel *m) {
  return m->integrator == CS_INTEG_RK4 ? "sim.dt" : "sim.rtol";
}
static double step_value(const csModel *m) {
  return m->integrator == CS_INTEG_RK4 ? m->dt : m->rtol;
}

csStatus cs_sim_check_state(const csModel *m, const double *y, double t,
                            csError *err) {
  for (int i = 0; i < CS_NY; i++)
    if (!isfinite(y[i])) {
      const char *what = i < CS_NQ       ? cs_coord_name(i)
                         : i < 2 * CS_NQ ? cs_coord_name(i - CS_NQ)
                                         : cs_face_name(i - 2 * CS_NQ);
      return cs_error_set(err, CS_ERR_DIVERGED, step_key(m),
                          "diverged at t = %.6g s: %s%s is not finite", t,
                          i >= CS_NQ && i < 2 * CS_NQ ? "rate of " : "", what);
    }
  for (int i = 0; i < 3; i++)
    if (fabs(y[i]) > 0.5 || fabs(y[3 + i]) > 0.2)
      return cs_error_set(err, CS_ERR_DIVERGED, step_key(m),
                          "diverged at t = %.6g s: chassis coordinate %s = %g "
                          "left the small-displacement range", t,
                          cs_coord_name(fabs(y[i]) > 0.5 ? i : 3 + i),
                          fabs(y[i]) > 0.5 ? y[i] : y[3 + i]);
  if (!(y[CS_Z5] > 0.0 && y[CS_Z5] < m->l4))
    return cs_error_set(err, CS_ERR_DIVERGED, step_key(m),
                        "diverged at t = %.6g s: telescope extension z5 = %g m "
                        "left its guide (0, %g)", t, y[CS_Z5], m->l4);
  if (m->friction)
    for (int f = 0; f < CS_NF; f++) {
      const csLuGre *p = &m->face[f];
      double bound = 2.0 * cs_lugre_gmax(p) / p->sigma0, z = y[2 * CS_NQ + f];
      if (p->sigma0 > 0.0 && fabs(z) > bound)
        return cs_error_set(err, CS_ERR_DIVERGED, step_key(m),
                            "diverged at t = %.6g s: LuGre state of face %s, "
                            "z = %.3g m, is beyond twice its bound mu_s/sigma0 "
                            "= %.3g m: %s %s = %g is too %s for the bristle "
                            "dynamics", t, cs_face_name(f), z, bound / 2.0,
                            m->integrator == CS_INTEG_RK4 ? "the step" : "the tolerance",
                            step_key(m), step_value(m),
                            m->integrator == CS_INTEG_RK4 ? "large" : "loose");
    }
  return CS_OK;
}

/* the fastest spring or damper at the start: damping d over the inertia
 * it acts on, or sqrt(stiffness / inertia); d must describe the initial
 * state (its A) */
static void fastest_element(csSim *s) {
  const csModel *m = s->m;
  const csData *d = s->d;
  s->fast_rate = 0;
  s->fast_key[0] = s->fast_what[0] = '\0';
#define CONSIDER(rate, key, ...)                                          \
  do {                                                                    \
    double r_ = (rate);                                                   \
    if (r_ > s->fast_rate) {                                              \
      s->fast_rate = r_;                                                  \
      snprintf(s->fast_key, sizeof s->fast_key, "%s", key);               \
      snprintf(s->fast_what, sizeof s->fast_what, __VA_ARGS__);           \
    }                                                                     \
  } while (0)
  CONSIDER(m->rope_damp / m->load_mass, "rope.damping", "rope.damping = %g N s/m on load.mass = %g kg", m->rope_damp,
           m->load_mass);
  CONSIDER(sqrt(m->rope_stiff / m->load_mass), "rope.stiffness", "rope.stiffness = %g N/m on load.mass = %g kg",
           m->rope_stiff, m->load_mass);
  for (int j = 0; j < CS_ND; j++) {
    double I = d->A[CS_PSI2 + j][CS_PSI2 + j];
    char key[32];
    if (!(I > 0)) continue;
    snprintf(key, sizeof key, "drive%d.damping", j + 2);
    CONSIDER(m->drive[j].damp / I, key, "%s = %g on an inertia of %g", key, m->drive[j].damp, I);
    snprintf(key, sizeof key, "drive%d.stiffness", j + 2);
    CONSIDER(sqrt(m->drive[j].stiff / I), key, "%s = %g on an inertia of %g", key, m->drive[j].stiff, I);
  }
  for (int i = 0; i < CS_NS; i++)
    for (int r = 0; r < 3; r++) {
      double M = d->A[r][r];
      char key[32];
      if (!(M > 0)) continue;
      snprintf(key, sizeof key, "support%d.d%c", i + 1, "xyz"[r]);
      CONSIDER(m->support[i].damp[r] / M, key, "%s = %g N s/m on the chassis' %g kg", key, m->support[i].damp[r], M);
      snprintf(key, sizeof key, "support%d.s%c", i + 1, "xyz"[r]);
      CONSIDER(sqrt(m->support[i].stiff[r] / M), key, "%s = %g N/m on the chassis' %g kg", key, m->support[i].stiff[r], M);
    }
#undef CONSIDER
}

/* RK4 at sim.dt too coarse for the fastest element: the error names it */
static int step_too_coarse(const csSim *s) {
  return s->m->integrator == CS_INTEG_RK4 && s->fast_rate * s->m->dt > 2.0;
}

static csStatus coarse_error(const csSim *s, csStatus code, double t, const char *seen, csError *err) {
  const csModel *m = s->m;
  return cs_error_set(err, code, "sim.dt",
                      "%s at t = %.6g s: the step sim.dt = %g s is too large for %s, a mode of %.3g 1/s (RK4 needs "
                      "sim.dt below %.2g s; sim.integrator = cvode takes stiff modes in its stride)",
                      seen, t, m->dt, s->fast_what, s->fast_rate, 2.8 / s->fast_rate);
}

static csStatus rhs_error(const csSim *s, int rc, double t, csError *err) {
  const csModel *m = s->m;
  const csData *d = s->d;
  if (rc == CS_RHS_FRICTION) {
    if (step_too_coarse(s)) return coarse_error(s, CS_ERR_FRICTION, t, "the friction loop did not converge", err);
    int fm = 0;
    for (int f = 1; f < CS_NF; f++)
      if (fabs(d->mu[f]) > fabs(d->mu[fm])) fm = f;
    if (m->integrator == CS_INTEG_RK4)
      return cs_error_set(err, CS_ERR_FRICTION, "sim.dt",
                          "the friction loop did not converge at t = %.6g s (LuGre state of face %s gives mu = %.3g): the "
                          "step sim.dt = %g s is most likely too large for the bristle dynamics (RK4 with friction "
                          "needs about 1e-5 s), or friction.fp_maxit = %d too small", t, cs_face_name(fm), d->mu[fm],
                          m->dt, m->fp_maxit);
    return cs_error_set(err, CS_ERR_FRICTION, "friction.fp_maxit",
                        "the friction loop did not converge at t = %.6g s (LuGre state of face %s gives mu = %.3g) "
                        "within friction.fp_maxit = %d iterations", t, cs_face_name(fm), d->mu[fm], m->fp_maxit);
  }
  if (step_too_coarse(s))
    return coarse_error(s, CS_ERR_DIVERGED, t, rc == CS_RHS_NOT_SPD ? "diverged" : "diverged (a non-finite acceleration)",
                        err);
  if (rc == CS_RHS_NOT_SPD) {
    csStatus st = cs_sim_check_state(m, d->y, t, err); /* a state gone wild says more than its mass matrix */
    if (st != CS_OK) return st;
    return cs_error_set(err, CS_ERR_NOT_SPD, "", "the mass matrix is not positive definite at t = %.6g s", t);
  }
  return cs_error_set(err, CS_ERR_DIVERGED, step_key(m), "diverged at t = %.6g s: a non-finite acceleration", t);
}

/* one visited state (d describes it): metrics with time weight w, the
 * sampler when it is a sample time, the cancel flag */
static csStatus visit(csSim *s, double w, int sample, long n, csError *err) {
  cs_metrics_update(&s->metrics, s->m, s->d, w);
  if (sample && s->sampler && s->sampler(s->user, s->m, s->d) != 0)
    return cs_error_set(err, CS_ERR_IO, "", "the output writer failed");
  if (s->cancel && *s->cancel) /* every step: a volatile read costs nothing beside a step */
    return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted at t = %g s", s->d->t);
  if (s->progress && n % 4096 == 0) s->progress(s->progress_user, s->d->t, s->m->duration);
  return CS_OK;
}

/* the paper's fixed-step RK4: each pass computes f(t, y) first (its data
 * describe the state at t), then samples and accumulates, then finishes the
 * step; metrics weigh each state with the step that follows it */
static csStatus run_rk4(csSim *s, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  csStatus st;
  long nsteps = lround(m->duration / m->dt);
  long every = lround(m->output_dt / m->dt);
  if (every < 1) every = 1;
  for (long n = 0;; n++) {
    int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
    s->rhs_calls++;
    if (rc != 0) return rhs_error(s, rc, d->t, err);
    st = visit(s, n < nsteps ? m->dt : 0.0, n % every == 0 || n == nsteps, n, err);
    if (st != CS_OK) return st;
    if (n == nsteps) break;
    rc = cs_rk4_advance(m, d, m->dt);
    s->rhs_calls += 3;
    s->steps++;
    d->t = (double)(n + 1) * m->dt; /* no drift of the clock */
    if (rc != 0) return rhs_error(s, rc, d->t, err);
    if ((st = cs_sim_check_state(m, d->y, d->t, err)) != CS_OK)
      return step_too_coarse(s) ? coarse_error(s, st, d->t, "diverged", err) : st;
  }
  return CS_OK;
}

/* time of sample k: k output steps, the last one cut at the duration */
static double sample_time(const csModel *m, long k) {
  return fmin((double)k * m->output_dt, m->duration);
}

static csStatus too_many_steps(const csSim *s, csError *err) {
  if (s->m->integrator == CS_INTEG_DOPRI5 && s->fast_rate > 1e5) /* stability, not accuracy, sets its step */
    return cs_error_set(err, CS_ERR_TOLERANCE, "sim.max_steps",
                        "%ld steps reached at t = %.6g s before the end: Dormand-Prince is held to steps below about "
                        "%.2g s by %s, a mode of %.3g 1/s, whatever sim.rtol; sim.integrator = cvode takes it in its "
                        "stride", s->steps, s->d->t, 3.3 / s->fast_rate, s->fast_what, s->fast_rate);
  return cs_error_set(err, CS_ERR_TOLERANCE, "sim.max_steps",
                      "%ld steps reached at t = %.6g s before the end: "
                      "sim.max_steps = %d is too small for sim.rtol = %g",
                      s->steps, s->d->t, s->m->max_steps, s->m->rtol);
}

/* the samples in (t_sampled, t] of an adaptive run, from the interpolant
 * of its last step (dopri5: the continuous extension; cvode: CVODE's
 * polynomial); each overwrites d->y, d->t and, for a full sampler, the
 * right-hand-side data of d */
static csStatus samples_upto(csSim *s, double t, long *k, double *t_sampled,
                             csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  for (double ts; s->sampler && (ts = sample_time(m, *k)) <= t && ts > *t_sampled; (*k)++) {
    *t_sampled = ts;
    if (m->integrator == CS_INTEG_DOPRI5)
      cs_dopri5_dense(d, ts, d->y);
    else if (cs_cvode_state(s->cv, ts, d->y) != CS_OK)
      return cs_error_set(err, CS_ERR_ARG, "", "CVODE interpolation failed at t = %g s", ts);
    d->t = ts;
    if (!s->state_only) {
      /* the friction loop of a sample starts where the integrator's last
       * one ended, and the integrator's next one where it had left off:
       * what is sampled, and how often, leaves the run's numbers alone */
      double warm[CS_ND];
      int warm_valid = d->warm_valid;
      memcpy(warm, d->sf_warm, sizeof warm);
      int rc = cs_rhs(m, d, ts, d->y, d->stage[1]);
      memcpy(d->sf_warm, warm, sizeof warm);
      d->warm_valid = warm_valid;
      s->rhs_calls++;
      if (rc != 0) return rhs_error(s, rc, ts, err);
    }
    if (s->sampler(s->user, m, d) != 0)
      return cs_error_set(err, CS_ERR_IO, "", "the output writer failed");
    /* a step may hold millions of samples (a tiny sim.output_dt): the stop
     * flag is read at every one, the progress every 4096 */
    if (s->cancel && *s->cancel) return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted at t = %g s", ts);
    if (s->progress && *k % 4096 == 0) s->progress(s->progress_user, ts, m->duration);
  }
  return CS_OK;
}

/* Dormand-Prince 5(4): metrics at each accepted step (its last stage is the
 * new state's right-hand side), weighed with the step that led there */
static csStatus run_dopri5(csSim *s, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  double atol[CS_NY], h = m->dt, t_sampled = 0.0;
  long k = 1;
  cs_integ_atol(m, atol);
  int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
  s->rhs_calls++;
  if (rc != 0) return rhs_error(s, rc, d->t, err);
  csStatus st = visit(s, 0.0, 1, 0, err);
  while (st == CS_OK && d->t < m->duration) {
    double t_old = d->t;
    rc = cs_dopri5_advance(m, d, atol, m->duration, &h, &s->rhs_calls);
    if (rc == CS_STEP_TOO_SMALL)
      return cs_error_set(err, CS_ERR_TOLERANCE, "sim.rtol",
                          "the Dormand-Prince step fell below 1e-14 s at t = "
                          "%.6g s: sim.rtol = %g, sim.atol = %g cannot be met",
                          d->t, m->rtol, m->atol);
    if (rc != 0) return rhs_error(s, rc, d->t, err);
    if (++s->steps > m->max_steps) return too_many_steps(s, err);
    if ((st = cs_sim_check_state(m, d->y, d->t, err)) != CS_OK) return st;
    if ((st = visit(s, d->t - t_old, 0, s->steps, err)) != CS_OK) return st;
    /* samples overwrite d->y; the step's result is still in d->ynew */
    double t = d->t;
    st = samples_upto(s, t, &k, &t_sampled, err);
    memcpy(d->y, d->ynew, sizeof d->y);
    d->t = t;
  }
  return st;
}

/* CVODE: metrics at each internal step, from its last Newton iterate */
static csStatus run_cvode(csSim *s, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  if (!s->cv && !(s->cv = cs_cvode_create(m, d)))
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory for CVODE");
  csStatus st = cs_cvode_init(s->cv, d->t, d->y, m->duration, err);
  if (st != CS_OK) return st;
  int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
  s->rhs_calls++;
  if (rc != 0) return rhs_error(s, rc, d->t, err);
  if ((st = visit(s, 0.0, 1, 0, err)) != CS_OK) return st;
  double *y = d->ynew, t_sampled = 0.0;
  long k = 1;
  while (d->t < m->duration) {
    double t_old = d->t, t;
    if ((st = cs_cvode_step(s->cv, &t, y, err)) != CS_OK) return st;
    if (++s->steps > m->max_steps) return too_many_steps(s, err);
    if ((st = cs_sim_check_state(m, y, t, err)) != CS_OK) return st;
    /* the right-hand-side data in d are those of CVODE's last Newton
     * iterate, which is the accepted state to within the iteration's
     * tolerance (a tenth of the error tolerance): the metrics use them
     * rather than pay one more right-hand side per step */
    memcpy(d->y, y, sizeof d->y);
    d->t = t;
    if ((st = visit(s, t - t_old, 0, s->steps, err)) != CS_OK) return st;
    if ((st = samples_upto(s, t, &k, &t_sampled, err)) != CS_OK) return st;
    memcpy(d->y, y, sizeof d->y);
    d->t = t;
  }
  return CS_OK;
}

csStatus cs_sim_run(csSim *s, csError *err) {
  const csModel *m = s->m;
  csStatus st = cs_initial_state(m, s->d, err);
  if (st != CS_OK) return st;
  fastest_element(s);
  cs_metrics_init(&s->metrics, m);
  s->rhs_calls = s->steps = 0;
  switch (m->integrator) {
    case CS_INTEG_DOPRI5: st = run_dopri5(s, err); break;
    case CS_INTEG_CVODE: st = run_cvode(s, err); break;
    default: st = run_rk4(s, err); break;
  }
  if (s->cv) {
    long rhs = 0;
    cs_cvode_stats(s->cv, NULL, &rhs, NULL);
    s->rhs_calls += rhs;
  }
  return st;
}
