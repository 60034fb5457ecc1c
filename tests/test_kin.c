/* test_kin.c - kinematics, Lagrange terms and Newton-Euler reactions.
 *
 * The paper's formulation is the definition: A_ij = sum_p tr(T_i H T_j^T)
 * and h_i = sum_p sum_m sum_n tr(T_i H T_mn^T) qd_m qd_n (the full double
 * sum), with T_i and T_mn formed here by differentiating the product of the
 * printed local transforms factor by factor.  cs_kin_compute() must give
 * the same numbers. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "cs_dyn.h"
#include "cs_kin.h"
#include "cs_linalg.h"
#include "cs_math.h"

static void mul(const double a[4][4], const double b[4][4], double c[4][4]) {
  double t[4][4];
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) {
      t[i][j] = 0;
      for (int k = 0; k < 4; k++) t[i][j] += a[i][k] * b[k][j];
    }
  memcpy(c, t, sizeof t);
}

static double trace_abt(const double a[4][4], const double H[4][4],
                        const double b[4][4]) {
  double ah[4][4], s = 0;
  mul(a, H, ah);
  for (int i = 0; i < 4; i++)
    for (int j = 0; j < 4; j++) s += ah[i][j] * b[i][j];
  return s;
}

/* local factor f of link chain, differentiated `nd` times w.r.t. the
 * coordinates in ks (all of which belong to factor f) */
static void factor(const csModel *m, int f, const double *q, int nd,
                   const int *ks, double out[4][4]) {
  if (nd == 0) {
    cs_kin_local(m, f, q, out);
  } else if (f == 0) {
    if (nd == 1) cs_kin_local_deriv(m, 0, ks[0], q, out);
    else memset(out, 0, 16 * sizeof(double)); /* T~1 is linear */
  } else if (nd == 1) {
    cs_kin_local_deriv(m, f, 0, q, out);
  } else { /* second derivative of a joint factor: T~ Q Q */
    double T[4][4], Q[4][4] = {{0}};
    cs_kin_local(m, f, q, T);
    if (f == 4) memset(out, 0, 16 * sizeof(double));
    else {
      Q[0][0] = -1; Q[1][1] = -1;
      mul(T, Q, out);
    }
  }
}

static int owner(int i) { return i < 6 ? 0 : i - 5; }

/* d^k T^(p) / dq_a (dq_b): product of factors, derivatives placed in order */
static void deriv(const csModel *m, int p, const double *q, int na,
                  const int *idx, double out[4][4]) {
  double acc[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  for (int f = 0; f <= p; f++) {
    int ks[2], nd = 0;
    for (int a = 0; a < na; a++)
      if (owner(idx[a]) == f) ks[nd++] = idx[a];
    double F[4][4];
    factor(m, f, q, nd, ks, F);
    mul(acc, F, acc);
  }
  for (int a = 0; a < na; a++)
    if (owner(idx[a]) > p) memset(out, 0, 16 * sizeof(double));
  int zero = 0;
  for (int a = 0; a < na; a++) zero |= owner(idx[a]) > p;
  if (zero) memset(out, 0, 16 * sizeof(double));
  else memcpy(out, acc, sizeof acc);
}

static void paper_terms(const csModel *m, const double *q, const double *qd,
                        double A[CS_NC][CS_NC], double h[CS_NC],
                        double g[CS_NC]) {
  memset(A, 0, sizeof(double) * CS_NC * CS_NC);
  memset(h, 0, sizeof(double) * CS_NC);
  memset(g, 0, sizeof(double) * CS_NC);
  for (int p = 0; p < CS_NL; p++) {
    int n = p == 0 ? 6 : 6 + p;
    double Ti[CS_NC][4][4];
    for (int i = 0; i < n; i++) deriv(m, p, q, 1, &i, Ti[i]);
    for (int i = 0; i < n; i++) {
      for (int j = 0; j < n; j++) A[i][j] += trace_abt(Ti[i], m->H[p], Ti[j]);
      for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
          int ab[2] = {a, b};
          double Tab[4][4];
          deriv(m, p, q, 2, ab, Tab);
          h[i] += trace_abt(Ti[i], m->H[p], Tab) * qd[a] * qd[b];
        }
      /* m g [j3^T 0] T_i r_C */
      const csLink *L = &m->link[p];
      double rc[4] = {L->c[0], L->c[1], L->c[2], 1};
      double z = 0;
      for (int c = 0; c < 4; c++) z += Ti[i][2][c] * rc[c];
      g[i] += L->mass * m->gravity * z;
    }
  }
}

static double urand(double a, double b) { return a + (b - a) * rand() / (double)RAND_MAX; }

static void random_state(double *q, double *qd) {
  for (int i = 0; i < 3; i++) q[i] = urand(-0.05, 0.05);
  for (int i = 3; i < 6; i++) q[i] = urand(-0.03, 0.03);
  q[CS_PSI2] = urand(-3, 3);
  q[CS_PSI3] = urand(-1.4, 0);
  q[CS_PSI4] = urand(-1.5, 0.5);
  q[CS_Z5] = urand(0.5, 2.8);
  q[CS_XL] = 6; q[CS_YL] = 0.1; q[CS_ZL] = 3;
  for (int i = 0; i < 6; i++) qd[i] = urand(-0.2, 0.2);
  for (int i = 6; i < CS_NQ; i++) qd[i] = urand(-1, 1);
}

static double max_abs(const double *a, int n) {
  double s = 0;
  for (int i = 0; i < n; i++) s = fmax(s, fabs(a[i]));
  return s;
}

int main(void) {
  static csModel m;
  cs_model_default(&m);
  CHECK(cs_model_finalize(&m, NULL) == CS_OK, "finalize");
  csData *d = cs_data_create(&m);
  srand(12345);

  /* the initial pose of MODEL.md: tip at about (6.58, 0, 6.00) */
  {
    double q[CS_NQ] = {0}, qd[CS_NQ] = {0};
    q[CS_PSI3] = -60 * CS_PI / 180; q[CS_PSI4] = -30 * CS_PI / 180; q[CS_Z5] = 1.5;
    cs_kin_compute(&m, d, q, qd);
    CHECK(fabs(d->tip[0] - 6.5832) < 1e-3 && fabs(d->tip[1]) < 1e-12 &&
          fabs(d->tip[2] - 6.0009) < 1e-3,
          "tip at (%g %g %g), expected (6.583, 0, 6.001)", d->tip[0], d->tip[1], d->tip[2]);
  }

  /* fast terms equal the paper's sums at random states */
  double worstA = 0, worsth = 0, worstg = 0;
  for (int trial = 0; trial < 20; trial++) {
    double q[CS_NQ], qd[CS_NQ], A[CS_NC][CS_NC], h[CS_NC], g[CS_NC];
    random_state(q, qd);
    paper_terms(&m, q, qd, A, h, g);
    cs_kin_compute(&m, d, q, qd);
    double sA = max_abs(&A[0][0], CS_NC * CS_NC), sh = max_abs(h, CS_NC),
           sg = max_abs(g, CS_NC);
    for (int i = 0; i < CS_NC; i++) {
      for (int j = 0; j < CS_NC; j++)
        worstA = fmax(worstA, fabs(A[i][j] - d->A[i][j]) / sA);
      worsth = fmax(worsth, fabs(h[i] - d->h[i]) / sh);
      worstg = fmax(worstg, fabs(g[i] - d->grav[i]) / sg);
    }
  }
  NOTE("fast vs printed sums: A %.2e, h %.2e, grav %.2e (relative)", worstA, worsth, worstg);
  CHECK(worstA < 1e-12, "A differs from the paper's sum by %g", worstA);
  CHECK(worsth < 1e-12, "h differs from the paper's full double sum by %g", worsth);
  CHECK(worstg < 1e-12, "grav differs from the paper's term by %g", worstg);

  /* the printed inner sum from n = m drops half the off-diagonal terms:
   * check that this test would see that error */
  {
    double q[CS_NQ], qd[CS_NQ];
    random_state(q, qd);
    double hp[CS_NC] = {0};
    for (int p = 0; p < CS_NL; p++) {
      int n = p == 0 ? 6 : 6 + p;
      for (int i = 0; i < n; i++) {
        double Ti[4][4];
        deriv(&m, p, q, 1, &i, Ti);
        for (int a = 0; a < n; a++)
          for (int b = a; b < n; b++) {
            int ab[2] = {a, b};
            double Tab[4][4];
            deriv(&m, p, q, 2, ab, Tab);
            hp[i] += trace_abt(Ti, m.H[p], Tab) * qd[a] * qd[b];
          }
      }
    }
    cs_kin_compute(&m, d, q, qd);
    double diff = 0;
    for (int i = 0; i < CS_NC; i++) diff = fmax(diff, fabs(hp[i] - d->h[i]));
    CHECK(diff > 1e-3 * max_abs(d->h, CS_NC),
          "the printed half sum is not distinguishable (%g)", diff);
  }

  /* h agrees with the Lagrangian by finite differences of A:
   * h_i = sum_jk dA_ij/dq_k qd_j qd_k - 1/2 qd^T dA/dq_i qd */
  {
    double worst = 0;
    for (int trial = 0; trial < 5; trial++) {
      double q[CS_NQ], qd[CS_NQ], dA[CS_NC][CS_NC][CS_NC];
      random_state(q, qd);
      double eps = 1e-6;
      for (int k = 0; k < CS_NC; k++) {
        double qp[CS_NQ], qm[CS_NQ], Ap[CS_NC][CS_NC];
        memcpy(qp, q, sizeof qp); memcpy(qm, q, sizeof qm);
        qp[k] += eps; qm[k] -= eps;
        cs_kin_compute(&m, d, qp, qd);
        memcpy(Ap, d->A, sizeof Ap);
        cs_kin_compute(&m, d, qm, qd);
        for (int i = 0; i < CS_NC; i++)
          for (int j = 0; j < CS_NC; j++) dA[k][i][j] = (Ap[i][j] - d->A[i][j]) / (2 * eps);
      }
      cs_kin_compute(&m, d, q, qd);
      double hmax = max_abs(d->h, CS_NC);
      for (int i = 0; i < CS_NC; i++) {
        double hl = 0;
        for (int j = 0; j < CS_NC; j++)
          for (int k = 0; k < CS_NC; k++)
            hl += (dA[k][i][j] - 0.5 * dA[i][j][k]) * qd[j] * qd[k];
        worst = fmax(worst, fabs(hl - d->h[i]) / hmax);
      }
    }
    NOTE("h vs finite-difference Lagrangian: %.2e (relative)", worst);
    CHECK(worst < 1e-6, "velocity term disagrees with the Lagrangian: %g", worst);
  }

  /* grav and dP/dq agree with finite differences of the potential and of P */
  {
    double q[CS_NQ], qd[CS_NQ] = {0}, eps = 1e-6, worst = 0, worstp = 0;
    random_state(q, qd);
    memset(qd, 0, sizeof qd);
    cs_kin_compute(&m, d, q, qd);
    double g0[CS_NC], dp0[CS_NC][3];
    memcpy(g0, d->grav, sizeof g0);
    memcpy(dp0, d->dtip, sizeof dp0);
    for (int k = 0; k < CS_NC; k++) {
      double qp[CS_NQ], qm[CS_NQ], Vp, Pp[3];
      memcpy(qp, q, sizeof qp); memcpy(qm, q, sizeof qm);
      qp[k] += eps; qm[k] -= eps;
      cs_kin_compute(&m, d, qp, qd);
      Vp = d->pot_grav; memcpy(Pp, d->tip, sizeof Pp);
      cs_kin_compute(&m, d, qm, qd);
      worst = fmax(worst, fabs((Vp - d->pot_grav) / (2 * eps) - g0[k]) / max_abs(g0, CS_NC));
      for (int r = 0; r < 3; r++)
        worstp = fmax(worstp, fabs((Pp[r] - d->tip[r]) / (2 * eps) - dp0[k][r]));
    }
    CHECK(worst < 1e-7, "grav vs dV/dq: %g", worst);
    CHECK(worstp < 1e-7, "dP/dq vs finite differences: %g", worstp);
  }

  /* A symmetric and positive definite along a trajectory */
  {
    static csModel mf;
    mf = m;
    mf.friction = 0;
    mf.dt = 1e-3;
    csData *e = cs_data_create(&mf);
    CHECK(cs_initial_state(&mf, e, NULL) == CS_OK, "initial state");
    int spd = 1, sym = 1, n = 0;
    for (double t = 0; t < 6.0; t += mf.dt, n++) {
      double yd[CS_NY];
      if (cs_rhs(&mf, e, t, e->y, yd) != 0) { spd = 0; break; }
      for (int i = 0; i < CS_NC; i++)
        for (int j = 0; j < CS_NC; j++)
          if (e->A[i][j] != e->A[j][i]) sym = 0;
      double L[CS_NC * CS_NC], Ldinv[CS_NC];
      if (cs_chol(CS_NC, &e->A[0][0], L, Ldinv) != 0) spd = 0;
      for (int i = 0; i < CS_NY; i++) e->y[i] += mf.dt * yd[i]; /* Euler is enough here */
    }
    CHECK(sym, "A is not symmetric along the trajectory");
    CHECK(spd, "A is not positive definite along the trajectory");
    NOTE("A symmetric and positive definite at %d states of the slew", n);
    cs_data_free(e);
  }

  /* Newton-Euler, static, chassis at rest: the slew bearing carries the
   * weight above it plus the rope; each joint torque equals the Lagrange
   * gravity-and-rope row */
  {
    double q[CS_NQ] = {0}, qd[CS_NQ] = {0}, qdd[CS_NQ] = {0};
    q[CS_PSI2] = 0.7; q[CS_PSI3] = -1.0; q[CS_PSI4] = -0.4; q[CS_Z5] = 2.0;
    cs_kin_compute(&m, d, q, qd);
    double T = 8000, rope[3] = {0, 0, -T}; /* rope hanging vertically, pulls down */
    double fO[CS_ND][3], nO[CS_ND][3];
    cs_rnea(&m, d, q, qd, qdd, rope, fO, nO);
    double above = (m.link[1].mass + m.link[2].mass + m.link[3].mass + m.link[4].mass) * m.gravity + T;
    CHECK(fabs(fO[0][2] - above) < 1e-9 * above, "slew axial force %g, expected %g", fO[0][2], above);
    CHECK(fabs(fO[0][0]) < 1e-9 && fabs(fO[0][1]) < 1e-9 && fabs(nO[0][2]) < 1e-9,
          "slew bearing: radial force and axial torque must vanish in a static vertical load case");
    /* boom torque by hand: weights of boom, jib, telescope and the rope
     * about the horizontal boom axis through the frame-3 origin */
    double o3[3] = {d->T[2][0][3], d->T[2][1][3], d->T[2][2][3]};
    double ax[3] = {d->T[2][0][2], d->T[2][1][2], d->T[2][2][2]};
    double mom = 0;
    for (int p = 2; p < CS_NL; p++) {
      const csLink *L = &m.link[p];
      double c[3];
      for (int r = 0; r < 3; r++)
        c[r] = d->T[p][r][0] * L->c[0] + d->T[p][r][1] * L->c[1] + d->T[p][r][2] * L->c[2] + d->T[p][r][3] - o3[r];
      /* moment of (0,0,-mg) at c about the axis: ax . (c x F) */
      mom += ax[0] * (c[1] * (-L->mass * m.gravity)) - ax[1] * (c[0] * (-L->mass * m.gravity));
    }
    double cp[3] = {d->tip[0] - o3[0], d->tip[1] - o3[1], d->tip[2] - o3[2]};
    mom += ax[0] * (cp[1] * (-T)) - ax[1] * (cp[0] * (-T));
    CHECK(fabs(nO[1][2] + mom) < 1e-9 * fabs(mom),
          "boom joint torque %g, hand value %g", nO[1][2], -mom);
    /* Lagrange: joint torque = grav_j - Q_rope_j in statics */
    for (int j = 0; j < CS_ND; j++) {
      int i = CS_PSI2 + j;
      double qr = 0;
      for (int r = 0; r < 3; r++) qr += rope[r] * d->dtip[i][r];
      double lag = d->grav[i] - qr, ne = nO[j][2];
      if (j == 3) ne = fO[3][2];
      CHECK(fabs(lag - ne) < 1e-8 * (1 + fabs(lag)), "joint %d: Lagrange %g vs Newton-Euler %g", j + 2, lag, ne);
    }
  }

  /* Newton-Euler, dynamic: joint rows of A qdd + h + grav - Q_rope equal the
   * joint torques; exactly with the chassis held, to ~1e-4 when it moves */
  for (int moving = 0; moving < 2; moving++) {
    double worst = 0;
    for (int trial = 0; trial < 10; trial++) {
      double q[CS_NQ], qd[CS_NQ], qdd[CS_NQ];
      random_state(q, qd);
      for (int i = 0; i < CS_NQ; i++) qdd[i] = urand(-2, 2);
      if (!moving)
        for (int i = 0; i < 6; i++) q[i] = qd[i] = qdd[i] = 0;
      else
        for (int i = 0; i < 6; i++) { q[i] *= 0.1; qd[i] *= 0.1; qdd[i] *= 0.1; }
      cs_kin_compute(&m, d, q, qd);
      double rope[3] = {300, -200, -9000}, fO[CS_ND][3], nO[CS_ND][3];
      cs_rnea(&m, d, q, qd, qdd, rope, fO, nO);
      for (int j = 0; j < CS_ND; j++) {
        int i = CS_PSI2 + j;
        double lag = d->h[i] + d->grav[i];
        for (int k = 0; k < CS_NC; k++) lag += d->A[i][k] * qdd[k];
        for (int r = 0; r < 3; r++) lag -= rope[r] * d->dtip[i][r];
        double ne = j == 3 ? fO[3][2] : nO[j][2];
        double scale = j == 3 ? 1e4 : 1e5; /* typical drive force and torque */
        worst = fmax(worst, fabs(lag - ne) / scale);
      }
    }
    NOTE("Newton-Euler vs Lagrange joint torques, chassis %s: %.2e relative",
         moving ? "moving" : "held", worst);
    if (moving) CHECK(worst < 1e-3, "moving chassis: %g", worst);
    else CHECK(worst < 1e-10, "held chassis: %g", worst);
  }

  /* the acceleration part of Newton-Euler: reactions(qdd + dq) -
   * reactions(qdd) = cs_rnea_accel(dq) (cs_rnea is affine in qdd; the
   * friction loop relies on it) */
  {
    double worst = 0, scale = 0;
    for (int trial = 0; trial < 10; trial++) {
      double q[CS_NQ], qd[CS_NQ], qdd[CS_NQ], dq[CS_ND][CS_NC], q2[CS_NQ];
      random_state(q, qd);
      for (int i = 0; i < 6; i++) { q[i] *= 0.1; qd[i] *= 0.1; }
      for (int i = 0; i < CS_NQ; i++) qdd[i] = urand(-2, 2);
      for (int k = 0; k < CS_ND; k++)
        for (int i = 0; i < CS_NC; i++) dq[k][i] = urand(-2, 2);
      cs_kin_compute(&m, d, q, qd);
      double rope[3] = {300, -200, -9000}, f1[CS_ND][3], n1[CS_ND][3], f2[CS_ND][3],
             n2[CS_ND][3], fl[CS_ND][CS_ND][3], nl[CS_ND][CS_ND][3];
      cs_rnea(&m, d, q, qd, qdd, rope, f1, n1);
      cs_rnea_accel(&m, d, dq, fl, nl); /* CS_ND increments at once */
      for (int k = 0; k < CS_ND; k++) {
        memcpy(q2, qdd, sizeof q2);
        for (int i = 0; i < CS_NC; i++) q2[i] += dq[k][i];
        cs_rnea(&m, d, q, qd, q2, rope, f2, n2);
        for (int j = 0; j < CS_ND; j++)
          for (int r = 0; r < 3; r++) {
            worst = fmax(worst, fabs(f2[j][r] - f1[j][r] - fl[k][j][r]));
            worst = fmax(worst, fabs(n2[j][r] - n1[j][r] - nl[k][j][r]));
            scale = fmax(scale, fmax(fabs(fl[k][j][r]), fabs(nl[k][j][r])));
          }
      }
    }
    CHECK(scale > 100 && worst < 1e-11 * scale,
          "Newton-Euler is not affine in qdd as cs_rnea_accel says: %g of %g", worst, scale);
  }

  cs_data_free(d);
  return check_done("test_kin");
}
