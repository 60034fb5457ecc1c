/* sim.c - the simulation handle (create / set / run / free), the table of
 * integrators (each one's time loop in its own file: sim_rk4.c,
 * sim_dopri5.c, sim_cvode.c), and what they share: the initial state, the
 * checks of the state, the errors, the visit of a step (metrics, samples,
 * the stop flag) and the samples between steps. */
#include "cs_sim.h"
#include "sim_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <string.h>

#include "cs_cvode.h"
#include "cs_dyn.h"
#include "cs_friction.h"
#include "cs_integrate.h"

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
  return cs_sim_integrator(m->integrator)->fixed_step ? "sim.dt" : "sim.rtol";
}
static double step_value(const csModel *m) {
  return cs_sim_integrator(m->integrator)->fixed_step ? m->dt : m->rtol;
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
                            cs_sim_integrator(m->integrator)->fixed_step ? "the step" : "the tolerance",
                            step_key(m), step_value(m),
                            cs_sim_integrator(m->integrator)->fixed_step ? "large" : "loose");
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
int cs_sim_step_too_coarse(const csSim *s) {
  return s->kind->fixed_step && s->kind->explicit_ && s->fast_rate * s->m->dt > 2.0;
}

csStatus cs_sim_coarse_error(const csSim *s, csStatus code, double t, const char *seen, csError *err) {
  const csModel *m = s->m;
  return cs_error_set(err, code, "sim.dt",
                      "%s at t = %.6g s: the step sim.dt = %g s is too large for %s, a mode of %.3g 1/s (RK4 needs "
                      "sim.dt below %.2g s; sim.integrator = cvode takes stiff modes in its stride)",
                      seen, t, m->dt, s->fast_what, s->fast_rate, 2.8 / s->fast_rate);
}

csStatus cs_sim_rhs_error(const csSim *s, int rc, double t, csError *err) {
  const csModel *m = s->m;
  const csData *d = s->d;
  if (rc == CS_RHS_FRICTION) {
    if (cs_sim_step_too_coarse(s)) return cs_sim_coarse_error(s, CS_ERR_FRICTION, t, "the friction loop did not converge", err);
    int fm = 0;
    for (int f = 1; f < CS_NF; f++)
      if (fabs(d->mu[f]) > fabs(d->mu[fm])) fm = f;
    if (s->kind->fixed_step)
      return cs_error_set(err, CS_ERR_FRICTION, "sim.dt",
                          "the friction loop did not converge at t = %.6g s (LuGre state of face %s gives mu = %.3g): the "
                          "step sim.dt = %g s is most likely too large for the bristle dynamics (RK4 with friction "
                          "needs about 1e-5 s), or friction.fp_maxit = %d too small", t, cs_face_name(fm), d->mu[fm],
                          m->dt, m->fp_maxit);
    return cs_error_set(err, CS_ERR_FRICTION, "friction.fp_maxit",
                        "the friction loop did not converge at t = %.6g s (LuGre state of face %s gives mu = %.3g) "
                        "within friction.fp_maxit = %d iterations", t, cs_face_name(fm), d->mu[fm], m->fp_maxit);
  }
  if (cs_sim_step_too_coarse(s))
    return cs_sim_coarse_error(s, CS_ERR_DIVERGED, t, rc == CS_RHS_NOT_SPD ? "diverged" : "diverged (a non-finite acceleration)",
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
csStatus cs_sim_visit(csSim *s, double w, int sample, long n, csError *err) {
  cs_metrics_update(&s->metrics, s->m, s->d, w);
  if (sample && s->sampler && s->sampler(s->user, s->m, s->d) != 0)
    return cs_error_set(err, CS_ERR_IO, "", "the output writer failed");
  if (s->cancel && *s->cancel) /* every step: a volatile read costs nothing beside a step */
    return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted at t = %g s", s->d->t);
  if (s->progress && n % 4096 == 0) s->progress(s->progress_user, s->d->t, s->m->duration);
  return CS_OK;
}

/* time of sample k: k output steps, the last one cut at the duration */
static double sample_time(const csModel *m, long k) {
  return fmin((double)k * m->output_dt, m->duration);
}

csStatus cs_sim_too_many_steps(const csSim *s, csError *err) {
  if (s->kind->explicit_ && !s->kind->fixed_step && s->fast_rate > 1e5) /* stability, not accuracy, sets its step */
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
csStatus cs_sim_samples_upto(csSim *s, double t, long *k, double *t_sampled, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  for (double ts; s->sampler && (ts = sample_time(m, *k)) <= t && ts > *t_sampled; (*k)++) {
    *t_sampled = ts;
    csStatus st = s->kind->interpolate(s, ts, d->y, err);
    if (st != CS_OK) return st;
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
      if (rc != 0) return cs_sim_rhs_error(s, rc, ts, err);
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

/* ---- the integrators: one row each, the run in its own file ---------------- */

static const csIntegratorKind INTEGRATORS[] = {
    [CS_INTEG_RK4] = {.name = "rk4", .title = "RK4", .fixed_step = 1, .explicit_ = 1, .run = cs_run_rk4},
    [CS_INTEG_DOPRI5] = {.name = "dopri5", .title = "Dormand-Prince 5(4)", .explicit_ = 1, .run = cs_run_dopri5,
                         .interpolate = cs_interpolate_dopri5},
    [CS_INTEG_CVODE] = {.name = "cvode", .title = "SUNDIALS CVODE (BDF)", .run = cs_run_cvode,
                        .interpolate = cs_interpolate_cvode},
};
_Static_assert(sizeof INTEGRATORS / sizeof *INTEGRATORS == CS_INTEG_COUNT,
               "one row of INTEGRATORS for each csIntegrator");

const csIntegratorKind *cs_sim_integrator(int integrator) {
  return integrator >= 0 && integrator < CS_INTEG_COUNT ? &INTEGRATORS[integrator] : &INTEGRATORS[CS_INTEG_RK4];
}

const char *cs_integrator_name(int integrator) {
  return integrator >= 0 && integrator < CS_INTEG_COUNT ? INTEGRATORS[integrator].name : "?";
}

csStatus cs_sim_run(csSim *s, csError *err) {
  const csModel *m = s->m;
  csStatus st = cs_initial_state(m, s->d, err);
  if (st != CS_OK) return st;
  fastest_element(s);
  cs_metrics_init(&s->metrics, m);
  s->rhs_calls = s->steps = 0;
  s->kind = cs_sim_integrator(m->integrator);
  st = s->kind->run(s, err);
  if (s->cv) {
    long rhs = 0;
    cs_cvode_stats(s->cv, NULL, &rhs, NULL);
    s->rhs_calls += rhs;
  }
  return st;
}
