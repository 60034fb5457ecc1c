/* simulate.c - `cranesim simulate` as a library call (cs_simulate.h): the
 * folder (new or overwritten, one writer, its reserve), the run with its
 * time series, and the closing files, metrics.csv, manifest.ini and
 * report.md, written whatever way the run ends. */
#include "cs_simulate.h"

#include <stdio.h>
#include <string.h>

#include "cs_report.h"
#include "cs_results.h"
#include "cs_sys.h"
#include "cs_timeseries.h"

void cs_integrator_desc(const csModel *m, char *buf, size_t size) {
  if (m->integrator == CS_INTEG_RK4) snprintf(buf, size, "rk4 dt %g s", m->dt);
  else snprintf(buf, size, "%s rtol %g atol %g", cs_integrator_name(m->integrator), m->rtol, m->atol);
}

/* manifest.ini (the folder closed) and report.md of a simulate folder */
static csStatus close_folder(csResults *res, const csSimulateSpec *spec, const csModel *m, const char *integ,
                             double wall, csStatus st, const csError *why, csError *err) {
  csManifest mf = {0};
  cs_manifest_set(&mf, "model", "%s", spec->model_file ? spec->model_file : "(the embedded default crane)");
  cs_manifest_set(&mf, "simulated", "%g s, %s", m->duration, integ);
  cs_manifest_set(&mf, "friction", "%s", m->friction ? "on" : "off");
  cs_manifest_set(&mf, "output_dt", "%g s", m->output_dt);
  cs_manifest_set(&mf, "initial", "%s", m->initial == CS_INIT_EQUILIBRIUM ? "equilibrium" : "unloaded");
  cs_manifest_set(&mf, "wall_time_s", "%.3f", wall);
  char reason[700] = "";
  csRunState state = CS_STATE_COMPLETE;
  if (st != CS_OK) {
    cs_error_format(why, reason, sizeof reason);
    state = st == CS_ERR_CANCELLED ? CS_STATE_INTERRUPTED : CS_STATE_FAILED;
  }
  csStatus s = cs_results_close(res, state, reason, &mf, err);
  return s == CS_OK ? cs_report_write(res->dir, err) : s;
}

/* the files of a finished (or failed, or interrupted) run: the time series
 * up to where it stopped, every row valid; the metrics saying how it ended.
 * When the time series cannot be written (a full disk), the folder's
 * reserve is given up so that metrics.csv and manifest.ini can still say
 * that the run failed and why. */
static csStatus write_files(csResults *res, const csSimulateSpec *spec, const csModel *m, const csSim *sim,
                            csTsWriter *w, const char *integ, double wall, csStatus st, const csError *run,
                            csError *err) {
  char path[1100];
  csStatus ws = cs_ts_close(w, 1, err);
  const csError *why = run;
  if (ws != CS_OK) {
    cs_results_free_reserve(res);
    why = err;
    st = ws;
  }
  csError e2;
  cs_error_clear(&e2);
  snprintf(path, sizeof path, "%s/metrics.csv", res->dir);
  csStatus ms = cs_write_metrics(path, cs_sim_metrics(sim), st == CS_OK ? run : why, &e2);
  csError me;
  cs_error_clear(&me);
  if (ms != CS_OK) me = e2; /* the manifest says why metrics.csv is missing */
  csStatus cs2 = close_folder(res, spec, m, integ, wall, ms != CS_OK && st == CS_OK ? ms : st,
                              ms != CS_OK && st == CS_OK ? &me : why, &e2);
  if (ms == CS_OK) ms = cs2;
  if (ws == CS_OK && ms != CS_OK) *err = e2, ws = ms;
  return ws;
}

csStatus cs_simulate_run(const csModel *m, const csSimulateSpec *spec, csSimulateReport *rep, csError *err) {
  memset(rep, 0, sizeof *rep);
  cs_integrator_desc(m, rep->integ, sizeof rep->integ);
  char path[1100];
  snprintf(path, sizeof path, "%s/timeseries.csv", spec->dir);
  csTsWriter *w = NULL;
  csSim *sim = NULL;
  csResults res;
  csResultsSpec rs = {"simulate", spec->owner, 0, spec->overwrite, CS_SIMULATE_RESERVE};
  int opened = 0;
  if ((opened = cs_results_open(&res, spec->dir, &rs, err) == CS_OK) == 0 ||
      cs_results_manifest(&res, CS_STATE_RUNNING, NULL, NULL, err) != CS_OK || !(w = cs_ts_open(path, err)) ||
      !(sim = cs_sim_create(m))) {
    if (w) cs_ts_close(w, 0, NULL);
    if (opened) cs_results_close(&res, CS_STATE_FAILED, err->msg, NULL, NULL);
    return err->code != CS_OK ? err->code : cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  }
  cs_sim_set_sampler(sim, cs_ts_sample, w);
  cs_sim_set_cancel(sim, spec->cancel);
  if (spec->progress) cs_sim_set_progress(sim, spec->progress, spec->user);
  if (spec->started) spec->started(spec->user, m, rep->integ);
  double t0 = cs_wall_clock();
  cs_error_clear(&rep->run_err);
  rep->run = cs_sim_run(sim, &rep->run_err);
  rep->wall = cs_wall_clock() - t0;
  cs_error_clear(&rep->files_err);
  rep->files = write_files(&res, spec, m, sim, w, rep->integ, rep->wall, rep->run, &rep->run_err, &rep->files_err);
  rep->metrics = *cs_sim_metrics(sim);
  rep->steps = cs_sim_steps(sim);
  rep->rhs_calls = cs_sim_rhs_calls(sim);
  cs_sim_free(sim);
  return CS_OK;
}
