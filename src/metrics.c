/* metrics.c - sway, peaks and margins accumulated along a simulation. */
#include "cs_metrics.h"

#include <math.h>
#include <string.h>

double cs_metrics_sway(const csData *d) {
  double dx = d->tip[0] - d->y[CS_XL], dy = d->tip[1] - d->y[CS_YL],
         dz = d->tip[2] - d->y[CS_ZL];
  return atan2(sqrt(dx * dx + dy * dy), dz);
}

void cs_metrics_init(csMetrics *mt) {
  memset(mt, 0, sizeof *mt);
  mt->fsz_min = INFINITY;
}

void cs_metrics_update(csMetrics *mt, const csModel *m, const csData *d) {
  (void)m;
  double sway = cs_metrics_sway(d);
  if (sway > mt->max_sway || mt->samples == 0) {
    mt->max_sway = sway;
    mt->t_max_sway = d->t;
  }
  for (int j = 0; j < CS_ND; j++) {
    mt->tdr_peak[j] = fmax(mt->tdr_peak[j], fabs(d->tdr[j]));
    mt->sf_peak[j] = fmax(mt->sf_peak[j], fabs(d->sf[j]));
  }
  mt->rope_peak = fmax(mt->rope_peak, d->rope_tension);
  for (int i = 0; i < CS_NS; i++)
    if (d->support_force[i][2] < mt->fsz_min) {
      mt->fsz_min = d->support_force[i][2];
      mt->fsz_min_support = i + 1;
      mt->t_fsz_min = d->t;
    }
  double th = d->y[CS_THETA1], ph = d->y[CS_PHI1];
  mt->max_tilt = fmax(mt->max_tilt, sqrt(th * th + ph * ph));
  memcpy(mt->final_load, d->y + CS_XL, sizeof mt->final_load);
  mt->t_end = d->t;
  mt->samples++;
}

static const csMetricInfo INFO[CS_METRIC_COUNT] = {
    {"max_sway", "rad", "largest rope angle from the vertical"},
    {"t_max_sway", "s", "time of the largest sway"},
    {"tdr2_peak", "N m", "peak |drive torque| of the slew (joint 2)"},
    {"tdr3_peak", "N m", "peak |drive torque| of the boom (joint 3)"},
    {"tdr4_peak", "N m", "peak |drive torque| of the jib (joint 4)"},
    {"tdr5_peak", "N", "peak |drive force| of the telescope (joint 5)"},
    {"tf2_peak", "N m", "peak |friction torque| of joint 2"},
    {"tf3_peak", "N m", "peak |friction torque| of joint 3"},
    {"tf4_peak", "N m", "peak |friction torque| of joint 4"},
    {"ff5_peak", "N", "peak |friction force| of joint 5"},
    {"rope_tension_peak", "N", "peak rope tension"},
    {"fsz_min", "N", "smallest vertical support force (< 0: would lift off)"},
    {"fsz_min_support", "-", "support of the smallest force (1-4 wheels, 5-6 outriggers)"},
    {"t_fsz_min", "s", "time of the smallest support force"},
    {"max_tilt", "rad", "largest chassis tilt sqrt(theta1^2 + phi1^2)"},
    {"xl_end", "m", "load x at the end"},
    {"yl_end", "m", "load y at the end"},
    {"zl_end", "m", "load z at the end"},
    {"t_end", "s", "time reached"},
    {"steps", "-", "integrator steps taken"},
};

const csMetricInfo *cs_metric_info(int i) {
  return i >= 0 && i < CS_METRIC_COUNT ? &INFO[i] : NULL;
}

double cs_metric_value(const csMetrics *mt, int i) {
  switch (i) {
    case 0: return mt->max_sway;
    case 1: return mt->t_max_sway;
    case 2: case 3: case 4: case 5: return mt->tdr_peak[i - 2];
    case 6: case 7: case 8: case 9: return mt->sf_peak[i - 6];
    case 10: return mt->rope_peak;
    case 11: return mt->fsz_min;
    case 12: return mt->fsz_min_support;
    case 13: return mt->t_fsz_min;
    case 14: return mt->max_tilt;
    case 15: case 16: case 17: return mt->final_load[i - 15];
    case 18: return mt->t_end;
    case 19: return (double)(mt->samples > 0 ? mt->samples - 1 : 0);
    default: return NAN;
  }
}
