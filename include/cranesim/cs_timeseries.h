/* cs_timeseries.h - the time series of a simulation (timeseries.csv): its
 * columns, defined once, and the writer.
 *
 * CS_TS_LIST(X) lists every column as X(name, unit, description, value),
 * value an expression of m (const csModel *) and d (const csData *, the
 * state of a sample with its right-hand-side fields).  The names, the
 * header, the values, the fit channels and the README's table come from
 * this list: adding a column is one line here. */
#ifndef CS_TIMESERIES_H
#define CS_TIMESERIES_H

#include "cs_data.h"
#include "cs_status.h"

#define CS_TS_LIST(X)                                                                   \
  X(t, "s", "time", d->t)                                                               \
  X(x1, "m", "chassis displacement along x", d->y[CS_X1])                               \
  X(y1, "m", "chassis displacement along y", d->y[CS_Y1])                               \
  X(z1, "m", "chassis displacement along z", d->y[CS_Z1])                               \
  X(psi1, "rad", "chassis rotation about z (small)", d->y[CS_PSI1])                     \
  X(theta1, "rad", "chassis rotation about y (small)", d->y[CS_THETA1])                 \
  X(phi1, "rad", "chassis rotation about x (small)", d->y[CS_PHI1])                     \
  X(psi2, "rad", "column slew", d->y[CS_PSI2])                                          \
  X(psi3, "rad", "boom angle", d->y[CS_PSI3])                                           \
  X(psi4, "rad", "jib angle", d->y[CS_PSI4])                                            \
  X(z5, "m", "telescope extension", d->y[CS_Z5])                                        \
  X(xl, "m", "load position x", d->y[CS_XL])                                            \
  X(yl, "m", "load position y", d->y[CS_YL])                                            \
  X(zl, "m", "load position z", d->y[CS_ZL])                                            \
  X(sway, "rad", "rope angle from the vertical, atan2(sqrt(dx^2 + dy^2), dz) of P - L", \
    cs_metrics_sway(d))                                                                 \
  X(tdr2, "N m", "drive torque of the slew, s_dr (q_dr - q) + d_dr (qdot_dr - qdot)",   \
    d->tdr[0])                                                                          \
  X(tdr3, "N m", "drive torque of the boom", d->tdr[1])                                 \
  X(tdr4, "N m", "drive torque of the jib", d->tdr[2])                                  \
  X(tdr5, "N", "drive force of the telescope", d->tdr[3])                               \
  X(tf2, "N m", "friction torque of joint 2", d->sf[0])                                 \
  X(tf3, "N m", "friction torque of joint 3", d->sf[1])                                 \
  X(tf4, "N m", "friction torque of joint 4", d->sf[2])                                 \
  X(ff5, "N", "friction force of joint 5", d->sf[3])                                    \
  X(rope_tension, "N", "rope tension, never negative", d->rope_tension)                 \
  X(fs1z, "N", "vertical force of support 1 (front wheel, +y; < 0: it would lift off)", \
    d->support_force[0][2])                                                             \
  X(fs2z, "N", "vertical force of support 2 (front wheel, -y)", d->support_force[1][2]) \
  X(fs3z, "N", "vertical force of support 3 (rear wheel, +y)", d->support_force[2][2])  \
  X(fs4z, "N", "vertical force of support 4 (rear wheel, -y)", d->support_force[3][2])  \
  X(fs5z, "N", "vertical force of support 5 (outrigger, +y)", d->support_force[4][2])   \
  X(fs6z, "N", "vertical force of support 6 (outrigger, -y)", d->support_force[5][2])   \
  X(energy, "J", "kinetic + gravity + supports + rope + drive springs (bristles left out)", \
    cs_energy(m, d, d->y))                                                              \
  X(xp, "m", "rope point P (the telescope tip) x", d->tip[0])                           \
  X(yp, "m", "rope point P y", d->tip[1])                                               \
  X(zp, "m", "rope point P z", d->tip[2])                                               \
  X(psi2_ref, "rad", "slew reference q_dr(t) plus the static preload offset", d->qref[0]) \
  X(psi3_ref, "rad", "boom reference plus preload", d->qref[1])                         \
  X(psi4_ref, "rad", "jib reference plus preload", d->qref[2])                          \
  X(z5_ref, "m", "telescope reference plus preload", d->qref[3])

#define CS_TS_ENUM_(name, unit, desc, value) CS_TS_##name,
enum { CS_TS_LIST(CS_TS_ENUM_) CS_TS_COUNT };
#undef CS_TS_ENUM_

typedef struct {
  const char *name;          /* column name, e.g. "tdr2" */
  const char *unit;          /* SI unit */
  const char *desc;          /* one line */
} csTsColumn;

/* column i, NULL past the end */
const csTsColumn *cs_ts_column(int i);
/* the index of a column by name, -1 if there is none */
int cs_ts_find(const char *name);

/* every column's value for the state d describes (CS_TS_COUNT values) */
void cs_ts_values(const csModel *m, const csData *d, double *v);

/* the writer of timeseries.csv: cs_ts_sample() is a csSampleFn */
typedef struct csTsWriter csTsWriter;
csTsWriter *cs_ts_open(const char *path, csError *err);
int cs_ts_sample(void *writer, const csModel *m, const csData *d);
/* why the writer stopped (a full disk, say): CS_ERR_IO naming the file
 * and the system's reason; CS_OK when it did not */
csStatus cs_ts_failure(csTsWriter *w, csError *err);
/* close; keep = 1 puts the file in place, 0 throws it away */
csStatus cs_ts_close(csTsWriter *w, int keep, csError *err);

#endif
