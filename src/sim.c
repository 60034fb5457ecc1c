/* sim.c - the time loop: initial state, RK4 steps, checks, sampling. */
#include "cs_sim.h"

#include <math.h>
#include <stdlib.h>

#include "cs_dyn.h"
#include "cs_integrate.h"

struct csSim {
  const csModel *m;   /* shared, read-only */
  csData *d;          /* this run's state */
  csMetrics metrics;
  csSampleFn sampler;
  void *user;
  const volatile int *cancel;
  long rhs_calls;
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
}

void cs_sim_set_cancel(csSim *s, const volatile int *flag) { s->cancel = flag; }

const csMetrics *cs_sim_metrics(const csSim *s) { return &s->metrics; }
const csData *cs_sim_data(const csSim *s) { return s->d; }
long cs_sim_rhs_calls(const csSim *s) { return s->rhs_calls; }

void cs_sim_free(csSim *s) {
  if (!s) return;
  cs_data_free(s->d);
  free(s);
}

csStatus cs_sim_check_state(const csModel *m, const double *y, double t,
                            csError *err) {
  for (int i = 0; i < CS_NY; i++)
    if (!isfinite(y[i])) {
      const char *what = i < CS_NQ       ? cs_coord_name(i)
                         : i < 2 * CS_NQ ? cs_coord_name(i - CS_NQ)
                                         : cs_face_name(i - 2 * CS_NQ);
      return cs_error_set(err, CS_ERR_DIVERGED, "sim.dt",
                          "diverged at t = %.6g s: %s%s is not finite", t,
                          i >= CS_NQ && i < 2 * CS_NQ ? "rate of " : "", what);
    }
  for (int i = 0; i < 3; i++)
    if (fabs(y[i]) > 0.5 || fabs(y[3 + i]) > 0.2)
      return cs_error_set(err, CS_ERR_DIVERGED, "sim.dt",
                          "diverged at t = %.6g s: chassis coordinate %s = %g "
                          "left the small-displacement range", t,
                          cs_coord_name(fabs(y[i]) > 0.5 ? i : 3 + i),
                          fabs(y[i]) > 0.5 ? y[i] : y[3 + i]);
  if (!(y[CS_Z5] > 0.0 && y[CS_Z5] < m->l4))
    return cs_error_set(err, CS_ERR_DIVERGED, "sim.dt",
                        "diverged at t = %.6g s: telescope extension z5 = %g m "
                        "left its guide (0, %g)", t, y[CS_Z5], m->l4);
  if (m->friction)
    for (int f = 0; f < CS_NF; f++) {
      const csLuGre *p = &m->face[f];
      double bound = 2.0 * p->mu_s / p->sigma0, z = y[2 * CS_NQ + f];
      if (p->sigma0 > 0.0 && fabs(z) > bound)
        return cs_error_set(err, CS_ERR_DIVERGED, "sim.dt",
                            "diverged at t = %.6g s: LuGre state of face %s, "
                            "z = %.3g m, is beyond twice its bound mu_s/sigma0 "
                            "= %.3g m: the step sim.dt = %g s is too large for "
                            "the bristle dynamics", t, cs_face_name(f), z, bound / 2.0,
                            m->dt);
    }
  return CS_OK;
}

static csStatus rhs_error(const csModel *m, const csData *d, int rc, double t,
                          csError *err) {
  if (rc == CS_RHS_FRICTION) {
    int fm = 0;
    for (int f = 1; f < CS_NF; f++)
      if (fabs(d->mu[f]) > fabs(d->mu[fm])) fm = f;
    return cs_error_set(err, CS_ERR_FRICTION, "sim.dt",
                        "the friction loop did not converge at t = %.6g s "
                        "(LuGre state of face %s gives mu = %.3g): the step "
                        "sim.dt = %g s is most likely too large for the "
                        "bristle dynamics (RK4 with friction needs about "
                        "1e-5 s), or friction.fp_maxit = %d too small", t,
                        cs_face_name(fm), d->mu[fm], m->dt, m->fp_maxit);
  }
  if (rc == CS_RHS_NOT_SPD)
    return cs_error_set(err, CS_ERR_NOT_SPD, "",
                        "the mass matrix is not positive definite at t = %.6g s",
                        t);
  return cs_error_set(err, CS_ERR_DIVERGED, "sim.dt",
                      "diverged at t = %.6g s: a non-finite acceleration", t);
}

csStatus cs_sim_run(csSim *s, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  csStatus st = cs_initial_state(m, d, err);
  if (st != CS_OK) return st;
  cs_metrics_init(&s->metrics, m);
  long nsteps = lround(m->duration / m->dt);
  long every = lround(m->output_dt / m->dt);
  if (every < 1) every = 1;

  /* each pass: f(t, y) first (its data describe the state at t), then
   * sample and accumulate, then finish the step */
  for (long n = 0;; n++) {
    int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
    s->rhs_calls++;
    if (rc != 0) return rhs_error(m, d, rc, d->t, err);
    cs_metrics_update(&s->metrics, m, d, n < nsteps ? m->dt : 0.0);
    if (s->sampler && (n % every == 0 || n == nsteps))
      if (s->sampler(s->user, m, d) != 0)
        return cs_error_set(err, CS_ERR_IO, "", "the output writer failed");
    if (n == nsteps) break;
    if (s->cancel && n % 1024 == 0 && *s->cancel)
      return cs_error_set(err, CS_ERR_CANCELLED, "", "cancelled at t = %g s", d->t);
    rc = cs_rk4_advance(m, d, m->dt);
    s->rhs_calls += 3;
    d->t = (double)(n + 1) * m->dt; /* no drift of the clock */
    if (rc != 0) return rhs_error(m, d, rc, d->t, err);
    if ((st = cs_sim_check_state(m, d->y, d->t, err)) != CS_OK) return st;
  }
  return CS_OK;
}
