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

/* names, units and values of the scalar metrics, for writers; a value that
 * does not apply (no target set) is NaN and written as an empty cell */
enum { CS_METRIC_COUNT = 36 };
typedef struct {
  const char *name;   /* column name, e.g. "tdr2_peak" */
  const char *unit;   /* SI unit */
  const char *desc;   /* one line */
} csMetricInfo;
const csMetricInfo *cs_metric_info(int i);
double cs_metric_value(const csMetrics *mt, const csModel *m, int i);
int cs_metric_find(const char *name);

#endif
