/* cvode.c - SUNDIALS CVODE (BDF, Newton) around the crane's cs_rhs(): the
 * integrator handle, its settings, steps, interpolation and counters.  The
 * Jacobian and the linear solver are in cvode_ls.c, the vector kernels in
 * cvode_vec.c. */
#include "cvode_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_integrate.h"

/* the failures CVODE tolerates within one step before it gives up, raised
 * from SUNDIALS' defaults (7 error-test and 10 convergence failures) when
 * CVODE came in (14142bd) and not tuned since: each failure retries the
 * step smaller, and a stick transient may need many, for a recoverable
 * right-hand side (the friction loop, CS_RHS_FRICTION) counts as a
 * convergence failure */
#define CV_MAX_ERR_FAILS 20
#define CV_MAX_CONV_FAILS 50

/* cs_rhs()'s code as CVODE wants it: 0 ok, 1 recoverable (a smaller step
 * may help), -1 fatal (the mass matrix is not positive definite) */
int cs_cvode_code(int rc) {
  if (rc == CS_RHS_OK) return 0;
  return rc == CS_RHS_NOT_SPD ? -1 : 1;
}

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user) {
  csCvode *c = user;
  const double *yv = N_VGetArrayPointer(y);
  for (int k = 0; k < CS_ND; k++) c->iter_rate[k] = yv[IV + CS_PSI2 + k]; /* for the kink's side */
  int rc = cs_rhs(c->m, c->d, t, yv, N_VGetArrayPointer(ydot));
  if (rc != CS_RHS_OK) {
    c->nrec++;
    c->rec_rc = rc;
    cs_rhs_describe(c->m, c->d, t, yv, rc, c->rec_msg, sizeof c->rec_msg);
  }
  return cs_cvode_code(rc);
}

csCvode *cs_cvode_create(const csModel *m, csData *d) {
  csCvode *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->m = m;
  c->d = d;
  c->sunmsg = (csSunMsg){c->msg, sizeof c->msg};
  if (cs_sun_context(&c->ctx, &c->sunmsg) != 0) {
    free(c);
    return NULL;
  }
  c->y = N_VNew_Serial(CS_NY, c->ctx);
  c->atol = N_VNew_Serial(CS_NY, c->ctx);
  c->ewt = N_VNew_Serial(CS_NY, c->ctx);
  c->dky = N_VNew_Serial(CS_NY, c->ctx);
  if (c->y) cs_cvode_vec_ops(c->y); /* CVODE's vectors are clones of y: they inherit them */
  c->mem = CVodeCreate(CV_BDF, c->ctx);
  if (c->y && c->atol) c->J = cs_cvode_matrix(c->ctx);
  if (c->J) c->ls = cs_cvode_solver(c, c->ctx);
  if (!c->y || !c->atol || !c->ewt || !c->dky || !c->mem || !c->J || !c->ls) {
    cs_cvode_free(c);
    return NULL;
  }
  return c;
}

csStatus cs_cvode_init(csCvode *c, double t0, const double *y0, double t_stop,
                       csError *err) {
  memcpy(N_VGetArrayPointer(c->y), y0, CS_NY * sizeof(double));
  cs_integ_atol(c->m, N_VGetArrayPointer(c->atol)); /* the model may have changed since the last run */
  /* CVodeInit the first time, CVodeReInit for a later run */
  int flag = c->started ? CVodeReInit(c->mem, t0, c->y) : CVodeInit(c->mem, cv_rhs, t0, c->y);
  c->jac_rhs = 0; /* the counters of CVODE restart too */
  c->nrec = 0;    /* a failure of the last run is not this one's */
  memset(c->kink, 0, sizeof c->kink);
  memset(c->iter_rate, 0, sizeof c->iter_rate);
  c->J_last_valid = 0;
  c->J_last_kept = 0;
  c->started = 1;
  c->t_stop = t_stop;
  if (flag == CV_SUCCESS) flag = cs_sun_cvode_errors(c->mem, &c->sunmsg);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(c->mem, c);
  if (flag == CV_SUCCESS) flag = CVodeSVtolerances(c->mem, c->m->rtol, c->atol);
  if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(c->mem, c->ls, c->J);
  if (flag == CV_SUCCESS) flag = CVodeSetJacFn(c->mem, cs_cvode_jac);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxStep(c->mem, c->m->hmax);
  if (flag == CV_SUCCESS) flag = CVodeSetInitStep(c->mem, c->m->dt);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(c->mem, c->m->max_steps);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(c->mem, t_stop);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxErrTestFails(c->mem, CV_MAX_ERR_FAILS);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxConvFails(c->mem, CV_MAX_CONV_FAILS);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxOrd(c->mem, c->m->max_order);
  if (flag == CV_SUCCESS) flag = CVodeSetNonlinConvCoef(c->mem, c->m->nls_coef);
  /* BDF of order 3 to 5 is unstable near the imaginary axis, and the crane
   * has lightly damped stiff modes (a sticking joint on its bristles, the
   * rope): without CVODE's stability limit detection, which lowers the
   * order there, a run could settle into steps of 10 us with the state
   * alternating from one step to the next, for seconds of simulated time
   * (sim.nls_coef = 0.1: 30,000 steps instead of 7,000) */
  if (flag == CV_SUCCESS) flag = CVodeSetStabLimDet(c->mem, c->m->max_order > 2);
  if (flag != CV_SUCCESS)
    return cs_error_set(err, CS_ERR_ARG, "sim.integrator",
                        "CVODE could not be set up (flag %d): %s", flag, c->msg);
  return CS_OK;
}

csStatus cs_cvode_step(csCvode *c, double *t, double *y, csError *err) {
  sunrealtype tr = 0.0;
  int flag = CVode(c->mem, c->t_stop, c->y, &tr, CV_ONE_STEP);
  *t = tr;
  memcpy(y, N_VGetArrayPointer(c->y), CS_NY * sizeof(double));
  if (flag >= 0) {
    c->nrec = 0;
    return CS_OK;
  }
  long steps = 0;
  CVodeGetNumSteps(c->mem, &steps);
  if (flag == CV_RHSFUNC_FAIL)
    return cs_error_set(err, CS_ERR_NOT_SPD, "",
                        "the mass matrix is not positive definite at t = %.6g s", tr);
  /* the model fails, not the tolerance: name the part (no tolerance
   * suggested: a tighter or looser one fails at the same time) */
  if (c->nrec > 0 && (flag == CV_REPTD_RHSFUNC_ERR || flag == CV_UNREC_RHSFUNC_ERR ||
                      flag == CV_FIRST_RHSFUNC_ERR || flag == CV_CONV_FAILURE))
    return cs_error_set(err, c->rec_rc == CS_RHS_FRICTION ? CS_ERR_FRICTION : CS_ERR_DIVERGED, "",
                        "CVODE gave up at t = %.6g s after %ld steps, the model failing %ld times "
                        "in a row: %s", tr, steps, c->nrec, c->rec_msg);
  return cs_error_set(err, CS_ERR_TOLERANCE, "sim.rtol",
                      "CVODE gave up at t = %.6g s after %ld steps (flag %d, "
                      "%s): sim.rtol = %g and sim.atol = %g cannot be met "
                      "(or sim.max_steps = %d is too small)", tr, steps, flag,
                      c->msg[0] ? c->msg : "no message", c->m->rtol, c->m->atol,
                      c->m->max_steps);
}

csStatus cs_cvode_state(csCvode *c, double t, double *y) {
  int flag = CVodeGetDky(c->mem, t, 0, c->dky);
  memcpy(y, N_VGetArrayPointer(c->dky), CS_NY * sizeof(double));
  return flag == CV_SUCCESS ? CS_OK : CS_ERR_ARG;
}

void cs_cvode_stats(const csCvode *c, long *steps, long *rhs, long *jacs) {
  long ns = 0, nf = 0, nfl = 0, nj = 0;
  CVodeGetNumSteps(c->mem, &ns);
  CVodeGetNumRhsEvals(c->mem, &nf);
  CVodeGetNumLinRhsEvals(c->mem, &nfl);
  CVodeGetNumJacEvals(c->mem, &nj);
  if (steps) *steps = ns;
  if (rhs) *rhs = nf + nfl + c->jac_rhs;
  if (jacs) *jacs = nj;
}

void cs_cvode_free(csCvode *c) {
  if (!c) return;
  if (c->mem) CVodeFree(&c->mem);
  if (c->ls) SUNLinSolFree(c->ls);
  if (c->J) SUNMatDestroy(c->J);
  if (c->atol) N_VDestroy(c->atol);
  if (c->ewt) N_VDestroy(c->ewt);
  if (c->dky) N_VDestroy(c->dky);
  if (c->y) N_VDestroy(c->y);
  SUNContext_Free(&c->ctx);
  free(c);
}
