/* cs_data.h - everything one simulation changes (the mjData of cranesim; layer: engine).
 *
 * One csData per case and per thread; it is allocated once by
 * cs_data_create() and never reallocated while a simulation steps.  The
 * fields below "right-hand side results" always describe the state of the
 * last cs_rhs() call. */
#ifndef CS_DATA_H
#define CS_DATA_H

#include "cs_model.h"

struct csData {
  /* state */
  double t;                      /* s, time */
  double y[CS_NY];               /* [q (13), qdot (13), z (10, m)] */
  double drive_offset[CS_ND];    /* rad | m, reference offset carrying the
                                    static preload of each drive */

  /* kinematics (cs_kin_compute) */
  double Tloc[CS_NL][4][4];      /* -, m: local transforms T~^(p) */
  double T[CS_NL][4][4];         /* -, m: link frame -> reference frame */
  double Tdot[CS_NL][4][4];      /* 1/s, m/s: time derivative of T */
  double Delta[CS_NC][4][4];     /* dT^(p)/dq_i = Delta_i T^(p); last row 0 */
  double TQ[CS_NL][4][4];        /* -, m: T^(p) Q_p (joint generator applied) */
  double TH[CS_NL][4][4];        /* kg m^2, kg m, kg: T^(p) H^(p) */
  double A[CS_NC][CS_NC];        /* kg m^2 ...: mass matrix of the chain */
  double h[CS_NC];               /* N | N m: velocity (Coriolis, centrifugal) */
  double grav[CS_NC];            /* N | N m: dV/dq of link gravity */
  double pot_grav;               /* J, gravity energy of the links */
  double tip[3];                 /* m, rope point P in the reference frame */
  double tip_vel[3];             /* m/s */
  double dtip[CS_NC][3];         /* m/rad | -, dP/dq_i */

  /* applied forces */
  double Qs[CS_NC];              /* generalised support forces */
  double Qr[CS_NQ];              /* generalised rope forces */
  double support_force[CS_NS][3];/* N, force of each support on the chassis */
  double support_u[CS_NS][3];    /* m, support deflection (T1 - I) r_E */
  double rope_len;               /* m, |P - L| */
  double rope_tension;           /* N, >= 0 */
  double rope_force[3];          /* N, force of the rope on the load */
  double qref[CS_ND];            /* rad | m, q_dr(t) + preload offset */
  double qref_dot[CS_ND];        /* rad/s | m/s */
  double tdr[CS_ND];             /* N m | N, drive torques and force */

  /* friction */
  double fO[CS_ND][3];           /* N, joint force on link p from p-1, frame p */
  double nO[CS_ND][3];           /* N m, joint moment, frame p */
  double face_v[CS_NF];          /* m/s, sliding velocity of each face */
  double face_n[CS_NF];          /* N, normal force of each face */
  double mu[CS_NF];              /* -, LuGre friction coefficient */
  double zdot[CS_NF];            /* m/s, bristle rate */
  double sf[CS_ND];              /* N m | N, friction torques and force */
  double rope_on_tip[3];         /* N, force of the rope on the telescope */
  int fp_iter;                   /* iterations of the last friction loop */
  double fp_change[CS_ND];       /* N m | N, each joint's friction change in
                                    the last iteration of a loop that did
                                    not converge */
  double sf_warm[CS_ND];         /* N m | N, friction values of the last
                                    converged loop, where the next starts */
  int warm_valid;                /* 1 when sf_warm is (0 at a case's start) */

  /* right-hand side results */
  double qacc[CS_NQ];            /* generalised accelerations */

  /* work arrays */
  double L[CS_NC][CS_NC];        /* Cholesky factor of A */
  double Ldinv[CS_NC];           /* 1 / diagonal of L */
  double rhs[CS_NC];             /* right-hand side before friction */
  double AinvE[CS_ND][CS_NC];    /* A^-1 times the unit vector of joint j */
  double acc0[CS_NC];            /* qddot of the chain without friction */
  double react_f0[CS_ND][3];     /* N: joint forces at zero friction */
  double react_n0[CS_ND][3];     /* N m: joint moments at zero friction */
  double react_fg[CS_ND][CS_ND][3]; /* N per N m | N: their change per unit
                                    friction torque (force) of joint j */
  double react_ng[CS_ND][CS_ND][3]; /* N m per N m | N */
  double base_y[CS_NY];          /* q and qdot that the kinematic fields and
                                    the fields above describe (z unused) */
  double base_t;                 /* s, their time */
  int base_valid;                /* 1 when base_y, base_t are valid */
  double stage[7][CS_NY];        /* Runge-Kutta stage derivatives (RK4 uses
                                    4, Dormand-Prince 7); stage[0] = f(t, y) */
  double ytmp[CS_NY];            /* Runge-Kutta stage state */
  double ynew[CS_NY];            /* the state a step reached (Dormand-Prince's
                                    trial result, CVODE's step) while d->y
                                    holds an interpolated sample */
  double dense[5][CS_NY];        /* Dormand-Prince: continuous extension of
                                    the last accepted step */
  double dense_t0, dense_h;      /* s, start and length of that step */
};

/* allocate data for model m, zeroed; NULL when out of memory */
csData *cs_data_create(const csModel *m);
void cs_data_free(csData *d);

#endif
