/* cs_kin.h - kinematics and the Lagrange terms of the chain, and the
 * recursive Newton-Euler joint reactions.
 *
 * The paper defines A_ij = sum_p tr(T_i^(p) H^(p) T_j^(p)T) and the velocity
 * term through second derivatives T_mn^(p).  cs_kin_compute() gives the same
 * numbers without second derivatives: every first derivative is
 * T_i^(p) = Delta_i T^(p) with Delta_i independent of p (Uicker's form), so
 * A_ij = tr(Delta_i Phi_k Delta_j^T) with Phi_k the suffix sum of
 * T H T^T over links k..5; the velocity term uses W = d2T/dt2 at qddot = 0,
 * built recursively.  tests/test_kin.c checks it against the printed sums. */
#ifndef CS_KIN_H
#define CS_KIN_H

#include "cs_data.h"

/* the printed local transform T~^(p) of link p (0-based, 0 = chassis) at q */
void cs_kin_local(const csModel *m, int p, const double *q, double T[4][4]);

/* dT~^(p)/dq for joints p = 1..4 (0-based), or chassis coordinate k (p = 0) */
void cs_kin_local_deriv(const csModel *m, int p, int k, const double *q,
                        double dT[4][4]);

/* link that coordinate i (0..9) belongs to (0-based) */
static inline int cs_kin_owner(int i) { return i < 6 ? 0 : i - 5; }

/* transforms, their derivatives, A, h, grav and the tip P for (q, qd):
 * cs_kin_position() then cs_kin_velocity() */
void cs_kin_compute(const csModel *m, csData *d, const double *q,
                    const double *qd);

/* what depends on q alone: T, Delta, A, grav, the tip P and dP/dq (and
 * it marks d's cached right-hand-side state stale, see cs_rhs_cached) */
void cs_kin_position(const csModel *m, csData *d, const double *q);

/* what depends on qd as well: Tdot, h and the tip velocity; needs
 * cs_kin_position() at the same q first */
void cs_kin_velocity(const csModel *m, csData *d, const double *q,
                     const double *qd);

/* Newton-Euler (Craig) reactions of joints 2..5: fO[j], nO[j] are the force
 * and moment on link j+2 from link j+1 at the origin of frame j+2, in that
 * frame.  Uses the local transforms of cs_kin_compute() at the same q.  rope[3] is the force
 * of the rope on the telescope at P, in the reference frame. */
void cs_rnea(const csModel *m, const csData *d, const double *q,
             const double *qd, const double *qdd, const double rope[3],
             double fO[CS_ND][3], double nO[CS_ND][3]);

/* the part of cs_rnea() linear in qdd (no velocity terms, gravity or rope)
 * for CS_ND vectors qdd[k] of the chain's accelerations at once (fO, nO:
 * CS_ND sets of reactions):
 * cs_rnea() is affine in qdd, so reactions(qdd0 + dq) = reactions(qdd0) +
 * cs_rnea_accel(dq).  The friction loop's gains use it. */
void cs_rnea_accel(const csModel *m, const csData *d, const double (*qdd)[CS_NC],
                   double (*fO)[CS_ND][3], double (*nO)[CS_ND][3]);

#endif
