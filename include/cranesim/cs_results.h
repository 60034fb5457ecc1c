/* cs_results.h - the result files that every command shares: the results
 * folder (opened and closed the same way by every command), metrics.csv,
 * manifest.ini and the cells of a comparison table. */
#ifndef CS_RESULTS_H
#define CS_RESULTS_H

#include <stddef.h>
#include <stdio.h>

#include "cs_files.h"
#include "cs_metrics.h"

/* the results folder: out when given (--out), else results/<name> */
void cs_results_dir(char *buf, size_t size, const char *out, const char *name);

/* metrics.csv: name,value,unit,description with status (and reason) first */
csStatus cs_write_metrics(const char *path, const csMetrics *mt,
                          const csError *run_err, csError *err);

/* manifest.ini: [run] with program, commit, host and date (UTC), then the
 * keys set here, in order */
enum { CS_MANIFEST_MAX = 32 };
typedef struct {
  int n;
  char key[CS_MANIFEST_MAX][32];
  char value[CS_MANIFEST_MAX][800];
} csManifest;

/* set key (a new one goes last); the value is printf-like */
void cs_manifest_set(csManifest *mf, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
csStatus cs_manifest_write(const csManifest *mf, const char *dir, csError *err);

/* ---- the results folder: one open and one close for every command ------------

 * cs_results_open() takes a folder for a run of `kind` (simulate, friction,
 * sweep, tune, fit) that belongs to `name` (a study's name; simulate and
 * friction: the model file, or "default"):
 *   - a folder that does not exist, or is empty: created, new;
 *   - a folder of the same kind and name (manifest.ini says so, and every
 *     file in it is one that kind writes): rewritten; a sweep's only with
 *     resume (continued) or overwrite (its cases removed, started afresh);
 *   - anything else (another study or kind, no manifest, files cranesim did
 *     not write): CS_ERR_EXISTS naming what is there, unless overwrite;
 * then locks it (one writer: CS_ERR_BUSY with the holder's process id) and
 * keeps a reserve of `reserve` bytes (at most a quarter of the free space)
 * for the last words.  cs_results_manifest() writes manifest.ini (kind,
 * name, state, reason, started, then mf's keys); cs_results_close() gives
 * the reserve back, writes the manifest and drops the lock. */
typedef enum {
  CS_STATE_RUNNING,          /* being written (or its run died) */
  CS_STATE_COMPLETE,         /* the run went to its end and wrote its results */
  CS_STATE_INCOMPLETE,       /* it went to its end, but parts could not be stored (reason) */
  CS_STATE_FAILED,           /* no result: the run failed or an output could not be written (reason) */
  CS_STATE_INTERRUPTED,      /* stopped by SIGINT or SIGTERM; what is there is valid */
  CS_STATE_COUNT
} csRunState;

/* "running", "complete", "incomplete", "failed", "interrupted" */
const char *cs_state_name(csRunState s);

typedef struct {
  const char *kind;          /* "simulate", "friction", "sweep", "tune", "fit" */
  const char *name;          /* what the folder belongs to */
  int resume;                /* continue an own folder (sweeps) */
  int overwrite;             /* --overwrite: take any folder */
  size_t reserve;            /* bytes the last words need */
} csResultsSpec;

typedef struct {
  char dir[1024];
  char kind[16];
  char name[256];
  char started[64];          /* UTC */
  int existed;               /* the folder held files already */
  csLock lock;
} csResults;

csStatus cs_results_open(csResults *r, const char *dir, const csResultsSpec *spec, csError *err);
csStatus cs_results_manifest(csResults *r, csRunState state, const char *reason, const csManifest *mf,
                             csError *err);
/* the last word: the reserve given back, the manifest, the lock dropped
 * (also when the manifest cannot be written) */
csStatus cs_results_close(csResults *r, csRunState state, const char *reason, const csManifest *mf,
                          csError *err);
/* drop the lock without a word (nothing was written) */
void cs_results_release(csResults *r);
/* give the reserve back early (before the last files on a full disk) */
void cs_results_free_reserve(csResults *r);

/* ---- the size of a run's output, before it runs ---------------------------------

 * about what a run will write, in bytes (a time-series value about 13
 * bytes, as measured on the default manoeuvre), and what most of it is
 * (into what, for the message of a refusal) */
double cs_estimate_simulate(const csModel *m, char *what, size_t n);
/* a time-series value with its comma (480 bytes a row of 38 on the default run) */
#define CS_VALUE_BYTES 13.0
/* rows of a run's timeseries.csv */
double cs_estimate_ts_rows(const csModel *m);

/* the value cells of one comparison row, to CSV and markdown at once:
 * "a,b,diff,rel" and "| a | b | diff | rel |", where diff = a - b and
 * rel = diff / |b| when ref_is_b, else diff = b - a and rel = diff / |a|;
 * a missing value (has = 0) leaves its cells empty ("–" in markdown) */
void cs_write_pair_cells(FILE *csv, FILE *md, int has_a, double a, int has_b,
                         double b, int ref_is_b);

#endif
