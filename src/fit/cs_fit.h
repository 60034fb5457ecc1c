/* cs_fit.h - the objective of a fit over its measured records.
 *
 * A point x (the variables, in their units) gives for each record r the
 * residuals rho = (simulated - measured) / noise of every sample present in
 * its window, channel by channel (row-major: sample, then channel).  The fit
 * vector stacks the fit records' residuals, record r scaled by
 * sqrt(weight_r / n_r), so that its squared norm, the objective, is
 *   f(x) = sum over fit records of weight_r x mean(rho^2) of record r.
 * Validate records are simulated apart and never enter f.
 *
 * A csFitWork is one thread's: a model, the crane's simulation handle and
 * the rig's integrator (re-initialised for every evaluation, created once),
 * and buffers.  cs_fit_batch() evaluates many points at once, each
 * (point, record) pair one job over the threads and MPI ranks, so the
 * numbers are the same whatever their count. */
#ifndef CS_FIT_H
#define CS_FIT_H

#include "cs_study.h"

/* the noise of every channel of every record: what the residuals divide by
 * (starts as the records' noise; a fit may re-estimate it) */
typedef struct {
  double sigma[CS_MAX_RECORDS][CS_MAX_CHANNELS];
} csFitNoise;

void cs_fit_noise_init(csFitNoise *n, const csStudy *st);

/* the fit vector's length and record r's place in it (-1: validate) */
int cs_fit_size(const csStudy *st);
int cs_fit_offset(const csStudy *st, int r);
/* sqrt(weight_r / n_r): record r's scale in the fit vector */
double cs_fit_scale(const csStudy *st, int r);

/* how far apart two fit vectors of st are in units of the noise: the root
 * of the sum of squared differences of the unscaled residuals (a step of
 * one standard error along a parameter alone moves about 1) */
double cs_fit_change(const csStudy *st, const double *R1, const double *R0);

/* a difference quotient's step (its own, for each variable): when a
 * column moves the residuals by more than CS_FIT_DIFF_MAX noise units
 * (cs_fit_change) the step is a secant over that many standard errors,
 * not a slope (a spring pull's x at 1e-7 m sees F_c to 1e-7 relative:
 * 1e-4 of the range is 7000 of its standard errors, across the slips'
 * timing), so it shrinks to move them by CS_FIT_DIFF_TARGET, never below
 * CS_FIT_DIFF_FLOOR of the range (where the integrator's error shows) */
#define CS_FIT_DIFF_MAX 30000.0
#define CS_FIT_DIFF_TARGET 3000.0
#define CS_FIT_DIFF_FLOOR 1e-9

typedef struct csFitWork csFitWork;
csFitWork *cs_fit_work_create(const csStudy *st, const csFitNoise *noise,
                              const volatile int *cancel);
void cs_fit_work_free(csFitWork *w);
/* evaluate st's records from now on: a study of the same records and
 * variables with fewer rows (a fit's horizon stage) */
void cs_fit_work_bind(csFitWork *w, const csStudy *st);

/* record r at x: rho (its n_r residuals) and, when not NULL, sim (the
 * simulated values at the same places) */
csStatus cs_fit_record(csFitWork *w, int r, const double *x, double *rho, double *sim,
                       csError *err);

/* the fit vector R (cs_fit_size entries) at x, record after record */
csStatus cs_fit_vector(csFitWork *w, const double *x, double *R, csError *err);

/* the fit vectors of P points (x: P rows of CS_MAX_VARS) into R (P rows of
 * cs_fit_size), each (point, record) a job on the `threads` works (at least
 * one) and over the MPI ranks; ok[p] = 0 when a record of point p failed,
 * with the reason (reason may be NULL).  Every rank gets every result. */
void cs_fit_batch(csFitWork *const *works, int threads, int P, const double (*x)[CS_MAX_VARS],
                  double *R, int *ok, char (*reason)[300]);

#endif
