/* cs_drive.h - driving functions q_dr(t) of the drives. */
#ifndef CS_DRIVE_H
#define CS_DRIVE_H

#include "cs_model.h"

/* reference and its rate at time t.  Moves: quintic rest-to-rest
 * delta (10 s^3 - 15 s^4 + 6 s^5), s = (t - t0)/duration clamped to [0, 1];
 * trapezoidal velocity: constant acceleration over ramp*duration, cruise,
 * constant deceleration.  Tables: monotone cubic (Fritsch-Carlson)
 * interpolation, held constant outside the table. */
void cs_drive_eval(const csProfile *p, double t, double *q, double *qdot);

/* time at which the last move (or the table) has ended */
double cs_drive_end(const csProfile *p);

/* the slopes of a table of n rows (t, q, slope): column 3 from columns 1
 * and 2 (Fritsch-Carlson; zero at the ends, where the table is at rest) */
void cs_drive_table_slopes(int n, double *table);

#endif
