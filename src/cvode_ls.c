/* cvode_ls.c - the crane's Jacobian for CVODE (forward differences that
 * reuse what depends on q alone), CVODE's matrix holding only its nonzero
 * blocks, and the linear solver that eliminates them (a 13 x 13 LU instead
 * of 36 x 36). */
#include "cvode_impl.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_linalg.h"

/* CVODE's matrix: the Jacobian's blocks; CVODE turns it into its Newton
 * matrix I - gamma J by SUNMatScaleAddI(-gamma), which is only recorded */
typedef struct {
  csJacobian J;
  double c;    /* the matrix is J when shifted = 0, I + c J when 1 */
  int shifted;
} csJacMat;

SUNMatrix cs_cvode_matrix(SUNContext ctx);

static SUNMatrix_ID jm_id(SUNMatrix A) {
  (void)A;
  return SUNMATRIX_CUSTOM;
}

static SUNMatrix jm_clone(SUNMatrix A) { return cs_cvode_matrix(A->sunctx); }

static void jm_destroy(SUNMatrix A) {
  free(A->content);
  A->content = NULL;
  SUNMatFreeEmpty(A);
}

static int jm_zero(SUNMatrix A) {
  memset(A->content, 0, sizeof(csJacMat));
  return CS_SUN_OK;
}

static int jm_copy(SUNMatrix A, SUNMatrix B) {
  memcpy(B->content, A->content, sizeof(csJacMat));
  return CS_SUN_OK;
}

/* A = c A + I: recorded; CVODE does it once to a copy of J */
static int jm_scaleaddi(sunrealtype c, SUNMatrix A) {
  csJacMat *a = A->content;
  if (a->shifted) return CS_SUN_OP_FAIL;
  a->shifted = 1;
  a->c = c;
  return CS_SUN_OK;
}

SUNMatrix cs_cvode_matrix(SUNContext ctx) {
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
                     sunrealtype tol) {
  (void)A;
  (void)tol;
  cs_newton_solve(S->content, N_VGetArrayPointer(rhs), N_VGetArrayPointer(x));
  return CS_SUN_OK;
}

static sunindextype bls_lastflag(SUNLinearSolver S) {
  return ((const csNewtonLU *)S->content)->last;
}

static int bls_free(SUNLinearSolver S) {
  SUNLinSolFreeEmpty(S); /* the content belongs to csCvode */
  return CS_SUN_OK;
}

SUNLinearSolver cs_cvode_solver(csNewtonLU *b, SUNContext ctx) {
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
int cs_cvode_jac(sunrealtype t, N_Vector yv, N_Vector fyv, SUNMatrix Jm, void *user,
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
  if (rc != CS_RHS_OK) return cs_cvode_code(rc);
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
    if (rc != CS_RHS_OK) return cs_cvode_code(rc);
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

