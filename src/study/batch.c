/* batch.c - the batch driver of a sweep: the results folder (new, or
 * resumed with an unchanged study; one writer at a time), the cases still
 * to run, run in parallel on threads (and MPI ranks), each stored
 * atomically as it ends; the tables and the manifest at the end. */
#include "batch_impl.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cs_files.h"
#include "cs_mpi.h"
#include "cs_results.h"
#include "cs_sim.h"
#include "cs_sys.h"
#include "cs_timeseries.h"

/* the bytes kept free for the manifest at the end (one 4 KiB block and its
 * temporary twin) */
#define BATCH_RESERVE ((size_t)8 << 10)

static int file_exists(const char *p) {
  struct stat sb;
  return stat(p, &sb) == 0;
}

/* ---- one case --------------------------------------------------------------- */

/* the case file: header and row, stored atomically; 0 when it failed
 * (why in werr) */
static int store_case(const csStudy *st, const char *dir, int k, const csModel *m, const csMetrics *mt,
                      const csError *run, csError *werr) {
  char path[1100];
  cs_case_path(dir, k, ".csv", path, sizeof path);
  csOut o;
  if (cs_out_open(&o, path, werr) != CS_OK) return 0;
  cs_case_header(o.f, st);
  cs_case_row(o.f, st, k, m, mt, run);
  return cs_out_commit(&o, werr) == CS_OK;
}

/* run case k into dir and store it; 0 done, 1 failed, -1 cancelled or not
 * stored (it runs again on --resume; why says why it was not stored) */
static int run_case(const csStudy *st, const char *dir, int k, const volatile int *cancel, csError *why) {
  csModel m;
  csError run;
  cs_error_clear(&run);
  csMetrics empty;
  const csMetrics *mt = &empty;
  csSim *sim = NULL;
  csTsWriter *ts = NULL;
  csStatus s = cs_study_case_model(st, k, &m, &run);
  cs_metrics_init(&empty, &m);
  if (s == CS_OK && !(sim = cs_sim_create(&m))) s = cs_error_set(&run, CS_ERR_NOMEM, "", "out of memory");
  if (s == CS_OK && st->timeseries) {
    char tp[1100];
    csError werr;
    cs_case_path(dir, k, "_timeseries.csv", tp, sizeof tp);
    if (!(ts = cs_ts_open(tp, &werr))) {
      cs_sim_free(sim);
      *why = werr;
      return -1;
    }
    cs_sim_set_sampler(sim, cs_ts_sample, ts);
  }
  if (s == CS_OK) {
    cs_sim_set_cancel(sim, cancel);
    s = cs_sim_run(sim, &run);
    mt = cs_sim_metrics(sim);
  }
  int result = s == CS_OK ? 0 : 1;
  if (s == CS_ERR_CANCELLED || s == CS_ERR_IO) result = -1; /* not a result: rerun on resume */
  if (s == CS_ERR_IO && !(ts && cs_ts_failure(ts, why) != CS_OK)) *why = run;
  csError werr;
  cs_error_clear(&werr);
  if (ts && cs_ts_close(ts, result >= 0, &werr) != CS_OK) result = -1, *why = werr;
  if (result >= 0 && !store_case(st, dir, k, &m, mt, &run, &werr)) result = -1, *why = werr;
  cs_sim_free(sim);
  return result;
}

/* ---- the run's counts ------------------------------------------------------------ */

typedef struct {
  const csStudy *st;
  const csBatchOptions *opt;
  csBatchReport *rep;
  int done, failed, lost;      /* cases finished in this run (under
                                  critical(cs_progress)) */
  int interrupted;             /* cases stopped by a signal (on any rank) */
  char lost_why[600];          /* why the first lost case was not stored */
  double start;                /* s, wall clock at the start */
} run_state;

static void case_done(void *ctx, int r, const char *why) {
  run_state *t = ctx;
  if (r >= 0) t->done++;
  if (r > 0) t->failed++;
  if (r == CS_CASE_INTERRUPTED) t->interrupted++;
  else if (r < 0) t->lost++;
  if (r == CS_CASE_LOST && why && why[0] && !t->lost_why[0]) snprintf(t->lost_why, sizeof t->lost_why, "%s", why);
  if (t->opt->progress && r >= 0)
    t->opt->progress(t->opt->progress_user, t->done, t->rep->total, t->failed, cs_wall_clock() - t->start);
}

static int case_run(void *ctx, int k, const char *dir, char *whytext, size_t n) {
  run_state *t = ctx;
  csError why;
  cs_error_clear(&why);
  int r = run_case(t->st, dir, k, t->opt->cancel, &why);
  if (r < 0 && t->opt->cancel && *t->opt->cancel) return CS_CASE_INTERRUPTED;
  if (r < 0 && why.msg[0]) cs_error_format(&why, whytext, (int)n);
  return r;
}

/* one process: the pending cases over the threads, dynamically */
static void local_cases(run_state *t, const int *pending, int np) {
  const csBatchOptions *opt = t->opt;
#pragma omp parallel for schedule(dynamic, 1) num_threads(t->rep->threads)
  for (int i = 0; i < np; i++) {
    if (opt->cancel && *opt->cancel) continue;
    char why[600] = "";
    int r = case_run(t, pending[i], t->rep->dir, why, sizeof why);
#pragma omp critical(cs_progress)
    case_done(t, r, why);
  }
}

/* ---- the folder -------------------------------------------------------------------- */

static unsigned long long read_fingerprint(const char *dir) {
  char path[1100], line[256];
  snprintf(path, sizeof path, "%s/manifest.ini", dir);
  FILE *f = fopen(path, "r");
  unsigned long long fp = 0;
  if (!f) return 0;
  while (fgets(line, sizeof line, f))
    if (strncmp(line, "fingerprint = ", 14) == 0) fp = strtoull(line + 14, NULL, 16);
  fclose(f);
  return fp;
}

static csStatus write_manifest(csResults *res, const csStudy *st, const csBatchReport *r, csRunState state,
                               const char *reason, int last, csError *err) {
  csManifest mf = {0};
  cs_manifest_set(&mf, "study", "%.95s", st->file);
  cs_manifest_set(&mf, "fingerprint", "%016llx", cs_study_fingerprint(st));
  cs_manifest_set(&mf, "output_dt", "%g s", st->base->output_dt);
  cs_manifest_set(&mf, "threads", "%d", r->threads);
  cs_manifest_set(&mf, "wall_time_s", "%.3f", r->wall);
  cs_manifest_set(&mf, "cases", "%d", r->total);
  cs_manifest_set(&mf, "done", "%d", r->done);
  cs_manifest_set(&mf, "failed", "%d", r->failed);
  cs_manifest_set(&mf, "resumed", "%d", r->resumed);
  cs_manifest_set(&mf, "description", "%.95s", st->description);
  cs_manifest_set(&mf, "ranks", "%d", r->ranks);
  return last ? cs_results_close(res, state, reason, &mf, err) : cs_results_manifest(res, state, reason, &mf, err);
}

/* a folder to resume: its study and model have not changed */
static csStatus check_resume(const csStudy *st, const char *dir, csError *err) {
  unsigned long long fp = read_fingerprint(dir);
  if (!fp) return cs_error_set(err, CS_ERR_INVALID, "--resume", "%s has no sweep's manifest.ini to resume", dir);
  if (fp != cs_study_fingerprint(st))
    return cs_error_set(err, CS_ERR_INVALID, "--resume",
                        "the study or its model changed since %s was written "
                        "(fingerprint %016llx, now %016llx): run it into a new folder",
                        dir, fp, cs_study_fingerprint(st));
  return CS_OK;
}

/* copies of the study file and of its model file */
static csStatus copy_inputs(const csStudy *st, const char *dir, csError *err) {
  char path[1100];
  snprintf(path, sizeof path, "%s/study.ini", dir);
  csStatus s = cs_out_write(path, st->text, (size_t)st->text_len, err);
  if (s != CS_OK || !st->model_file[0]) return s;
  char *text = NULL;
  size_t len = 0;
  s = cs_file_read(st->model_file, CS_LIMIT_INI, "the model file", &text, &len, err);
  snprintf(path, sizeof path, "%s/model.ini", dir);
  if (s == CS_OK) s = cs_out_write(path, text, len, err);
  free(text);
  return s;
}

/* rank 0 (or the only process): check, create and lock the folder, find
 * the cases still to run and write the first manifest */
static csStatus prepare(const csStudy *st, const csBatchOptions *opt, csBatchReport *rep, csResults *res,
                        int **pending_out, int *np_out, csError *err) {
  const char *dir = rep->dir;
  char path[1100];
  /* new, resumed (locked before it is read) or overwritten: cs_results_open */
  csResultsSpec spec = {cs_study_kind(CS_KIND_SWEEP)->name, st->name, opt->resume, opt->overwrite, BATCH_RESERVE};
  csStatus s = cs_results_open(res, dir, &spec, err); /* a second writer stops here */
  if (s != CS_OK) return s;
  if (opt->resume) s = check_resume(st, dir, err);
  snprintf(path, sizeof path, "%s/cases", dir);
  if (s == CS_OK) s = cs_mkdir_p(path, err);
  if (s == CS_OK && !opt->resume) s = copy_inputs(st, dir, err);
  if (s != CS_OK) {
    cs_results_release(res);
    return s;
  }
  int *pending = malloc(sizeof(int) * (size_t)(rep->total > 0 ? rep->total : 1));
  if (!pending) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  int np = 0;
  for (int k = 0; k < rep->total; k++) {
    cs_case_path(dir, k, ".csv", path, sizeof path);
    if (file_exists(path)) rep->resumed++;
    else pending[np++] = k;
  }
  if ((s = write_manifest(res, st, rep, CS_STATE_RUNNING, NULL, 0, err)) != CS_OK) {
    free(pending);
    cs_results_release(res);
    return s;
  }
  *pending_out = pending;
  *np_out = np;
  return CS_OK;
}

/* the tables, then the manifest that says what is in the folder */
static csStatus conclude(const csStudy *st, csBatchReport *rep, csResults *res, int lost, const char *lost_why,
                         int remote, csError *err) {
  csStatus s = cs_tables_write(st, rep->dir, &rep->done, &rep->failed, err);
  char reason[800] = "";
  csRunState state = CS_STATE_COMPLETE;
  if (s != CS_OK) {
    state = CS_STATE_FAILED;
    cs_error_format(err, reason, sizeof reason);
    size_t n = strlen(reason);
    snprintf(reason + n, sizeof reason - n, " (the tables could not be written)");
  } else if (rep->cancelled) {
    state = CS_STATE_INTERRUPTED;
    snprintf(reason, sizeof reason, "interrupted (SIGINT or SIGTERM%s): %d of %d cases done; --resume runs the rest",
             remote ? " on another rank" : "", rep->done, rep->total);
  } else if (lost || rep->done < rep->total) {
    state = CS_STATE_INCOMPLETE;
    snprintf(reason, sizeof reason, "%d cases could not be stored (%.600s); --resume runs them", rep->total - rep->done,
             lost_why[0] ? lost_why : lost ? "a case file could not be written" : "not run");
  }
  csError merr;
  csStatus ms = write_manifest(res, st, rep, state, reason, 1, s == CS_OK ? err : &merr);
  if (s == CS_OK) s = ms;
  if (s != CS_OK) return s;
  if (rep->cancelled)
    return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted%s: %d of %d cases done", remote ? " on another rank" : "",
                        rep->done, rep->total);
  if (lost)
    return cs_error_set(err, CS_ERR_IO, "", "%d cases could not be stored (the first: %.600s); --resume runs them again",
                        lost, lost_why[0] ? lost_why : "a case file of another rank could not be written");
  return CS_OK;
}

static const char *const CASE_FILES[] = {"cases/%06d.csv", "cases/%06d_timeseries.csv", NULL};

csStatus cs_batch_run(const csStudy *st, const csBatchOptions *opt, csBatchReport *rep, csError *err) {
  memset(rep, 0, sizeof *rep);
  cs_results_dir(rep->dir, sizeof rep->dir, opt->out, st->name);
  rep->total = cs_study_cases(st);
  rep->ranks = cs_mpi_size();
  rep->threads = cs_thread_count(opt->threads);
  run_state t = {st, opt, rep, 0, 0, 0, 0, "", 0.0};
  csCaseWork work = {case_run, case_done, &t, CASE_FILES, opt->cancel};
  if (cs_mpi_rank() > 0) /* the other ranks hear rank 0's go, then run what it hands out */
    return cs_mpi_go(0) ? cs_mpi_work_cases(&work, rep->threads, err) : CS_OK;
  int *pending = NULL, np = 0;
  csResults res;
  csStatus s = prepare(st, opt, rep, &res, &pending, &np, err);
  cs_mpi_go(s == CS_OK); /* the other ranks start, or return */
  if (s != CS_OK) return s;
  t.done = rep->resumed;
  t.start = cs_wall_clock();
  if (opt->progress) opt->progress(opt->progress_user, t.done, rep->total, 0, 0.0);
  if (rep->ranks > 1) cs_mpi_serve_cases(&work, pending, np, rep->threads, rep->dir);
  else local_cases(&t, pending, np);
  free(pending);
  rep->wall = cs_wall_clock() - t.start;
  int here = opt->cancel && *opt->cancel;
  rep->cancelled = here || t.interrupted; /* here, or on another rank */
  return conclude(st, rep, &res, t.lost, t.lost_why, !here && t.interrupted, err);
}
