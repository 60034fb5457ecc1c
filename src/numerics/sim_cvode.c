/* sim_cvode.c - SUNDIALS CVODE (BDF, for stiff friction) as a simulation's
 * time loop (sim.integrator = cvode). */
#include <math.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_integrate.h"
#include "sim_impl.h"

/* CVODE: metrics at each internal step, from its last Newton iterate */
csStatus cs_run_cvode(csSim *s, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  if (!s->cv && !(s->cv = cs_cvode_create(m, d)))
    return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory for CVODE");
  csStatus st = cs_cvode_init(s->cv, d->t, d->y, m->duration, err);
  if (st != CS_OK) return st;
  int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
  s->rhs_calls++;
  if (rc != 0) return cs_sim_rhs_error(s, rc, d->t, err);
  if ((st = cs_sim_visit(s, 0.0, 1, 0, err)) != CS_OK) return st;
  double *y = d->ynew, t_sampled = 0.0;
  long k = 1;
  while (d->t < m->duration) {
    double t_old = d->t, t;
    if ((st = cs_cvode_step(s->cv, &t, y, err)) != CS_OK) return st;
    if (++s->steps > m->max_steps) return cs_sim_too_many_steps(s, err);
    if ((st = cs_sim_check_state(m, y, t, err)) != CS_OK) return st;
    /* the right-hand-side data in d are those of CVODE's last Newton
     * iterate, which is the accepted state to within the iteration's
     * tolerance (a tenth of the error tolerance): the metrics use them
     * rather than pay one more right-hand side per step */
    memcpy(d->y, y, sizeof d->y);
    d->t = t;
    if ((st = cs_sim_visit(s, t - t_old, 0, s->steps, err)) != CS_OK) return st;
    if ((st = cs_sim_samples_upto(s, t, &k, &t_sampled, err)) != CS_OK) return st;
    memcpy(d->y, y, sizeof d->y);
    d->t = t;
  }
  return CS_OK;
}

/* CVODE's interpolating polynomial of its last step */
csStatus cs_interpolate_cvode(csSim *s, double t, double *y, csError *err) {
  if (cs_cvode_state(s->cv, t, y) != CS_OK)
    return cs_error_set(err, CS_ERR_ARG, "", "CVODE interpolation failed at t = %g s", t);
  return CS_OK;
}
