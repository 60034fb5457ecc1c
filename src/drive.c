/* drive.c - driving functions of the drives. */
#include "cs_drive.h"

void cs_drive_eval(const csProfile *p, double t, double *q, double *qdot) {
  if (p->duration <= 0.0 || p->delta == 0.0) {
    *q = p->q0 + (p->duration <= 0.0 && t >= p->t0 ? p->delta : 0.0);
    *qdot = 0.0;
    return;
  }
  double s = (t - p->t0) / p->duration;
  if (s <= 0.0) {
    *q = p->q0;
    *qdot = 0.0;
  } else if (s >= 1.0) {
    *q = p->q0 + p->delta;
    *qdot = 0.0;
  } else {
    double s2 = s * s, s3 = s2 * s;
    *q = p->q0 + p->delta * s3 * (10.0 - 15.0 * s + 6.0 * s2);
    *qdot = p->delta / p->duration * 30.0 * s2 * (1.0 - 2.0 * s + s2);
  }
}

double cs_drive_end(const csProfile *p) {
  return p->t0 + (p->duration > 0.0 ? p->duration : 0.0);
}
