/* cs_metrics.h - crane metrics accumulated along a simulation.
 *
 * cs_metrics_update() is called once per integrator step with the data of
 * the step's start state (all forces consistent with it), so peaks are
 * resolved at the integrator step, not at the output sampling. */
#ifndef CS_METRICS_H
#define CS_METRICS_H

#include "cs_data.h"

typedef struct {
  double max_sway;          /* rad, largest rope angle from the vertical */
  double t_max_sway;        /* s, when it occurred */
  double tdr_peak[CS_ND];   /* N m | N, peak |drive torque/force| */
  double sf_peak[CS_ND];    /* N m | N, peak |friction torque/force| */
  double rope_peak;         /* N, peak rope tension */
  double fsz_min;           /* N, smallest vertical support force */
  int fsz_min_support;      /* 1..6, the support where it occurred */
  double t_fsz_min;         /* s */
  double max_tilt;          /* rad, largest chassis tilt sqrt(theta^2+phi^2) */
  double final_load[3];     /* m, load position at the end */
  double t_end;             /* s, time reached */
  long samples;             /* steps accumulated */
} csMetrics;

/* the rope's angle from the vertical, atan2(|horizontal|, vertical) of P - L */
double cs_metrics_sway(const csData *d);

void cs_metrics_init(csMetrics *mt);
void cs_metrics_update(csMetrics *mt, const csModel *m, const csData *d);

/* names, units and values of the scalar metrics, for writers */
enum { CS_METRIC_COUNT = 20 };
typedef struct {
  const char *name;   /* column name, e.g. "tdr2_peak" */
  const char *unit;   /* SI unit */
  const char *desc;   /* one line */
} csMetricInfo;
const csMetricInfo *cs_metric_info(int i);
double cs_metric_value(const csMetrics *mt, int i);

#endif
