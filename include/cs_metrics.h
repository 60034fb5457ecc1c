/* cs_metrics.h - crane metrics accumulated along a simulation.
 *
 * cs_metrics_update() is called once per integrator step with the data of
 * the step's start state (all forces consistent with it) and the weight w of
 * that state in time integrals (the step, 0 for the final state), so peaks
 * are resolved at the integrator step, not at the output sampling. */
#ifndef CS_METRICS_H
#define CS_METRICS_H

#include "cs_data.h"

typedef struct {
  double max_sway;          /* rad, largest rope angle from the vertical */
  double t_max_sway;        /* s, when it occurred */
  double residual_sway;     /* rad, largest sway in the window after the
                               last drive has stopped */
  double t_drive_end;       /* s, when the last drive move ends */
  double t_last_above;      /* s, last time the sway was >= the threshold */
  double tdr_peak[CS_ND];   /* N m | N, peak |drive torque/force| */
  double tdr_sq[CS_ND];     /* N^2 m^2 s | N^2 s, integral of tdr^2 */
  double sf_peak[CS_ND];    /* N m | N, peak |friction torque/force| */
  double friction_work[CS_ND]; /* J, integral of s_f qdot: friction energy */
  double rope_peak;         /* N, peak rope tension */
  double slack_time;        /* s, time with a slack rope */
  double fsz_min;           /* N, smallest vertical support force */
  int fsz_min_support;      /* 1..6, the support where it occurred */
  double t_fsz_min;         /* s */
  double max_tilt;          /* rad, largest chassis tilt sqrt(theta^2+phi^2) */
  double sway_end;          /* rad, sway at the end */
  double tilt_end;          /* rad, chassis tilt at the end */
  double final_load[3];     /* m, load position at the end */
  double target_error;      /* m, |final load - target| (NaN: no target) */
  double t_end;             /* s, time reached */
  double time;              /* s, integrated time (sum of weights) */
  long samples;             /* states accumulated */
} csMetrics;

/* the rope's angle from the vertical, atan2(|horizontal|, vertical) of P - L */
double cs_metrics_sway(const csData *d);

/* start accumulating for model m (reads the drive end time and settings) */
void cs_metrics_init(csMetrics *mt, const csModel *m);
void cs_metrics_update(csMetrics *mt, const csModel *m, const csData *d,
                       double w);

/* The scalar metrics, in the order of metrics.csv, summary.csv and the
 * README's table: X(name, unit, description, value), where value is an
 * expression of mt (const csMetrics *) and T (the integrated time, s; 1 when
 * nothing was integrated).  Adding a metric is one line here (and, for a
 * new quantity, its accumulation in cs_metrics_update).  A value that does
 * not apply (no target set) is NaN and written as an empty cell. */
#define CS_METRIC_LIST(X)                                                                    \
  X(max_sway, "rad", "largest rope angle from the vertical", mt->max_sway)                   \
  X(t_max_sway, "s", "time of the largest sway", mt->t_max_sway)                             \
  X(residual_sway, "rad", "largest sway within metrics.residual_window after the last drive stops", \
    mt->residual_sway)                                                                       \
  X(settling_time, "s", "time after the last drive stops until the sway stays below metrics.settle_threshold", \
    fmax(0.0, mt->t_last_above - mt->t_drive_end))                                           \
  X(settled, "-", "1 if the sway was below the threshold at the end, else 0",                \
    mt->t_last_above < mt->t_end ? 1.0 : 0.0)                                                \
  X(tdr2_peak, "N m", "peak |drive torque| of the slew (joint 2)", mt->tdr_peak[0])          \
  X(tdr3_peak, "N m", "peak |drive torque| of the boom (joint 3)", mt->tdr_peak[1])          \
  X(tdr4_peak, "N m", "peak |drive torque| of the jib (joint 4)", mt->tdr_peak[2])           \
  X(tdr5_peak, "N", "peak |drive force| of the telescope (joint 5)", mt->tdr_peak[3])        \
  X(tdr2_rms, "N m", "RMS drive torque of joint 2 over the run", sqrt(mt->tdr_sq[0] / T))    \
  X(tdr3_rms, "N m", "RMS drive torque of joint 3 over the run", sqrt(mt->tdr_sq[1] / T))    \
  X(tdr4_rms, "N m", "RMS drive torque of joint 4 over the run", sqrt(mt->tdr_sq[2] / T))    \
  X(tdr5_rms, "N", "RMS drive force of joint 5 over the run", sqrt(mt->tdr_sq[3] / T))       \
  X(tf2_peak, "N m", "peak |friction torque| of joint 2", mt->sf_peak[0])                    \
  X(tf3_peak, "N m", "peak |friction torque| of joint 3", mt->sf_peak[1])                    \
  X(tf4_peak, "N m", "peak |friction torque| of joint 4", mt->sf_peak[2])                    \
  X(ff5_peak, "N", "peak |friction force| of joint 5", mt->sf_peak[3])                       \
  X(ef2, "J", "friction energy of joint 2 (integral of t_f qdot)", mt->friction_work[0])     \
  X(ef3, "J", "friction energy of joint 3", mt->friction_work[1])                            \
  X(ef4, "J", "friction energy of joint 4", mt->friction_work[2])                            \
  X(ef5, "J", "friction energy of joint 5", mt->friction_work[3])                            \
  X(rope_tension_peak, "N", "peak rope tension", mt->rope_peak)                              \
  X(slack_time, "s", "time with a slack rope", mt->slack_time)                               \
  X(fsz_min, "N", "smallest vertical support force (< 0: would lift off)", mt->fsz_min)      \
  X(fsz_min_support, "-", "support of the smallest force (1-4 wheels, 5-6 outriggers)",      \
    mt->fsz_min_support)                                                                     \
  X(t_fsz_min, "s", "time of the smallest support force", mt->t_fsz_min)                     \
  X(max_tilt, "rad", "largest chassis tilt sqrt(theta1^2 + phi1^2)", mt->max_tilt)           \
  X(xl_end, "m", "load x at the end", mt->final_load[0])                                     \
  X(yl_end, "m", "load y at the end", mt->final_load[1])                                     \
  X(zl_end, "m", "load z at the end", mt->final_load[2])                                     \
  X(target_error, "m", "distance of the final load position to metrics.target_x/y/z (with metrics.target = on)", \
    mt->target_error)                                                                        \
  X(t_drive_end, "s", "when the last drive move ends", mt->t_drive_end)                      \
  X(t_end, "s", "time reached", mt->t_end)                                                   \
  X(steps, "-", "integrator steps taken", (double)(mt->samples > 0 ? mt->samples - 1 : 0))   \
  X(sway_end, "rad", "sway at the end", mt->sway_end)                                        \
  X(tilt_end, "rad", "chassis tilt at the end", mt->tilt_end)

/* CS_METRIC_max_sway, ... and CS_METRIC_COUNT */
#define CS_METRIC_ENUM_(name, unit, desc, value) CS_METRIC_##name,
enum { CS_METRIC_LIST(CS_METRIC_ENUM_) CS_METRIC_COUNT };
#undef CS_METRIC_ENUM_

typedef struct {
  const char *name;   /* column name, e.g. "tdr2_peak" */
  const char *unit;   /* SI unit */
  const char *desc;   /* one line */
} csMetricInfo;

/* the description of metric i, NULL past the end */
const csMetricInfo *cs_metric_info(int i);
/* the value of metric i (NaN: does not apply) */
double cs_metric_value(const csMetrics *mt, int i);
/* the index of a metric by name, -1 if there is none */
int cs_metric_find(const char *name);

#endif
