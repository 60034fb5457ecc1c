/* cs_model.h - the crane model (what a run never changes) and the per-run data.
 *
 * csModel holds every parameter of the crane, its drives, friction and the
 * simulation settings, plus quantities derived from them by cs_model_finalize().
 * It is filled through the parameter registry (cs_params.h) and then shared
 * read-only by every thread.  csData holds everything a simulation changes:
 * the state, the time, the work arrays of the right-hand side.  Engine calls
 * look like cs_xxx(const csModel *m, csData *d, ...).
 *
 * Generalised coordinates q (13), as in the paper:
 *   0..5  x1 y1 z1 psi1 theta1 phi1  chassis, small displacements [m, rad]
 *   6..8  psi2 psi3 psi4              column slew, boom, jib      [rad]
 *   9     z5                          telescope extension         [m]
 *   10..12 xl yl zl                   load, reference frame       [m]
 * Integration state y = [q (13), qdot (13), z (10 LuGre bristle states)]. */
#ifndef CS_MODEL_H
#define CS_MODEL_H

#include "cs_status.h"

enum {
  CS_NQ = 13,               /* generalised coordinates */
  CS_NC = 10,               /* coordinates of the chain (chassis + joints) */
  CS_NL = 5,                /* links: chassis, column, boom, jib, telescope */
  CS_NS = 6,                /* supports: 4 wheels, 2 outriggers */
  CS_ND = 4,                /* drives in joints 2..5 */
  CS_NF = 10,               /* friction faces (LuGre states) */
  CS_NY = 2 * CS_NQ + CS_NF /* integration state */
};

/* coordinate indices */
enum { CS_X1, CS_Y1, CS_Z1, CS_PSI1, CS_THETA1, CS_PHI1,
       CS_PSI2, CS_PSI3, CS_PSI4, CS_Z5, CS_XL, CS_YL, CS_ZL };

/* friction faces: A, B, C of joints 2..4 and the pads of joint 5 */
enum { CS_F2A, CS_F2B, CS_F2C, CS_F3A, CS_F3B, CS_F3C,
       CS_F4A, CS_F4B, CS_F4C, CS_F5 };

/* enumerated settings */
typedef enum { CS_INTEG_RK4 = 0, CS_INTEG_DOPRI5 = 1, CS_INTEG_CVODE = 2, CS_INTEG_COUNT } csIntegrator;
typedef enum { CS_INIT_EQUILIBRIUM = 0, CS_INIT_UNLOADED = 1 } csInitial;
typedef enum { CS_THRUST_UNIFORM = 0, CS_THRUST_PRINTED = 1 } csThrustFace;
typedef enum { CS_SIGMA1_CONSTANT = 0, CS_SIGMA1_EXPONENTIAL = 1 } csSigma1Law;
typedef enum { CS_RIG_CVODE = 0, CS_RIG_RK4 = 1, CS_RIG_RK8PD = 2 } csRigIntegrator;

/* one rigid link of the chain */
typedef struct {
  double mass;               /* kg */
  double c[3];               /* m, centre of mass in the link's frame */
  double inertia[3];         /* kg m^2, principal inertias about the centre,
                                along the link frame's axes */
} csLink;

/* one flexible support (wheel or outrigger) of the chassis */
typedef struct {
  double r[3];               /* m, point E in the chassis frame */
  double stiff[3];           /* N/m, stiffness along x, y, z */
  double damp[3];            /* N s/m, damping along x, y, z */
} csSupport;

/* LuGre parameters of one friction face (dimensionless friction coefficient) */
typedef struct {
  double sigma0;             /* 1/m, bristle stiffness */
  double sigma1;             /* s/m, bristle damping */
  double sigma2;             /* s/m, viscous coefficient */
  double mu_s;               /* -, static (break-away) coefficient */
  double mu_k;               /* -, kinetic (Coulomb) coefficient */
  double v_s;                /* m/s, Stribeck velocity */
} csLuGre;

/* driving functions: q_dr(t) = q0 + the sum of up to CS_MAX_MOVES moves
 * (a sequence when they do not overlap), or a table of (t, q) points */
enum { CS_MAX_MOVES = 4, CS_TABLE_MAX = 1000000 };
typedef enum { CS_MOVE_NONE = 0, CS_MOVE_QUINTIC = 1, CS_MOVE_TRAPEZOID = 2 } csMoveKind;

typedef struct {
  int kind;                  /* csMoveKind */
  double t0;                 /* s, start */
  double duration;           /* s (0: a step at t0) */
  double delta;              /* rad or m, amplitude */
  double ramp;               /* -, trapezoid: fraction of the duration spent
                                accelerating (and again decelerating) */
} csMove;

/* an input shaper on a drive's driving function (Singer and Seering 1990,
 * Singhose): the reference becomes the sum of copies of the moves (or the
 * table) shifted by imp_t[i] and scaled by imp_a[i] (the amplitudes add up
 * to 1) */
enum { CS_SHAPER_MAX = 3 };
typedef enum { CS_SHAPER_NONE = 0, CS_SHAPER_ZV = 1, CS_SHAPER_ZVD = 2, CS_SHAPER_EI = 3 } csShaperKind;
typedef struct {
  int kind;                  /* csShaperKind */
  double frequency;          /* Hz, undamped natural frequency (0: the load's
                                pendulum, cs_pendulum_frequency) */
  double damping;            /* -, damping ratio zeta of the mode */
  double vtol;               /* -, EI: residual vibration allowed at the
                                design frequency */
  /* derived by cs_model_finalize(): */
  int nimp;                  /* impulses (0: no shaper) */
  double imp_t[CS_SHAPER_MAX]; /* s, impulse times */
  double imp_a[CS_SHAPER_MAX]; /* -, impulse amplitudes */
} csShaper;

/* a spline move: the rate is a sum of n uniform cubic B-splines with
 * weights c[k] >= 0 spread over [t0, t0 + duration] (knot spacing
 * duration / (n + 3), each basis function inside the interval, so the move
 * starts and ends at rest with zero acceleration), scaled so that the move
 * travels delta: rest to rest and monotone, its shape the weights' */
enum { CS_SPLINE_MAX = 32 };
typedef struct {
  int n;                     /* weights used (0: no spline move) */
  double t0;                 /* s, start */
  double duration;           /* s */
  double delta;              /* rad or m, amplitude */
  double c[CS_SPLINE_MAX];   /* -, weights (only their ratios matter) */
} csSpline;

typedef struct {
  double q0;                 /* rad or m, reference before the moves */
  csMove move[CS_MAX_MOVES];
  csSpline spline;           /* added to the moves (shaped with them) */
  csShaper shaper;           /* applied to the moves or the table */
  int ntable;                /* > 0: q_dr from the table, q0 and moves unused */
  const double *table;       /* ntable x 3, row-major: t (s, increasing), q
                                (rad or m), slope (rad/s or m/s, monotone
                                cubic); read-only, shared by the model's
                                copies (see csModel.table_own) */
} csProfile;

/* one spring-damper drive with its driving function */
typedef struct {
  double stiff;              /* N m/rad (revolute) or N/m (prismatic) */
  double damp;               /* N m s/rad or N s/m */
  csProfile ref;             /* the driving function q_dr(t) */
} csDrive;

/* the single-mass friction rig of Canudas de Wit et al. (1995) */
typedef struct {
  double mass;               /* kg */
  csLuGre lugre;             /* friction law, here in N (normal force 1) */
  double spring;             /* N/m, pulling spring of the stick-slip test */
  double pull_speed;         /* m/s, speed of the spring's far end */
  double dt;                 /* s, RK4 step of the rig (and of its samples) */
  int integrator;            /* csRigIntegrator of the fits' rig records */
  double rtol;               /* -, CVODE: relative tolerance */
  double atol;               /* m | m/s, CVODE: absolute tolerance of x and v
                                (z: rtol F_s / sigma0) */
} csRig;

typedef struct {
  /* the chain: links 1..5 as indices 0..4 */
  csLink link[CS_NL];
  double l2;                 /* m, column length l^(2) */
  double alpha2;             /* rad, column angle alpha^(2) */
  double l3;                 /* m, boom length l^(3) */
  double l4;                 /* m, jib length l^(4) (prismatic guide) */
  double rp[3];              /* m, rope point P in the telescope's frame */

  /* load and rope */
  double load_mass;          /* kg */
  double rope_l0;            /* m, unstretched rope length */
  double rope_stiff;         /* N/m */
  double rope_damp;          /* N s/m */

  /* supports and drives */
  csSupport support[CS_NS];
  int unilateral;            /* 0: linear supports as the paper; 1: lift off */
  csDrive drive[CS_ND];      /* joints 2, 3, 4, 5 */

  /* joint geometry for friction */
  double ja[3];              /* m, bearing spacing a of joints 2, 3, 4 */
  double jdA[3];             /* m, diameter of bearing A, joints 2, 3, 4 */
  double jdB[3];             /* m, diameter of bearing B and inner thrust face */
  double jdC[3];             /* m, outer diameter of thrust face C */
  double pad_x;              /* m, pad offset x_z of joint 5 */
  double pad_y;              /* m, pad offset y_z of joint 5 */

  /* friction */
  int friction;              /* 0 off, 1 on */
  csLuGre face[CS_NF];       /* LuGre parameters of each face */
  int thrust_face;           /* csThrustFace: factor 1/3 or the printed 1/2 */
  int sigma1_law;            /* csSigma1Law */
  double v_d;                /* m/s, velocity scale of sigma1(v) */
  double fp_tol;             /* -, relative tolerance of the friction loop */
  int fp_maxit;              /* -, iterations allowed in the friction loop */

  /* simulation */
  double gravity;            /* m/s^2 */
  double duration;           /* s */
  double dt;                 /* s, integrator step */
  double output_dt;          /* s, sampling of the time series */
  int integrator;            /* csIntegrator */
  double rtol;               /* -, adaptive integrators: relative tolerance */
  double atol;               /* m | rad (and per s for rates): absolute tolerance */
  double hmax;               /* s, adaptive integrators: largest step */
  int max_steps;             /* -, adaptive integrators: steps allowed per run */
  int max_order;             /* -, cvode: highest BDF order, 1..5 */
  double nls_coef;           /* -, cvode: Newton stops at this fraction of the
                                error tolerance (CVODE's nlscoef) */
  int initial;               /* csInitial */

  /* metrics settings */
  double residual_window;    /* s, residual sway window after the drives stop */
  double settle_threshold;   /* rad, sway below which the load has settled */
  double sway_limit;         /* rad, sway beyond which a case is beyond the model */
  int use_target;            /* 1: report the distance to target[] at the end */
  double target[3];          /* m, target load position */

  csRig rig;                 /* the LuGre single-mass rig */

  /* the drive tables this model loaded: it frees them (cs_model_release);
   * NULL for a drive whose table it shares with the model it was copied
   * from (cs_model_copy), or that has none */
  double *table_own[CS_ND];

  /* derived by cs_model_finalize(): never set these directly */
  double H[CS_NL][4][4];     /* kg m^2 | kg m | kg, pseudo-inertia matrices */
  double face_r[CS_NF];      /* m, radius turning joint rate into face speed
                                (1 for the prismatic pads) */
  double thrust_k[3];        /* m, t_C = mu_C |f_z| thrust_k (joints 2..4) */
  double total_mass;         /* kg, links and load */
} csModel;

/* names: coordinate i ("x1" .. "zl") and friction face f ("j2A" .. "j5") */
const char *cs_coord_name(int i);
const char *cs_face_name(int f);
/* the drive (0 = joint 2 .. 3 = joint 5) whose joint friction face f sits in */
static inline int cs_face_joint(int f) { return f < CS_F5 ? f / 3 : 3; }

/* fill m with the embedded default crane of MODEL.md and default settings */
void cs_model_default(csModel *m);

/* the natural frequency (Hz) of the load's pendulum, linearised: a point
 * mass on the rope stretched by its static load, L = l_r0 + m g / s_r,
 * f = sqrt(g / L) / (2 pi) (the crane's own motion and the rope's
 * damping left out) */
double cs_pendulum_frequency(const csModel *m);

/* check cross-parameter consistency and compute the derived fields */
csStatus cs_model_finalize(csModel *m, csError *err);

/* dst = src, sharing src's drive tables (dst owns none of them); src must
 * outlive dst.  A copy is a few KB: cheap per case and fine on the stack. */
void cs_model_copy(csModel *dst, const csModel *src);

/* free the tables m owns (its copies must not be used afterwards) */
void cs_model_release(csModel *m);

/* give drive j (0 = joint 2) the table of the n points (t[k], q[k]), t
 * strictly increasing; the model owns the copy it makes */
csStatus cs_model_set_table(csModel *m, int j, const double *t, const double *q,
                            int n, csError *err);

/* per-run mutable data (allocated by cs_data_create, see cs_dyn.h) */
typedef struct csData csData;

#endif
