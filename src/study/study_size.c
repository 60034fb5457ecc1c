/* study_size.c - what a study's run will write, in bytes, before it runs
 * (cranesim check and the --max-output refusal). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cs_results.h"
#include "cs_study.h"
#include "cs_timeseries.h"

double cs_estimate_study(const csStudy *st, char *what, size_t n) {
  if (what && n) what[0] = '\0';
  if (st->kind == CS_KIND_SWEEP) {
    int cases = cs_study_cases(st);
    double row = (st->naxes + CS_METRIC_COUNT) * CS_VALUE_BYTES + 200, ts = 0, rows = 0;
    int per_case = 0; /* the rows differ from case to case only when a sim.* setting is swept */
    for (int a = 0; a < st->naxes; a++) per_case |= strncmp(st->axis[a].param->name, "sim.", 4) == 0;
    int step = per_case && cases > 10000 ? cases / 10000 : 1; /* a sample of at most 10000 of them */
    for (int k = 0; st->timeseries && per_case && k < cases; k += step) {
      csModel m;
      csError e;
      if (cs_study_case_model(st, k, &m, &e) != CS_OK) continue;
      rows += cs_estimate_ts_rows(&m) * (k + step <= cases ? step : cases - k);
      cs_model_release(&m);
    }
    if (st->timeseries && !per_case) rows = cs_estimate_ts_rows(st->base) * cases;
    ts = rows * CS_TS_COUNT * CS_VALUE_BYTES;
    if (what && st->timeseries)
      snprintf(what, n, "cases/NNNNNN_timeseries.csv: %.4g rows in all over %d cases (timeseries = all)", rows, cases);
    else if (what)
      snprintf(what, n, "%d cases and their tables", cases);
    return ts + 3.0 * cases * row + 65536.0;
  }
  /* tune and fit: the history (every evaluation a line), the residuals of
   * every sample, the start's and the optimum's time series of a tune */
  int phases = st->opt.lsq ? 1 + st->nvars : st->opt.local >= 0 ? 2 : 1; /* lsq: Jacobian columns too */
  double evals = (double)st->opt.starts * st->opt.maxeval * phases;
  double hist = evals * ((st->nvars + st->ncons + 4) * CS_VALUE_BYTES + 40);
  double samples = 0;
  for (int r = 0; r < st->nrecords; r++) samples += (double)st->record[r].nrows * st->record[r].nch;
  double res = samples * 90.0, ts = st->kind == CS_KIND_TUNE ? 2 * cs_estimate_ts_rows(st->base) * CS_TS_COUNT * CS_VALUE_BYTES : 0;
  if (what) {
    if (ts >= hist && ts >= res)
      snprintf(what, n, "start_timeseries.csv and best_timeseries.csv: %.4g rows each", cs_estimate_ts_rows(st->base));
    else if (res >= hist)
      snprintf(what, n, "residuals.csv: %.4g samples", samples);
    else
      snprintf(what, n, "history.csv: up to %.4g evaluations", evals);
  }
  return hist + res + ts + 65536.0;
}
