/* test_batch.c - the batch driver: tables bit-identical for 1 and 2
 * threads, resume after an interruption gives the same tables, failing
 * cases are recorded and the others go on, folders are never overwritten. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "cs_batch.h"
#include "cs_stats.h"

static char *slurp(const char *path) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *b = calloc(1, (size_t)n + 1);
  if (fread(b, 1, (size_t)n, f) != (size_t)n) b[0] = '\0';
  fclose(f);
  return b;
}

static int same_file(const char *a, const char *b) {
  char *x = slurp(a), *y = slurp(b);
  int same = x && y && strcmp(x, y) == 0;
  free(x);
  free(y);
  return same;
}

static int same_tables(const char *d1, const char *d2) {
  static const char *const t[] = {"summary.csv", "compare.csv", "compare.md"};
  int ok = 1;
  for (int i = 0; i < 3; i++) {
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/%s", d1, t[i]);
    snprintf(b, sizeof b, "%s/%s", d2, t[i]);
    ok &= same_file(a, b);
  }
  return ok;
}

static int count_lines(const char *path, const char *pat) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  char line[16384];
  int n = 0;
  while (fgets(line, sizeof line, f)) n += strstr(line, pat) != NULL;
  fclose(f);
  return n;
}

int main(void) {
  char root[] = "/tmp/cs_test_batchXXXXXX";
  CHECK(mkdtemp(root) != NULL, "temp dir");
  char d1[256], d2[256], d3[256], path[512];
  snprintf(d1, sizeof d1, "%s/t1", root);
  snprintf(d2, sizeof d2, "%s/t2", root);
  snprintf(d3, sizeof d3, "%s/resumed", root);
  csStudy *st;
  csError err;
  CHECK(cs_study_load("tests/data/studies/batch.ini", &st, &err) == CS_OK, "load: %s", err.msg);
  CHECK(cs_study_cases(st) == 12, "12 cases");

  /* 1 thread and 2 threads */
  csBatchOptions o = {0};
  csBatchReport r1, r2;
  o.threads = 1;
  o.out = d1;
  CHECK(cs_batch_run(st, &o, &r1, &err) == CS_OK, "run 1 thread: %s", err.msg);
  o.threads = 2;
  o.out = d2;
  CHECK(cs_batch_run(st, &o, &r2, &err) == CS_OK, "run 2 threads: %s", err.msg);
  CHECK(r1.done == 12 && r2.done == 12, "all cases done");
  CHECK(same_tables(d1, d2), "tables differ between 1 and 2 threads");
  NOTE("12 cases: %.2f s on 1 thread, %.2f s on %d threads", r1.wall, r2.wall, r2.threads);

  /* the failing cases: recorded with their reason, the rest went on */
  CHECK(r1.failed == 3, "3 failed cases (friction on at dt 1e-4), got %d", r1.failed);
  snprintf(path, sizeof path, "%s/summary.csv", d1);
  CHECK(count_lines(path, ",failed,\"") == 3 && count_lines(path, ",ok,") == 9, "summary statuses");
  CHECK(count_lines(path, ",failed,\"sim.dt: ") == 3, "the reason names the step");
  snprintf(path, sizeof path, "%s/compare.md", d1);
  CHECK(count_lines(path, "| on | ") == 3 && count_lines(path, "| sim.dt: ") == 3 && count_lines(path, "## point") == 0 &&
            count_lines(path, "## Friction effect") == 1,
        "compare.md: the friction-effect table and the 3 failed cases with their parameters, no per-point blocks");
  snprintf(path, sizeof path, "%s/compare.csv", d1);
  CHECK(count_lines(path, ",max_sway,") == 6 && count_lines(path, "nan") == 0, "compare.csv rows, no NaN");
  snprintf(path, sizeof path, "%s/cases/000000_timeseries.csv", d1);
  CHECK(access(path, F_OK) == 0, "time series per case");
  snprintf(path, sizeof path, "%s/manifest.ini", d1);
  CHECK(count_lines(path, "state = complete") == 1 && count_lines(path, "failed = 3") == 1 &&
        count_lines(path, "threads = 1") == 1, "manifest");

  /* never overwrite: the same folder again without --resume */
  o.out = d1;
  CHECK(cs_batch_run(st, &o, &r1, &err) == CS_ERR_EXISTS, "existing folder refused");

  /* an interrupted run: a cancel before any case, then some cases removed
   * as if killed mid-way; --resume runs only the missing ones */
  volatile int cancel = 1;
  o.out = d3;
  o.cancel = &cancel;
  csBatchReport r3;
  CHECK(cs_batch_run(st, &o, &r3, &err) == CS_ERR_CANCELLED && r3.done == 0, "cancelled run");
  snprintf(path, sizeof path, "%s/manifest.ini", d3);
  CHECK(count_lines(path, "state = interrupted") == 1, "manifest says interrupted");
  cancel = 0;
  o.resume = 1;
  CHECK(cs_batch_run(st, &o, &r3, &err) == CS_OK && r3.done == 12 && r3.resumed == 0, "resume from nothing");
  for (int k = 3; k < 12; k += 2) {
    snprintf(path, sizeof path, "%s/cases/%06d.csv", d3, k);
    remove(path);
  }
  snprintf(path, sizeof path, "%s/summary.csv", d3);
  remove(path);
  CHECK(cs_batch_run(st, &o, &r3, &err) == CS_OK, "resume: %s", err.msg);
  CHECK(r3.resumed == 7 && r3.done == 12, "resumed %d, done %d", r3.resumed, r3.done);
  CHECK(same_tables(d1, d3), "a resumed run ends with the same tables");
  cs_study_free(st);

  /* --resume of a folder whose study has changed is refused */
  CHECK(cs_study_load("tests/data/studies/grid.ini", &st, &err) == CS_OK, "grid");
  CHECK(cs_batch_run(st, &o, &r3, &err) == CS_ERR_INVALID && strstr(err.msg, "changed"), "changed study: %s", err.msg);
  o.out = root; /* a folder without a manifest, of files cranesim did not write */
  CHECK(cs_batch_run(st, &o, &r3, &err) == CS_ERR_EXISTS && strstr(err.msg, "cranesim did not write"),
        "nothing to resume: %s", err.msg);
  cs_study_free(st);

  /* Spearman's rho on known cases */
  {
    double x[5] = {1, 2, 3, 4, 5}, up[5] = {1, 4, 9, 16, 100}, down[5] = {5, 4, 3, 2, 1};
    double flat[5] = {2, 2, 2, 2, 2}, tie[5] = {1, 2, 2, 3, 4};
    CHECK(fabs(cs_spearman(x, up, 5) - 1) < 1e-15, "monotone: rho = 1");
    CHECK(fabs(cs_spearman(x, down, 5) + 1) < 1e-15, "reversed: rho = -1");
    CHECK(isnan(cs_spearman(x, flat, 5)), "constant: undefined");
    CHECK(fabs(cs_spearman(x, tie, 5) - 0.9746794344808963) < 1e-12, "ties averaged: %g", cs_spearman(x, tie, 5));
  }

  /* a sampled study writes the sensitivity table: the unloaded start drops
   * the load, so the peak rope tension grows with the mass; the bearing
   * spacing of joint 2 (friction off) changes nothing */
  {
    char d4[300];
    snprintf(d4, sizeof d4, "%s/sens", root);
    CHECK(cs_study_load("tests/data/studies/sens.ini", &st, &err) == CS_OK, "sens: %s", err.msg);
    csBatchOptions os = {0};
    os.out = d4;
    csBatchReport rs;
    CHECK(cs_batch_run(st, &os, &rs, &err) == CS_OK && rs.done == 12, "sens run: %s", err.msg);
    snprintf(path, sizeof path, "%s/sensitivity.csv", d4);
    FILE *f = fopen(path, "r");
    double rho_mass = 0, rho_a = 1;
    int have_a = 0;
    char line[512];
    while (f && fgets(line, sizeof line, f)) {
      if (strncmp(line, "rope_tension_peak,load.mass,", 28) == 0) rho_mass = strtod(line + 28, NULL);
      if (strncmp(line, "rope_tension_peak,joint2.a,", 27) == 0) {
        have_a = 1;
        rho_a = line[27] == ',' ? 0 : strtod(line + 27, NULL);
      }
    }
    if (f) fclose(f);
    NOTE("sensitivity of the peak rope tension: %.3f to load.mass, %.3f to joint2.a", rho_mass, rho_a);
    CHECK(rho_mass > 0.9, "peak rope tension must rank with the load mass (%g)", rho_mass);
    CHECK(have_a && fabs(rho_a) < 0.7, "joint2.a without friction has no monotone effect (%g)", rho_a);
    snprintf(path, sizeof path, "%s/sensitivity.md", d4);
    CHECK(count_lines(path, "| rope_tension_peak |") == 1, "sensitivity.md");
    cs_study_free(st);
  }

  char cmd[300];
  snprintf(cmd, sizeof cmd, "rm -rf %s", root);
  CHECK(system(cmd) == 0, "cleanup");
  return check_done("test_batch");
}
