/* integrate.c - classical fourth-order Runge-Kutta with a fixed step. */
#include "cs_integrate.h"

#include "cs_dyn.h"

int cs_rk4_advance(const csModel *m, csData *d, double dt) {
  double *k1 = d->stage[0], *k2 = d->stage[1], *k3 = d->stage[2],
         *k4 = d->stage[3], *yt = d->ytmp;
  double t = d->t;
  int rc;
  for (int i = 0; i < CS_NY; i++) yt[i] = d->y[i] + 0.5 * dt * k1[i];
  if ((rc = cs_rhs(m, d, t + 0.5 * dt, yt, k2)) != 0) return rc;
  for (int i = 0; i < CS_NY; i++) yt[i] = d->y[i] + 0.5 * dt * k2[i];
  if ((rc = cs_rhs(m, d, t + 0.5 * dt, yt, k3)) != 0) return rc;
  for (int i = 0; i < CS_NY; i++) yt[i] = d->y[i] + dt * k3[i];
  if ((rc = cs_rhs(m, d, t + dt, yt, k4)) != 0) return rc;
  for (int i = 0; i < CS_NY; i++)
    d->y[i] += dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
  d->t = t + dt;
  return 0;
}

int cs_rk4_step(const csModel *m, csData *d, double dt) {
  int rc = cs_rhs(m, d, d->t, d->y, d->stage[0]);
  if (rc != 0) return rc;
  return cs_rk4_advance(m, d, dt);
}
