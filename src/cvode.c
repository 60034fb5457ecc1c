/* cvode.c - SUNDIALS CVODE (BDF, Newton) around the crane's cs_rhs(), with
 * the crane's own Jacobian (cv_jac) and linear solver (the block
 * elimination of cs_newton_factor / cs_newton_solve). */
#include "cs_cvode.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "cs_dyn.h"
#include "cs_integrate.h"
#include "cs_linalg.h"

/* index ranges of the state y = [q | qdot | z] */
enum { IQ = 0, IV = CS_NQ, IZ = 2 * CS_NQ };

struct csCvode {
  const csModel *m;   /* shared, read-only */
  csData *d;          /* the case's data, filled by every rhs call */
  SUNContext ctx;
  void *mem;          /* CVODE memory */
  N_Vector y;         /* state, CS_NY */
  N_Vector atol;      /* absolute tolerances, CS_NY */
  SUNMatrix J;        /* dense Jacobian */
  SUNLinearSolver ls; /* the block solver below */
  csNewtonLU bls;     /* its factors */
  N_Vector ewt;       /* error weights, for the Jacobian's increments */
  N_Vector dky;       /* interpolated states (no allocation per sample) */
  long jac_rhs;       /* right-hand sides of the Jacobians */
  int started;        /* CVodeInit done */
  double t_stop;      /* s, end of the run */
  char msg[256];      /* CVODE's last error message */
};

/* cs_rhs()'s code as CVODE wants it: 0 ok, 1 recoverable (a smaller step
 * may help), -1 fatal (the mass matrix is not positive definite) */
static int cv_code(int rc) {
  if (rc == CS_RHS_OK) return 0;
  return rc == CS_RHS_NOT_SPD ? -1 : 1;
}

static int cv_rhs(realtype t, N_Vector y, N_Vector ydot, void *user) {
  csCvode *c = user;
  return cv_code(cs_rhs(c->m, c->d, t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)));
}

/* keep CVODE's messages instead of printing them */
static void cv_error(int code, const char *module, const char *function,
                     char *msg, void *user) {
  csCvode *c = user;
  (void)code;
  (void)module;
  snprintf(c->msg, sizeof c->msg, "%s: %s", function, msg);
}

/* M(i, j) of a dense (column-major) SUNMatrix */
#define MAT(A, i, j) (SM_DATA_D(A)[(sunindextype)(j) * CS_NY + (i)])

static SUNLinearSolver_Type bls_type(SUNLinearSolver S) {
  (void)S;
  return SUNLINEARSOLVER_DIRECT;
}

int cs_newton_factor(csNewtonLU *b, const double *M) {
#define MC(i, j) M[(j) * CS_NY + (i)]
  double g = -MC(0, IV);
  for (int i = 0; i < CS_NQ; i++)
    for (int j = 0; j < CS_NY; j++) {
      double want = j == i ? 1.0 : (j == IV + i ? -g : 0.0);
      if (MC(i, j) != want) return b->last = -1;
    }
  for (int f = 0; f < CS_NF; f++) {
    for (int j = 0; j < CS_NQ; j++)
      if (MC(IZ + f, j) != 0.0) return b->last = -1;
    for (int k = 0; k < CS_NF; k++)
      if (k != f && MC(IZ + f, IZ + k) != 0.0) return b->last = -1;
    double dz = MC(IZ + f, IZ + f);
    if (dz == 0.0) return b->last = -1;
    b->Dinv[f] = 1.0 / dz;
  }
  b->gamma = g;
  for (int i = 0; i < CS_NQ; i++) {
    for (int j = 0; j < CS_NQ; j++) b->Mvq[i][j] = MC(IV + i, j);
    for (int f = 0; f < CS_NF; f++) b->Mvz[i][f] = MC(IV + i, IZ + f);
  }
  for (int f = 0; f < CS_NF; f++)
    for (int j = 0; j < CS_NQ; j++) b->Mzv[f][j] = MC(IZ + f, IV + j);
  for (int i = 0; i < CS_NQ; i++)
    for (int j = 0; j < CS_NQ; j++) {
      double v = MC(IV + i, IV + j) + g * b->Mvq[i][j];
      for (int f = 0; f < CS_NF; f++) v -= b->Mvz[i][f] * b->Dinv[f] * b->Mzv[f][j];
      b->S[i * CS_NQ + j] = v;
    }
#undef MC
  return b->last = cs_lu_factor(CS_NQ, b->S, b->piv);
}

void cs_newton_solve(const csNewtonLU *b, const double *bq, double *xq) {
  const double *bv = bq + IV, *bz = bq + IZ;
  double *xv = xq + IV, *xz = xq + IZ;
  double r[CS_NQ], wz[CS_NF];
  for (int f = 0; f < CS_NF; f++) wz[f] = b->Dinv[f] * bz[f];
  for (int i = 0; i < CS_NQ; i++) {
    double v = bv[i];
    for (int j = 0; j < CS_NQ; j++) v -= b->Mvq[i][j] * bq[j];
    for (int f = 0; f < CS_NF; f++) v -= b->Mvz[i][f] * wz[f];
    r[i] = v;
  }
  cs_lu_apply(CS_NQ, b->S, b->piv, r);
  for (int f = 0; f < CS_NF; f++) {
    double v = bz[f];
    for (int j = 0; j < CS_NQ; j++) v -= b->Mzv[f][j] * r[j];
    xz[f] = b->Dinv[f] * v;
  }
  for (int i = 0; i < CS_NQ; i++) {
    xq[i] = bq[i] + b->gamma * r[i];
    xv[i] = r[i];
  }
}

/* CVODE's linear solver: the block elimination above; a matrix of another
 * form or a singular one is a recoverable failure (a smaller step) */
static int bls_setup(SUNLinearSolver S, SUNMatrix A) {
  return cs_newton_factor(S->content, SM_DATA_D(A)) ? 1 : 0;
}

static int bls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector rhs,
                     realtype tol) {
  (void)A;
  (void)tol;
  cs_newton_solve(S->content, N_VGetArrayPointer(rhs), N_VGetArrayPointer(x));
  return SUNLS_SUCCESS;
}

static sunindextype bls_lastflag(SUNLinearSolver S) {
  return ((const csNewtonLU *)S->content)->last;
}

static int bls_free(SUNLinearSolver S) {
  SUNLinSolFreeEmpty(S); /* the content belongs to csCvode */
  return SUNLS_SUCCESS;
}

static SUNLinearSolver bls_create(csNewtonLU *b, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return NULL;
  S->ops->gettype = bls_type;
  S->ops->setup = bls_setup;
  S->ops->solve = bls_solve;
  S->ops->lastflag = bls_lastflag;
  S->ops->free = bls_free;
  S->content = b;
  return S;
}

/* the Jacobian: rows of q exact ([0 I 0]), the others by forward
 * differences of cs_rhs() with increments sqrt(eps) max(|y_j|, 1/w_j)
 * (w the error weights); the columns of z and qdot are cheaper
 * (cs_rhs_cached); 1 (recoverable) when a perturbed state fails */
static int cv_jac(realtype t, N_Vector yv, N_Vector fyv, SUNMatrix J, void *user,
                  N_Vector tmp1, N_Vector tmp2, N_Vector tmp3) {
  (void)tmp3;
  csCvode *c = user;
  const double *y = N_VGetArrayPointer(yv), *fy = N_VGetArrayPointer(fyv);
  double *yp = N_VGetArrayPointer(tmp1), *fp = N_VGetArrayPointer(tmp2);
  const double *w = N_VGetArrayPointer(c->ewt);
  if (CVodeGetErrWeights(c->mem, c->ewt) != CV_SUCCESS) return -1;
  const double srur = 1.4901161193847656e-08; /* sqrt(DBL_EPSILON) */
  memcpy(yp, y, CS_NY * sizeof(double));
  /* the state itself first: the columns of z and qdot (cs_rhs_cached)
   * then reuse its kinematics, A and reactions */
  int rc = cs_rhs(c->m, c->d, t, y, fp);
  c->jac_rhs++;
  if (rc != CS_RHS_OK) return cv_code(rc);
  for (int n = 0; n < CS_NY; n++) {
    int j = CS_NY - 1 - n; /* z, qdot (at the same q), then q */
    double inc = srur * fmax(fabs(y[j]), 1.0 / w[j]);
    yp[j] = y[j] + inc;
    inc = yp[j] - y[j]; /* the increment that is representable */
    rc = cs_rhs_cached(c->m, c->d, t, yp, fp);
    c->jac_rhs++;
    yp[j] = y[j];
    if (rc != CS_RHS_OK) return cv_code(rc);
    for (int i = 0; i < CS_NQ; i++) MAT(J, i, j) = j == IV + i ? 1.0 : 0.0;
    for (int i = CS_NQ; i < CS_NY; i++) MAT(J, i, j) = (fp[i] - fy[i]) / inc;
  }
  return 0;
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
  c->ewt = N_VNew_Serial(CS_NY, c->ctx);
  c->dky = N_VNew_Serial(CS_NY, c->ctx);
  c->mem = CVodeCreate(CV_BDF, c->ctx);
  if (c->y && c->atol) c->J = SUNDenseMatrix(CS_NY, CS_NY, c->ctx);
  if (c->J) c->ls = bls_create(&c->bls, c->ctx);
  if (!c->y || !c->atol || !c->ewt || !c->dky || !c->mem || !c->J || !c->ls) {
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
  c->jac_rhs = 0; /* the counters of CVODE restart too */
  c->started = 1;
  c->t_stop = t_stop;
  if (flag == CV_SUCCESS) flag = CVodeSetErrHandlerFn(c->mem, cv_error, c);
  if (flag == CV_SUCCESS) flag = CVodeSetUserData(c->mem, c);
  if (flag == CV_SUCCESS) flag = CVodeSVtolerances(c->mem, c->m->rtol, c->atol);
  if (flag == CV_SUCCESS) flag = CVodeSetLinearSolver(c->mem, c->ls, c->J);
  if (flag == CV_SUCCESS) flag = CVodeSetJacFn(c->mem, cv_jac);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxStep(c->mem, c->m->hmax);
  if (flag == CV_SUCCESS) flag = CVodeSetInitStep(c->mem, c->m->dt);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(c->mem, c->m->max_steps);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(c->mem, t_stop);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxErrTestFails(c->mem, 20);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxConvFails(c->mem, 50);
  if (flag == CV_SUCCESS) flag = CVodeSetMaxOrd(c->mem, c->m->max_order);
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
