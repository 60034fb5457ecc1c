/* cs_cvode.h - the stiff integrator: SUNDIALS CVODE (variable-order BDF with
 * Newton iterations on the crane's own Jacobian and block solver) around
 * cs_rhs().
 *   csCvode *c = cs_cvode_create(m, d);      tolerances from m (cs_integ_atol)
 *   cs_cvode_init(c, t0, y0, t_stop);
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

/* The crane's Jacobian J = df/dy has a known block form.  qdot is the rate
 * of q, so the rows of q are [0 I 0]; a bristle rate depends on its own
 * state and the joint rates only, so the rows of z are [0 J_zv diag(J_zz)].
 * Only the rows of qddot and these are kept (CVODE's matrix is this
 * structure, not a dense 36 x 36 one). */
typedef struct {
  double Jv[CS_NQ][CS_NY];    /* d qddot_i / d y_j, 1/s^2 | 1/s | 1/(m s^2) */
  double Jzv[CS_NF][CS_NQ];   /* d zdot_f / d qdot_j, m | m/rad */
  double Jzz[CS_NF];          /* d zdot_f / d z_f, 1/s */
} csJacobian;

/* Eliminating q and z from the Newton system (I - gamma J) x = b leaves a
 * 13 x 13 system in the rates (M = I - gamma J in blocks, D = M_zz):
 *   S x_v = b_v - M_vq b_q - M_vz D^-1 b_z,  S = M_vv + gamma M_vq - M_vz D^-1 M_zv
 *   x_z = D^-1 (b_z - M_zv x_v),  x_q = b_q + gamma x_v
 * which costs a 13 x 13 LU instead of a 36 x 36 one.  CVODE's linear
 * solver is this; the two calls are public for the tests. */
typedef struct {
  double gamma;               /* s, the step's gamma */
  double Mvq[CS_NQ][CS_NQ];   /* blocks of M, row-major */
  double Mvz[CS_NQ][CS_NF];
  double Mzv[CS_NF][CS_NQ];
  double Dinv[CS_NF];         /* 1 / diagonal of M_zz */
  double S[CS_NQ * CS_NQ];    /* LU factors of the reduced matrix */
  int piv[CS_NQ];
  int last;                   /* 0 or the 1-based column of a zero pivot */
} csNewtonLU;

/* factor I - gamma J: 0 or the 1-based column of a zero pivot */
int cs_newton_factor(csNewtonLU *f, const csJacobian *J, double gamma);
/* x = (I - gamma J)^-1 b with the factors (b and x of CS_NY entries, distinct) */
void cs_newton_solve(const csNewtonLU *f, const double *b, double *x);

#endif
