/* cs_integrate.h - fixed-step integrators of the state y. */
#ifndef CS_INTEGRATE_H
#define CS_INTEGRATE_H

#include "cs_data.h"

/* one classical RK4 step of d->y from d->t; d->stage[0] must already hold
 * f(t, y) (the simulation loop computes it first, so the data of the step's
 * start state can be sampled for free).  Returns cs_rhs()'s code. */
int cs_rk4_advance(const csModel *m, csData *d, double dt);

/* one whole RK4 step (computes f(t, y) itself) */
int cs_rk4_step(const csModel *m, csData *d, double dt);

#endif
