/* cs_cvode.h - the stiff integrator: SUNDIALS CVODE (variable-order BDF with
 * Newton iterations on the crane's own Jacobian and block solver) around
 * cs_rhs().
 *   csCvode *c = cs_cvode_create(m, d);
 *   cs_cvode_init(c, t0, y0, t_stop);       tolerances from m (cs_integ_atol), again
 *                                            at every run
 *   cs_cvode_step(c, &t, y, &err);           one internal step, never past t_stop
 *   cs_cvode_state(c, t, y);                 the interpolated state at t in the
 *                                            last step
 *   cs_cvode_free(c);
 * cs_rhs() failures (the friction loop, a non-finite value from a too large
 * trial step) go back to CVODE as recoverable: it retries with a smaller step.
 * Nothing is printed: CVODE's messages are kept for cs_cvode_message(). */
#ifndef CS_CVODE_H
#define CS_CVODE_H

#include "cs_data.h"

typedef struct csCvode csCvode;

/* d is the data the right-hand side fills (the case's own) */
csCvode *cs_cvode_create(const csModel *m, csData *d);
csStatus cs_cvode_init(csCvode *c, double t0, const double *y0, double t_stop,
                       csError *err);
/* one internal step; *t the time reached and y (CS_NY) the state there.
 * CS_ERR_TOLERANCE when CVODE gives up (step too small, too many steps,
 * repeated failures) */
csStatus cs_cvode_step(csCvode *c, double *t, double *y, csError *err);
/* y(t) for t within the last step (CVODE's interpolating polynomial) */
csStatus cs_cvode_state(csCvode *c, double t, double *y);
/* counters: steps, right-hand sides (including the Jacobian's), Jacobians */
void cs_cvode_stats(const csCvode *c, long *steps, long *rhs, long *jacs);
void cs_cvode_free(csCvode *c);

#endif
