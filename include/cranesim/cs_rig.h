/* cs_rig.h - the LuGre element alone on the single-mass rig of Canudas de
 * Wit, Olsson, Astrom and Lischinsky (1995), with RK4 at rig.dt:
 *   force drive:    m xdd = u(t) - F
 *   spring pull:    m xdd = k (v_p t - x) - F
 *   velocity drive: xd = v(t) imposed
 * F = sigma0 z + sigma1 zdot + sigma2 v, zdot = v - sigma0 |v| z / g(v),
 * g(v) = F_c + (F_s - F_c) exp(-(v/v_s)^2) (the rig's csLuGre, in N). */
#ifndef CS_RIG_H
#define CS_RIG_H

#include "cs_model.h"

/* one sample of a rig run: t, applied force (or spring force), x, v, F, z */
typedef struct {
  double t, u, x, v, F, z;
} csRigSample;

/* called every `every` steps; return non-zero to stop: CS_RIG_STOP_CANCEL
 * (the stop flag was set: CS_ERR_CANCELLED), anything else CS_ERR_IO */
typedef int (*csRigSampleFn)(void *user, const csRigSample *s);
enum { CS_RIG_STOP_CANCEL = 2 };

/* presliding: a triangular force 0 -> +a -> -a -> +a -> -a -> 0 with
 * a = ratio F_s, each quarter ramp lasting tq seconds.  *xmax: largest |x|;
 * *closure: |x| difference between the two passes through +a;
 * *fpeak: largest |F| */
csStatus cs_rig_presliding(const csRig *r, double ratio, double tq,
                           csRigSampleFn fn, void *user, int every,
                           double *xmax, double *closure, double *fpeak,
                           csError *err);

/* frictional lag: v = v0 (cos(w t) + CS_RIG_LAG_OFFSET) for `periods` periods; the loop of
 * the last period: *area = |closed integral of F dv| (N m/s), *width = the
 * largest difference of F at equal v between the rising and the falling
 * branch (N); the offset keeps the velocity from reversing */
#define CS_RIG_LAG_OFFSET 1.5
csStatus cs_rig_lag(const csRig *r, double v0, double w, int periods,
                    csRigSampleFn fn, void *user, int every, double *area,
                    double *width, csError *err);

/* stick-slip: the spring pulled at rig.pull_speed for `duration` seconds;
 * *stick_fraction: fraction of the time after the first slip with
 * |v| < 1e-3 v_p, *slips: number of slip events (v rising through v_p) */
csStatus cs_rig_stickslip(const csRig *r, double duration, csRigSampleFn fn,
                          void *user, int every, double *stick_fraction,
                          int *slips, csError *err);

/* a chirp: the velocity v = a(t) sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T)))
 * imposed for T = duration seconds, the frequency swept from f0 to f1 and
 * the amplitude a(t) from a0 to a1 (slow sliding first, fast at the end) */
csStatus cs_rig_chirp(const csRig *r, double duration, double a0, double a1, double f0, double f1,
                      csRigSampleFn fn, void *user, int every, csError *err);

/* break-away: force u = rate t from rest; the break-away force is the peak
 * of the friction force F before the mass slides (v > 10 v_s) */
csStatus cs_rig_breakaway(const csRig *r, double rate, double *f_break, const volatile int *cancel,
                          csError *err);

/* steady state: the friction force after holding v constant until z
 * settles, to compare with the Stribeck curve g(v) sgn v + sigma2 v.
 * (Both stop with CS_ERR_CANCELLED soon after *cancel becomes non-zero;
 * cancel may be NULL.) */
csStatus cs_rig_steady(const csRig *r, double v, double *F, const volatile int *cancel, csError *err);

/* ---- the rig driven as a measured record (fits) ---------------------------------
 * Four experiments: the velocity or the displacement imposed as measured
 * (a C1 Hermite cubic through the samples' velocities; a displacement's
 * velocity by central differences), the mass pulled through the spring
 * rig.spring whose far end moves at rig.pull_speed from t = 0 (the classic
 * stick-slip test), or the mass driven by a measured force (the same
 * cubic).  The mass starts at rest with z = 0 (at t = 0 for the spring,
 * else at the first sample).  Integrated with rig.integrator: CVODE (BDF, error-controlled to
 * rig.rtol) or RK4 at rig.dt. */

typedef enum { CS_RIG_IMPOSED_V, CS_RIG_IMPOSED_X, CS_RIG_PULLED, CS_RIG_FORCED } csRigExperiment;

/* what a run gives at each sample: friction force, position, velocity and
 * the applied force (the spring's, or the measured one) */
enum { CS_RIG_F, CS_RIG_X, CS_RIG_V, CS_RIG_U, CS_RIG_NOUT };

typedef struct {
  int experiment;            /* csRigExperiment */
  int n;                     /* samples, >= 1 */
  const double *t;           /* s, increasing */
  const double *in;          /* v (m/s), x (m) or u (N) at the samples; NULL
                                for the spring pull */
  int nout;                  /* > 0: the outputs at tout[0 .. nout-1]
                                (increasing, within the run: from its start
                                to t[n-1]); 0: at the samples */
  const double *tout;        /* s */
  int inertia;               /* imposed motion: F is the friction plus
                                rig.mass x the imposed acceleration (the
                                rate of the cubic through the velocities):
                                the force measured behind a mass */
  int from_state;            /* 1: the run starts at t[0] in the state
                                y0 = (x, v, z), not at rest (a segment of a
                                record, re-initialised from its measurements) */
  double y0[3];
} csRigDrive;

/* the integrator memory of rig runs, reused from run to run */
typedef struct csRigSim csRigSim;
csRigSim *cs_rig_sim_create(void);
void cs_rig_sim_free(csRigSim *s);
/* a flag read at every sample of a run: non-zero stops it, CS_ERR_CANCELLED */
void cs_rig_sim_set_cancel(csRigSim *s, const volatile int *flag);

/* run the rig r as d says; out[k][CS_RIG_F ..] at sample (or output
 * time) k; the run goes on to the last sample whatever the outputs.  A state that
 * diverges (non-finite, or z beyond twice F_s / sigma0) is CS_ERR_DIVERGED
 * naming rig.dt or rig.rtol; CVODE giving up is CS_ERR_TOLERANCE */
csStatus cs_rig_run(csRigSim *s, const csRig *r, const csRigDrive *d, double (*out)[CS_RIG_NOUT],
                    csError *err);

#endif
