/* results.c - metrics.csv, manifest.ini and comparison cells. */
#include "cs_results.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

#include "cs_files.h"
#include "cs_sys.h"
#include "cs_version.h"

void cs_results_dir(char *buf, size_t size, const char *out, const char *name) {
  if (out) snprintf(buf, size, "%s", out);
  else snprintf(buf, size, "results/%s", name);
}

csStatus cs_write_metrics(const char *path, const csMetrics *mt,
                          const csError *run_err, csError *err) {
  csOut o;
  csStatus s = cs_out_open(&o, path, err);
  if (s != CS_OK) return s;
  FILE *f = o.f;
  int failed = run_err && run_err->code != CS_OK;
  fprintf(f, "name,value,unit,description\n");
  fprintf(f, "status,%s,-,ok or failed\n", failed ? "failed" : "ok");
  if (failed) {
    char msg[700];
    cs_error_format(run_err, msg, sizeof msg);
    fprintf(f, "reason,");
    cs_csv_text(f, msg);
    fprintf(f, ",-,%s\n", cs_status_name(run_err->code));
  }
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    const csMetricInfo *in = cs_metric_info(i);
    double v = cs_metric_value(mt, i);
    if (isfinite(v))
      fprintf(f, "%s,%.10g,%s,%s\n", in->name, v, in->unit, in->desc);
    else
      fprintf(f, "%s,,%s,%s (does not apply)\n", in->name, in->unit, in->desc);
  }
  return cs_out_commit(&o, err);
}

void cs_manifest_set(csManifest *mf, const char *key, const char *fmt, ...) {
  int i = 0;
  while (i < mf->n && strcmp(mf->key[i], key) != 0) i++;
  if (i == CS_MANIFEST_MAX) return;
  if (i == mf->n) {
    snprintf(mf->key[i], sizeof mf->key[i], "%s", key);
    mf->n++;
  }
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(mf->value[i], sizeof mf->value[i], fmt, ap);
  va_end(ap);
  for (char *p = mf->value[i]; *p; p++) /* one line per key */
    if (*p == '\n' || *p == '\r') *p = ' ';
}

csStatus cs_manifest_write(const csManifest *mf, const char *dir, csError *err) {
  char host[128], date[64];
  cs_hostname(host, sizeof host);
  cs_utc_now(date, sizeof date);
  csOut o;
  csStatus s = cs_out_open_in(&o, dir, "manifest.ini", err);
  if (s != CS_OK) return s;
  fprintf(o.f, "[run]\nprogram = cranesim %s\ncommit = %s\nhost = %s\nupdated = %s\n",
          CS_VERSION, cs_build_commit(), host, date);
  for (int i = 0; i < mf->n; i++) fprintf(o.f, "%s = %s\n", mf->key[i], mf->value[i]);
  return cs_out_commit(&o, err);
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
