/* cvode_impl.h - the inside of the CVODE integrator (cvode.c: SUNDIALS
 * glue; cvode_ls.c: the crane's Jacobian, matrix and linear solver), and
 * the SUNDIALS 6 / 7 differences.  Not a public header: the tests include it
 * for the block solver. */
#ifndef CS_CVODE_IMPL_H
#define CS_CVODE_IMPL_H

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>

#include "cs_cvode.h"
#include "sun_impl.h"

/* The crane's Jacobian J = df/dy has a known block form.  qdot is the rate
 * of q, so the rows of q are [0 I 0]; a bristle rate depends on its own
 * state and the joint rates only, so the rows of z are [0 J_zv diag(J_zz)].
 * Only the rows of qddot and these are kept (CVODE's matrix is this
 * structure, not a dense 36 x 36 one). */
typedef struct {
  double Jv[CS_NQ][CS_NY];    /* d qddot_i / d y_j, 1/s^2 | 1/s | 1/(m s^2) */
  double Jzv[CS_NF][CS_NQ];   /* d zdot_f / d qdot_j, m | m/rad */
  double Jzz[CS_NF];          /* d zdot_f / d z_f, 1/s */
} csJacobian;

/* Eliminating q and z from the Newton system (I - gamma J) x = b leaves a
 * 13 x 13 system in the rates (M = I - gamma J in blocks, D = M_zz):
 *   S x_v = b_v - M_vq b_q - M_vz D^-1 b_z,  S = M_vv + gamma M_vq - M_vz D^-1 M_zv
 *   x_z = D^-1 (b_z - M_zv x_v),  x_q = b_q + gamma x_v
 * which costs a 13 x 13 LU instead of a 36 x 36 one.  CVODE's linear
 * solver is this; the two calls are public for the tests. */
typedef struct {
  double gamma;               /* s, the step's gamma */
  double Mvq[CS_NQ][CS_NQ];   /* blocks of M, row-major */
  double Mvz[CS_NQ][CS_NF];
  double Mzv[CS_NF][CS_NQ];
  double Dinv[CS_NF];         /* 1 / diagonal of M_zz */
  double S[CS_NQ * CS_NQ];    /* LU factors of the reduced matrix */
  int piv[CS_NQ];
  int last;                   /* 0 or the 1-based column of a zero pivot */
} csNewtonLU;

/* factor I - gamma J: 0 or the 1-based column of a zero pivot */
int cs_newton_factor(csNewtonLU *f, const csJacobian *J, double gamma);
/* x = (I - gamma J)^-1 b with the factors (b and x of CS_NY entries, distinct) */
void cs_newton_solve(const csNewtonLU *f, const double *b, double *x);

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
  /* joints on LuGre's kink at zero rate (see cvode_ls.c): the Jacobian's
   * column of each such rate on either side, and the side in use */
  int kink[CS_ND];                 /* 1 when joint k's column has two sides */
  double kink_v[CS_ND][2][CS_NQ];  /* d qddot / d rate_k on the side - | + */
  double kink_z[CS_ND][2][CS_NF];  /* d zdot / d rate_k on the side - | + */
  int kink_side[CS_ND];            /* 0 | 1: the side factored now */
  int kink_base[CS_ND];            /* 0 | 1: the side the Jacobian holds */
  double iter_rate[CS_ND];         /* rad/s | m/s, the joint rates of the
                                      last right-hand side CVODE asked for
                                      (its Newton iterate) */
  csJacobian J_fact;               /* the Jacobian factored now */
  int started;        /* CVodeInit done */
  double t_stop;      /* s, end of the run */
  char msg[256];      /* CVODE's last error message */
  csSunMsg sunmsg;    /* where SUNDIALS puts it: msg */
  int rec_rc;         /* its cs_rhs() code */
  long nrec;          /* recoverable right-hand side failures since the last step */
  char rec_msg[600];  /* what the last of them was (cs_rhs_describe) */
};

/* cs_rhs()'s code as CVODE wants it */
int cs_cvode_code(int rc);

/* the Jacobian (a CVLsJacFn) and CVODE's matrix and linear solver for it
 * (cvode_ls.c) */
int cs_cvode_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *user,
                 N_Vector tmp1, N_Vector tmp2, N_Vector tmp3);
SUNMatrix cs_cvode_matrix(SUNContext ctx);
SUNLinearSolver cs_cvode_solver(csCvode *c, SUNContext ctx);

/* the vector kernels CVODE spends its own time in, compiled here
 * (cvode_vec.c), installed on v */
void cs_cvode_vec_ops(N_Vector v);

#endif
