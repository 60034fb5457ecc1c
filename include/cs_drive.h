/* cs_drive.h - driving functions q_dr(t) of the drives. */
#ifndef CS_DRIVE_H
#define CS_DRIVE_H

#include "cs_model.h"

/* reference and its rate at time t: hold q0 until t0, then the quintic
 * rest-to-rest move q0 + delta (10 s^3 - 15 s^4 + 6 s^5), s = (t - t0)/T
 * clamped to [0, 1] */
void cs_drive_eval(const csProfile *p, double t, double *q, double *qdot);

/* time at which the last move of the profile has ended */
double cs_drive_end(const csProfile *p);

#endif
