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
  csCvode *c = S->content;
  const csJacMat *a = A->content;
  if (!a->shifted) return -1; /* CVODE always hands over I - gamma J */
  c->J_fact = a->J;
  memcpy(c->kink_side, c->kink_base, sizeof c->kink_side);
  return cs_newton_factor(&c->bls, &c->J_fact, -a->c) ? 1 : 0;
}

/* a semi-smooth Newton iteration on LuGre's kink: when the iterate of a
 * joint on the kink has crossed to the other side of zero rate, its column
 * of that side goes in and the matrix is factored again (a 13 x 13 LU) */
static int kink_sides(csCvode *c) {
  int changed = 0;
  for (int k = 0; k < CS_ND; k++) {
    if (!c->kink[k] || c->iter_rate[k] == 0.0) continue;
    int want = c->iter_rate[k] > 0.0;
    if (want == c->kink_side[k]) continue;
    for (int i = 0; i < CS_NQ; i++) c->J_fact.Jv[i][IV + CS_PSI2 + k] = c->kink_v[k][want][i];
    for (int f = 0; f < CS_NF; f++) c->J_fact.Jzv[f][CS_PSI2 + k] = c->kink_z[k][want][f];
    c->kink_side[k] = want;
    changed = 1;
  }
  return changed ? cs_newton_factor(&c->bls, &c->J_fact, c->bls.gamma) : 0;
}

static int bls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector rhs,
                     sunrealtype tol) {
  (void)A;
  (void)tol;
  csCvode *c = S->content;
  if (kink_sides(c) != 0) return 1;
  cs_newton_solve(&c->bls, N_VGetArrayPointer(rhs), N_VGetArrayPointer(x));
  return CS_SUN_OK;
}

static sunindextype bls_lastflag(SUNLinearSolver S) {
  return ((const csCvode *)S->content)->bls.last;
}

static int bls_free(SUNLinearSolver S) {
  SUNLinSolFreeEmpty(S); /* the content belongs to csCvode */
  return CS_SUN_OK;
}

SUNLinearSolver cs_cvode_solver(csCvode *c, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return NULL;
  S->ops->gettype = bls_type;
  S->ops->setup = bls_setup;
  S->ops->solve = bls_solve;
  S->ops->lastflag = bls_lastflag;
  S->ops->free = bls_free;
  S->content = c; /* for the factors, and the kink's columns */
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

/* LuGre's bristle rate v - sigma0 |v| z / g has a kink at v = 0: its slope
 * in v is 1 + sigma0 |z| / g where v runs against z and 1 - sigma0 |z| / g
 * where it runs with it (10 to 100 times less near saturation), and the
 * friction's damping sigma1 zdot jumps with it.  A joint that sticks with
 * its rate within a few tolerances of zero sits on the kink, and a Newton
 * iteration with the slope of one side diverges when its iterate lies on
 * the other (by the ratio of the slopes) or crawls (the other way round):
 * the step shrank to the bristle time constant, a few microseconds, and
 * stayed there for thousands of steps (whole runs 20 to 70 times slower,
 * on settings picked at random).  So the rate column of such a joint is
 * taken on both sides (differences within each side) while the rate is
 * within KINK_WINDOW of its tolerance scales (rtol |v| + atol) of zero, and
 * the solver uses the side of each iterate (kink_sides).  A window of 10
 * let loose settings (rtol 1e-3, atol 1e-4, order 2, nls_coef 0.1) run
 * the telescope's bristles past their bound in 4 of 63 runs; 3 and 5 in
 * none, and no trap in 150 */
#define KINK_WINDOW 3.0

static int kink_columns(csCvode *c, double t, int k, double *yp, double scale,
                        double *fa, double *fb) {
  int j = IV + CS_PSI2 + k;
  for (int side = 0; side < 2; side++) {
    double sg = side ? 1.0 : -1.0, v1 = sg * scale, v2 = sg * 2.0 * scale;
    yp[j] = v1;
    int rc = cs_rhs_cached(c->m, c->d, t, yp, fa);
    if (rc == CS_RHS_OK) {
      yp[j] = v2;
      rc = cs_rhs_cached(c->m, c->d, t, yp, fb);
    }
    c->jac_rhs += 2;
    if (rc != CS_RHS_OK) return rc;
    for (int i = 0; i < CS_NQ; i++) c->kink_v[k][side][i] = (fb[IV + i] - fa[IV + i]) / (v2 - v1);
    for (int f = 0; f < CS_NF; f++) c->kink_z[k][side][f] = (fb[IZ + f] - fa[IZ + f]) / (v2 - v1);
  }
  return CS_RHS_OK;
}

/* joint k has the kink: a face of it with dry friction (bristles and a
 * friction coefficient; without one, LuGre is viscous only) */
static int has_kink(const csModel *m, int k) {
  if (!m->friction) return 0;
  for (int f = 0; f < CS_NF; f++) {
    const csLuGre *p = &m->face[f];
    if (cs_face_joint(f) == k && p->sigma0 > 0.0 && (p->mu_s > 0.0 || p->mu_k > 0.0)) return 1;
  }
  return 0;
}

/* the side a joint at exactly zero rate starts from: the stiff one, where
 * the rate runs against its faces' z (weighed with normal force and
 * radius) */
static int stiff_side(const csCvode *c, int joint, const double *z) {
  double lean = 0.0;
  for (int f = 0; f < CS_NF; f++)
    if (cs_face_joint(f) == joint) lean += c->d->face_n[f] * c->m->face_r[f] * z[f];
  return lean < 0.0;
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
  double *fa = N_VGetArrayPointer(tmp3);
  for (int n = 0; n < CS_NY; n++) {
    int j = CS_NY - 1 - n; /* z, qdot (at the same q), then q */
    if (j < IV && !new_q) {
      for (int i = 0; i < CS_NQ; i++) J->Jv[i][j] = c->J_last.Jv[i][j];
      continue;
    }
    int k = j - IV - CS_PSI2;
    if (k >= 0 && k < CS_ND) {
      c->kink[k] = has_kink(c->m, k) && fabs(y[j]) < KINK_WINDOW / w[j];
      if (c->kink[k]) { /* a joint on the kink: both sides */
        rc = kink_columns(c, t, k, yp, 1.0 / w[j], fa, fp);
        yp[j] = y[j];
        if (rc != CS_RHS_OK) return cs_cvode_code(rc);
        int side = y[j] > 0.0 ? 1 : y[j] < 0.0 ? 0 : stiff_side(c, k, y + IZ);
        c->kink_base[k] = side;
        for (int i = 0; i < CS_NQ; i++) J->Jv[i][j] = c->kink_v[k][side][i];
        for (int f = 0; f < CS_NF; f++) J->Jzv[f][j - IV] = c->kink_z[k][side][f];
        continue;
      }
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

