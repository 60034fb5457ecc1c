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

#define INFO_(name, unit, desc, value) {#name, unit, desc},
static const csMetricInfo INFO[CS_METRIC_COUNT] = {CS_METRIC_LIST(INFO_)};
#undef INFO_

const csMetricInfo *cs_metric_info(int i) {
  return i >= 0 && i < CS_METRIC_COUNT ? &INFO[i] : NULL;
}

int cs_metric_find(const char *name) {
  for (int i = 0; i < CS_METRIC_COUNT; i++)
    if (strcmp(INFO[i].name, name) == 0) return i;
  return -1;
}

double cs_metric_value(const csMetrics *mt, int i) {
  double T = mt->time > 0 ? mt->time : 1.0;
  (void)T;
#define VALUE_(name, unit, desc, value) \
  case CS_METRIC_##name: return (value);
  switch (i) {
    CS_METRIC_LIST(VALUE_)
    default: return NAN;
  }
#undef VALUE_
}
