/* cvode.c - SUNDIALS CVODE (BDF, dense Newton) around the crane's cs_rhs(). */
#include "cs_cvode.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "cs_dyn.h"
#include "cs_integrate.h"

struct csCvode {
  const csModel *m;   /* shared, read-only */
  csData *d;          /* the case's data, filled by every rhs call */
  SUNContext ctx;
  void *mem;          /* CVODE memory */
  N_Vector y;         /* state, CS_NY */
  N_Vector atol;      /* absolute tolerances, CS_NY */
  SUNMatrix J;        /* dense Jacobian */
  SUNLinearSolver ls; /* dense LU */
  int started;        /* CVodeInit done */
  double t_stop;      /* s, end of the run */
  char msg[256];      /* CVODE's last error message */
};

/* CVODE's right-hand side: 0 ok, 1 recoverable (a smaller step may help),
 * -1 fatal (the mass matrix is not positive definite) */
static int cv_rhs(realtype t, N_Vector y, N_Vector ydot, void *user) {
  csCvode *c = user;
  int rc = cs_rhs(c->m, c->d, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  if (rc == CS_RHS_OK) return 0;
  return rc == CS_RHS_NOT_SPD ? -1 : 1;
}

/* keep CVODE's messages instead of printing them */
static void cv_error(int code, const char *module, const char *function,
                     char *msg, void *user) {
  csCvode *c = user;
  (void)code;
  (void)module;
  snprintf(c->msg, sizeof c->msg, "%s: %s", function, msg);
}

csCvode *cs_cvode_create(const csModel *m, csData *d) {
  csCvode *c = calloc(1, sizeof *c);
  if (!c) return NULL;
  c->m = m;
  c->d = d;
  if (SUNContext_Create(NULL, &c->ctx) != 0) {
    free(c);
    return NULL;
  }
  c->y = N_VNew_Serial(CS_NY, c->ctx);
  c->atol = N_VNew_Serial(CS_NY, c->ctx);
  c->mem = CVodeCreate(CV_BDF, c->ctx);
  if (c->y && c->atol) c->J = SUNDenseMatrix(CS_NY, CS_NY, c->ctx);
  if (c->J) c->ls = SUNLinSol_Dense(c->y, c->J, c->ctx);
  if (!c->y || !c->atol || !c->mem || !c->J || !c->ls) {
    cs_cvode_free(c);
    return NULL;
  }
  cs_integ_atol(m, N_VGetArrayPointer(c->atol));
  return c;
}

csStatus cs_cvode_init(csCvode *c, double t0, const double *y0, double t_stop,
                       csError *err) {
  memcpy(N_VGetArrayPointer(c->y), y0, CS_NY * sizeof(double));
  /* CVodeInit the first time, CVodeReInit for a later run */
  int flag = c->started ? CVodeReInit(c->mem, t0, c->y) : CVodeInit(c->mem, cv_rhs, t0, c->y);
  c->started = 1;
  c->t_stop = t_stop;
  if (flag == CV_SUCCESS) flag = CVodeSetErrHandlerFn(c->mem, cv_error, c);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(c->mem, c);
  if (flag == CV_SUCCESS) flag = CVodeSVtolerances(c->mem, c->m->rtol, c->atol);
  if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(c->mem, c->ls, c->J);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxStep(c->mem, c->m->hmax);
  if (flag == CV_SUCCESS) flag = CVodeSetInitStep(c->mem, c->m->dt);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(c->mem, c->m->max_steps);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(c->mem, t_stop);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxErrTestFails(c->mem, 20);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxConvFails(c->mem, 50);
  if (flag != CV_SUCCESS)
    return cs_error_set(err, CS_ERR_ARG, "sim.integrator",
                        "CVODE could not be set up (flag %d): %s", flag, c->msg);
  return CS_OK;
}

csStatus cs_cvode_step(csCvode *c, double *t, double *y, csError *err) {
  realtype tr = 0.0;
  int flag = CVode(c->mem, c->t_stop, c->y, &tr, CV_ONE_STEP);
  *t = tr;
  memcpy(y, N_VGetArrayPointer(c->y), CS_NY * sizeof(double));
  if (flag >= 0) return CS_OK;
  long steps = 0;
  CVodeGetNumSteps(c->mem, &steps);
  if (flag == CV_RHSFUNC_FAIL)
    return cs_error_set(err, CS_ERR_NOT_SPD, "",
                        "the mass matrix is not positive definite at t = %.6g s", tr);
  return cs_error_set(err, CS_ERR_TOLERANCE, "sim.rtol",
                      "CVODE gave up at t = %.6g s after %ld steps (flag %d, "
                      "%s): sim.rtol = %g and sim.atol = %g cannot be met "
                      "(or sim.max_steps = %d is too small)", tr, steps, flag,
                      c->msg[0] ? c->msg : "no message", c->m->rtol, c->m->atol,
                      c->m->max_steps);
}

csStatus cs_cvode_state(csCvode *c, double t, double *y) {
  N_Vector v = N_VMake_Serial(CS_NY, y, c->ctx);
  if (!v) return CS_ERR_NOMEM;
  int flag = CVodeGetDky(c->mem, t, 0, v);
  N_VDestroy(v);
  return flag == CV_SUCCESS ? CS_OK : CS_ERR_ARG;
}

void cs_cvode_stats(const csCvode *c, long *steps, long *rhs, long *jacs) {
  long ns = 0, nf = 0, nfl = 0, nj = 0;
  CVodeGetNumSteps(c->mem, &ns);
  CVodeGetNumRhsEvals(c->mem, &nf);
  CVodeGetNumLinRhsEvals(c->mem, &nfl);
  CVodeGetNumJacEvals(c->mem, &nj);
  if (steps) *steps = ns;
  if (rhs) *rhs = nf + nfl;
  if (jacs) *jacs = nj;
}

void cs_cvode_free(csCvode *c) {
  if (!c) return;
  if (c->mem) CVodeFree(&c->mem);
  if (c->ls) SUNLinSolFree(c->ls);
  if (c->J) SUNMatDestroy(c->J);
  if (c->atol) N_VDestroy(c->atol);
  if (c->y) N_VDestroy(c->y);
  SUNContext_Free(&c->ctx);
  free(c);
}
