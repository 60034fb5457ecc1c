/* init_impl.h - a fit's start from the data (init.c): smoothing and
 * differentiation of measured motion, the friction force's samples, the
 * Stribeck curve and the presliding stiffness fitted to them.  Not a
 * public header: the fit (optim.c) and the tests use it. */
#ifndef CS_INIT_IMPL_H
#define CS_INIT_IMPL_H

#include <stddef.h>

#include "cs_status.h"

#include "cs_study.h"

/* y smoothed (y0), and its first and second derivatives (y1, y2) at the n
 * samples (t increasing), by a Gaussian of standard deviation `width`
 * seconds on the uniform grid of the span (uneven samples are
 * interpolated onto it and back); a line and a parabola are exact.  Any output may be NULL.
 * 0, or -1 (fewer than 8 samples, no span, no memory). */
int cs_smooth_derivatives(const double *t, const double *y, int n, double width, double *y0, double *y1,
                          double *y2);

/* the friction force's samples pooled over records: v (NaN where neither
 * sliding nor sticking, 0 where sticking), F, x (the position where it is
 * known: the stick phases give the presliding stiffness) */
typedef struct {
  double *v, *F, *x;
  int *run;                  /* the stick phase of a sample (-1: none) */
  int *rec;                  /* the record (the call of cs_inv_add) it came from */
  double *speed;             /* |v| over the largest of its record */
  int n, cap, nruns, nrec;
} csInvSamples;

/* add n samples of one record (x may be NULL); 0, or -1 when out of memory */
int cs_inv_add(csInvSamples *s, const double *v, const double *F, const double *x, int n);
void cs_inv_samples_free(csInvSamples *s);

/* the steady Stribeck curve fitted to the sliding samples, v_s searched in
 * [vs_lo, vs_hi], F_s given (fs_fixed) or fitted (NAN): out = F_c, F_s,
 * v_s, sigma2, the grid of v_s on `threads` threads (the same result on
 * any count); 0, or -1 (too few samples, no curve with positive levels) */
int cs_inv_stribeck(const csInvSamples *s, double vs_lo, double vs_hi, double fs_fixed, int threads, double out[4]);

/* the breakaway force: the median over the stick-slip cycles (a stick
 * phase to the next of the same record) of their largest |F| (about F_s at
 * slow loading); 0, or -1 (no whole cycle) */
int cs_inv_breakaway(const csInvSamples *s, double *fs);

/* the presliding stiffness sigma0 from the stick phases, whose bristles
 * follow dz/dx = 1 - sigma0 z / F_s; 0, or -1 (no stick phase long enough) */
int cs_inv_stiffness(const csInvSamples *s, double fs, double *sigma0);

/* the trajectories of the dynamic equation error, where the motion is
 * imposed: per record its times, the imposed velocity and the friction
 * force measured, concatenated; track k is first[k] .. first[k + 1] - 1 */
typedef struct {
  double *t, *v, *F;
  int *first;
  int n, cap, ntrack;
} csInvTracks;

int cs_inv_track_add(csInvTracks *k, const double *t, const double *v, const double *F, int n);
void cs_inv_tracks_free(csInvTracks *k);

/* the LuGre law fitted to the tracks by its equation error: the bristle
 * state integrated along the imposed velocity from z = 0 at each track's
 * start, the law's force against the measured one.  fine = 0: the
 * interval's mean velocity held (exact for it: the state is linear);
 * fine = 1: in substeps on the cubic the rig simulation imposes (Hermite,
 * central-difference slopes), each with a change of velocity of at most
 * 0.2 v_s, and at most 30 iterations (a polish of the coarse fit).
 * theta = sigma0, sigma1, sigma2, F_c, F_s, v_s: the start in, the fit out,
 * for those with fit[q] = 1 (the others held), searched within lo/hi (a
 * sine map: no step leaves them, none is clamped flat).  *rms: the force's
 * RMS residual; the Jacobian's columns on threads (the same numbers on
 * any).  0, or -1 (no samples, a rise, no memory).  (A simulated
 * mass has no such estimate: the noise of its differentiated velocity,
 * rectified by |v|, relaxes the bristles in every stick phase; its cycles
 * are shot instead.) */
int cs_inv_dynamic(const csInvTracks *k, const int fit[6], const double lo[6], const double hi[6], double theta[6],
                   int fine, int threads, double *rms);

/* the start of a fit from its rig records: the variables among rig.fc,
 * rig.fs, rig.vs, rig.sigma2 and rig.sigma0 that the data give are set in
 * x (clamped into their bounds), the others left as given; what was done
 * into note (empty: nothing); *sigma1_cycles 1 when sigma1 came from the data's
 * cycles: the ringing after a spring pull's re-sticks (sigma0 with it), or
 * the cycles shot with sigma1 free.  CS_OK, or an error when out of memory. */
csStatus cs_fit_inverse_start(const csStudy *st, double *x, double *x_curve, int threads, char *note, size_t nnote,
                              int *sigma1_cycles, csError *err);

#endif
