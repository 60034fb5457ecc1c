/* cs_simulate.h - `cranesim simulate` as a library call: one model run
 * into its results folder (opened new or overwritten, locked, with a
 * reserve for the closing files), its time series, metrics.csv,
 * manifest.ini and report.md, whatever way the run ends.
 *
 *   csSimulateSpec spec = {dir, owner, model_file, overwrite, cancel, ...};
 *   csSimulateReport rep;
 *   csStatus s = cs_simulate_run(&model, &spec, &rep, &err);
 *
 * It never prints: the caller is told when the run starts and how it
 * progresses through the callbacks, and reads the outcome from rep. */
#ifndef CS_SIMULATE_H
#define CS_SIMULATE_H

#include <stddef.h>

#include "cs_metrics.h"
#include "cs_model.h"
#include "cs_sim.h"
#include "cs_status.h"

typedef struct {
  const char *dir;           /* the results folder */
  const char *owner;         /* whose folder it is: the model's name */
  const char *model_file;    /* for the manifest; NULL: the embedded crane */
  int overwrite;             /* a folder of another kind may be replaced */
  const volatile int *cancel; /* nonzero: stop (SIGINT), the valid part kept */
  /* called once the folder and the writer are ready, before the run */
  void (*started)(void *user, const csModel *m, const char *integ);
  csProgressTimeFn progress; /* the run's progress (may be NULL) */
  void *user;                /* for both */
} csSimulateSpec;

typedef struct {
  char integ[128];           /* "rk4 dt 1e-05 s" | "cvode rtol .. atol .." */
  csStatus run;              /* how the simulation ended (CS_OK, a failure,
                                CS_ERR_CANCELLED) */
  csError run_err;           /* why, when it did not end well */
  csStatus files;            /* CS_OK when timeseries.csv, metrics.csv,
                                manifest.ini and report.md were written */
  csError files_err;
  double wall;               /* s, the simulation's wall time */
  csMetrics metrics;         /* of the run, up to where it stopped */
  long steps, rhs_calls;
} csSimulateReport;

/* the folder's reserve for its closing files (a full disk) */
enum { CS_SIMULATE_RESERVE = 16 << 10 };

/* "rk4 dt 1e-05 s" or "cvode rtol 1e-06 atol 1e-08" */
void cs_integrator_desc(const csModel *m, char *buf, size_t size);

/* run m into spec->dir.  Returns an error (nothing run) when the folder,
 * the writer or the simulation cannot be set up; otherwise CS_OK with the
 * run's and the files' outcomes in rep. */
csStatus cs_simulate_run(const csModel *m, const csSimulateSpec *spec, csSimulateReport *rep, csError *err);

#endif
