/* sim_impl.h - inside the simulation handle (sim.c): its struct, the row
 * of an integrator, and what the integrators' files (sim_rk4.c,
 * sim_dopri5.c, sim_cvode.c) share.  Adding an integrator: its value in
 * csIntegrator (cs_model.h) and its name in sim.integrator's choices
 * (params.c, in the same order: test_sim checks it), its row in
 * INTEGRATORS (sim.c), and its file with its run. */
#ifndef CS_SIM_IMPL_H
#define CS_SIM_IMPL_H

#include "cs_cvode.h"
#include "cs_sim.h"

typedef struct csIntegratorKind csIntegratorKind;

struct csSim {
  const csModel *m;   /* shared, read-only */
  csData *d;          /* this run's state */
  csMetrics metrics;
  csSampleFn sampler;
  void *user;
  const volatile int *cancel;
  csProgressTimeFn progress;
  void *progress_user;
  int state_only;     /* the sampler reads only d->t and d->y */
  const csIntegratorKind *kind; /* the integrator of the run */
  csCvode *cv;        /* CVODE memory, created by the first cvode run */
  long rhs_calls;     /* right-hand sides of the last run */
  long steps;         /* integrator steps of the last run */
  /* the fastest spring or damper of the model at the start (friction
   * aside): what an explicit step too large fails on first */
  double fast_rate;   /* 1/s */
  char fast_key[48];  /* its parameter */
  char fast_what[160];/* in words */
};

/* one integrator */
struct csIntegratorKind {
  const char *name;   /* as sim.integrator spells it */
  const char *title;  /* in words */
  int fixed_step;     /* 1: sim.dt sets its accuracy; 0: sim.rtol and sim.atol */
  int explicit_;      /* explicit: stiff modes limit its step */
  /* integrate from the initial state in s->d to sim.duration */
  csStatus (*run)(csSim *s, csError *err);
  /* adaptive: the state at t within the last step, into y */
  csStatus (*interpolate)(csSim *s, double t, double *y, csError *err);
};

const csIntegratorKind *cs_sim_integrator(int integrator);

csStatus cs_run_rk4(csSim *s, csError *err);
csStatus cs_run_dopri5(csSim *s, csError *err);
csStatus cs_interpolate_dopri5(csSim *s, double t, double *y, csError *err);
csStatus cs_run_cvode(csSim *s, csError *err);
csStatus cs_interpolate_cvode(csSim *s, double t, double *y, csError *err);

/* shared by the runs (sim.c) */
/* one visited state (s->d describes it): metrics with time weight w, the
 * sampler when sample is set, the stop flag, the progress every 4096 (n) */
csStatus cs_sim_visit(csSim *s, double w, int sample, long n, csError *err);
/* the samples in (*t_sampled, t] of an adaptive run, from the interpolant */
csStatus cs_sim_samples_upto(csSim *s, double t, long *k, double *t_sampled, csError *err);
/* the error of a right-hand side that returned rc at t */
csStatus cs_sim_rhs_error(const csSim *s, int rc, double t, csError *err);
csStatus cs_sim_too_many_steps(const csSim *s, csError *err);
/* a fixed step too coarse for the fastest element, and the error saying so */
int cs_sim_step_too_coarse(const csSim *s);
csStatus cs_sim_coarse_error(const csSim *s, csStatus code, double t, const char *seen, csError *err);

#endif
