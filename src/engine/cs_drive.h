/* cs_drive.h - driving functions q_dr(t) of the drives. */
#ifndef CS_DRIVE_H
#define CS_DRIVE_H

#include "cs_model.h"

/* reference and its rate at time t.  Moves: quintic rest-to-rest
 * delta (10 s^3 - 15 s^4 + 6 s^5), s = (t - t0)/duration clamped to [0, 1];
 * trapezoidal velocity: constant acceleration over ramp*duration, cruise,
 * constant deceleration; the spline move (csSpline) adds to them.  Tables:
 * monotone cubic (Fritsch-Carlson)
 * interpolation, held constant outside the table. */
void cs_drive_eval(const csProfile *p, double t, double *q, double *qdot);
/* with a shaper (p->shaper.nimp > 0) the moves' sum (or the table) is
 * replaced by sum_i a_i (the same at t - t_i); q0 stays */

/* a shaper's impulses: times t[] (s) and amplitudes a[] of kind (csShaperKind)
 * for an undamped natural frequency f (Hz, > 0), damping ratio zeta (0 <= zeta
 * < 1) and, for EI, the residual vibration vtol; returns their number (0 for
 * none).  With the damped period T_d = 1 / (f sqrt(1 - zeta^2)) and
 * K = exp(-zeta pi / sqrt(1 - zeta^2)):
 *   ZV:  [1, K] / (1 + K) at [0, T_d/2]
 *   ZVD: [1, 2K, K^2] / (1 + K)^2 at [0, T_d/2, T_d]
 *   EI:  [(1 + V)/4, (1 - V)/2, (1 + V)/4] at [0, T_d/2, T_d] (the undamped
 *        form; zeta only changes T_d) */
int cs_shaper_impulses(int kind, double f, double zeta, double vtol, double *t,
                       double *a);

/* time at which the last move (or the table) has ended */
double cs_drive_end(const csProfile *p);

/* the slopes of a table of n rows (t, q, slope): column 3 from columns 1
 * and 2 (Fritsch-Carlson; zero at the ends, where the table is at rest) */
void cs_drive_table_slopes(int n, double *table);

#endif
