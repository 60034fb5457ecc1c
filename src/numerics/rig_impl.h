/* rig_impl.h - what the rig's two drivers share: the classic experiments
 * (rig.c: inputs as functions of time) and the measured records (rig_sim.c:
 * sampled inputs, CVODE or RK4) integrate the same state (x, v, z) with
 * the same rates and stop on the same check. */
#ifndef CS_RIG_IMPL_H
#define CS_RIG_IMPL_H

#include "cs_rig.h"

/* the rates dy of the state y = (x, v, z) at the velocity v (imposed, or
 * y[1]) under the applied force u; an imposed velocity leaves v' = 0.
 * Returns the friction force. */
double cs_rig_rates(const csRig *r, int imposed, double v, double u, const double *y, double *dy);

/* CS_OK, or CS_ERR_DIVERGED when the state has left what the rig can do:
 * not finite, or a bristle beyond twice its bound F_s / sigma0 (RK4 at a
 * step too large for the bristle dynamics does that first; with key
 * "rig.dt" the message says the step RK4 needs) */
csStatus cs_rig_check_state(const csRig *r, const double *y, double t, const char *key, csError *err);

#endif
