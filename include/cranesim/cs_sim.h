/* cs_sim.h - one simulation of the crane, as an opaque handle:
 *   csSim *s = cs_sim_create(model);          model stays read-only
 *   cs_sim_set_sampler(s, fn, user);           called every sim.output_dt (the
 *                                              adaptive integrators interpolate)
 *   csStatus st = cs_sim_run(s, &err);         integrate to sim.duration with
 *                                              sim.integrator
 *   cs_sim_metrics(s), cs_sim_data(s);         results
 *   cs_sim_free(s);
 * A step that leaves the valid range of the model (non-finite values, a
 * bristle state beyond its bound, the chassis beyond small displacements,
 * the telescope out of its guide) stops the run with CS_ERR_DIVERGED, the
 * time and the state named in err; nothing after it is sampled.  An
 * adaptive integrator that cannot meet sim.rtol (its step underflows, or
 * sim.max_steps run out) stops it with CS_ERR_TOLERANCE. */
#ifndef CS_SIM_H
#define CS_SIM_H

#include "cs_data.h"
#include "cs_metrics.h"

typedef struct csSim csSim;

/* sampler: return 0 to go on, non-zero to stop the run (CS_ERR_IO) */
typedef int (*csSampleFn)(void *user, const csModel *m, const csData *d);

csSim *cs_sim_create(const csModel *m);
void cs_sim_set_sampler(csSim *s, csSampleFn fn, void *user);
/* a sampler that reads only d->t and d->y (the adaptive integrators then
 * skip the right-hand side at interpolated samples) */
void cs_sim_set_state_sampler(csSim *s, csSampleFn fn, void *user);
/* stop with CS_ERR_CANCELLED soon after *flag becomes non-zero */
void cs_sim_set_cancel(csSim *s, const volatile int *flag);
/* called every few thousand steps with the time reached (s); for a
 * progress line */
typedef void (*csProgressTimeFn)(void *user, double t, double duration);
void cs_sim_set_progress(csSim *s, csProgressTimeFn fn, void *user);
csStatus cs_sim_run(csSim *s, csError *err);
const csMetrics *cs_sim_metrics(const csSim *s);
const csData *cs_sim_data(const csSim *s);
long cs_sim_rhs_calls(const csSim *s);  /* right-hand sides of the last run */
long cs_sim_steps(const csSim *s);      /* integrator steps of the last run */
void cs_sim_free(csSim *s);

/* "rk4", "dopri5", "cvode": sim.integrator's name of an integrator ("?" for none) */
const char *cs_integrator_name(int integrator);

/* check a state against the model's valid range; fills err and returns
 * CS_ERR_DIVERGED when it is out */
csStatus cs_sim_check_state(const csModel *m, const double *y, double t,
                            csError *err);

#endif
