/* cs_output.h - CSV writers for simulation results.  All text output of the
 * engine's numbers goes through here; files are written to a temporary name
 * and renamed when complete, so a reader never sees half a file. */
#ifndef CS_OUTPUT_H
#define CS_OUTPUT_H

#include <stdio.h>

#include "cs_data.h"
#include "cs_metrics.h"

/* create a directory and its parents (like mkdir -p) */
csStatus cs_mkdir_p(const char *path, csError *err);

/* time series writer: cs_ts_sample() is a csSampleFn */
typedef struct csTsWriter csTsWriter;
csTsWriter *cs_ts_open(const char *path, csError *err);
int cs_ts_sample(void *writer, const csModel *m, const csData *d);
/* close; keep = 1 renames into place, 0 removes the temporary file */
csStatus cs_ts_close(csTsWriter *w, int keep, csError *err);

/* all time-series values of the state d describes, in column order */
void cs_ts_values(const csModel *m, const csData *d, double *v);

/* number and names of the time-series columns */
int cs_ts_columns(void);
const char *cs_ts_column(int i);

/* metrics.csv: name,value,unit,description with status (and reason) first */
csStatus cs_write_metrics(const char *path, const csModel *m,
                          const csMetrics *mt, const csError *run_err,
                          csError *err);

/* DIR/manifest.ini: [run] with program, commit, host, date (UTC) and then
 * the n given key = value pairs */
csStatus cs_write_manifest(const char *dir, int n, const char *const *keys,
                           const char *const *values, csError *err);

/* the value cells of one comparison row, to CSV and markdown at once:
 * "a,b,diff,rel" and "| a | b | diff | rel |", where diff = a - b and
 * rel = diff / |b| when ref_is_b, else diff = b - a and rel = diff / |a|;
 * a missing value (has = 0) leaves its cells empty ("–" in markdown) */
void cs_write_pair_cells(FILE *csv, FILE *md, int has_a, double a, int has_b,
                         double b, int ref_is_b);

/* seconds on a monotonic clock (for wall times) */
double cs_wall_clock(void);

/* the commit this program was built from */
const char *cs_build_commit(void);

/* open path.tmp for writing; cs_file_commit() renames it to path */
FILE *cs_file_begin(const char *path, csError *err);
csStatus cs_file_commit(FILE *f, const char *path, csError *err);

#endif
