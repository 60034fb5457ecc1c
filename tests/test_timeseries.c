/* test_timeseries.c - the time series and metrics writers: required
 * columns, one row per sample, no non-finite value, atomic files, failure
 * recorded in metrics.csv. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "cs_files.h"
#include "cs_results.h"
#include "cs_timeseries.h"
#include "cs_sim.h"

int main(void) {
  static csModel m;
  cs_model_default(&m);
  m.friction = 0;
  m.duration = 0.2;
  m.dt = 1e-3;
  m.output_dt = 0.05;
  cs_model_finalize(&m, NULL);
  char dir[] = "/tmp/cs_test_outXXXXXX";
  CHECK(mkdtemp(dir) != NULL, "temp dir");
  char path[512], sub[256];
  snprintf(sub, sizeof sub, "%s/a/b", dir);
  csError err;
  CHECK(cs_mkdir_p(sub, &err) == CS_OK, "mkdir -p");
  snprintf(path, sizeof path, "%s/timeseries.csv", sub);

  csTsWriter *w = cs_ts_open(path, &err);
  CHECK(w != NULL, "open");
  char tmp[600];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  CHECK(access(path, F_OK) != 0 && access(tmp, F_OK) == 0, "written under a temporary name");
  csSim *s = cs_sim_create(&m);
  cs_sim_set_sampler(s, cs_ts_sample, w);
  CHECK(cs_sim_run(s, &err) == CS_OK, "run");
  CHECK(cs_ts_close(w, 1, &err) == CS_OK && access(path, F_OK) == 0 && access(tmp, F_OK) != 0,
        "renamed into place");

  /* header: the columns the issue names, in order */
  static const char *const req[] = {
      "t", "x1", "y1", "z1", "psi1", "theta1", "phi1", "psi2", "psi3", "psi4", "z5", "xl", "yl",
      "zl", "sway", "tdr2", "tdr3", "tdr4", "tdr5", "tf2", "tf3", "tf4", "ff5", "rope_tension",
      "fs1z", "fs2z", "fs3z", "fs4z", "fs5z", "fs6z", "energy"};
  FILE *f = fopen(path, "r");
  char line[8192];
  CHECK(fgets(line, sizeof line, f) != NULL, "header");
  char *save, *tok = strtok_r(line, ",\n", &save);
  size_t k = 0;
  int ok = 1;
  for (; tok && k < sizeof req / sizeof *req; k++, tok = strtok_r(NULL, ",\n", &save))
    ok &= strcmp(tok, req[k]) == 0;
  CHECK(ok && k == sizeof req / sizeof *req, "required columns in order");
  int rows = 0, finite = 1, ncol_ok = 1;
  while (fgets(line, sizeof line, f)) {
    int cols = 0;
    for (tok = strtok_r(line, ",\n", &save); tok; tok = strtok_r(NULL, ",\n", &save), cols++)
      finite &= isfinite(strtod(tok, NULL)) != 0;
    ncol_ok &= cols == CS_TS_COUNT;
    rows++;
  }
  fclose(f);
  CHECK(rows == 5, "%d rows for 0.2 s at 0.05 s", rows);
  CHECK(finite && ncol_ok, "all values finite, every row complete");

  /* metrics.csv of a failed run says so and why */
  csError run;
  cs_error_set(&run, CS_ERR_DIVERGED, "sim.dt", "diverged at t = 1 s");
  snprintf(path, sizeof path, "%s/metrics.csv", sub);
  CHECK(cs_write_metrics(path, cs_sim_metrics(s), &run, &err) == CS_OK, "metrics written");
  f = fopen(path, "r");
  int status_failed = 0, reason = 0;
  while (fgets(line, sizeof line, f)) {
    status_failed |= strncmp(line, "status,failed", 13) == 0;
    reason |= strncmp(line, "reason,", 7) == 0 && strstr(line, "diverged") != NULL;
    CHECK(strstr(line, "nan") == NULL && strstr(line, "inf,") == NULL, "no NaN/Inf: %s", line);
  }
  fclose(f);
  CHECK(status_failed && reason, "failure and its reason recorded");
  cs_sim_free(s);
  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  CHECK(system(cmd) == 0, "cleanup");
  return check_done("test_timeseries");
}
