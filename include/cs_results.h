/* cs_results.h - the result files that every command shares: metrics.csv,
 * manifest.ini and the cells of a comparison table. */
#ifndef CS_RESULTS_H
#define CS_RESULTS_H

#include <stddef.h>
#include <stdio.h>

#include "cs_metrics.h"

/* the results folder: out when given (--out), else results/<name> */
void cs_results_dir(char *buf, size_t size, const char *out, const char *name);

/* metrics.csv: name,value,unit,description with status (and reason) first */
csStatus cs_write_metrics(const char *path, const csMetrics *mt,
                          const csError *run_err, csError *err);

/* manifest.ini: [run] with program, commit, host and date (UTC), then the
 * keys set here, in order */
enum { CS_MANIFEST_MAX = 24 };
typedef struct {
  int n;
  char key[CS_MANIFEST_MAX][32];
  char value[CS_MANIFEST_MAX][256];
} csManifest;

/* set key (a new one goes last); the value is printf-like */
void cs_manifest_set(csManifest *mf, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
csStatus cs_manifest_write(const csManifest *mf, const char *dir, csError *err);

/* the value cells of one comparison row, to CSV and markdown at once:
 * "a,b,diff,rel" and "| a | b | diff | rel |", where diff = a - b and
 * rel = diff / |b| when ref_is_b, else diff = b - a and rel = diff / |a|;
 * a missing value (has = 0) leaves its cells empty ("–" in markdown) */
void cs_write_pair_cells(FILE *csv, FILE *md, int has_a, double a, int has_b,
                         double b, int ref_is_b);

#endif
