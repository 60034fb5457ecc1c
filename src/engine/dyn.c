/* dyn.c - applied forces, the friction loop, energy and initial states. */
#include "cs_dyn.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cs_drive.h"
#include "cs_friction.h"
#include "cs_kin.h"
#include "cs_linalg.h"
#include "cs_math.h"

/* supports, rope and drives at (t, q, qd); the kinematics must be current */
static void applied_forces(const csModel *m, csData *d, double t, const double *q,
                           const double *qd) {
  /* supports: u = (T~1 - I) r_E, force -(S u + D udot) on the chassis */
  memset(d->Qs, 0, sizeof d->Qs);
  for (int i = 0; i < CS_NS; i++) {
    const csSupport *s = &m->support[i];
    double u[3], ud[3], F[3];
    for (int r = 0; r < 3; r++) {
      double T1 = d->T[0][r][3], Td = d->Tdot[0][r][3];
      u[r] = T1; ud[r] = Td;
      for (int c = 0; c < 3; c++) {
        u[r] += (d->T[0][r][c] - (r == c)) * s->r[c];
        ud[r] += d->Tdot[0][r][c] * s->r[c];
      }
      F[r] = -(s->stiff[r] * u[r] + s->damp[r] * ud[r]);
    }
    if (m->unilateral && F[2] < 0.0) F[0] = F[1] = F[2] = 0.0;
    memcpy(d->support_u[i], u, sizeof u);
    memcpy(d->support_force[i], F, sizeof F);
    /* du/dq_k = E_k r_E: the chassis generators applied to E */
    const double *E = s->r;
    const double du[6][3] = {{1, 0, 0},          {0, 1, 0},
                             {0, 0, 1},          {-E[1], E[0], 0},
                             {E[2], 0, -E[0]},   {0, -E[2], E[1]}};
    for (int k = 0; k < 6; k++)
      d->Qs[k] += F[0] * du[k][0] + F[1] * du[k][1] + F[2] * du[k][2];
  }

  /* rope between P and the load: pulls only, with damping */
  {
    const double *L = q + CS_XL, *Ld = qd + CS_XL;
    double dv[3], dd[3], len2 = 0.0, ldot = 0.0;
    for (int r = 0; r < 3; r++) {
      dv[r] = d->tip[r] - L[r];
      dd[r] = d->tip_vel[r] - Ld[r];
      len2 += dv[r] * dv[r];
    }
    double len = sqrt(len2);
    for (int r = 0; r < 3; r++) ldot += dv[r] * dd[r] / len;
    double e = len - m->rope_l0, N = 0.0;
    if (e > 0.0) N = m->rope_stiff * e + m->rope_damp * ldot;
    if (N < 0.0) N = 0.0;
    d->rope_len = len;
    d->rope_tension = N;
    for (int r = 0; r < 3; r++) d->rope_force[r] = N * dv[r] / len;
    for (int i = 0; i < CS_NC; i++) {
      double s = 0.0;
      for (int r = 0; r < 3; r++) s -= d->rope_force[r] * d->dtip[i][r];
      d->Qr[i] = s;
    }
    for (int r = 0; r < 3; r++) d->Qr[CS_XL + r] = d->rope_force[r];
  }

  /* spring-damper drives about their references */
  for (int j = 0; j < CS_ND; j++) {
    const csDrive *dr = &m->drive[j];
    double qr, qrd;
    cs_drive_eval(&dr->ref, t, &qr, &qrd);
    d->qref[j] = qr + d->drive_offset[j];
    d->qref_dot[j] = qrd;
    d->tdr[j] = dr->stiff * (d->qref[j] - q[CS_PSI2 + j]) +
                dr->damp * (qrd - qd[CS_PSI2 + j]);
  }
}

void cs_forces(const csModel *m, csData *d, double t, const double *q,
               const double *qd) {
  cs_kin_compute(m, d, q, qd);
  applied_forces(m, d, t, q, qd);
}

/* friction torques and force of the joints from the current reactions */
static void joint_friction(const csModel *m, csData *d, const double *q) {
  for (int j = 0; j < 3; j++) {
    double nf[3];
    cs_friction_revolute(m, j, d->fO[j], d->nO[j], nf);
    double t = 0.0;
    for (int k = 0; k < 3; k++) {
      int f = 3 * j + k;
      d->face_n[f] = nf[k];
      t += d->mu[f] * nf[k] * m->face_r[f];
    }
    d->sf[j] = t;
  }
  double pad[8];
  d->face_n[CS_F5] = cs_friction_pads(m, q[CS_Z5], d->fO[3], d->nO[3], pad);
  d->sf[3] = d->mu[CS_F5] * d->face_n[CS_F5];
}

/* Phi: friction values s_in -> reactions -> friction values s_out.  The
 * joint reactions are an affine function of s, R(s) = R0 - sum_j s_j G_j
 * (Newton-Euler is affine in qddot, and qddot = qddot0 - A^-1 E s), with
 * R0 and G in d->react_* */
static void friction_map(const csModel *m, csData *d, const double *q,
                         const double *s_in, double *s_out) {
  for (int k = 0; k < CS_ND; k++)
    for (int i = 0; i < 3; i++) {
      double f = d->react_f0[k][i], n = d->react_n0[k][i];
      for (int j = 0; j < CS_ND; j++) {
        f -= s_in[j] * d->react_fg[j][k][i];
        n -= s_in[j] * d->react_ng[j][k][i];
      }
      d->fO[k][i] = f;
      d->nO[k][i] = n;
    }
  joint_friction(m, d, q);
  memcpy(s_out, d->sf, sizeof d->sf);
}

/* the convergence measures of the friction loop in one pass: *change =
 * max |change of qddot| when the friction values go from a to b, *size =
 * max |qddot| at b (comparisons written out: fmax is a libm call) */
static void accel_measures(const csData *d, const double *acc0, const double *a,
                           const double *b, double *change, double *size) {
  double db[CS_ND], wc = 0.0, ws = 0.0;
  for (int j = 0; j < CS_ND; j++) db[j] = b[j] - a[j];
  for (int i = 0; i < CS_NC; i++) {
    double c = 0.0, v = acc0[i];
    for (int j = 0; j < CS_ND; j++) {
      c += d->AinvE[j][i] * db[j];
      v -= d->AinvE[j][i] * b[j];
    }
    c = fabs(c);
    v = fabs(v);
    wc = c > wc ? c : wc;
    ws = v > ws ? v : ws;
  }
  *change = wc;
  *size = ws;
}

static int all_finite(const double *v, int n) {
  for (int i = 0; i < n; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* the friction loop's under-relaxed restarts (5742fe4: the fixed point
 * diverges in stick transients, mu ~ 9 on the telescope pads): a pass is
 * given up after FP_GROWING successive growing changes (it diverges), and
 * the next one halves the relaxation w, down to the last above FP_W_MIN
 * (1/32: five relaxed passes after the plain one); none converged is a
 * recoverable failure of the right-hand side (CS_RHS_FRICTION) */
#define FP_GROWING 4
#define FP_W_MIN (1.0 / 64)

/* the friction of bristle states z at the joint rates of the last
 * cs_forces(): LuGre values, the friction loop, qddot (d->qacc); needs
 * d->acc0, d->AinvE and the affine reactions of the same state */
static int friction_solve(const csModel *m, csData *d, const double *q,
                          const double *z) {
  for (int f = 0; f < CS_NF; f++)
    d->mu[f] = cs_lugre_eval(&m->face[f], m->sigma1_law, m->v_d, d->face_v[f],
                             z[f], &d->zdot[f]);
  /* fixed-point iteration s <- Phi(s), first from the friction values of
   * the last converged loop of this case (d->sf_warm: the states of one
   * step or Jacobian are close, so it settles in fewer iterations; the
   * root is the same to fp_tol); when that fails, from s = 0, and when
   * that diverges (a large mu in a stick transient makes its gain exceed
   * 1) or does not settle, again under-relaxed, s <- s + w (Phi(s) - s)
   * with w = 1/2, 1/4, ...: it follows the same branch from s = 0, so it
   * cannot jump to another solution, and with w = 1 it is the plain loop */
  const double *acc0 = d->acc0;
  double sf[CS_ND], next[CS_ND];
  int converged = 0, it = 0;
  /* w = 2 marks the warm pass (a plain one, wk = 1) */
  for (double w = d->warm_valid ? 2.0 : 1.0; !converged && w > FP_W_MIN; w *= 0.5) {
    double prev_diff = INFINITY, wk = w > 1.0 ? 1.0 : w;
    int growing = 0;
    if (w > 1.0) memcpy(sf, d->sf_warm, sizeof sf);
    else memset(sf, 0, sizeof sf);
    for (int k = 0; k < m->fp_maxit && !converged && growing < FP_GROWING; k++, it++) {
      friction_map(m, d, q, sf, next);
      double diff, size;
      accel_measures(d, acc0, sf, next, &diff, &size);
      converged = diff <= m->fp_tol * (1.0 + size);
      growing = diff > prev_diff ? growing + 1 : 0;
      prev_diff = diff;
      if (!converged)
        for (int j = 0; j < CS_ND; j++) d->fp_change[j] = next[j] - sf[j];
      for (int j = 0; j < CS_ND; j++) sf[j] = converged ? next[j] : sf[j] + wk * (next[j] - sf[j]);
    }
  }
  d->fp_iter = it;
  d->warm_valid = converged;
  if (!converged) return CS_RHS_FRICTION;
  memcpy(d->sf_warm, sf, sizeof sf);
  /* the accelerations of the friction found; d->sf already holds it and
   * the reactions are those of the last iterate (within fp_tol) */
  for (int i = 0; i < CS_NC; i++) {
    d->qacc[i] = acc0[i];
    for (int j = 0; j < CS_ND; j++) d->qacc[i] -= d->AinvE[j][i] * sf[j];
  }
  return CS_RHS_OK;
}

static int rhs_output(const csData *d, const double *qd, double *ydot) {
  memcpy(ydot, qd, CS_NQ * sizeof(double));
  memcpy(ydot + CS_NQ, d->qacc, CS_NQ * sizeof(double));
  memcpy(ydot + 2 * CS_NQ, d->zdot, CS_NF * sizeof(double));
  return all_finite(ydot, CS_NY) ? CS_RHS_OK : CS_RHS_NONFINITE;
}

/* qddot of the chain without friction from the current kinematics and
 * forces and the factor of A; then, with friction, the data the friction
 * loop needs (face speeds, d->acc0, the reactions at zero friction; the
 * reactions' change per unit friction, which depends on q alone, only when
 * with_gains) and the loop itself */
static int rhs_from_forces(const csModel *m, csData *d, const double *y,
                           int with_gains) {
  const double *q = y, *qd = y + CS_NQ, *z = y + 2 * CS_NQ;
  for (int i = 0; i < CS_NC; i++)
    d->rhs[i] = -d->h[i] - d->grav[i] + d->Qs[i] + d->Qr[i];
  for (int j = 0; j < CS_ND; j++) d->rhs[CS_PSI2 + j] += d->tdr[j];
  double *acc = d->qacc;
  memcpy(acc, d->rhs, CS_NC * sizeof(double));
  cs_chol_solve(CS_NC, &d->L[0][0], d->Ldinv, acc);
  for (int r = 0; r < 3; r++)
    acc[CS_XL + r] = d->rope_force[r] / m->load_mass - (r == 2 ? m->gravity : 0);

  /* friction: mu depends on the state only, the normal forces on qddot
   * through the reactions, so iterate qddot -> reactions -> s_f -> qddot */
  memset(d->sf, 0, sizeof d->sf);
  d->fp_iter = 0;
  if (!m->friction) {
    memset(d->zdot, 0, sizeof d->zdot);
    memset(d->mu, 0, sizeof d->mu);
    return CS_RHS_OK;
  }
  for (int f = 0; f < CS_NF; f++) {
    d->face_v[f] = qd[CS_PSI2 + cs_face_joint(f)] * m->face_r[f];
  }
  for (int r = 0; r < 3; r++) d->rope_on_tip[r] = -d->rope_force[r];
  /* friction enters the joint rows only: qddot = qddot0 - A^-1 E s_f */
  memcpy(d->acc0, acc, sizeof d->acc0);
  if (with_gains) {
    cs_chol_solve_units(CS_NC, &d->L[0][0], d->Ldinv, CS_PSI2, CS_ND, &d->AinvE[0][0]);
    cs_rnea_accel(m, d, d->AinvE, d->react_fg, d->react_ng);
  }
  cs_rnea(m, d, q, qd, d->acc0, d->rope_on_tip, d->react_f0, d->react_n0);
  return friction_solve(m, d, q, z);
}

int cs_rhs(const csModel *m, csData *d, double t, const double *y,
           double *ydot) {
  d->base_valid = 0;
  if (!all_finite(y, CS_NY)) return CS_RHS_NONFINITE;
  cs_forces(m, d, t, y, y + CS_NQ);
  if (cs_chol(CS_NC, &d->A[0][0], &d->L[0][0], d->Ldinv) != 0) return CS_RHS_NOT_SPD;
  memcpy(d->base_y, y, sizeof d->base_y);
  d->base_t = t;
  d->base_valid = 1;
  int rc = rhs_from_forces(m, d, y, 1);
  return rc != CS_RHS_OK ? rc : rhs_output(d, y + CS_NQ, ydot);
}

int cs_rhs_cached(const csModel *m, csData *d, double t, const double *y,
                  double *ydot) {
  const size_t nq = CS_NQ * sizeof(double);
  if (!d->base_valid || t != d->base_t || memcmp(y, d->base_y, nq) != 0)
    return cs_rhs(m, d, t, y, ydot);
  if (!all_finite(y, CS_NY)) return CS_RHS_NONFINITE;
  int rc;
  if (memcmp(y + CS_NQ, d->base_y + CS_NQ, nq) == 0) {
    /* only z differs: the friction loop again */
    if (m->friction && (rc = friction_solve(m, d, y, y + 2 * CS_NQ)) != CS_RHS_OK) return rc;
  } else {
    /* qdot differs: the velocity terms, forces and reactions again */
    cs_kin_velocity(m, d, y, y + CS_NQ);
    applied_forces(m, d, t, y, y + CS_NQ);
    memcpy(d->base_y + CS_NQ, y + CS_NQ, nq); /* what the fields now describe */
    if ((rc = rhs_from_forces(m, d, y, 0)) != CS_RHS_OK) return rc;
  }
  return rhs_output(d, y + CS_NQ, ydot);
}

/* what failed in a right-hand side that returned rc != 0 at (t, y), from
 * the fields it left in d: the part and the state */
void cs_rhs_describe(const csModel *m, const csData *d, double t, const double *y, int rc,
                     char *buf, size_t n) {
  static const char *const FACE[3] = {"radial bearing A", "radial bearing B", "thrust face C"};
  static const char *const JOINT[CS_ND] = {"slew", "boom", "jib", "telescope"};
  size_t k = 0;
#define ADD_(...) (k += (size_t)snprintf(buf + k, k < n ? n - k : 0, __VA_ARGS__), k = k < n ? k : n)
  buf[0] = '\0';
  if (rc == CS_RHS_NOT_SPD) {
    ADD_("the mass matrix is not positive definite");
  } else if (rc == CS_RHS_FRICTION) {
    /* the joint whose friction moved most in the last iteration, and its
     * face with the largest friction */
    int j = 0;
    double worst = -1;
    for (int i = 0; i < CS_ND; i++) {
      double r = fabs(d->fp_change[i]) / (fabs(d->sf[i]) + 1.0);
      if (r > worst) worst = r, j = i;
    }
    int f = j < 3 ? 3 * j : CS_F5;
    for (int i = 1; j < 3 && i < 3; i++)
      if (fabs(d->mu[3 * j + i] * d->face_n[3 * j + i] * m->face_r[3 * j + i]) >
          fabs(d->mu[f] * d->face_n[f] * m->face_r[f]))
        f = 3 * j + i;
    ADD_("friction loop: joint %d (%s) unsettled after %d iterations (%s %.4g %s, last change %.3g); "
         "%s: normal force %.4g N, mu %.3g, sliding %.3g m/s",
         j + 2, JOINT[j], d->fp_iter, j < 3 ? "torque" : "force", d->sf[j], j < 3 ? "N m" : "N",
         fabs(d->fp_change[j]), j < 3 ? FACE[f - 3 * j] : "pads", d->face_n[f], d->mu[f], d->face_v[f]);
  } else {
    int bad = -1;
    for (int i = 0; i < CS_NY && bad < 0; i++)
      if (!isfinite(y[i])) bad = i;
    if (bad >= 0) {
      ADD_("the state is not finite (component %d)", bad);
      return;
    }
    int sup = -1;
    for (int i = 0; i < CS_NS && sup < 0; i++)
      for (int r = 0; r < 3; r++)
        if (!isfinite(d->support_force[i][r])) sup = i;
    if (sup >= 0) ADD_("the force of support %d is not finite", sup + 1);
    else if (!isfinite(d->rope_tension)) ADD_("the rope tension is not finite");
    else ADD_("the accelerations are not finite");
  }
  const double *q = y, *qd = y + CS_NQ, R = 180.0 / CS_PI;
  double dx = d->tip[0] - y[CS_XL], dy = d->tip[1] - y[CS_YL], dz = d->tip[2] - y[CS_ZL];
  double fmin = INFINITY;
  for (int i = 0; i < CS_NS; i++) fmin = fmin < d->support_force[i][2] ? fmin : d->support_force[i][2];
  ADD_("; state at t = %.6g s: sway %.3g deg, joints %.4g, %.4g, %.4g deg, %.4g m, "
       "rates %.3g, %.3g, %.3g deg/s, %.3g m/s, rope %.4g N, smallest support force %.4g N",
       t, atan2(sqrt(dx * dx + dy * dy), dz) * R, q[CS_PSI2] * R, q[CS_PSI2 + 1] * R, q[CS_PSI2 + 2] * R,
       q[CS_Z5], qd[CS_PSI2] * R, qd[CS_PSI2 + 1] * R, qd[CS_PSI2 + 2] * R, qd[CS_Z5], d->rope_tension, fmin);
#undef ADD_
}

double cs_energy(const csModel *m, const csData *d, const double *y) {
  const double *q = y, *qd = y + CS_NQ;
  double e = d->pot_grav;
  for (int i = 0; i < CS_NC; i++)
    for (int j = 0; j < CS_NC; j++) e += 0.5 * qd[i] * d->A[i][j] * qd[j];
  for (int r = 0; r < 3; r++) {
    const double *Ld = qd + CS_XL;
    e += 0.5 * m->load_mass * Ld[r] * Ld[r];
  }
  e += m->load_mass * m->gravity * q[CS_ZL];
  for (int i = 0; i < CS_NS; i++)
    for (int r = 0; r < 3; r++)
      e += 0.5 * m->support[i].stiff[r] * d->support_u[i][r] *
           d->support_u[i][r];
  double er = d->rope_len - m->rope_l0;
  if (er > 0.0) e += 0.5 * m->rope_stiff * er * er;
  for (int j = 0; j < CS_ND; j++) {
    double dq = d->qref[j] - q[CS_PSI2 + j];
    e += 0.5 * m->drive[j].stiff * dq * dq;
  }
  return e;
}

void cs_static_residual(const csModel *m, csData *d, double t, const double *q,
                        double *out) {
  static const double zero[CS_NQ] = {0};
  cs_forces(m, d, t, q, zero);
  for (int i = 0; i < CS_NC; i++)
    out[i] = -d->grav[i] + d->Qs[i] + d->Qr[i];
  for (int j = 0; j < CS_ND; j++) out[CS_PSI2 + j] += d->tdr[j];
  for (int r = 0; r < 3; r++)
    out[CS_XL + r] = d->Qr[CS_XL + r] - (r == 2 ? m->load_mass * m->gravity : 0);
}

/* the static equilibrium's Newton iteration: converged when the largest
 * residual force is below EQ_TOL of the whole weight (truck, crane and
 * load); the Jacobian by central differences of EQ_STEP (m | rad: the
 * truncation error goes as its square, the rounding as 1e-16 / EQ_STEP, and
 * Newton needs the Jacobian only roughly); EQ_MAXIT steps bound a case that
 * does not converge, which is then refused (CS_ERR_EQUILIBRIUM) */
#define EQ_TOL 1e-10
#define EQ_STEP 1e-7
#define EQ_MAXIT 50

/* the coordinates that the equilibrium solves for: chassis and load */
static const int EQ_IDX[9] = {0, 1, 2, 3, 4, 5, CS_XL, CS_YL, CS_ZL};

csStatus cs_initial_state(const csModel *m, csData *d, csError *err) {
  double *q = d->y;
  memset(d->y, 0, sizeof d->y);
  memset(d->drive_offset, 0, sizeof d->drive_offset);
  d->t = 0.0;
  d->warm_valid = 0; /* a case starts its friction loops from zero */
  for (int j = 0; j < CS_ND; j++) {
    double qd;
    cs_drive_eval(&m->drive[j].ref, 0.0, &q[CS_PSI2 + j], &qd);
    d->y[CS_NQ + CS_PSI2 + j] = qd;
  }
  /* the load hangs straight below P at the unstretched rope length */
  static const double zero[CS_NQ] = {0};
  cs_kin_compute(m, d, q, zero);
  q[CS_XL] = d->tip[0];
  q[CS_YL] = d->tip[1];
  q[CS_ZL] = d->tip[2] - m->rope_l0;
  if (m->initial == CS_INIT_UNLOADED) return CS_OK;

  /* static equilibrium: Newton on chassis and load with a central-difference
   * Jacobian; the joints stay at their references and the drives carry the
   * static load through a reference offset (their preload) */
  q[CS_ZL] -= m->load_mass * m->gravity / m->rope_stiff;
  double weight = m->total_mass * m->gravity, res[CS_NQ], rnorm = 0.0;
  for (int it = 0; it < EQ_MAXIT; it++) {
    cs_static_residual(m, d, 0.0, q, res);
    rnorm = 0.0;
    for (int k = 0; k < 9; k++) rnorm = fmax(rnorm, fabs(res[EQ_IDX[k]]));
    if (rnorm <= EQ_TOL * weight) break;
    double J[9][9], b[9], rp[CS_NQ], rm[CS_NQ];
    for (int c = 0; c < 9; c++) {
      double *qc = &q[EQ_IDX[c]], save = *qc, hstep = EQ_STEP;
      *qc = save + hstep;
      cs_static_residual(m, d, 0.0, q, rp);
      *qc = save - hstep;
      cs_static_residual(m, d, 0.0, q, rm);
      *qc = save;
      for (int r = 0; r < 9; r++)
        J[r][c] = (rp[EQ_IDX[r]] - rm[EQ_IDX[r]]) / (2.0 * hstep);
    }
    for (int r = 0; r < 9; r++) b[r] = -res[EQ_IDX[r]];
    if (cs_lu_solve(9, &J[0][0], b) != 0)
      return cs_error_set(err, CS_ERR_EQUILIBRIUM, "sim.initial",
                          "the static stiffness matrix is singular");
    for (int k = 0; k < 9; k++) q[EQ_IDX[k]] += b[k];
  }
  if (!(rnorm <= EQ_TOL * weight))
    return cs_error_set(err, CS_ERR_EQUILIBRIUM, "sim.initial",
                        "static equilibrium not found: residual %g N after %d "
                        "Newton steps", rnorm, EQ_MAXIT);
  /* drive preloads: the static torque that holds each joint in place */
  cs_static_residual(m, d, 0.0, q, res);
  for (int j = 0; j < CS_ND; j++) {
    if (!(m->drive[j].stiff > 0) && fabs(res[CS_PSI2 + j]) <= 1e-6) { /* nothing to hold */
      d->drive_offset[j] = 0.0;
      continue;
    }
    if (!(m->drive[j].stiff > 0))
      return cs_error_set(err, CS_ERR_EQUILIBRIUM, j == 0 ? "drive2.stiffness" : j == 1 ? "drive3.stiffness"
                                                   : j == 2 ? "drive4.stiffness" : "drive5.stiffness",
                          "drive %d has no stiffness, so it cannot hold its joint against the static load of %.4g %s "
                          "that sim.initial = equilibrium asks it to carry: give it a stiffness, or start unloaded",
                          j + 2, -res[CS_PSI2 + j], j == 3 ? "N" : "N m");
    d->drive_offset[j] = -res[CS_PSI2 + j] / m->drive[j].stiff;
  }
  return CS_OK;
}
