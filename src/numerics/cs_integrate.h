/* cs_integrate.h - the explicit integrators of the state y: the paper's
 * fixed-step RK4 and the adaptive Dormand-Prince 5(4) pair.  (The stiff
 * solver, SUNDIALS CVODE, is behind cs_cvode.h.)  The time loop that calls
 * them is cs_sim_run(). */
#ifndef CS_INTEGRATE_H
#define CS_INTEGRATE_H

#include "cs_data.h"

/* codes of cs_dopri5_advance() beside cs_rhs()'s */
enum { CS_STEP_TOO_SMALL = 100 };

/* a system of ordinary differential equations ydot = f(t, y): returns 0,
 * or a non-zero code that stops the step */
typedef int (*csOdeFn)(void *ctx, double t, const double *y, double *ydot);

/* one classical RK4 step of the n states y from t with step h: k[0] must
 * already hold f(t, y) (so that the caller can use the data of the step's
 * start); k[1..3] and ytmp are work arrays of n entries.  Returns f's
 * first non-zero code (y unchanged then).  Crane and rig both use it. */
int cs_rk4(csOdeFn f, void *ctx, int n, double t, double h, double *y,
           double *const k[4], double *ytmp);

/* one classical RK4 step of d->y from d->t; d->stage[0] must already hold
 * f(t, y) (the simulation loop computes it first, so the data of the step's
 * start state can be sampled for free).  Returns cs_rhs()'s code. */
int cs_rk4_advance(const csModel *m, csData *d, double dt);

/* one whole RK4 step (computes f(t, y) itself) */
int cs_rk4_step(const csModel *m, csData *d, double dt);

/* absolute tolerances of the adaptive integrators, one per state:
 * m->atol for coordinates and rates, m->rtol mu_s / sigma0 for the bristle
 * state of each face (its scale) */
void cs_integ_atol(const csModel *m, double atol[CS_NY]);

/* one accepted Dormand-Prince 5(4) step from d->t, not beyond t_end (a step
 * that would pass it is cut to land on it exactly).  On entry d->stage[0]
 * holds f(t, y) and *h the step to try; on return d->y, d->t are the new
 * state, d->stage[0] holds its f (first same as last) and every result
 * field of d describes it, and *h is the next step to try.  A trial step
 * is rejected and retried smaller when its error estimate exceeds 1 in the
 * weighted RMS norm (atol_i + rtol max(|y_i|, |ynew_i|)) or when cs_rhs()
 * fails at one of its stages.  Returns 0, or CS_STEP_TOO_SMALL when the
 * step fell below 1e-14 (1 + |t|) s; *nrhs counts the cs_rhs() calls. */
int cs_dopri5_advance(const csModel *m, csData *d, const double atol[CS_NY],
                      double t_end, double *h, long *nrhs);

/* y(t) for t within the last accepted Dormand-Prince step, from its
 * fourth-order continuous extension (Hairer, Norsett and Wanner, II.6) */
void cs_dopri5_dense(const csData *d, double t, double *y);

/* one fixed Dormand-Prince step of size h (the fifth-order solution, no
 * error control): for the convergence tests; computes f(t, y) itself */
int cs_dopri5_step(const csModel *m, csData *d, double h);

#endif
