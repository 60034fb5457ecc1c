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
  SUNMatrix J;        /* the Jacobian's blocks (csJacMat) */
  SUNLinearSolver ls; /* the block solver below */
  csNewtonLU bls;     /* its factors */
  N_Vector ewt;       /* error weights, for the Jacobian's increments */
  N_Vector dky;       /* interpolated states (no allocation per sample) */
  long jac_rhs;       /* right-hand sides of the Jacobians */
  csJacobian J_last;       /* the last Jacobian taken (its columns of q are
                              the kept ones), */
  double J_last_t;         /* s, at this time, */
  int J_last_valid;        /* 0 until the run's first one */
  int J_last_kept;         /* 1 while it may be handed back once */
  double Jq_pose[CS_NC];   /* rad | m, the chain's coordinates its columns
                              of q were taken at */
  double Jq_rope[3];       /* -, the rope's direction then */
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

/* CVODE's matrix: the Jacobian's blocks; CVODE turns it into its Newton
 * matrix I - gamma J by SUNMatScaleAddI(-gamma), which is only recorded */
typedef struct {
  csJacobian J;
  double c;    /* the matrix is J when shifted = 0, I + c J when 1 */
  int shifted;
} csJacMat;

static SUNMatrix jm_create(SUNContext ctx);

static SUNMatrix_ID jm_id(SUNMatrix A) {
  (void)A;
  return SUNMATRIX_CUSTOM;
}

static SUNMatrix jm_clone(SUNMatrix A) { return jm_create(A->sunctx); }

static void jm_destroy(SUNMatrix A) {
  free(A->content);
  A->content = NULL;
  SUNMatFreeEmpty(A);
}

static int jm_zero(SUNMatrix A) {
  memset(A->content, 0, sizeof(csJacMat));
  return SUNMAT_SUCCESS;
}

static int jm_copy(SUNMatrix A, SUNMatrix B) {
  memcpy(B->content, A->content, sizeof(csJacMat));
  return SUNMAT_SUCCESS;
}

/* A = c A + I: recorded; CVODE does it once to a copy of J */
static int jm_scaleaddi(realtype c, SUNMatrix A) {
  csJacMat *a = A->content;
  if (a->shifted) return SUNMAT_OPERATION_FAIL;
  a->shifted = 1;
  a->c = c;
  return SUNMAT_SUCCESS;
}

static SUNMatrix jm_create(SUNContext ctx) {
  SUNMatrix A = SUNMatNewEmpty(ctx);
  if (!A) return NULL;
  A->ops->getid = jm_id;
  A->ops->clone = jm_clone;
  A->ops->destroy = jm_destroy;
  A->ops->zero = jm_zero;
  A->ops->copy = jm_copy;
  A->ops->scaleaddi = jm_scaleaddi;
  A->content = calloc(1, sizeof(csJacMat));
  if (!A->content) {
    SUNMatFreeEmpty(A);
    return NULL;
  }
  return A;
}

static SUNLinearSolver_Type bls_type(SUNLinearSolver S) {
  (void)S;
  return SUNLINEARSOLVER_DIRECT;
}

int cs_newton_factor(csNewtonLU *b, const csJacobian *J, double g) {
  b->gamma = g;
  for (int f = 0; f < CS_NF; f++) {
    double dz = 1.0 - g * J->Jzz[f];
    if (dz == 0.0) return b->last = IZ + f + 1;
    b->Dinv[f] = 1.0 / dz;
    for (int j = 0; j < CS_NQ; j++) b->Mzv[f][j] = -g * J->Jzv[f][j];
  }
  for (int i = 0; i < CS_NQ; i++) {
    for (int j = 0; j < CS_NQ; j++) b->Mvq[i][j] = -g * J->Jv[i][IQ + j];
    for (int f = 0; f < CS_NF; f++) b->Mvz[i][f] = -g * J->Jv[i][IZ + f];
  }
  for (int i = 0; i < CS_NQ; i++)
    for (int j = 0; j < CS_NQ; j++) {
      double v = (i == j) - g * J->Jv[i][IV + j] + g * b->Mvq[i][j];
      for (int f = 0; f < CS_NF; f++) v -= b->Mvz[i][f] * b->Dinv[f] * b->Mzv[f][j];
      b->S[i * CS_NQ + j] = v;
    }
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

/* CVODE's linear solver: the block elimination above; a singular matrix
 * is a recoverable failure (a smaller step) */
static int bls_setup(SUNLinearSolver S, SUNMatrix A) {
  const csJacMat *a = A->content;
  if (!a->shifted) return -1; /* CVODE always hands over I - gamma J */
  return cs_newton_factor(S->content, &a->J, -a->c) ? 1 : 0;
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

/* the Jacobian's columns of q (the structural stiffness: supports, rope,
 * drives, inertia) change with the pose alone and cost a full right-hand
 * side each, so they are taken again only when the chain has moved by more
 * than JQ_MOVE (rad | m) or the rope has turned by more than JQ_TURN (rad)
 * since they were; CVODE's Newton iteration needs the Jacobian only
 * roughly, and its error control is untouched */
#define JQ_MOVE 0.1
#define JQ_TURN 0.05

/* CVODE asks for a new Jacobian after every failed Newton iteration, at
 * the smaller step it retries with; one taken less than J_KEEP (s) before is
 * handed back once instead (a second failure gets a fresh one), which
 * saves about 5-10 % of the right-hand sides with friction */
#define J_KEEP 1e-3

static void rope_direction(const csData *d, const double *y, double u[3]) {
  double n = 0.0;
  for (int r = 0; r < 3; r++) {
    u[r] = d->tip[r] - y[CS_XL + r];
    n += u[r] * u[r];
  }
  n = sqrt(n);
  for (int r = 0; r < 3; r++) u[r] /= n;
}

static int jq_stale(const csCvode *c, const double *y, const double rope[3]) {
  if (!c->J_last_valid) return 1;
  double move = 0.0, turn = 0.0;
  for (int i = 0; i < CS_NC; i++) move = fmax(move, fabs(y[i] - c->Jq_pose[i]));
  for (int r = 0; r < 3; r++) turn += (rope[r] - c->Jq_rope[r]) * (rope[r] - c->Jq_rope[r]);
  return move > JQ_MOVE || sqrt(turn) > JQ_TURN;
}

/* the Jacobian, by forward differences of the right-hand side with
 * increments sqrt(eps) max(|y_j|, 1/w_j) (w the error weights):
 *  - columns of z and qdot at the same q: cs_rhs_cached reuses the base
 *    state's kinematics, A and reaction gains;
 *  - columns of q (a full right-hand side each) when jq_stale says so,
 *    else the kept ones;
 * 1 (recoverable) when a perturbed state fails */
static int cv_jac(realtype t, N_Vector yv, N_Vector fyv, SUNMatrix Jm, void *user,
                  N_Vector tmp1, N_Vector tmp2, N_Vector tmp3) {
  (void)tmp3;
  csCvode *c = user;
  csJacobian *J = &((csJacMat *)Jm->content)->J;
  if (c->J_last_kept && fabs(t - c->J_last_t) < J_KEEP) {
    *J = c->J_last;
    c->J_last_kept = 0;
    return 0;
  }
  const double *y = N_VGetArrayPointer(yv), *fy = N_VGetArrayPointer(fyv);
  double *yp = N_VGetArrayPointer(tmp1), *fp = N_VGetArrayPointer(tmp2);
  const double *w = N_VGetArrayPointer(c->ewt);
  if (CVodeGetErrWeights(c->mem, c->ewt) != CV_SUCCESS) return -1;
  const double srur = 1.4901161193847656e-08; /* sqrt(DBL_EPSILON) */
  memcpy(yp, y, CS_NY * sizeof(double));
  /* the state itself first: the cached columns reuse its kinematics, A
   * and reaction gains */
  int rc = cs_rhs(c->m, c->d, t, y, fp);
  c->jac_rhs++;
  if (rc != CS_RHS_OK) return cv_code(rc);
  double rope[3];
  rope_direction(c->d, y, rope);
  int new_q = jq_stale(c, y, rope);
  for (int n = 0; n < CS_NY; n++) {
    int j = CS_NY - 1 - n; /* z, qdot (at the same q), then q */
    if (j < IV && !new_q) {
      for (int i = 0; i < CS_NQ; i++) J->Jv[i][j] = c->J_last.Jv[i][j];
      continue;
    }
    double inc = srur * fmax(fabs(y[j]), 1.0 / w[j]);
    yp[j] = y[j] + inc;
    inc = yp[j] - y[j]; /* the increment that is representable */
    rc = cs_rhs_cached(c->m, c->d, t, yp, fp);
    c->jac_rhs++;
    yp[j] = y[j];
    if (rc != CS_RHS_OK) return cv_code(rc);
    for (int i = 0; i < CS_NQ; i++) J->Jv[i][j] = (fp[IV + i] - fy[IV + i]) / inc;
    /* the rows of z: a bristle rate depends on its own z and its joint's
     * rate only (zero elsewhere, exactly) */
    if (j >= IZ) J->Jzz[j - IZ] = (fp[j] - fy[j]) / inc;
    else if (j >= IV)
      for (int f = 0; f < CS_NF; f++) J->Jzv[f][j - IV] = (fp[IZ + f] - fy[IZ + f]) / inc;
  }
  c->J_last = *J;
  c->J_last_t = t;
  c->J_last_valid = 1;
  c->J_last_kept = 1;
  if (new_q) {
    memcpy(c->Jq_pose, y, sizeof c->Jq_pose);
    memcpy(c->Jq_rope, rope, sizeof rope);
  }
  return 0;
}

/* Debian's SUNDIALS is compiled without optimisation: its serial vector
 * kernels keep every partial sum in memory, and the weighted norm alone took
 * a third of CVODE's own time.  The kernels CVODE spends most in are
 * compiled here instead, with the same operations in the same order (the
 * same numbers to the bit); the vectors stay SUNDIALS' serial ones. */
static realtype vec_wsqrsum(N_Vector xv, N_Vector wv) {
  const double *x = NV_DATA_S(xv), *w = NV_DATA_S(wv);
  sunindextype n = NV_LENGTH_S(xv);
  double sum = 0.0;
  for (sunindextype i = 0; i < n; i++) {
    double p = x[i] * w[i];
    sum += p * p;
  }
  return sum;
}

static realtype vec_wrmsnorm(N_Vector x, N_Vector w) {
  return sqrt(vec_wsqrsum(x, w) / NV_LENGTH_S(x));
}

/* Z_j = a_j x + Y_j */
static int vec_scaleaddmulti(int nv, realtype *a, N_Vector xv, N_Vector *Y, N_Vector *Z) {
  const double *x = NV_DATA_S(xv);
  sunindextype n = NV_LENGTH_S(xv);
  for (int j = 0; j < nv; j++) {
    const double *y = NV_DATA_S(Y[j]);
    double *z = NV_DATA_S(Z[j]), aj = a[j];
    for (sunindextype i = 0; i < n; i++) z[i] = aj * x[i] + y[i];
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
  if (c->y) { /* CVODE's vectors are clones of y: they inherit these */
    N_VEnableFusedOps_Serial(c->y, 1);
    c->y->ops->nvwsqrsumlocal = vec_wsqrsum;
    c->y->ops->nvwrmsnorm = vec_wrmsnorm;
    c->y->ops->nvscaleaddmulti = vec_scaleaddmulti;
  }
  c->mem = CVodeCreate(CV_BDF, c->ctx);
  if (c->y && c->atol) c->J = jm_create(c->ctx);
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
  c->J_last_valid = 0;
  c->J_last_kept = 0;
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
  if (flag == CV_SUCCESS) flag = CVodeSetNonlinConvCoef(c->mem, c->m->nls_coef);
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
