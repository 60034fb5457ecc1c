/* sim_dopri5.c - adaptive Dormand-Prince 5(4) as a simulation's time loop
 * (sim.integrator = dopri5). */
#include <math.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_integrate.h"
#include "sim_impl.h"

/* Dormand-Prince 5(4): metrics at each accepted step (its last stage is the
 * new state's right-hand side), weighed with the step that led there */
csStatus cs_run_dopri5(csSim *s, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  double atol[CS_NY], h = m->dt, t_sampled = 0.0;
  long k = 1;
  cs_integ_atol(m, atol);
  int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
  s->rhs_calls++;
  if (rc != 0) return cs_sim_rhs_error(s, rc, d->t, err);
  csStatus st = cs_sim_visit(s, 0.0, 1, 0, err);
  while (st == CS_OK && d->t < m->duration) {
    double t_old = d->t;
    rc = cs_dopri5_advance(m, d, atol, m->duration, &h, &s->rhs_calls);
    if (rc == CS_STEP_TOO_SMALL)
      return cs_error_set(err, CS_ERR_TOLERANCE, "sim.rtol",
                          "the Dormand-Prince step fell below 1e-14 s at t = "
                          "%.6g s: sim.rtol = %g, sim.atol = %g cannot be met",
                          d->t, m->rtol, m->atol);
    if (rc != 0) return cs_sim_rhs_error(s, rc, d->t, err);
    if (++s->steps > m->max_steps) return cs_sim_too_many_steps(s, err);
    if ((st = cs_sim_check_state(m, d->y, d->t, err)) != CS_OK) return st;
    if ((st = cs_sim_visit(s, d->t - t_old, 0, s->steps, err)) != CS_OK) return st;
    /* samples overwrite d->y; the step's result is still in d->ynew */
    double t = d->t;
    st = cs_sim_samples_upto(s, t, &k, &t_sampled, err);
    memcpy(d->y, d->ynew, sizeof d->y);
    d->t = t;
  }
  return st;
}

/* the continuous extension of the last step */
csStatus cs_interpolate_dopri5(csSim *s, double t, double *y, csError *err) {
  cs_dopri5_dense(s->d, t, y);
  return CS_OK;
}
