/* kin.c - homogeneous transformations, the Lagrange terms A, h, grav of the
 * chain and the recursive Newton-Euler joint reactions. */
#include "cs_kin.h"

#include <math.h>
#include <string.h>

/* ---- small 4x4 helpers ------------------------------------------------- */

static void m4_mul(const double a[4][4], const double b[4][4], double c[4][4]) {
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) {
      double s = 0.0;
      for (int k = 0; k < 4; k++) s += a[i][k] * b[k][j];
      c[i][j] = s;
    }
}

/* top three rows of c = a b, for a whose last row is zero */
static void m34_mul(const double a[4][4], const double b[4][4],
                    double c[4][4]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 4; j++)
      c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] +
                a[i][3] * b[3][j];
}

/* c = a b for affine a, b (last rows 0 0 0 1) */
static void m4_affine_mul(const double a[4][4], const double b[4][4], double c[4][4]) {
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 4; j++)
      c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    c[i][3] += a[i][3];
  }
  c[3][0] = c[3][1] = c[3][2] = 0.0;
  c[3][3] = 1.0;
}

/* c = a b for affine a and any b */
static void m4_affine_mul_any(const double a[4][4], const double b[4][4], double c[4][4]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 4; j++)
      c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j] +
                a[i][3] * b[3][j];
  for (int j = 0; j < 4; j++) c[3][j] = b[3][j];
}

/* top three rows of c = a b, skipping the zero entries of a (the sparse
 * generators of the chassis, the joint Deltas); row 3 of c is set to 0 */
static void m34_mul_sparse(const double a[4][4], const double b[4][4], double c[4][4]) {
  for (int i = 0; i < 3; i++) {
    double r[4] = {0, 0, 0, 0};
    for (int k = 0; k < 4; k++) {
      double v = a[i][k];
      if (v == 0.0) continue;
      for (int j = 0; j < 4; j++) r[j] += v * b[k][j];
    }
    for (int j = 0; j < 4; j++) c[i][j] = r[j];
  }
  for (int j = 0; j < 4; j++) c[3][j] = 0.0;
}

/* c = a b^T for a symmetric result (a H a^T with H symmetric): the upper
 * triangle mirrored */
static void m4_mul_t_sym(const double a[4][4], const double b[4][4], double c[4][4]) {
  for (int i = 0; i < 4; i++)
    for (int j = i; j < 4; j++)
      c[i][j] = c[j][i] = a[i][0] * b[j][0] + a[i][1] * b[j][1] +
                          a[i][2] * b[j][2] + a[i][3] * b[j][3];
}

/* c = a b^T for b whose last row is zero: column 3 of c is zero */
static void m4_mul_t_z(const double a[4][4], const double b[4][4], double c[4][4]) {
  for (int i = 0; i < 4; i++) {
    for (int j = 0; j < 3; j++)
      c[i][j] = a[i][0] * b[j][0] + a[i][1] * b[j][1] + a[i][2] * b[j][2] +
                a[i][3] * b[j][3];
    c[i][3] = 0.0;
  }
}

static void m4_add(double a[4][4], const double b[4][4], double f) {
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) a[i][j] += f * b[i][j];
}

/* inverse of an affine 4x4 whose 3x3 block need not be orthogonal */
static void m4_affine_inv(const double t[4][4], double inv[4][4]) {
  double a = t[0][0], b = t[0][1], c = t[0][2];
  double d = t[1][0], e = t[1][1], f = t[1][2];
  double g = t[2][0], h = t[2][1], k = t[2][2];
  double co00 = e * k - f * h, co01 = -(d * k - f * g), co02 = d * h - e * g;
  double det = a * co00 + b * co01 + c * co02;
  double r[3][3] = {
      {co00 / det, -(b * k - c * h) / det, (b * f - c * e) / det},
      {co01 / det, (a * k - c * g) / det, -(a * f - c * d) / det},
      {co02 / det, -(a * h - b * g) / det, (a * e - b * d) / det}};
  memset(inv, 0, 16 * sizeof(double));
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) inv[i][j] = r[i][j];
    inv[i][3] = -(r[i][0] * t[0][3] + r[i][1] * t[1][3] + r[i][2] * t[2][3]);
  }
  inv[3][3] = 1.0;
}

/* sum of elementwise products of the top 3 rows: tr(a b^T) when the last
 * rows of a or b are zero */
static double m34_dot(const double a[4][4], const double b[4][4]) {
  double s = 0.0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 4; j++) s += a[i][j] * b[i][j];
  return s;
}

/* joint generators in the joint's own frame: dT~/dq = T~ Q */
static const double Q_REV[4][4] = {{0, -1, 0, 0}, {1, 0, 0, 0}, {0}, {0}};
static const double Q_PRI[4][4] = {{0}, {0}, {0, 0, 0, 1}, {0}};

static const double (*joint_q(int p))[4] { return p == 4 ? Q_PRI : Q_REV; }

/* c = a Q_p: Q moves columns (revolute: c0 = a1, c1 = -a0; prismatic:
 * c3 = a2), so no full product is needed */
static void mul_q(int p, const double a[4][4], double c[4][4]) {
  for (int i = 0; i < 4; i++) {
    if (p == 4) {
      c[i][0] = c[i][1] = c[i][2] = 0.0;
      c[i][3] = a[i][2];
    } else {
      c[i][0] = a[i][1];
      c[i][1] = -a[i][0];
      c[i][2] = c[i][3] = 0.0;
    }
  }
}

/* ---- local transforms as printed in the paper --------------------------- */

void cs_kin_local(const csModel *m, int p, const double *q, double T[4][4]) {
  memset(T, 0, 16 * sizeof(double));
  T[3][3] = 1.0;
  switch (p) {
    case 0: { /* chassis, linearised rotation */
      double x = q[0], y = q[1], z = q[2], ps = q[3], th = q[4], ph = q[5];
      T[0][0] = 1;   T[0][1] = -ps; T[0][2] = th;  T[0][3] = x;
      T[1][0] = ps;  T[1][1] = 1;   T[1][2] = -ph; T[1][3] = y;
      T[2][0] = -th; T[2][1] = ph;  T[2][2] = 1;   T[2][3] = z;
      break;
    }
    case 1: { /* column slew about z */
      double c = cos(q[CS_PSI2]), s = sin(q[CS_PSI2]);
      T[0][0] = c; T[0][1] = -s; T[1][0] = s; T[1][1] = c; T[2][2] = 1;
      break;
    }
    case 2: { /* boom */
      double c = cos(q[CS_PSI3]), s = sin(q[CS_PSI3]);
      T[0][0] = c;  T[0][1] = -s; T[0][3] = -m->l2 * cos(m->alpha2);
      T[1][2] = 1;
      T[2][0] = -s; T[2][1] = -c; T[2][3] = m->l2 * sin(m->alpha2);
      break;
    }
    case 3: { /* jib */
      double c = cos(q[CS_PSI4]), s = sin(q[CS_PSI4]);
      T[0][0] = c; T[0][1] = -s; T[0][3] = m->l3;
      T[1][0] = s; T[1][1] = c; T[2][2] = 1;
      break;
    }
    default: /* telescope, sliding along the jib's y axis */
      T[0][0] = 1; T[1][2] = 1; T[1][3] = q[CS_Z5]; T[2][1] = -1;
      break;
  }
}

/* the chassis: T~1 is linear in its coordinates, so dT~1/dq_k = E_k is
 * constant, with at most one +-1 in each row r: in column CHASSIS_ROW[k][r]
 * (-1: none), of sign CHASSIS_SIGN[k][r].  Rows 0-2 of E_k S for any S are
 * then +- rows of S (exactly) or zero: chassis_rows() */
static const int CHASSIS_ROW[6][3] = {{3, -1, -1}, {-1, 3, -1}, {-1, -1, 3},
                                      {1, 0, -1},  {2, -1, 0},  {-1, 2, 1}};
static const double CHASSIS_SIGN[6][3] = {{1, 0, 0}, {0, 1, 0},  {0, 0, 1},
                                          {-1, 1, 0}, {1, 0, -1}, {0, -1, 1}};

static void chassis_rows(int k, const double src[4][4], double dst[4][4]) {
  for (int r = 0; r < 3; r++) {
    int c = CHASSIS_ROW[k][r];
    if (c < 0) dst[r][0] = dst[r][1] = dst[r][2] = dst[r][3] = 0.0;
    else if (CHASSIS_SIGN[k][r] > 0) memcpy(dst[r], src[c], sizeof dst[r]);
    else
      for (int j = 0; j < 4; j++) dst[r][j] = -src[c][j];
  }
}

void cs_kin_local_deriv(const csModel *m, int p, int k, const double *q,
                        double dT[4][4]) {
  memset(dT, 0, 16 * sizeof(double));
  if (p == 0) {
    for (int r = 0; r < 3; r++)
      if (CHASSIS_ROW[k][r] >= 0) dT[r][CHASSIS_ROW[k][r]] = CHASSIS_SIGN[k][r];
    return;
  }
  double T[4][4];
  cs_kin_local(m, p, q, T);
  m4_mul(T, joint_q(p), dT);
}

/* ---- the Lagrange terms ------------------------------------------------- */

/* A and grav from the Deltas, the suffix sums Phi_o of T H T^T and C_o of
 * T (m c, m), and T1^-1 (inv1) */
static void mass_matrix(const csModel *m, csData *d, const double inv1[4][4],
                        const double (*Phi)[4][4], const double (*C)[4]) {
  /* the chassis' Delta_k Phi_o: its rows are +- rows of T1^-1 Phi_o (the
   * same products in the same order, so the same numbers), formed once per
   * o for all six coordinates; row 3 of T1^-1 is (0 0 0 1) */
  double IP[CS_NL][4][4];
  for (int o = 0; o < CS_NL; o++) {
    m34_mul_sparse(inv1, Phi[o], IP[o]);
    for (int c = 0; c < 4; c++) IP[o][3][c] = 0.0 + Phi[o][3][c];
  }

  /* the chassis' rows of A: Delta_k Phi_o has one or two nonzero rows
   * (+- rows of IP_o), so A_kj sums only their terms; the terms of its
   * zero rows are zeros, whose sum left the same numbers */
  for (int i = 0; i < 6; i++) {
    for (int j = i; j < CS_NC; j++) {
      const double (*P)[4] = IP[cs_kin_owner(j)];
      double s = 0.0;
      for (int r = 0; r < 3; r++) {
        int c = CHASSIS_ROW[i][r];
        if (c < 0) continue;
        double sg = CHASSIS_SIGN[i][r];
        for (int k = 0; k < 4; k++) s += (sg * P[c][k]) * d->Delta[j][r][k];
      }
      d->A[i][j] = d->A[j][i] = s;
    }
  }

  /* the joints' rows; Delta_i Phi_o is formed once per (i, o) */
  for (int i = 6; i < CS_NC; i++) {
    int oi = cs_kin_owner(i);
    double DP[CS_NL][4][4];
    for (int o = oi; o < CS_NL; o++) m34_mul(d->Delta[i], Phi[o], DP[o]);
    for (int j = i; j < CS_NC; j++)
      d->A[i][j] = d->A[j][i] = m34_dot(DP[cs_kin_owner(j)], d->Delta[j]);
  }

  /* grav_i = g e_z^T Delta_i C_o */
  for (int i = 0; i < CS_NC; i++) {
    double gs = 0.0;
    for (int c = 0; c < 4; c++) gs += d->Delta[i][2][c] * C[cs_kin_owner(i)][c];
    d->grav[i] = m->gravity * gs;
  }
}

void cs_kin_position(const csModel *m, csData *d, const double *q) {
  d->base_valid = 0; /* what cs_rhs_cached() reuses is being overwritten */
  double (*Tl)[4][4] = d->Tloc; /* local transforms */
  double (*TQ)[4][4] = d->TQ;   /* T^(p) Q_p */
  double Phi[CS_NL][4][4];      /* suffix sums of T H T^T */
  double C[CS_NL][4];           /* suffix sums of T (m c, m) */

  /* chain of transforms */
  for (int p = 0; p < CS_NL; p++) cs_kin_local(m, p, q, Tl[p]);
  memcpy(d->T[0], Tl[0], sizeof Tl[0]);
  for (int p = 1; p < CS_NL; p++) {
    m4_affine_mul(d->T[p - 1], Tl[p], d->T[p]);
    mul_q(p, d->T[p], TQ[p]);
  }

  /* Delta_i: chassis E_k T1^-1 (a row r of E_k with its +-1 in column c
   * makes row r of Delta_k +- row c of T1^-1), joints T^(J) Q_J T^(J)^-1 */
  double inv1[4][4];
  m4_affine_inv(d->T[0], inv1);
  {
    double inv[4][4];
    for (int k = 0; k < 6; k++) {
      chassis_rows(k, inv1, d->Delta[k]);
      for (int c = 0; c < 4; c++) d->Delta[k][3][c] = 0.0;
    }
    for (int p = 1; p < CS_NL; p++) {
      m4_affine_inv(d->T[p], inv);
      m34_mul(TQ[p], inv, d->Delta[5 + p]);
      for (int c = 0; c < 4; c++) d->Delta[5 + p][3][c] = 0.0;
    }
  }

  /* composite (suffix) sums over the links */
  d->pot_grav = 0.0;
  for (int p = CS_NL - 1; p >= 0; p--) {
    double phi[4][4];
    m4_affine_mul_any(d->T[p], m->H[p], d->TH[p]);
    m4_mul_t_sym(d->TH[p], d->T[p], phi);
    for (int i = 0; i < 4; i++) {
      for (int j = 0; j < 4; j++)
        Phi[p][i][j] = phi[i][j] + (p + 1 < CS_NL ? Phi[p + 1][i][j] : 0.0);
      C[p][i] = d->TH[p][i][3] + (p + 1 < CS_NL ? C[p + 1][i] : 0.0);
    }
    d->pot_grav += m->gravity * d->TH[p][2][3];
  }

  mass_matrix(m, d, (const double (*)[4])inv1, (const double (*)[4][4])Phi, (const double (*)[4])C);

  /* rope point P and its derivatives */
  for (int r = 0; r < 3; r++) {
    const double *rp = m->rp;
    d->tip[r] = d->T[4][r][0] * rp[0] + d->T[4][r][1] * rp[1] +
                d->T[4][r][2] * rp[2] + d->T[4][r][3];
  }
  for (int i = 0; i < CS_NC; i++)
    for (int r = 0; r < 3; r++)
      d->dtip[i][r] = d->Delta[i][r][0] * d->tip[0] +
                      d->Delta[i][r][1] * d->tip[1] +
                      d->Delta[i][r][2] * d->tip[2] + d->Delta[i][r][3];
}

void cs_kin_velocity(const csModel *m, csData *d, const double *q,
                     const double *qd) {
  const double (*Tl)[4][4] = d->Tloc;
  const double (*TQ)[4][4] = d->TQ;
  double W[CS_NL][4][4];    /* d2T/dt2 at qddot = 0 */
  double Psi[CS_NL][4][4];  /* suffix sums of T H W^T */

  /* velocities and velocity-product accelerations along the chain */
  /* the chassis: T~1 is linear in its coordinates, so its rate is the
   * local transform's pattern with the rates in place (zero diagonal) */
  {
    double (*Td)[4] = d->Tdot[0];
    memset(Td, 0, sizeof d->Tdot[0]);
    Td[0][1] = -qd[CS_PSI1]; Td[0][2] = qd[CS_THETA1]; Td[0][3] = qd[CS_X1];
    Td[1][0] = qd[CS_PSI1];  Td[1][2] = -qd[CS_PHI1];  Td[1][3] = qd[CS_Y1];
    Td[2][0] = -qd[CS_THETA1]; Td[2][1] = qd[CS_PHI1]; Td[2][3] = qd[CS_Z1];
  }
  memset(W[0], 0, sizeof W[0]);
  for (int p = 1; p < CS_NL; p++) {
    double v = qd[5 + p], tmp[4][4];
    m34_mul(d->Tdot[p - 1], Tl[p], d->Tdot[p]);  /* before the joint term */
    m34_mul(W[p - 1], Tl[p], W[p]);
    for (int c = 0; c < 4; c++) d->Tdot[p][3][c] = W[p][3][c] = 0.0;
    mul_q(p, d->Tdot[p], tmp);                   /* Tdot^(p-1) T~p Q */
    m4_add(W[p], tmp, 2.0 * v);
    m4_add(d->Tdot[p], TQ[p], v);
    mul_q(p, TQ[p], tmp);                        /* T^(p) Q Q */
    m4_add(W[p], tmp, v * v);
  }

  /* the velocity term h_i = tr(Delta_i Psi_o) */
  for (int p = CS_NL - 1; p >= 0; p--) {
    double psi[4][4];
    m4_mul_t_z(d->TH[p], W[p], psi);
    for (int i = 0; i < 4; i++)
      for (int j = 0; j < 4; j++)
        Psi[p][i][j] = psi[i][j] + (p + 1 < CS_NL ? Psi[p + 1][i][j] : 0.0);
  }
  for (int i = 0; i < CS_NC; i++) {
    int oi = cs_kin_owner(i);
    double hs = 0.0;
    for (int r = 0; r < 3; r++)
      for (int c = 0; c < 4; c++) hs += d->Delta[i][r][c] * Psi[oi][c][r];
    d->h[i] = hs;
  }

  for (int r = 0; r < 3; r++) {
    const double *rp = m->rp;
    d->tip_vel[r] = d->Tdot[4][r][0] * rp[0] + d->Tdot[4][r][1] * rp[1] +
                    d->Tdot[4][r][2] * rp[2] + d->Tdot[4][r][3];
  }
}

void cs_kin_compute(const csModel *m, csData *d, const double *q,
                    const double *qd) {
  cs_kin_position(m, d, q);
  cs_kin_velocity(m, d, q, qd);
}

/* ---- recursive Newton-Euler --------------------------------------------- */

static void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* c = R^T a for the rotation block of a 4x4 */
static void rot_t(const double R[4][4], const double a[3], double c[3]) {
  for (int i = 0; i < 3; i++)
    c[i] = R[0][i] * a[0] + R[1][i] * a[1] + R[2][i] * a[2];
}

/* c = R a */
static void rot(const double R[4][4], const double a[3], double c[3]) {
  for (int i = 0; i < 3; i++)
    c[i] = R[i][0] * a[0] + R[i][1] * a[1] + R[i][2] * a[2];
}

/* inward pass for nv independent inputs at once (their chains interleave):
 * the force and moment at each joint from the inertial forces F, moments N
 * of the links (own frames) and the load f_end, n_end that the telescope
 * carries at its origin */
static void rnea_inward(const csModel *m, const double (*Tl)[4][4], int nv,
                        const double (*F)[CS_NL][3], const double (*N)[CS_NL][3],
                        const double (*f_end)[3], const double (*n_end)[3],
                        double (*fO)[CS_ND][3], double (*nO)[CS_ND][3]) {
  for (int p = CS_NL - 1; p >= 1; p--)
    for (int k = 0; k < nv; k++) {
      double fn[3], nn[3], cf[3];
      if (p == CS_NL - 1) {
        memcpy(fn, f_end[k], sizeof fn);
        memcpy(nn, n_end[k], sizeof nn);
      } else {
        const double pv[3] = {Tl[p + 1][0][3], Tl[p + 1][1][3], Tl[p + 1][2][3]};
        double pf[3];
        rot(Tl[p + 1], fO[k][p], fn); /* the next joint's force, moment */
        rot(Tl[p + 1], nO[k][p], nn);
        cross(pv, fn, pf);
        for (int i = 0; i < 3; i++) nn[i] += pf[i];
      }
      cross(m->link[p].c, F[k][p], cf);
      for (int i = 0; i < 3; i++) {
        fO[k][p - 1][i] = fn[i] + F[k][p][i];
        nO[k][p - 1][i] = nn[i] + N[k][p][i] + cf[i];
      }
    }
}

void cs_rnea(const csModel *m, const csData *d, const double *q,
             const double *qd, const double *qdd, const double rope[3],
             double fO[CS_ND][3], double nO[CS_ND][3]) {
  const double (*Tl)[4][4] = d->Tloc; /* from cs_kin_compute() at q */
  double w[CS_NL][3], al[CS_NL][3], a[CS_NL][3]; /* per link, own frame */
  double F[CS_NL][3], N[CS_NL][3];
  (void)q;

  /* base: the chassis, first order, rotated into its own frame; gravity
   * enters as an upward acceleration of the base */
  {
    double wv[3] = {qd[CS_PHI1], qd[CS_THETA1], qd[CS_PSI1]};
    double av[3] = {qdd[CS_PHI1], qdd[CS_THETA1], qdd[CS_PSI1]};
    double lv[3] = {qdd[CS_X1], qdd[CS_Y1], qdd[CS_Z1] + m->gravity};
    rot_t(Tl[0], wv, w[0]);
    rot_t(Tl[0], av, al[0]);
    rot_t(Tl[0], lv, a[0]);
  }

  /* outward: velocities and accelerations of links 2..5 */
  for (int p = 1; p < CS_NL; p++) {
    const double *pv = (const double[3]){Tl[p][0][3], Tl[p][1][3], Tl[p][2][3]};
    double t1[3], t2[3], t3[3], s[3];
    double v = qd[5 + p], acc = qdd[5 + p];
    cross(al[p - 1], pv, t1);
    cross(w[p - 1], pv, t2);
    cross(w[p - 1], t2, t3);
    for (int i = 0; i < 3; i++) s[i] = t1[i] + t3[i] + a[p - 1][i];
    rot_t(Tl[p], s, a[p]);
    rot_t(Tl[p], w[p - 1], w[p]);
    rot_t(Tl[p], al[p - 1], al[p]);
    if (p < 4) { /* revolute about the local z */
      double zv[3] = {0, 0, v}, c[3];
      cross(w[p], zv, c);
      for (int i = 0; i < 3; i++) al[p][i] += c[i];
      al[p][2] += acc;
      w[p][2] += v;
    } else {     /* prismatic along the local z */
      double zv[3] = {0, 0, v}, c[3];
      cross(w[p], zv, c);
      for (int i = 0; i < 3; i++) a[p][i] += 2.0 * c[i];
      a[p][2] += acc;
    }
    /* inertial force and moment of link p at its centre */
    const csLink *L = &m->link[p];
    double ac[3], u1[3], u2[3], u3[3], Iw[3], Ia[3], wIw[3];
    cross(al[p], L->c, u1);
    cross(w[p], L->c, u2);
    cross(w[p], u2, u3);
    for (int i = 0; i < 3; i++) {
      ac[i] = a[p][i] + u1[i] + u3[i];
      F[p][i] = L->mass * ac[i];
      Iw[i] = L->inertia[i] * w[p][i];
      Ia[i] = L->inertia[i] * al[p][i];
    }
    cross(w[p], Iw, wIw);
    for (int i = 0; i < 3; i++) N[p][i] = Ia[i] + wIw[i];
  }

  /* the rope acts on the telescope at P: the telescope exerts -rope on it;
   * reference -> telescope frame with transposed rotation blocks */
  double f[3], n[3];
  {
    double neg[3] = {-rope[0], -rope[1], -rope[2]}, tmp[3];
    rot_t(Tl[0], neg, tmp);
    for (int p = 1; p < CS_NL; p++) {
      rot_t(Tl[p], tmp, f);
      memcpy(tmp, f, sizeof tmp);
    }
    cross(m->rp, f, n);
  }

  rnea_inward(m, Tl, 1, (const double (*)[CS_NL][3])F, (const double (*)[CS_NL][3])N,
              (const double (*)[3])f, (const double (*)[3])n,
              (double (*)[CS_ND][3])fO, (double (*)[CS_ND][3])nO);
}

/* the part of cs_rnea() that is linear in qdd: no velocities, no gravity,
 * no rope (cs_rnea is affine in qdd, so its reactions at qdd0 + dqdd are
 * those at qdd0 plus these at dqdd); the CS_ND inputs go through the chain
 * together, so that their independent chains of products overlap */
void cs_rnea_accel(const csModel *m, const csData *d, const double (*qdd)[CS_NC],
                   double (*fO)[CS_ND][3], double (*nO)[CS_ND][3]) {
  const double (*Tl)[4][4] = d->Tloc;
  double al[CS_ND][3], a[CS_ND][3], F[CS_ND][CS_NL][3], N[CS_ND][CS_NL][3];
  for (int k = 0; k < CS_ND; k++) {
    double av[3] = {qdd[k][CS_PHI1], qdd[k][CS_THETA1], qdd[k][CS_PSI1]};
    double lv[3] = {qdd[k][CS_X1], qdd[k][CS_Y1], qdd[k][CS_Z1]};
    rot_t(Tl[0], av, al[k]);
    rot_t(Tl[0], lv, a[k]);
  }
  for (int p = 1; p < CS_NL; p++) {
    const double pv[3] = {Tl[p][0][3], Tl[p][1][3], Tl[p][2][3]};
    const csLink *L = &m->link[p];
    for (int k = 0; k < CS_ND; k++) {
      double t1[3], s[3], u1[3];
      cross(al[k], pv, t1);
      for (int i = 0; i < 3; i++) s[i] = t1[i] + a[k][i];
      rot_t(Tl[p], s, a[k]);
      memcpy(s, al[k], sizeof s);
      rot_t(Tl[p], s, al[k]);
      if (p < 4) al[k][2] += qdd[k][5 + p];
      else a[k][2] += qdd[k][5 + p];
      cross(al[k], L->c, u1);
      for (int i = 0; i < 3; i++) {
        F[k][p][i] = L->mass * (a[k][i] + u1[i]);
        N[k][p][i] = L->inertia[i] * al[k][i];
      }
    }
  }
  static const double zero[CS_ND][3];
  rnea_inward(m, Tl, CS_ND, (const double (*)[CS_NL][3])F, (const double (*)[CS_NL][3])N,
              zero, zero, fO, nO);
}
