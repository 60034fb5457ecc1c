/* sim_rk4.c - the paper's fixed-step classical Runge-Kutta as a simulation's
 * time loop (sim.integrator = rk4). */
#include <math.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_integrate.h"
#include "sim_impl.h"

/* the paper's fixed-step RK4: each pass computes f(t, y) first (its data
 * describe the state at t), then samples and accumulates, then finishes the
 * step; metrics weigh each state with the step that follows it */
csStatus cs_run_rk4(csSim *s, csError *err) {
  const csModel *m = s->m;
  csData *d = s->d;
  csStatus st;
  long nsteps = lround(m->duration / m->dt);
  long every = lround(m->output_dt / m->dt);
  if (every < 1) every = 1;
  for (long n = 0;; n++) {
    int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
    s->rhs_calls++;
    if (rc != 0) return cs_sim_rhs_error(s, rc, d->t, err);
    st = cs_sim_visit(s, n < nsteps ? m->dt : 0.0, n % every == 0 || n == nsteps, n, err);
    if (st != CS_OK) return st;
    if (n == nsteps) break;
    rc = cs_rk4_advance(m, d, m->dt);
    s->rhs_calls += 3;
    s->steps++;
    d->t = (double)(n + 1) * m->dt; /* no drift of the clock */
    if (rc != 0) return cs_sim_rhs_error(s, rc, d->t, err);
    if ((st = cs_sim_check_state(m, d->y, d->t, err)) != CS_OK)
      return cs_sim_step_too_coarse(s) ? cs_sim_coarse_error(s, st, d->t, "diverged", err) : st;
  }
  return CS_OK;
}
