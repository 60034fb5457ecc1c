/* rig_experiments.c - the five classic LuGre experiments of the single-
 * mass rig (cranesim friction) written to a folder: steady state, presliding
 * hysteresis, frictional lag, stick-slip and break-away; and a chirp of the
 * velocity, a record to fit. */
#include "cs_rig.h"
#include "cs_rig_experiments.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>

#include "cs_files.h"
#include "cs_friction.h"

/* a sample writer: one CSV line per sample, optionally after a constant */
typedef struct {
  FILE *f;
  double extra;                  /* a column that stays constant through a run */
  int with_extra;
  const volatile int *cancel;    /* read at every sample */
} rig_writer;

static int rig_sample(void *user, const csRigSample *s) {
  rig_writer *w = user;
  if (w->cancel && *w->cancel) return CS_RIG_STOP_CANCEL;
  if (w->with_extra) fprintf(w->f, "%.10g,", w->extra);
  fprintf(w->f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", s->t, s->u, s->x, s->v, s->F, s->z);
  return ferror(w->f) ? 1 : 0;
}

/* open dir/name with its header */
static csStatus open_csv(csOut *o, const char *dir, const char *name, const char *header, csError *err) {
  csStatus s = cs_out_open_in(o, dir, name, err);
  if (s == CS_OK) fprintf(o->f, "%s\n", header);
  return s;
}

/* finish an experiment's file: kept when the experiment succeeded */
static csStatus close_csv(csOut *o, csStatus s, csError *err) {
  if (s != CS_OK) {
    cs_out_abort(o);
    return s;
  }
  return cs_out_commit(o, err);
}

/* steady state at 2 CS_RIG_STEADY_N speeds against the Stribeck curve
 * g(v) sgn v + sigma2 v */
static csStatus steady(const csRig *r, const char *dir, const volatile int *cancel, csRigReport *rep, csError *err) {
  csOut o;
  csStatus s = open_csv(&o, dir, "steady.csv", "v,F_sim,F_stribeck", err);
  if (s != CS_OK) return s;
  rep->steady_worst = 0.0;
  for (int i = -CS_RIG_STEADY_N; i <= CS_RIG_STEADY_N && s == CS_OK; i++) {
    if (i == 0) continue;
    double v = (i > 0 ? 1 : -1) * r->lugre.v_s * 1e-2 * pow(10.0, abs(i) / 10.0), fs;
    if ((s = cs_rig_steady(r, v, &fs, cancel, err)) != CS_OK) break;
    double fe = cs_lugre_steady(&r->lugre, v);
    rep->steady_worst = fmax(rep->steady_worst, fabs(fs - fe));
    fprintf(o.f, "%.10g,%.10g,%.10g\n", v, fs, fe);
  }
  return close_csv(&o, s, err);
}

static csStatus presliding(const csRig *r, const char *dir, int every, const volatile int *cancel, csRigReport *rep,
                           csError *err) {
  csOut o;
  csStatus s = open_csv(&o, dir, "presliding.csv", "t,u,x,v,F,z", err);
  if (s != CS_OK) return s;
  rig_writer w = {o.f, 0, 0, cancel};
  s = cs_rig_presliding(r, CS_RIG_PRE_RATIO, CS_RIG_PRE_TQ, rig_sample, &w, every, &rep->pre_xmax, &rep->pre_closure, &rep->pre_fpeak, err);
  return close_csv(&o, s, err);
}

static csStatus lag(const csRig *r, const char *dir, int every, const volatile int *cancel, csRigReport *rep,
                           csError *err) {
  csOut o;
  csStatus s = open_csv(&o, dir, "lag.csv", "omega,t,u,x,v,F,z", err);
  if (s != CS_OK) return s;
  static const double W[CS_RIG_LAG_N] = {1, 10, 25};
  for (int k = 0; s == CS_OK && k < CS_RIG_LAG_N; k++) {
    double area;
    rig_writer w = {o.f, W[k], 1, cancel};
    rep->lag_omega[k] = W[k];
    s = cs_rig_lag(r, CS_RIG_LAG_V0, W[k], CS_RIG_LAG_PERIODS, rig_sample, &w, every / 10 ? every / 10 : 1, &area, &rep->lag_width[k], err);
  }
  return close_csv(&o, s, err);
}

static csStatus stickslip(const csRig *r, const char *dir, int every, const volatile int *cancel, csRigReport *rep,
                           csError *err) {
  csOut o;
  csStatus s = open_csv(&o, dir, "stickslip.csv", "t,u,x,v,F,z", err);
  if (s != CS_OK) return s;
  rig_writer w = {o.f, 0, 0, cancel};
  s = cs_rig_stickslip(r, CS_RIG_STICKSLIP_S, rig_sample, &w, every, &rep->stick, &rep->slips, err);
  return close_csv(&o, s, err);
}

/* the chirp record: CS_RIG_CHIRP_S (20 s) of the velocity swept from
 * CS_RIG_CHIRP_F0 to _F1 (0.2 to 5 Hz), its amplitude from CS_RIG_CHIRP_A0
 * to _A1 (2 to 100) v_s */
static csStatus chirp(const csRig *r, const char *dir, int every, const volatile int *cancel, csError *err) {
  csOut o;
  csStatus s = open_csv(&o, dir, "chirp.csv", "t,u,x,v,F,z", err);
  if (s != CS_OK) return s;
  rig_writer w = {o.f, 0, 0, cancel};
  s = cs_rig_chirp(r, CS_RIG_CHIRP_S, CS_RIG_CHIRP_A0 * r->lugre.v_s, CS_RIG_CHIRP_A1 * r->lugre.v_s, CS_RIG_CHIRP_F0,
                   CS_RIG_CHIRP_F1, rig_sample, &w, every, err);
  return close_csv(&o, s, err);
}

/* break-away against the force rate, up to ~50 N/s: beyond that the
 * sigma1 zdot spike of the fast ramp, not the bristle lag, sets the peak */
static csStatus breakaway(const csRig *r, const char *dir, const volatile int *cancel, csRigReport *rep,
                          csError *err) {
  csOut o;
  csStatus s = open_csv(&o, dir, "breakaway.csv", "rate,F_breakaway", err);
  if (s != CS_OK) return s;
  for (int k = 0; s == CS_OK && k < CS_RIG_BREAK_N; k++) {
    double rate = 0.1 * pow(10.0, k / 3.0);
    rep->break_rate[k] = rate;
    s = cs_rig_breakaway(r, rate, &rep->break_force[k], cancel, err);
    if (s == CS_OK) fprintf(o.f, "%.10g,%.10g\n", rate, rep->break_force[k]);
  }
  return close_csv(&o, s, err);
}

csStatus cs_rig_experiments(const csRig *r, const char *dir, const volatile int *cancel, csRigReport *rep,
                            csError *err) {
  static const char *const FILES[] = {"steady.csv", "presliding.csv", "lag.csv", "stickslip.csv", "breakaway.csv",
                                      "chirp.csv"};
  int every = (int)lround(1e-3 / r->dt);
  if (every < 1) every = 1;
  csStatus s = CS_OK;
  char done[200] = "";
  for (int k = 0; k < 6 && s == CS_OK; k++) {
    if (cancel && *cancel)
      return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted; written: %s", done[0] ? done : "nothing");
    switch (k) {
      case 0: s = steady(r, dir, cancel, rep, err); break;
      case 1: s = presliding(r, dir, every, cancel, rep, err); break;
      case 2: s = lag(r, dir, every, cancel, rep, err); break;
      case 3: s = stickslip(r, dir, every, cancel, rep, err); break;
      case 4: s = breakaway(r, dir, cancel, rep, err); break;
      default: s = chirp(r, dir, every, cancel, err); break;
    }
    if (s == CS_ERR_CANCELLED && err) { /* say what is complete */
      size_t n = strlen(err->msg);
      snprintf(err->msg + n, sizeof err->msg - n, "; written: %s", done[0] ? done : "nothing");
    }
    if (s == CS_OK) snprintf(done + strlen(done), sizeof done - strlen(done), "%s%s", done[0] ? ", " : "", FILES[k]);
  }
  return s;
}
