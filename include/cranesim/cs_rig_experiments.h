/* cs_rig_experiments.h - the five classic experiments of the LuGre element
 * on the single-mass rig (cs_rig.h), run one after the other and written to
 * a folder: what `cranesim friction` does. */
#ifndef CS_RIG_EXPERIMENTS_H
#define CS_RIG_EXPERIMENTS_H

#include "cs_rig.h"

enum { CS_RIG_LAG_N = 3, CS_RIG_BREAK_N = 9 };

/* the experiments' settings, named once for cs_rig_experiments and for the
 * summary that tells a user what they did */
#define CS_RIG_STEADY_N 40      /* steady state: speeds of each sign, 10 a decade from 1e-2 to 1e2 v_s */
#define CS_RIG_PRE_RATIO 0.95   /* presliding: the force's amplitude, in F_s */
#define CS_RIG_PRE_TQ 2.0       /* s, presliding: each quarter ramp */
#define CS_RIG_LAG_V0 1e-3      /* m/s, frictional lag: v = v0 (cos w t + CS_RIG_LAG_OFFSET) */
#define CS_RIG_LAG_PERIODS 3    /* frictional lag: periods run, the last one measured */
#define CS_RIG_STICKSLIP_S 30.0 /* s, stick-slip: the spring pulled this long */
#define CS_RIG_CHIRP_S 20.0     /* s, the chirp record's length */
#define CS_RIG_CHIRP_F0 0.2     /* Hz, the chirp's first frequency */
#define CS_RIG_CHIRP_F1 5.0     /* Hz, its last */
#define CS_RIG_CHIRP_A0 2.0     /* v_s, the chirp's first amplitude */
#define CS_RIG_CHIRP_A1 100.0   /* v_s, its last */

/* what the experiments found, for the summary a user reads */
typedef struct {
  double steady_worst;           /* N, largest |F - Stribeck curve| over 2 CS_RIG_STEADY_N speeds */
  double pre_xmax, pre_fpeak;    /* m, N: presliding |x| and |F| at most */
  double pre_closure;            /* m, |x| difference of the two passes through +a */
  double lag_omega[CS_RIG_LAG_N];/* rad/s */
  double lag_width[CS_RIG_LAG_N];/* N, width of the lag loop */
  int slips;                     /* stick-slip: slip events in CS_RIG_STICKSLIP_S */
  double stick;                  /* -, fraction of the time stuck */
  double break_rate[CS_RIG_BREAK_N];  /* N/s */
  double break_force[CS_RIG_BREAK_N]; /* N */
} csRigReport;

/* run the experiments of the rig r and write dir/steady.csv,
 * presliding.csv, lag.csv, stickslip.csv, breakaway.csv and chirp.csv (the
 * velocity a sin(...) from CS_RIG_CHIRP_F0 to _F1 in CS_RIG_CHIRP_S, a from
 * CS_RIG_CHIRP_A0 to _A1 v_s: a record to fit);
 * samples every millisecond, or every step when rig.dt is coarser.  When
 * *cancel becomes non-zero it stops after the experiment running
 * (CS_ERR_CANCELLED, the files finished so far kept and named) */
csStatus cs_rig_experiments(const csRig *r, const char *dir, const volatile int *cancel, csRigReport *rep,
                            csError *err);

#endif
