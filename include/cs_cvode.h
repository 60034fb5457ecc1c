/* cs_cvode.h - the stiff integrator: SUNDIALS CVODE (variable-order BDF with
 * Newton iterations on a dense difference-quotient Jacobian) around cs_rhs().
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

/* The Newton matrix M = I - gamma J of the crane has a known block form.
 * qdot is the rate of q, so M_qq = I, M_qv = -gamma I, M_qz = 0; a bristle
 * rate depends on its own state and the joint rates only, so M_zz is
 * diagonal and M_zq = 0.  Eliminating q and z leaves a 13 x 13 system in
 * the rates:
 *   S x_v = b_v - M_vq b_q - M_vz D^-1 b_z,  S = M_vv + gamma M_vq - M_vz D^-1 M_zv
 *   x_z = D^-1 (b_z - M_zv x_v),  x_q = b_q + gamma x_v
 * which costs a 13 x 13 LU instead of a 36 x 36 one.  CVODE's linear
 * solver is this; the two calls are public for the tests. */
typedef struct {
  double gamma;               /* -gamma is M_qv's diagonal */
  double Mvq[CS_NQ][CS_NQ];   /* blocks of M, row-major copies */
  double Mvz[CS_NQ][CS_NF];
  double Mzv[CS_NF][CS_NQ];
  double Dinv[CS_NF];         /* 1 / diagonal of M_zz */
  double S[CS_NQ * CS_NQ];    /* LU factors of the reduced matrix */
  int piv[CS_NQ];
  int last;                   /* 0, the failed pivot, or -1: M is not of this form */
} csNewtonLU;

/* factor M (CS_NY x CS_NY, column-major): 0, the 1-based column of a zero
 * pivot, or -1 when M is not of the block form */
int cs_newton_factor(csNewtonLU *f, const double *M);
/* x = M^-1 b with the factors (b and x of CS_NY entries, distinct) */
void cs_newton_solve(const csNewtonLU *f, const double *b, double *x);

#endif
