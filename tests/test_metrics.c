/* test_metrics.c - metrics on synthetic states with known answers. */
#include <math.h>
#include <string.h>

#include "check.h"
#include "cs_metrics.h"

int main(void) {
  static csModel m;
  cs_model_default(&m);
  static csData d;
  csMetrics mt;
  cs_metrics_init(&mt);

  /* sway: P above L, then 3-4-5 triangle (horizontal 3, vertical 4) */
  d.tip[0] = 1; d.tip[1] = 2; d.tip[2] = 10;
  d.y[CS_XL] = 1; d.y[CS_YL] = 2; d.y[CS_ZL] = 7;
  CHECK(cs_metrics_sway(&d) == 0, "vertical rope");
  d.y[CS_XL] = 1 + 1.8; d.y[CS_YL] = 2 - 2.4; d.y[CS_ZL] = 6;
  CHECK(fabs(cs_metrics_sway(&d) - atan2(3, 4)) < 1e-15, "sway %g", cs_metrics_sway(&d));

  /* a synthetic history: sway, torques, supports */
  for (int k = 0; k <= 10; k++) {
    d.t = 0.1 * k;
    double a = 0.05 * sin(k);       /* horizontal offset */
    d.y[CS_XL] = d.tip[0] + a; d.y[CS_YL] = d.tip[1]; d.y[CS_ZL] = d.tip[2] - 3;
    for (int j = 0; j < CS_ND; j++) { d.tdr[j] = (j + 1) * 100 * cos(k); d.sf[j] = -(j + 1) * k; }
    d.rope_tension = 1000 + 10 * k;
    for (int i = 0; i < CS_NS; i++) d.support_force[i][2] = 5000 - 700 * (i == 4) * k;
    d.y[CS_THETA1] = 0.003; d.y[CS_PHI1] = -0.004 * (k == 7);
    cs_metrics_update(&mt, &m, &d);
  }
  double sw = 0, tsw = 0;
  for (int k = 0; k <= 10; k++)
    if (atan2(fabs(0.05 * sin(k)), 3) > sw) { sw = atan2(fabs(0.05 * sin(k)), 3); tsw = 0.1 * k; }
  CHECK(fabs(mt.max_sway - sw) < 1e-15 && fabs(mt.t_max_sway - tsw) < 1e-15, "max sway %g at %g", mt.max_sway, mt.t_max_sway);
  CHECK(mt.tdr_peak[2] == 300 && mt.sf_peak[3] == 40, "peaks %g %g", mt.tdr_peak[2], mt.sf_peak[3]);
  CHECK(mt.rope_peak == 1100, "rope peak");
  CHECK(mt.fsz_min == 5000 - 7000 && mt.fsz_min_support == 5 && fabs(mt.t_fsz_min - 1.0) < 1e-15,
        "support minimum %g at %d", mt.fsz_min, mt.fsz_min_support);
  CHECK(fabs(mt.max_tilt - 0.005) < 1e-15, "tilt %g", mt.max_tilt);
  CHECK(mt.samples == 11 && fabs(mt.t_end - 1.0) < 1e-15, "samples");

  /* the table of metric names and values agrees with the fields */
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    CHECK(in && in->name && in->unit && in->desc, "metric %d described", i);
    CHECK(isfinite(cs_metric_value(&mt, i)), "metric %s finite", in->name);
  }
  CHECK(cs_metric_value(&mt, 5) == mt.tdr_peak[3] && strcmp(cs_metric_info(5)->name, "tdr5_peak") == 0, "tdr5");
  CHECK(cs_metric_info(CS_METRIC_COUNT) == NULL, "end of the table");
  return check_done("test_metrics");
}
