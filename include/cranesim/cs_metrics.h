/* cs_metrics.h - crane metrics accumulated along a simulation.
 *
 * cs_metrics_update() is called once per integrator step with the data of
 * the step's start state (all forces consistent with it) and the weight w of
 * that state in time integrals (the step, 0 for the final state), so peaks
 * are resolved at the integrator step, not at the output sampling. */
#ifndef CS_METRICS_H
#define CS_METRICS_H

#include <math.h>

#include "cs_data.h"

/* one peak's time and width: the first time of the largest |signal| and the
 * time around it spent at or above half of it (the width at half height),
 * resolved at the integrator step.  The left edge comes from the samples
 * that are below every later one (a stack of at most CS_PEAK_STACK; when
 * it fills, every other one is dropped, so a long slow rise has its edge
 * to within the spacing of the samples kept) */
enum { CS_PEAK_STACK = 256 };
typedef struct {
  double peak, t_peak;       /* the largest |signal| and its first time */
  double left, right;        /* s, the edges at half height */
  int open;                  /* at or above half the peak since its time */
  double t_prev, v_prev;     /* the last sample */
  int n;                     /* the stack: times, values (increasing), and */
  double st_t[CS_PEAK_STACK], st_v[CS_PEAK_STACK]; /* the sample after each */
  double nx_t[CS_PEAK_STACK], nx_v[CS_PEAK_STACK];
} csPeak;

/* the peaks that carry a time and a width: sway, the drives, the
 * friction of the joints, the rope */
enum { CS_PK_SWAY, CS_PK_TDR, CS_PK_SF = CS_PK_TDR + CS_ND, CS_PK_ROPE = CS_PK_SF + CS_ND, CS_NPEAK };

typedef struct {
  double max_sway;          /* rad, largest rope angle from the vertical */
  double t_max_sway;        /* s, when it occurred */
  double residual_sway;     /* rad, largest sway in the window after the
                               last drive has stopped */
  double residual_radial;   /* rad, its largest component in the boom's
                               vertical plane (the load swinging out and in) */
  double residual_tangential; /* rad, and across it (swinging sideways) */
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
  double tip_margin;        /* m, smallest distance of the vertical support
                               forces' centre of pressure inside the support
                               polygon (< 0: the load moment exceeds the
                               restoring moment about that edge) */
  double sway_limit;        /* rad, metrics.sway_limit of the model */
  double residual_window;   /* s, metrics.residual_window of the model */
  int nhull;                /* the support polygon (chassis x, y), counter- */
  double hull[CS_NS][2];    /* clockwise */
  csPeak pk[CS_NPEAK];      /* time and width of the peaks */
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


/* v, a metric of the residual window after the last drive stops; NaN
 * (does not apply) when the run ended before the window did: a shorter
 * window would score a motion that ends later as better */
static inline double cs_metrics_in_window(const csMetrics *mt, double v) {
  double e = mt->t_drive_end + mt->residual_window;
  return mt->t_end >= e - 1e-9 * fmax(1.0, fabs(e)) ? v : NAN;
}

/* The scalar metrics, in the order of metrics.csv, summary.csv and the
 * README's table: X(name, unit, kind, description, value), where kind
 * says how a change of it is read (REL: relative and absolute, ABS: only
 * absolute, for positions, indices, times and signed margins; MARK: a 0/1
 * validity mark; H...: a headline metric, a row of the friction-effect
 * table), and value is an
 * expression of mt (const csMetrics *) and T (the integrated time, s; 1 when
 * nothing was integrated).  Adding a metric is one line here (and, for a
 * new quantity, its accumulation in cs_metrics_update).  A value that does
 * not apply (no target set) is NaN and written as an empty cell. */
#define CS_METRIC_LIST(X)                                                                    \
  X(max_sway, "rad", HREL, "largest rope angle from the vertical", mt->max_sway)                   \
  X(t_max_sway, "s", ABS, "time of the largest sway", mt->t_max_sway)                             \
  X(residual_sway, "rad", HREL, "largest sway within metrics.residual_window after the last drive stops", \
    cs_metrics_in_window(mt, mt->residual_sway))                                             \
  X(residual_sway_radial, "rad", REL, "largest residual sway in the boom's vertical plane (out and in: the slew's centrifugal part)", \
    cs_metrics_in_window(mt, mt->residual_radial))                                           \
  X(residual_sway_tangential, "rad", REL, "largest residual sway across the boom's vertical plane (sideways: what a slew excites directly)", \
    cs_metrics_in_window(mt, mt->residual_tangential))                                       \
  X(settling_time, "s", HABS, "time after the last drive stops until the sway stays below metrics.settle_threshold", \
    mt->t_end >= mt->t_drive_end ? fmax(0.0, mt->t_last_above - mt->t_drive_end) : NAN)      \
  X(settled, "-", MARK, "1 if the sway was below the threshold at the end, else 0",                \
    mt->t_last_above < mt->t_end ? 1.0 : 0.0)                                                \
  X(tdr2_peak, "N m", HREL, "peak |drive torque| of the slew (joint 2)", mt->tdr_peak[0])          \
  X(tdr3_peak, "N m", HREL, "peak |drive torque| of the boom (joint 3)", mt->tdr_peak[1])          \
  X(tdr4_peak, "N m", HREL, "peak |drive torque| of the jib (joint 4)", mt->tdr_peak[2])           \
  X(tdr5_peak, "N", HREL, "peak |drive force| of the telescope (joint 5)", mt->tdr_peak[3])        \
  X(tdr2_rms, "N m", REL, "RMS drive torque of joint 2 over the run", sqrt(mt->tdr_sq[0] / T))    \
  X(tdr3_rms, "N m", REL, "RMS drive torque of joint 3 over the run", sqrt(mt->tdr_sq[1] / T))    \
  X(tdr4_rms, "N m", REL, "RMS drive torque of joint 4 over the run", sqrt(mt->tdr_sq[2] / T))    \
  X(tdr5_rms, "N", REL, "RMS drive force of joint 5 over the run", sqrt(mt->tdr_sq[3] / T))       \
  X(tf2_peak, "N m", REL, "peak |friction torque| of joint 2", mt->sf_peak[0])                    \
  X(tf3_peak, "N m", REL, "peak |friction torque| of joint 3", mt->sf_peak[1])                    \
  X(tf4_peak, "N m", REL, "peak |friction torque| of joint 4", mt->sf_peak[2])                    \
  X(ff5_peak, "N", REL, "peak |friction force| of joint 5", mt->sf_peak[3])                       \
  X(ef2, "J", REL, "friction energy of joint 2 (integral of t_f qdot)", mt->friction_work[0])     \
  X(ef3, "J", REL, "friction energy of joint 3", mt->friction_work[1])                            \
  X(ef4, "J", REL, "friction energy of joint 4", mt->friction_work[2])                            \
  X(ef5, "J", REL, "friction energy of joint 5", mt->friction_work[3])                            \
  X(rope_tension_peak, "N", HREL, "peak rope tension", mt->rope_peak)                              \
  X(slack_time, "s", ABS, "time with a slack rope", mt->slack_time)                               \
  X(fsz_min, "N", HABS, "smallest vertical support force (< 0: would lift off)", mt->fsz_min)      \
  X(fsz_min_support, "-", ABS, "support of the smallest force (1-4 wheels, 5-6 outriggers)",      \
    mt->fsz_min_support)                                                                     \
  X(t_fsz_min, "s", ABS, "time of the smallest support force", mt->t_fsz_min)                     \
  X(max_tilt, "rad", REL, "largest chassis tilt sqrt(theta1^2 + phi1^2)", mt->max_tilt)           \
  X(xl_end, "m", ABS, "load x at the end", mt->final_load[0])                                     \
  X(yl_end, "m", ABS, "load y at the end", mt->final_load[1])                                     \
  X(zl_end, "m", ABS, "load z at the end", mt->final_load[2])                                     \
  X(target_error, "m", ABS, "distance of the final load position to metrics.target_x/y/z (with metrics.target = on)", \
    mt->target_error)                                                                        \
  X(t_drive_end, "s", ABS, "when the last drive move ends", mt->t_drive_end)                      \
  X(t_end, "s", ABS, "time reached", mt->t_end)                                                   \
  X(steps, "-", REL, "integrator steps taken", (double)(mt->samples > 0 ? mt->samples - 1 : 0))   \
  X(sway_end, "rad", REL, "sway at the end", mt->sway_end)                                        \
  X(tilt_end, "rad", REL, "chassis tilt at the end", mt->tilt_end)                              \
  X(lifted_off, "-", MARK, "1 if a support force went below 0 (the support would lift off), else 0", \
    mt->fsz_min < 0 ? 1.0 : 0.0)                                                             \
  X(tip_margin, "m", HABS, "smallest distance of the support forces' centre of pressure inside the support polygon (< 0: would tip)", \
    mt->tip_margin)                                                                          \
  X(beyond_model, "-", MARK, "1 if tip_margin < 0 (the crane would tip) or max_sway > metrics.sway_limit, else 0", \
    mt->tip_margin < 0 || mt->max_sway > mt->sway_limit ? 1.0 : 0.0)                         \
  CS_PEAK_METRICS_(X, max_sway, CS_PK_SWAY, "the largest sway")                             \
  CS_PEAK_METRICS_(X, tdr2_peak, CS_PK_TDR + 0, "the peak slew drive torque")               \
  CS_PEAK_METRICS_(X, tdr3_peak, CS_PK_TDR + 1, "the peak boom drive torque")               \
  CS_PEAK_METRICS_(X, tdr4_peak, CS_PK_TDR + 2, "the peak jib drive torque")                \
  CS_PEAK_METRICS_(X, tdr5_peak, CS_PK_TDR + 3, "the peak telescope drive force")           \
  CS_PEAK_METRICS_(X, tf2_peak, CS_PK_SF + 0, "the peak friction torque of joint 2")        \
  CS_PEAK_METRICS_(X, tf3_peak, CS_PK_SF + 1, "the peak friction torque of joint 3")        \
  CS_PEAK_METRICS_(X, tf4_peak, CS_PK_SF + 2, "the peak friction torque of joint 4")        \
  CS_PEAK_METRICS_(X, ff5_peak, CS_PK_SF + 3, "the peak friction force of joint 5")         \
  CS_PEAK_METRICS_(X, rope_tension_peak, CS_PK_ROPE, "the peak rope tension")

/* the time of a peak (t_max_sway is the first metric: it has only its
 * length here) and its length: the time around it at or above half of it */
#define CS_PEAK_TIME_(X, name, k, what) X(t_##name, "s", ABS, "time of " what, mt->pk[k].t_peak)
#define CS_PEAK_LEN_(X, name, k, what)                                                       \
  X(len_##name, "s", ABS, "length of " what ": time around it at or above half of it", cs_peak_length(&mt->pk[k]))
#define CS_PEAK_METRICS_(X, name, k, what) CS_PEAK_TIME_IF_##name(X, name, k, what) CS_PEAK_LEN_(X, name, k, what)
#define CS_PEAK_TIME_IF_max_sway(X, name, k, what)
#define CS_PEAK_TIME_IF_tdr2_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_tdr3_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_tdr4_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_tdr5_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_tf2_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_tf3_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_tf4_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_ff5_peak CS_PEAK_TIME_
#define CS_PEAK_TIME_IF_rope_tension_peak CS_PEAK_TIME_

/* how a metric's change is read (the kind of CS_METRIC_LIST) */
enum { CS_MK_REL = 0, CS_MK_ABS = 1, CS_MK_MARK = 2, CS_MK_HEAD = 8,
       CS_MK_HREL = CS_MK_REL | CS_MK_HEAD, CS_MK_HABS = CS_MK_ABS | CS_MK_HEAD };

/* the width of a peak at half its height, s */
double cs_peak_length(const csPeak *p);

/* CS_METRIC_max_sway, ... and CS_METRIC_COUNT */
#define CS_METRIC_ENUM_(name, unit, kind, desc, value) CS_METRIC_##name,
enum { CS_METRIC_LIST(CS_METRIC_ENUM_) CS_METRIC_COUNT };
#undef CS_METRIC_ENUM_

typedef struct {
  const char *name;   /* column name, e.g. "tdr2_peak" */
  const char *unit;   /* SI unit */
  const char *desc;   /* one line */
  int kind;           /* CS_MK_REL, _ABS or _MARK, | CS_MK_HEAD for a headline */
} csMetricInfo;

/* the description of metric i, NULL past the end */
const csMetricInfo *cs_metric_info(int i);
/* the value of metric i (NaN: does not apply) */
double cs_metric_value(const csMetrics *mt, int i);
/* the index of a metric by name, -1 if there is none */
int cs_metric_find(const char *name);

#endif
