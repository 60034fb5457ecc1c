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
  m.drive[0].ref.move[0].t0 = 0.2;
  m.drive[0].ref.move[0].duration = 0.3; /* the drives end at 0.5 s */
  for (int j = 1; j < CS_ND; j++) m.drive[j].ref.move[0].kind = CS_MOVE_NONE;
  m.residual_window = 0.3;
  m.settle_threshold = 0.01;
  m.use_target = 1;
  m.target[0] = 1; m.target[1] = 2; m.target[2] = 4;
  cs_metrics_init(&mt, &m);

  /* sway: P above L, then 3-4-5 triangle (horizontal 3, vertical 4) */
  d.tip[0] = 1; d.tip[1] = 2; d.tip[2] = 10;
  d.y[CS_XL] = 1; d.y[CS_YL] = 2; d.y[CS_ZL] = 7;
  CHECK(cs_metrics_sway(&d) == 0, "vertical rope");
  d.y[CS_XL] = 1 + 1.8; d.y[CS_YL] = 2 - 2.4; d.y[CS_ZL] = 6;
  CHECK(fabs(cs_metrics_sway(&d) - atan2(3, 4)) < 1e-15, "sway %g", cs_metrics_sway(&d));

  /* a synthetic history: sway, torques, supports, 11 states 0.1 s apart */
  for (int k = 0; k <= 10; k++) {
    d.t = 0.1 * k;
    d.y[CS_NQ + CS_PSI2] = 2.0;  /* joint rates for the friction energy */
    d.y[CS_NQ + CS_Z5] = -0.5;
    double a = 0.05 * sin(k);       /* horizontal offset */
    d.y[CS_XL] = d.tip[0] + a; d.y[CS_YL] = d.tip[1]; d.y[CS_ZL] = d.tip[2] - 3;
    for (int j = 0; j < CS_ND; j++) { d.tdr[j] = (j + 1) * 100 * cos(k); d.sf[j] = -(j + 1) * k; }
    d.rope_tension = k == 3 || k == 4 ? 0 : 1000 + 10 * k;
    for (int i = 0; i < CS_NS; i++) d.support_force[i][2] = 5000 - 700 * (i == 4) * k;
    d.y[CS_THETA1] = 0.003; d.y[CS_PHI1] = -0.004 * (k == 7);
    cs_metrics_update(&mt, &m, &d, k < 10 ? 0.1 : 0.0);
  }
  double sw = 0, tsw = 0;
  for (int k = 0; k <= 10; k++)
    if (atan2(fabs(0.05 * sin(k)), 3) > sw) { sw = atan2(fabs(0.05 * sin(k)), 3); tsw = 0.1 * k; }
  CHECK(fabs(mt.max_sway - sw) < 1e-15 && fabs(mt.t_max_sway - tsw) < 1e-15, "max sway %g at %g", mt.max_sway, mt.t_max_sway);
  CHECK(mt.tdr_peak[2] == 300 && mt.sf_peak[3] == 40, "peaks %g %g", mt.tdr_peak[2], mt.sf_peak[3]);
  CHECK(mt.rope_peak == 1100, "rope peak");
  CHECK(fabs(mt.slack_time - 0.2) < 1e-15, "slack time %g", mt.slack_time);
  /* residual sway: max over t in [0.5, 0.8] of atan2(|0.05 sin k|, 3) */
  double rs = 0;
  for (int k = 5; k <= 8; k++) rs = fmax(rs, atan2(fabs(0.05 * sin(k)), 3));
  CHECK(fabs(mt.residual_sway - rs) < 1e-15, "residual sway %g, expected %g", mt.residual_sway, rs);
  /* the boom points along x (azimuth 0): the offset along x is all radial */
  CHECK(mt.residual_radial == mt.residual_sway && mt.residual_tangential == 0, "radial %g, tangential %g of %g",
        mt.residual_radial, mt.residual_tangential, mt.residual_sway);
  {
    /* azimuth 0.1 + 0.5 rad (chassis yaw + slew); an offset of 0.3 m out
     * along it and 0.4 m across, 1.2 m below: atan2(0.3, 1.2), atan2(0.4, 1.2) */
    csMetrics m2;
    cs_metrics_init(&m2, &m);
    static csData d2;
    d2.t = 0.6;
    d2.y[CS_PSI1] = 0.1, d2.y[CS_PSI2] = 0.5;
    double az = 0.6;
    d2.tip[0] = 1, d2.tip[1] = 2, d2.tip[2] = 5;
    d2.y[CS_XL] = 1 + 0.3 * cos(az) - 0.4 * sin(az), d2.y[CS_YL] = 2 + 0.3 * sin(az) + 0.4 * cos(az), d2.y[CS_ZL] = 3.8;
    cs_metrics_update(&m2, &m, &d2, 0.0);
    CHECK(fabs(m2.residual_radial - atan2(0.3, 1.2)) < 1e-14 && fabs(m2.residual_tangential - atan2(0.4, 1.2)) < 1e-14 &&
              fabs(m2.residual_sway - atan2(0.5, 1.2)) < 1e-14,
          "radial %.15g tangential %.15g sway %.15g", m2.residual_radial, m2.residual_tangential, m2.residual_sway);
  }
  {
    /* a run that ends inside the residual window (drives end at 0.5 s,
     * window 0.3 s): the window's metrics do not apply; one that reaches
     * its end (0.8 s) has them */
    csMetrics m3;
    cs_metrics_init(&m3, &m);
    static csData d3;
    d3.tip[2] = 5, d3.y[CS_ZL] = 4, d3.y[CS_XL] = 0.01;
    for (int k = 0; k <= 7; k++) d3.t = 0.1 * k, cs_metrics_update(&m3, &m, &d3, 0.1);
    CHECK(isnan(cs_metric_value(&m3, cs_metric_find("residual_sway"))) &&
              isnan(cs_metric_value(&m3, cs_metric_find("residual_sway_radial"))) &&
              isnan(cs_metric_value(&m3, cs_metric_find("residual_sway_tangential"))),
          "a run ending at 0.7 s, inside the window to 0.8 s: residual sway %g does not apply",
          cs_metric_value(&m3, cs_metric_find("residual_sway")));
    d3.t = 0.8;
    cs_metrics_update(&m3, &m, &d3, 0.0);
    CHECK(fabs(cs_metric_value(&m3, cs_metric_find("residual_sway")) - atan2(0.01, 1)) < 1e-15,
          "reaching the window's end: residual sway %g", cs_metric_value(&m3, cs_metric_find("residual_sway")));
    csMetrics m4;
    cs_metrics_init(&m4, &m);
    d3.t = 0.4;
    cs_metrics_update(&m4, &m, &d3, 0.0);
    CHECK(isnan(cs_metric_value(&m4, cs_metric_find("settling_time"))), "ending before the drives: no settling time");
  }
  /* settling: the last state with sway >= 0.01 after 0.5 s */
  double tl = 0;
  for (int k = 0; k <= 10; k++) if (atan2(fabs(0.05 * sin(k)), 3) >= 0.01) tl = 0.1 * k;
  CHECK(fabs(cs_metric_value(&mt, cs_metric_find("settling_time")) - (tl - 0.5)) < 1e-12,
        "settling time %g, expected %g", cs_metric_value(&mt, cs_metric_find("settling_time")), tl - 0.5);
  CHECK(cs_metric_value(&mt, cs_metric_find("settled")) == (tl < 1.0 - 1e-9 ? 1.0 : 0.0), "settled flag");
  /* RMS over 1 s of 300 cos k (weights 0.1 for k = 0..9) */
  double sq = 0;
  for (int k = 0; k < 10; k++) sq += 0.1 * 300 * cos(k) * 300 * cos(k);
  CHECK(fabs(cs_metric_value(&mt, cs_metric_find("tdr4_rms")) - sqrt(sq)) < 1e-9, "RMS");
  /* friction energy: sum of 0.1 s_f qdot: joint 2 sf = -k, qd = 2 */
  double ef = 0;
  for (int k = 0; k < 10; k++) ef += 0.1 * (-k) * 2.0;
  CHECK(fabs(mt.friction_work[0] - ef) < 1e-12, "friction energy %g, expected %g", mt.friction_work[0], ef);
  CHECK(fabs(mt.friction_work[3] - 0.5 * 0.1 * 4 * 45) < 1e-12, "friction energy of joint 5 %g", mt.friction_work[3]);
  CHECK(fabs(mt.t_drive_end - 0.5) < 1e-15, "drive end %g", mt.t_drive_end);
  CHECK(fabs(mt.target_error - hypot(0.05 * sin(10.0), 3.0)) < 1e-12, "target error %g", mt.target_error);
  CHECK(mt.fsz_min == 5000 - 7000 && mt.fsz_min_support == 5 && fabs(mt.t_fsz_min - 1.0) < 1e-15,
        "support minimum %g at %d", mt.fsz_min, mt.fsz_min_support);
  CHECK(fabs(mt.max_tilt - 0.005) < 1e-15, "tilt %g", mt.max_tilt);
  CHECK(mt.samples == 11 && fabs(mt.t_end - 1.0) < 1e-15, "samples");

  /* the table of metric names and values agrees with the fields */
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    CHECK(in && in->name && in->unit && in->desc, "metric %d described", i);
    CHECK(isfinite(cs_metric_value(&mt, i)), "metric %s finite", in->name);
    CHECK(cs_metric_find(in->name) == i, "metric %s found", in->name);
  }
  CHECK(cs_metric_value(&mt, cs_metric_find("tdr5_peak")) == mt.tdr_peak[3], "tdr5");
  CHECK(cs_metric_find("no_such_metric") == -1, "unknown metric");
  csMetrics none;
  m.use_target = 0;
  cs_metrics_init(&none, &m);
  cs_metrics_update(&none, &m, &d, 0.0);
  CHECK(isnan(cs_metric_value(&none, cs_metric_find("target_error"))), "no target: does not apply");
  CHECK(cs_metric_info(CS_METRIC_COUNT) == NULL, "end of the table");

  /* each metric's kind: the friction-effect table's rows and absolute-only metrics */
  static const char *const head[] = {"max_sway", "residual_sway", "tdr2_peak", "tdr3_peak", "tdr4_peak",
                                     "tdr5_peak", "fsz_min", "rope_tension_peak"};
  for (size_t k = 0; k < sizeof head / sizeof *head; k++)
    CHECK(cs_metric_info(cs_metric_find(head[k]))->kind & CS_MK_HEAD, "%s is a headline metric", head[k]);
  static const char *const absolute[] = {"xl_end", "yl_end", "zl_end", "fsz_min_support", "t_max_sway",
                                         "settling_time", "fsz_min", "t_tdr2_peak", "len_ff5_peak"};
  for (size_t k = 0; k < sizeof absolute / sizeof *absolute; k++)
    CHECK((cs_metric_info(cs_metric_find(absolute[k]))->kind & ~CS_MK_HEAD) == CS_MK_ABS, "%s: absolute", absolute[k]);
  CHECK(cs_metric_info(CS_METRIC_tdr2_peak)->kind == CS_MK_HREL, "tdr2_peak: relative");
  CHECK(cs_metric_info(CS_METRIC_lifted_off)->kind == CS_MK_MARK && cs_metric_info(CS_METRIC_beyond_model)->kind == CS_MK_MARK,
        "the validity marks");
  /* the run above: fsz_min < 0 lifts off */
  CHECK(cs_metric_value(&mt, CS_METRIC_lifted_off) == 1, "fsz_min %g < 0 lifts off", mt.fsz_min);
  CHECK(cs_metric_value(&mt, CS_METRIC_t_tdr2_peak) == mt.pk[CS_PK_TDR].t_peak, "t_tdr2_peak");
  CHECK(mt.pk[CS_PK_TDR].peak == mt.tdr_peak[0], "the peak tracker's peak is the metric");

  /* a peak's length: a triangle 0 -> 1 -> 0 over [1, 3] sampled at 1 ms
   * is at or above half its height for 1 s; a sway over the limit is
   * beyond the model */
  csMetrics tri;
  cs_metrics_init(&tri, &m);
  memset(d.tdr, 0, sizeof d.tdr);
  for (int k = 0; k <= 4000; k++) {
    d.t = 1e-3 * k;
    d.tdr[0] = d.t < 1 || d.t > 3 ? 0 : 1 - fabs(d.t - 2);
    cs_metrics_update(&tri, &m, &d, k < 4000 ? 1e-3 : 0);
  }
  CHECK(fabs(cs_metric_value(&tri, CS_METRIC_len_tdr2_peak) - 1.0) < 1e-9, "triangle length %.12g",
        cs_metric_value(&tri, CS_METRIC_len_tdr2_peak));
  CHECK(fabs(cs_metric_value(&tri, CS_METRIC_t_tdr2_peak) - 2.0) < 1e-9, "triangle peak time %g",
        cs_metric_value(&tri, CS_METRIC_t_tdr2_peak));
  tri.max_sway = m.sway_limit * 1.01;
  tri.tip_margin = 0.5;
  CHECK(cs_metric_value(&tri, CS_METRIC_beyond_model) == 1, "a sway beyond metrics.sway_limit");
  tri.max_sway = m.sway_limit * 0.99;
  CHECK(cs_metric_value(&tri, CS_METRIC_beyond_model) == 0, "within the model");
  tri.tip_margin = -0.01;
  CHECK(cs_metric_value(&tri, CS_METRIC_beyond_model) == 1, "the centre of pressure outside the supports");
  return check_done("test_metrics");
}
