/* timeseries.c - the columns of timeseries.csv and its writer. */
#include "cs_timeseries.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cs_dyn.h"
#include "cs_files.h"
#include "cs_metrics.h"
#include "cs_numfmt.h"

#define COLUMN_(name, unit, desc, value) {#name, unit, desc},
static const csTsColumn COLS[CS_TS_COUNT] = {CS_TS_LIST(COLUMN_)};
#undef COLUMN_

const csTsColumn *cs_ts_column(int i) { return i >= 0 && i < CS_TS_COUNT ? &COLS[i] : NULL; }

int cs_ts_find(const char *name) {
  for (int i = 0; i < CS_TS_COUNT; i++)
    if (strcmp(COLS[i].name, name) == 0) return i;
  return -1;
}

void cs_ts_values(const csModel *m, const csData *d, double *v) {
#define VALUE_(name, unit, desc, value) v[CS_TS_##name] = (value);
  CS_TS_LIST(VALUE_)
#undef VALUE_
}

struct csTsWriter {
  csOut out;
};

csTsWriter *cs_ts_open(const char *path, csError *err) {
  csTsWriter *w = calloc(1, sizeof *w);
  if (!w) {
    cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
    return NULL;
  }
  if (cs_out_open(&w->out, path, err) != CS_OK) {
    free(w);
    return NULL;
  }
  for (int i = 0; i < CS_TS_COUNT; i++) fprintf(w->out.f, "%s%s", i ? "," : "", COLS[i].name);
  fputc('\n', w->out.f);
  return w;
}

int cs_ts_sample(void *writer, const csModel *m, const csData *d) {
  csTsWriter *w = writer;
  double v[CS_TS_COUNT];
  cs_ts_values(m, d, v);
  for (int i = 0; i < CS_TS_COUNT; i++)
    if (!isfinite(v[i])) return 1; /* never a NaN in a file: the run stops */
  /* the bytes of "%.10g" per value, one write per row */
  char line[CS_TS_COUNT * CS_FMT_G10_MAX + 1];
  size_t k = 0;
  for (int i = 0; i < CS_TS_COUNT; i++) {
    if (i) line[k++] = ',';
    k += (size_t)cs_fmt_g10(v[i], line + k);
  }
  line[k++] = '\n';
  if (fwrite(line, 1, k, w->out.f) == k && !ferror(w->out.f)) return 0;
  if (!w->out.errnum) w->out.errnum = errno ? errno : EIO; /* the reason, for the message */
  return 1;
}

csStatus cs_ts_failure(csTsWriter *w, csError *err) {
  errno = 0;
  if (fflush(w->out.f) == 0 && !ferror(w->out.f)) return CS_OK;
  int e = w->out.errnum ? w->out.errnum : errno ? errno : EIO;
  csStatus s = cs_error_set(err, CS_ERR_IO, "", "writing it failed: %s", strerror(e));
  if (err) snprintf(err->file, sizeof err->file, "%s", w->out.path);
  return s;
}

csStatus cs_ts_close(csTsWriter *w, int keep, csError *err) {
  csStatus st = CS_OK;
  if (keep) st = cs_out_commit(&w->out, err);
  else cs_out_abort(&w->out);
  free(w);
  return st;
}
