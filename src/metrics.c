/* metrics.c - sway, peaks, integrals and margins along a simulation. */
#include "cs_metrics.h"

#include <math.h>
#include <string.h>

#include "cs_drive.h"

double cs_metrics_sway(const csData *d) {
  double dx = d->tip[0] - d->y[CS_XL], dy = d->tip[1] - d->y[CS_YL],
         dz = d->tip[2] - d->y[CS_ZL];
  return atan2(sqrt(dx * dx + dy * dy), dz);
}

void cs_metrics_init(csMetrics *mt, const csModel *m) {
  memset(mt, 0, sizeof *mt);
  mt->fsz_min = INFINITY;
  mt->target_error = NAN;
  for (int j = 0; j < CS_ND; j++)
    mt->t_drive_end = fmax(mt->t_drive_end, cs_drive_end(&m->drive[j].ref));
  mt->t_last_above = -INFINITY;
}

void cs_metrics_update(csMetrics *mt, const csModel *m, const csData *d,
                       double w) {
  double sway = cs_metrics_sway(d), t = d->t;
  if (sway > mt->max_sway || mt->samples == 0) {
    mt->max_sway = sway;
    mt->t_max_sway = t;
  }
  if (t >= mt->t_drive_end && t <= mt->t_drive_end + m->residual_window)
    mt->residual_sway = fmax(mt->residual_sway, sway);
  if (sway >= m->settle_threshold) mt->t_last_above = t;
  for (int j = 0; j < CS_ND; j++) {
    mt->tdr_peak[j] = fmax(mt->tdr_peak[j], fabs(d->tdr[j]));
    mt->tdr_sq[j] += w * d->tdr[j] * d->tdr[j];
    mt->sf_peak[j] = fmax(mt->sf_peak[j], fabs(d->sf[j]));
    mt->friction_work[j] += w * d->sf[j] * d->y[CS_NQ + CS_PSI2 + j];
  }
  mt->rope_peak = fmax(mt->rope_peak, d->rope_tension);
  if (d->rope_tension <= 0.0) mt->slack_time += w;
  for (int i = 0; i < CS_NS; i++)
    if (d->support_force[i][2] < mt->fsz_min) {
      mt->fsz_min = d->support_force[i][2];
      mt->fsz_min_support = i + 1;
      mt->t_fsz_min = t;
    }
  double th = d->y[CS_THETA1], ph = d->y[CS_PHI1];
  mt->max_tilt = fmax(mt->max_tilt, sqrt(th * th + ph * ph));
  mt->sway_end = sway;
  mt->tilt_end = sqrt(th * th + ph * ph);
  memcpy(mt->final_load, d->y + CS_XL, sizeof mt->final_load);
  if (m->use_target) {
    double e = 0.0;
    for (int r = 0; r < 3; r++) e += (d->y[CS_XL + r] - m->target[r]) * (d->y[CS_XL + r] - m->target[r]);
    mt->target_error = sqrt(e);
  }
  mt->t_end = t;
  mt->time += w;
  mt->samples++;
}

static const csMetricInfo INFO[CS_METRIC_COUNT] = {
    {"max_sway", "rad", "largest rope angle from the vertical"},
    {"t_max_sway", "s", "time of the largest sway"},
    {"residual_sway", "rad", "largest sway within metrics.residual_window after the last drive stops"},
    {"settling_time", "s", "time after the last drive stops until the sway stays below metrics.settle_threshold"},
    {"settled", "-", "1 if the sway was below the threshold at the end, else 0"},
    {"tdr2_peak", "N m", "peak |drive torque| of the slew (joint 2)"},
    {"tdr3_peak", "N m", "peak |drive torque| of the boom (joint 3)"},
    {"tdr4_peak", "N m", "peak |drive torque| of the jib (joint 4)"},
    {"tdr5_peak", "N", "peak |drive force| of the telescope (joint 5)"},
    {"tdr2_rms", "N m", "RMS drive torque of joint 2 over the run"},
    {"tdr3_rms", "N m", "RMS drive torque of joint 3 over the run"},
    {"tdr4_rms", "N m", "RMS drive torque of joint 4 over the run"},
    {"tdr5_rms", "N", "RMS drive force of joint 5 over the run"},
    {"tf2_peak", "N m", "peak |friction torque| of joint 2"},
    {"tf3_peak", "N m", "peak |friction torque| of joint 3"},
    {"tf4_peak", "N m", "peak |friction torque| of joint 4"},
    {"ff5_peak", "N", "peak |friction force| of joint 5"},
    {"ef2", "J", "friction energy of joint 2 (integral of t_f qdot)"},
    {"ef3", "J", "friction energy of joint 3"},
    {"ef4", "J", "friction energy of joint 4"},
    {"ef5", "J", "friction energy of joint 5"},
    {"rope_tension_peak", "N", "peak rope tension"},
    {"slack_time", "s", "time with a slack rope"},
    {"fsz_min", "N", "smallest vertical support force (< 0: would lift off)"},
    {"fsz_min_support", "-", "support of the smallest force (1-4 wheels, 5-6 outriggers)"},
    {"t_fsz_min", "s", "time of the smallest support force"},
    {"max_tilt", "rad", "largest chassis tilt sqrt(theta1^2 + phi1^2)"},
    {"xl_end", "m", "load x at the end"},
    {"yl_end", "m", "load y at the end"},
    {"zl_end", "m", "load z at the end"},
    {"target_error", "m", "distance of the final load position to metrics.target_x/y/z (with metrics.target = on)"},
    {"t_drive_end", "s", "when the last drive move ends"},
    {"t_end", "s", "time reached"},
    {"steps", "-", "integrator steps taken"},
    {"sway_end", "rad", "sway at the end"},
    {"tilt_end", "rad", "chassis tilt at the end"},
};

const csMetricInfo *cs_metric_info(int i) {
  return i >= 0 && i < CS_METRIC_COUNT ? &INFO[i] : NULL;
}

int cs_metric_find(const char *name) {
  for (int i = 0; i < CS_METRIC_COUNT; i++)
    if (strcmp(INFO[i].name, name) == 0) return i;
  return -1;
}

double cs_metric_value(const csMetrics *mt, const csModel *m, int i) {
  (void)m;
  double T = mt->time > 0 ? mt->time : 1.0;
  switch (i) {
    case 0: return mt->max_sway;
    case 1: return mt->t_max_sway;
    case 2: return mt->residual_sway;
    case 3: return fmax(0.0, mt->t_last_above - mt->t_drive_end);
    case 4: return mt->t_last_above < mt->t_end ? 1.0 : 0.0;
    case 5: case 6: case 7: case 8: return mt->tdr_peak[i - 5];
    case 9: case 10: case 11: case 12: return sqrt(mt->tdr_sq[i - 9] / T);
    case 13: case 14: case 15: case 16: return mt->sf_peak[i - 13];
    case 17: case 18: case 19: case 20: return mt->friction_work[i - 17];
    case 21: return mt->rope_peak;
    case 22: return mt->slack_time;
    case 23: return mt->fsz_min;
    case 24: return mt->fsz_min_support;
    case 25: return mt->t_fsz_min;
    case 26: return mt->max_tilt;
    case 27: case 28: case 29: return mt->final_load[i - 27];
    case 30: return mt->target_error;
    case 31: return mt->t_drive_end;
    case 32: return mt->t_end;
    case 33: return (double)(mt->samples > 0 ? mt->samples - 1 : 0);
    case 34: return mt->sway_end;
    case 35: return mt->tilt_end;
    default: return NAN;
  }
}
