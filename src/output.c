/* output.c - time series and metrics as CSV, written atomically. */
#include "cs_output.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "cs_dyn.h"
#include "cs_version.h"

#ifndef CS_GIT
#define CS_GIT "unknown"
#endif

const char *cs_build_commit(void) { return CS_GIT; }

double cs_wall_clock(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void cs_write_pair_cells(FILE *csv, FILE *md, int has_a, double a, int has_b,
                         double b, int ref_is_b) {
  if (has_a) { fprintf(csv, "%.10g", a); fprintf(md, " %.6g |", a); } else fprintf(md, " – |");
  fprintf(csv, ",");
  if (has_b) { fprintf(csv, "%.10g", b); fprintf(md, " %.6g |", b); } else fprintf(md, " – |");
  fprintf(csv, ",");
  if (has_a && has_b) {
    double diff = ref_is_b ? a - b : b - a, ref = ref_is_b ? b : a;
    fprintf(csv, "%.10g,", diff);
    fprintf(md, " %.4g |", diff);
    if (ref != 0.0) {
      fprintf(csv, "%.10g", diff / fabs(ref));
      fprintf(md, " %+.1f %% |", 100 * diff / fabs(ref));
    } else {
      fprintf(md, " – |");
    }
  } else {
    fprintf(csv, ",");
    fprintf(md, " – | – |");
  }
  fprintf(csv, "\n");
  fprintf(md, "\n");
}

csStatus cs_write_manifest(const char *dir, int n, const char *const *keys,
                           const char *const *values, csError *err) {
  char path[600], host[128] = "unknown", date[64];
  snprintf(path, sizeof path, "%s/manifest.ini", dir);
  gethostname(host, sizeof host - 1);
  time_t t = time(NULL);
  strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", gmtime(&t));
  FILE *f = cs_file_begin(path, err);
  if (!f) return CS_ERR_IO;
  fprintf(f, "[run]\nprogram = cranesim %s\ncommit = %s\nhost = %s\nupdated = %s\n",
          CS_VERSION, CS_GIT, host, date);
  for (int i = 0; i < n; i++) fprintf(f, "%s = %s\n", keys[i], values[i]);
  return cs_file_commit(f, path, err);
}

csStatus cs_mkdir_p(const char *path, csError *err) {
  char buf[512];
  snprintf(buf, sizeof buf, "%s", path);
  for (char *p = buf + 1;; p++) {
    if (*p == '/' || *p == '\0') {
      char c = *p;
      *p = '\0';
      if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return cs_error_set(err, CS_ERR_IO, "", "cannot create directory %s: %s",
                            buf, strerror(errno));
      *p = c;
      if (c == '\0') break;
    }
  }
  return CS_OK;
}

FILE *cs_file_begin(const char *path, csError *err) {
  char tmp[600];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "w");
  if (!f) cs_error_set(err, CS_ERR_IO, "", "cannot write %s: %s", tmp, strerror(errno));
  return f;
}

csStatus cs_file_commit(FILE *f, const char *path, csError *err) {
  char tmp[600];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  int bad = ferror(f);
  if (fclose(f) != 0 || bad) {
    remove(tmp);
    return cs_error_set(err, CS_ERR_IO, "", "writing %s failed", path);
  }
  if (rename(tmp, path) != 0)
    return cs_error_set(err, CS_ERR_IO, "", "cannot rename %s: %s", tmp,
                        strerror(errno));
  return CS_OK;
}

/* ---- time series ------------------------------------------------------------ */

static const char *const COLS[] = {
    "t",      "x1",     "y1",     "z1",     "psi1",   "theta1", "phi1",
    "psi2",   "psi3",   "psi4",   "z5",     "xl",     "yl",     "zl",
    "sway",   "tdr2",   "tdr3",   "tdr4",   "tdr5",   "tf2",    "tf3",
    "tf4",    "ff5",    "rope_tension",     "fs1z",   "fs2z",   "fs3z",
    "fs4z",   "fs5z",   "fs6z",   "energy", "xp",     "yp",     "zp",
    "psi2_ref", "psi3_ref", "psi4_ref", "z5_ref"};
enum { NCOLS = (int)(sizeof COLS / sizeof COLS[0]) };

int cs_ts_columns(void) { return NCOLS; }
const char *cs_ts_column(int i) { return i >= 0 && i < NCOLS ? COLS[i] : NULL; }

struct csTsWriter {
  FILE *f;
  char path[512];
  int bad;           /* a non-finite value was met */
};

csTsWriter *cs_ts_open(const char *path, csError *err) {
  csTsWriter *w = calloc(1, sizeof *w);
  if (!w) {
    cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    return NULL;
  }
  snprintf(w->path, sizeof w->path, "%s", path);
  w->f = cs_file_begin(path, err);
  if (!w->f) {
    free(w);
    return NULL;
  }
  for (int i = 0; i < NCOLS; i++) fprintf(w->f, "%s%s", i ? "," : "", COLS[i]);
  fputc('\n', w->f);
  return w;
}

void cs_ts_values(const csModel *m, const csData *d, double *v) {
  int k = 0;
  v[k++] = d->t;
  for (int i = 0; i < CS_NQ; i++) v[k++] = d->y[i];
  v[k++] = cs_metrics_sway(d);
  for (int j = 0; j < CS_ND; j++) v[k++] = d->tdr[j];
  for (int j = 0; j < CS_ND; j++) v[k++] = d->sf[j];
  v[k++] = d->rope_tension;
  for (int i = 0; i < CS_NS; i++) v[k++] = d->support_force[i][2];
  v[k++] = cs_energy(m, d, d->y);
  for (int r = 0; r < 3; r++) v[k++] = d->tip[r];
  for (int j = 0; j < CS_ND; j++) v[k++] = d->qref[j];
}

int cs_ts_sample(void *writer, const csModel *m, const csData *d) {
  csTsWriter *w = writer;
  double v[NCOLS];
  int k = NCOLS;
  cs_ts_values(m, d, v);
  for (int i = 0; i < k; i++) {
    if (!isfinite(v[i])) {
      w->bad = 1;
      return 1;
    }
    fprintf(w->f, "%s%.10g", i ? "," : "", v[i]);
  }
  fputc('\n', w->f);
  return ferror(w->f) ? 1 : 0;
}

csStatus cs_ts_close(csTsWriter *w, int keep, csError *err) {
  csStatus st = CS_OK;
  if (keep) {
    st = cs_file_commit(w->f, w->path, err);
  } else {
    char tmp[600];
    fclose(w->f);
    snprintf(tmp, sizeof tmp, "%s.tmp", w->path);
    remove(tmp);
  }
  free(w);
  return st;
}

/* ---- metrics ------------------------------------------------------------------ */

csStatus cs_write_metrics(const char *path, const csModel *m,
                          const csMetrics *mt, const csError *run_err,
                          csError *err) {
  FILE *f = cs_file_begin(path, err);
  if (!f) return CS_ERR_IO;
  int failed = run_err && run_err->code != CS_OK;
  fprintf(f, "name,value,unit,description\n");
  fprintf(f, "status,%s,-,ok or failed\n", failed ? "failed" : "ok");
  if (failed) {
    char msg[700];
    cs_error_format(run_err, msg, sizeof msg);
    for (char *p = msg; *p; p++)
      if (*p == '"') *p = '\'';
    fprintf(f, "reason,\"%s\",-,%s\n", msg, cs_status_name(run_err->code));
  }
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    double v = cs_metric_value(mt, m, i);
    if (isfinite(v))
      fprintf(f, "%s,%.10g,%s,%s\n", in->name, v, in->unit, in->desc);
    else
      fprintf(f, "%s,,%s,%s (does not apply)\n", in->name, in->unit, in->desc);
  }
  return cs_file_commit(f, path, err);
}
