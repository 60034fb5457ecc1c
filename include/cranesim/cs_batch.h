/* cs_batch.h - the batch driver: runs a study's cases in parallel (OpenMP)
 * and writes its results folder:
 *   study.ini        a copy of the study file (model.ini: of its model file)
 *   manifest.ini     program, commit, date, host, threads, wall time, cases
 *   cases/NNNNNN.csv one finished case (header + row), stored atomically
 *   cases/NNNNNN_timeseries.csv  with [study] timeseries = all
 *   summary.csv      one row per case: parameters, status, reason, metrics
 *   compare.csv, compare.md  with compare = friction
 *   sensitivity.csv, sensitivity.md  for lhs / random sweeps: Spearman rank
 *                    correlation of every metric with every parameter
 * Cases are independent and each is computed the same way whatever the
 * thread, so the tables are bit-identical for any thread count, and a
 * resumed run (only the missing cases) ends with the same tables.
 * Built with MPI (make MPI=1) and started by mpirun, the cases are spread
 * over the ranks as well; rank 0 writes the folder, the tables stay the
 * same.  Every rank calls cs_batch_run() with the same study. */
#ifndef CS_BATCH_H
#define CS_BATCH_H

#include "cs_study.h"

typedef void (*csProgressFn)(void *user, int done, int total, int failed,
                             double elapsed);

typedef struct {
  int threads;                 /* 0: all cores */
  int resume;                  /* continue an existing results folder */
  const char *out;             /* NULL: results/<study name> */
  csProgressFn progress;       /* called after every case (serialised) */
  void *progress_user;
  const volatile int *cancel;  /* stop soon after it becomes non-zero */
  int overwrite;               /* --overwrite: any folder, started afresh */
} csBatchOptions;

typedef struct {
  char dir[1024];              /* the results folder */
  int total, done, failed;     /* cases */
  int resumed;                 /* cases found finished from an earlier run */
  int threads;                 /* threads used (per rank) */
  int ranks;                   /* MPI processes (1 without MPI) */
  int cancelled;               /* stopped before all cases were done */
  double wall;                 /* s */
} csBatchReport;

/* the tables a sweep of st writes, "summary.csv, compare.csv, ..." in buf
 * (n bytes; 200 hold them all): what cs_batch_run writes, for a summary to
 * announce; buf returned */
const char *cs_sweep_tables(const csStudy *st, char *buf, size_t n);

/* run; returns CS_OK when every case ran (some may have failed: see
 * report->failed), CS_ERR_CANCELLED when stopped, or an input/IO error */
csStatus cs_batch_run(const csStudy *st, const csBatchOptions *opt,
                      csBatchReport *rep, csError *err);

#endif
