/* batch.c - the batch driver: parallel cases, atomic case files, resume,
 * summary and comparison tables, manifest. */
#include "cs_batch.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef CS_MPI
#include <mpi.h>
#endif

#include "cs_config.h"
#include "cs_mpi.h"
#include "cs_output.h"
#include "cs_sim.h"

static int file_exists(const char *p) {
  struct stat sb;
  return stat(p, &sb) == 0;
}

static int dir_is_empty(const char *p) {
  DIR *d = opendir(p);
  if (!d) return 1;
  struct dirent *e;
  int empty = 1;
  while ((e = readdir(d)))
    if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) empty = 0;
  closedir(d);
  return empty;
}

static void case_path(const char *dir, int k, const char *suffix, char *buf, size_t n) {
  snprintf(buf, n, "%s/cases/%06d%s", dir, k, suffix);
}

/* ---- the row of one case ------------------------------------------------ */

static void write_header(FILE *f, const csStudy *st) {
  fprintf(f, "case,point");
  if (st->compare_friction) fprintf(f, ",friction");
  for (int a = 0; a < st->naxes; a++) fprintf(f, ",%s", st->axis[a].param->name);
  fprintf(f, ",status,reason");
  for (int i = 0; i < CS_METRIC_COUNT; i++) fprintf(f, ",%s", cs_metric_info(i)->name);
  fputc('\n', f);
}

static void write_row(FILE *f, const csStudy *st, int k, const csModel *m,
                      const csMetrics *mt, const csError *run) {
  fprintf(f, "%d,%d", k, k / st->nvariants);
  if (st->compare_friction) fprintf(f, ",%s", m->friction ? "on" : "off");
  for (int a = 0; a < st->naxes; a++) {
    char v[64];
    cs_param_format(m, st->axis[a].param, v, sizeof v);
    fprintf(f, ",%s", v);
  }
  if (run->code == CS_OK) {
    fprintf(f, ",ok,");
  } else {
    char msg[700];
    cs_error_format(run, msg, sizeof msg);
    for (char *p = msg; *p; p++)
      if (*p == '"' || *p == '\n') *p = '\'';
    fprintf(f, ",failed,\"%s\"", msg);
  }
  for (int i = 0; i < CS_METRIC_COUNT; i++) {
    double v = cs_metric_value(mt, m, i);
    if (isfinite(v)) fprintf(f, ",%.10g", v);
    else fprintf(f, ",");
  }
  fputc('\n', f);
}

/* run case k and store it; returns 1 when it failed, -1 when cancelled or
 * not stored */
static int run_case(const csStudy *st, const char *dir, int k,
                    const volatile int *cancel) {
  csModel *m = malloc(sizeof *m);
  if (!m) return -1;
  csError run, werr;
  cs_error_clear(&run);
  cs_error_clear(&werr);
  csMetrics empty;
  const csMetrics *mt = &empty;
  csSim *sim = NULL;
  csTsWriter *ts = NULL;
  csStatus s = cs_study_case_model(st, k, m, &run);
  cs_metrics_init(&empty, m);
  if (s == CS_OK && !(sim = cs_sim_create(m))) s = cs_error_set(&run, CS_ERR_NOMEM, "", "out of memory");
  if (s == CS_OK) {
    char tp[600];
    case_path(dir, k, "_timeseries.csv", tp, sizeof tp);
    if (st->timeseries && !(ts = cs_ts_open(tp, &werr))) {
      cs_sim_free(sim);
      free(m);
      return -1;
    }
    if (ts) cs_sim_set_sampler(sim, cs_ts_sample, ts);
    cs_sim_set_cancel(sim, cancel);
    s = cs_sim_run(sim, &run);
    mt = cs_sim_metrics(sim);
  }
  int result = s == CS_OK ? 0 : 1;
  if (s == CS_ERR_CANCELLED || s == CS_ERR_IO) result = -1; /* not a result: rerun on resume */
  if (ts && cs_ts_close(ts, result >= 0, &werr) != CS_OK) result = -1;
  if (result >= 0) {
    char path[600];
    case_path(dir, k, ".csv", path, sizeof path);
    FILE *f = cs_file_begin(path, &werr);
    if (f) {
      write_header(f, st);
      write_row(f, st, k, m, mt, &run);
      if (cs_file_commit(f, path, &werr) != CS_OK) result = -1;
    } else {
      result = -1;
    }
  }
  cs_sim_free(sim);
  free(m);
  return result;
}

/* ---- reading case files back --------------------------------------------- */

/* the data row of case k (without newline), or 0 when it is not stored */
static int read_case_row(const char *dir, int k, char *row, int size) {
  char path[600];
  case_path(dir, k, ".csv", path, sizeof path);
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  char *head = malloc((size_t)size);
  int ok = head && fgets(head, size, f) && fgets(row, size, f);
  free(head);
  fclose(f);
  if (ok) row[strcspn(row, "\n")] = '\0';
  return ok;
}

/* ---- tables ------------------------------------------------------------- */

enum { ROW_MAX = 16384, FIELDS_MAX = 128 };

static csStatus write_summary(const csStudy *st, const char *dir, int *done,
                              int *failed, csError *err) {
  char path[600];
  snprintf(path, sizeof path, "%s/summary.csv", dir);
  FILE *f = cs_file_begin(path, err);
  if (!f) return CS_ERR_IO;
  write_header(f, st);
  char *row = malloc(ROW_MAX), *copy = malloc(ROW_MAX);
  *done = *failed = 0;
  int status_col = 2 + st->compare_friction + st->naxes;
  for (int k = 0; row && copy && k < cs_study_cases(st); k++) {
    if (!read_case_row(dir, k, row, ROW_MAX)) continue;
    fprintf(f, "%s\n", row);
    memcpy(copy, row, ROW_MAX);
    char *fld[FIELDS_MAX];
    int n = cs_csv_split(copy, fld, FIELDS_MAX);
    (*done)++;
    if (n > status_col && strcmp(fld[status_col], "ok") != 0) (*failed)++;
  }
  free(row);
  free(copy);
  return cs_file_commit(f, path, err);
}

static void md_escape(FILE *f, const char *s) {
  for (; *s; s++) {
    if (*s == '|') fputc('\\', f);
    fputc(*s, f);
  }
}

static csStatus write_compare(const csStudy *st, const char *dir, csError *err) {
  char path[600], mdpath[600];
  snprintf(path, sizeof path, "%s/compare.csv", dir);
  snprintf(mdpath, sizeof mdpath, "%s/compare.md", dir);
  FILE *f = cs_file_begin(path, err), *md = f ? cs_file_begin(mdpath, err) : NULL;
  if (!f || !md) {
    if (f) fclose(f);
    return CS_ERR_IO;
  }
  fprintf(f, "point");
  for (int a = 0; a < st->naxes; a++) fprintf(f, ",%s", st->axis[a].param->name);
  fprintf(f, ",metric,unit,with_friction,without_friction,abs_diff,rel_diff\n");
  fprintf(md, "# %s: with and without friction\n\n", st->name);
  if (st->description[0]) fprintf(md, "%s\n\n", st->description);
  fprintf(md, "Relative difference = (with − without) / |without|.\n");
  char *r0 = malloc(ROW_MAX), *r1 = malloc(ROW_MAX);
  int base = 3 + st->naxes; /* case, point, friction, axes..., status, reason */
  for (int p = 0; r0 && r1 && p < st->npoints; p++) {
    char *f0[FIELDS_MAX], *f1[FIELDS_MAX];
    int have0 = read_case_row(dir, 2 * p, r0, ROW_MAX), have1 = read_case_row(dir, 2 * p + 1, r1, ROW_MAX);
    int n0 = have0 ? cs_csv_split(r0, f0, FIELDS_MAX) : 0, n1 = have1 ? cs_csv_split(r1, f1, FIELDS_MAX) : 0;
    fprintf(md, "\n## point %d", p);
    for (int a = 0; a < st->naxes && have0; a++) {
      fprintf(md, "%s %s = %s", a ? "," : ":", st->axis[a].param->name, f0[3 + a]);
    }
    fprintf(md, "\n\n");
    if (!have0 || !have1 || n0 < base + 2 + CS_METRIC_COUNT || n1 < base + 2 + CS_METRIC_COUNT) {
      fprintf(md, "not run yet.\n");
      continue;
    }
    int ok0 = strcmp(f0[base], "ok") == 0, ok1 = strcmp(f1[base], "ok") == 0;
    if (!ok0 || !ok1) {
      fprintf(md, "failed: ");
      md_escape(md, !ok0 ? f0[base + 1] : f1[base + 1]);
      fprintf(md, " (friction %s)\n", !ok0 ? "on" : "off");
    }
    fprintf(md, "| metric | unit | with friction | without friction | difference | relative |\n");
    fprintf(md, "|---|---|---:|---:|---:|---:|\n");
    for (int i = 0; i <= CS_METRIC_COUNT; i++) {
      const char *name, *unit;
      double a, b;
      int ha, hb;
      char *e;
      if (i < CS_METRIC_COUNT) {
        name = cs_metric_info(i)->name;
        unit = cs_metric_info(i)->unit;
        a = strtod(f0[base + 2 + i], &e);
        ha = e != f0[base + 2 + i];
        b = strtod(f1[base + 2 + i], &e);
        hb = e != f1[base + 2 + i];
      } else { /* the distance between the two final load positions */
        name = "load_end_distance";
        unit = "m";
        int ix = base + 2 + cs_metric_find("xl_end");
        double s2 = 0;
        ha = hb = 1;
        for (int r = 0; r < 3; r++) {
          double d = strtod(f0[ix + r], NULL) - strtod(f1[ix + r], NULL);
          s2 += d * d;
        }
        a = sqrt(s2);
        b = 0.0;
      }
      if (!ok0) ha = 0;
      if (!ok1) hb = 0;
      fprintf(f, "%d", p);
      for (int k = 0; k < st->naxes; k++) fprintf(f, ",%s", f0[3 + k]);
      fprintf(f, ",%s,%s,", name, unit);
      fprintf(md, "| %s | %s |", name, unit);
      cs_write_pair_cells(f, md, ha, a, i < CS_METRIC_COUNT && hb, b, 1);
    }
  }
  free(r0);
  free(r1);
  csStatus s = cs_file_commit(f, path, err);
  csStatus s2 = cs_file_commit(md, mdpath, err);
  return s != CS_OK ? s : s2;
}

/* ---- sensitivity (sampled sweeps) ---------------------------------------------- */

/* ranks 1..n with ties averaged */
static void ranks(const double *v, int n, double *r) {
  for (int i = 0; i < n; i++) {
    int less = 0, equal = 0;
    for (int j = 0; j < n; j++) {
      less += v[j] < v[i];
      equal += v[j] == v[i];
    }
    r[i] = less + 0.5 * (equal + 1);
  }
}

/* Spearman's rank correlation; NaN when a side is constant */
double cs_spearman(const double *x, const double *y, int n) {
  double *rx = malloc(sizeof(double) * (size_t)n), *ry = malloc(sizeof(double) * (size_t)n);
  double sxy = 0, sxx = 0, syy = 0, mean = 0.5 * (n + 1);
  if (!rx || !ry) { free(rx); free(ry); return NAN; }
  ranks(x, n, rx);
  ranks(y, n, ry);
  for (int i = 0; i < n; i++) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  free(rx);
  free(ry);
  return sxx > 0 && syy > 0 ? sxy / sqrt(sxx * syy) : NAN;
}

static csStatus write_sensitivity(const csStudy *st, const char *dir, csError *err) {
  int np = st->npoints, na = st->naxes, base = 2 + st->compare_friction + na;
  double *x = malloc(sizeof(double) * (size_t)np * (size_t)na);
  double *y = malloc(sizeof(double) * (size_t)np * CS_METRIC_COUNT);
  char *row = malloc(ROW_MAX);
  int n = 0;
  csStatus s = CS_OK;
  if (!x || !y || !row) s = cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  /* the points whose (friction-on) case succeeded */
  for (int p = 0; s == CS_OK && p < np; p++) {
    char *fld[FIELDS_MAX];
    if (!read_case_row(dir, p * st->nvariants, row, ROW_MAX)) continue;
    int nf = cs_csv_split(row, fld, FIELDS_MAX);
    if (nf < base + 2 + CS_METRIC_COUNT || strcmp(fld[base], "ok") != 0) continue;
    for (int a = 0; a < na; a++) x[a * np + n] = st->point[p * na + a];
    for (int i = 0; i < CS_METRIC_COUNT; i++) {
      char *e;
      double v = strtod(fld[base + 2 + i], &e);
      y[i * np + n] = e != fld[base + 2 + i] ? v : NAN;
    }
    n++;
  }
  char path[600], mdpath[600];
  snprintf(path, sizeof path, "%s/sensitivity.csv", dir);
  snprintf(mdpath, sizeof mdpath, "%s/sensitivity.md", dir);
  FILE *f = s == CS_OK ? cs_file_begin(path, err) : NULL, *md = f ? cs_file_begin(mdpath, err) : NULL;
  if (s == CS_OK && (!f || !md)) s = CS_ERR_IO;
  if (s == CS_OK) {
    fprintf(f, "metric,parameter,spearman,cases\n");
    fprintf(md, "# %s: sensitivity\n\nSpearman rank correlation of each metric with each "
                "sampled parameter over the %d successful cases%s (+1: the metric rises "
                "with the parameter, 0: no monotone influence; |rho| below about %.2f is "
                "within sampling noise).\n\n| metric |", st->name, n,
            st->compare_friction ? " with friction" : "", n > 3 ? 2.0 / sqrt(n - 1.0) : 1.0);
    for (int a = 0; a < na; a++) fprintf(md, " %s |", st->axis[a].param->name);
    fprintf(md, "\n|---|");
    for (int a = 0; a < na; a++) fprintf(md, "---:|");
    fprintf(md, "\n");
    for (int i = 0; i < CS_METRIC_COUNT; i++) {
      const char *name = cs_metric_info(i)->name;
      int finite = 1;
      for (int k = 0; k < n; k++) finite &= isfinite(y[i * np + k]) != 0;
      if (!finite || n < 3) continue;
      fprintf(md, "| %s |", name);
      for (int a = 0; a < na; a++) {
        double r = cs_spearman(&x[a * np], &y[i * np], n);
        if (isfinite(r)) {
          fprintf(f, "%s,%s,%.6f,%d\n", name, st->axis[a].param->name, r, n);
          fprintf(md, " %+.2f |", r);
        } else {
          fprintf(f, "%s,%s,,%d\n", name, st->axis[a].param->name, n);
          fprintf(md, " – |");
        }
      }
      fprintf(md, "\n");
    }
    s = cs_file_commit(f, path, err);
    csStatus s2 = cs_file_commit(md, mdpath, err);
    if (s == CS_OK) s = s2;
  }
  free(x);
  free(y);
  free(row);
  return s;
}

/* ---- manifest ------------------------------------------------------------- */

static unsigned long long read_fingerprint(const char *dir) {
  char path[600], line[256];
  snprintf(path, sizeof path, "%s/manifest.ini", dir);
  FILE *f = fopen(path, "r");
  unsigned long long fp = 0;
  if (!f) return 0;
  while (fgets(line, sizeof line, f))
    if (strncmp(line, "fingerprint = ", 14) == 0) fp = strtoull(line + 14, NULL, 16);
  fclose(f);
  return fp;
}

static csStatus write_manifest(const csStudy *st, const char *dir, const csBatchReport *r,
                               const char *state, const char *started, csError *err) {
  char v[13][96];
  snprintf(v[0], sizeof v[0], "%.95s", st->file);
  snprintf(v[1], sizeof v[1], "%s", st->name);
  snprintf(v[2], sizeof v[2], "%016llx", cs_study_fingerprint(st));
  snprintf(v[3], sizeof v[3], "%s", state);
  snprintf(v[4], sizeof v[4], "%s", started);
  snprintf(v[5], sizeof v[5], "%d", r->threads);
  snprintf(v[6], sizeof v[6], "%.3f", r->wall);
  snprintf(v[7], sizeof v[7], "%d", r->total);
  snprintf(v[8], sizeof v[8], "%d", r->done);
  snprintf(v[9], sizeof v[9], "%d", r->failed);
  snprintf(v[10], sizeof v[10], "%d", r->resumed);
  snprintf(v[11], sizeof v[11], "%.95s", st->description);
  snprintf(v[12], sizeof v[12], "%d", r->ranks);
  static const char *const keys[13] = {"study", "name", "fingerprint", "state", "started", "threads",
                                       "wall_time_s", "cases", "done", "failed", "resumed",
                                       "description", "ranks"};
  const char *vals[13];
  for (int i = 0; i < 13; i++) vals[i] = v[i];
  return cs_write_manifest(dir, 13, keys, vals, err);
}

static csStatus copy_text(const char *path, const char *text, long len, csError *err) {
  FILE *f = cs_file_begin(path, err);
  if (!f) return CS_ERR_IO;
  if (text) fwrite(text, 1, (size_t)len, f);
  return cs_file_commit(f, path, err);
}

/* ---- running the cases ----------------------------------------------------- */

/* cases finished in this run; changed inside critical(cs_progress) only */
typedef struct {
  int done, failed, lost;
  double start;                /* s, wall clock at the start */
} csTally;

static void tally_case(const csBatchOptions *opt, const csBatchReport *rep, csTally *t, int r) {
  if (r >= 0) t->done++;
  if (r > 0) t->failed++;
  if (r < 0) t->lost++;
  if (opt->progress && r >= 0)
    opt->progress(opt->progress_user, t->done, rep->total, t->failed, cs_wall_clock() - t->start);
}

static int thread_count(const csBatchOptions *opt) {
#ifdef _OPENMP
  return opt->threads > 0 ? opt->threads : omp_get_max_threads();
#else
  (void)opt;
  return 1;
#endif
}

/* one process: the pending cases over the threads, dynamically */
static void local_cases(const csStudy *st, const csBatchOptions *opt, const csBatchReport *rep,
                        const int *pending, int np, csTally *tally) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(rep->threads)
  for (int i = 0; i < np; i++) {
    if (opt->cancel && *opt->cancel) continue;
    int r = run_case(st, rep->dir, pending[i], opt->cancel);
#pragma omp critical(cs_progress)
    tally_case(opt, rep, tally, r);
  }
}

/* ---- across machines (MPI) ---------------------------------------------------
 * Rank 0 owns the results folder and the queue of pending cases.  One extra
 * thread of rank 0 serves the other ranks: a request gets the next case (or
 * -1: stop), a result message carries the case's files, which rank 0 stores
 * atomically like its own.  The other threads of rank 0 take cases from
 * the same queue.  On every other rank each thread asks for a case, runs it
 * into a private scratch folder and sends the files; MPI calls there are
 * serialised (MPI_THREAD_SERIALIZED).  A case is computed the same way on
 * any rank, so the tables are those of a single-process run. */
#ifdef CS_MPI

enum { TAG_REQUEST = 11, TAG_WORK = 12, TAG_RESULT = 13 };

static void mpi_announce(int go) {
  if (cs_mpi_size() > 1) MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
}

/* growable message buffer */
typedef struct {
  char *p;
  size_t n, cap;
} csBuf;

static int buf_put(csBuf *b, const void *data, size_t n) {
  if (b->n + n > b->cap) {
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->n + n) cap *= 2;
    char *q = realloc(b->p, cap);
    if (!q) return -1;
    b->p = q;
    b->cap = cap;
  }
  memcpy(b->p + b->n, data, n);
  b->n += n;
  return 0;
}

/* append file "cases/<name>" of dir to b (nothing when it does not exist),
 * then delete it */
static int pack_file(csBuf *b, const char *dir, const char *name) {
  char path[700];
  snprintf(path, sizeof path, "%s/cases/%s", dir, name);
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  fseek(f, 0, SEEK_END);
  long len = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *data = malloc((size_t)len + 1);
  int rc = data && fread(data, 1, (size_t)len, f) == (size_t)len ? 0 : -1;
  fclose(f);
  remove(path);
  int nl = (int)strlen(name);
  if (rc == 0) rc = buf_put(b, &nl, sizeof nl) | buf_put(b, name, (size_t)nl) |
                    buf_put(b, &len, sizeof len) | buf_put(b, data, (size_t)len);
  free(data);
  return rc;
}

/* store the files of a result message in dir; returns the case's result
 * (-1 when it was not stored) */
static int unpack_result(const char *p, size_t n, const char *dir, csError *err) {
  int k, r;
  size_t at = 2 * sizeof(int);
  if (n < at) return -1;
  memcpy(&k, p, sizeof k);
  memcpy(&r, p + sizeof k, sizeof r);
  while (at + sizeof(int) <= n) {
    int nl;
    long len;
    char name[256], path[700];
    memcpy(&nl, p + at, sizeof nl);
    at += sizeof nl;
    if (nl <= 0 || nl >= (int)sizeof name || at + (size_t)nl + sizeof len > n) return -1;
    memcpy(name, p + at, (size_t)nl);
    name[nl] = 0;
    at += (size_t)nl;
    memcpy(&len, p + at, sizeof len);
    at += sizeof len;
    if (len < 0 || at + (size_t)len > n || strchr(name, '/')) return -1;
    snprintf(path, sizeof path, "%s/cases/%s", dir, name);
    FILE *f = cs_file_begin(path, err);
    if (!f) return -1;
    fwrite(p + at, 1, (size_t)len, f);
    if (cs_file_commit(f, path, err) != CS_OK) return -1;
    at += (size_t)len;
  }
  return r;
}

/* rank 0: serve the other ranks from one thread, compute with the others */
static void mpi_coordinate(const csStudy *st, const csBatchOptions *opt, const csBatchReport *rep,
                           const int *pending, int np, csTally *tally) {
  int nranks = rep->ranks, mine = rep->threads, remote = 0, next = 0;
  int *threads = malloc(sizeof(int) * (size_t)nranks);
  MPI_Gather(&mine, 1, MPI_INT, threads, 1, MPI_INT, 0, MPI_COMM_WORLD);
  for (int r = 1; r < nranks; r++) remote += threads[r];
  free(threads);
#pragma omp parallel num_threads(rep->threads + 1)
  {
#ifdef _OPENMP
    int server = omp_get_thread_num() == 0;
#else
    int server = 1;
#endif
    if (server) {
      int stopped = 0, outstanding = 0;
      while (stopped < remote || outstanding > 0) {
        int flag = 0;
        MPI_Status ms;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &ms);
        if (!flag) {
          struct timespec nap = {0, 500000}; /* 0.5 ms: no busy wait */
          nanosleep(&nap, NULL);
          continue;
        }
        if (ms.MPI_TAG == TAG_REQUEST) {
          int quit = 0, k = -1;
          MPI_Recv(&quit, 1, MPI_INT, ms.MPI_SOURCE, TAG_REQUEST, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          if (!quit && !(opt->cancel && *opt->cancel)) {
#pragma omp critical(cs_queue)
            if (next < np) k = pending[next++];
          }
          if (k >= 0) outstanding++;
          else stopped++;
          MPI_Send(&k, 1, MPI_INT, ms.MPI_SOURCE, TAG_WORK, MPI_COMM_WORLD);
        } else if (ms.MPI_TAG == TAG_RESULT) {
          int n = 0, r = -1;
          MPI_Get_count(&ms, MPI_BYTE, &n);
          char *msg = malloc((size_t)n + 1);
          MPI_Recv(msg ? msg : (char[1]){0}, msg ? n : 0, MPI_BYTE, ms.MPI_SOURCE, TAG_RESULT,
                   MPI_COMM_WORLD, MPI_STATUS_IGNORE);
          csError werr;
          cs_error_clear(&werr);
          if (msg) r = unpack_result(msg, (size_t)n, rep->dir, &werr);
          free(msg);
          outstanding--;
#pragma omp critical(cs_progress)
          tally_case(opt, rep, tally, r);
        }
      }
    } else {
      for (;;) {
        int k = -1;
#pragma omp critical(cs_queue)
        if (next < np && !(opt->cancel && *opt->cancel)) k = pending[next++];
        if (k < 0) break;
        int r = run_case(st, rep->dir, k, opt->cancel);
#pragma omp critical(cs_progress)
        tally_case(opt, rep, tally, r);
      }
    }
  }
}

/* every other rank: ask rank 0 for cases until it says stop */
static csStatus mpi_worker(const csStudy *st, const csBatchOptions *opt, csBatchReport *rep,
                           csError *err) {
  int go = 0, threads = thread_count(opt);
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!go) return CS_OK; /* rank 0 reports why */
  MPI_Gather(&threads, 1, MPI_INT, NULL, 1, MPI_INT, 0, MPI_COMM_WORLD);
  char scratch[512], cases[600];
  int ok = cs_mpi_scratch(scratch, sizeof scratch) == 0;
  snprintf(cases, sizeof cases, "%s/cases", scratch);
  if (ok) ok = mkdir(cases, 0777) == 0;
  rep->threads = threads;
#pragma omp parallel num_threads(threads)
  for (;;) {
    int k = -1, quit = !ok || (opt->cancel && *opt->cancel);
#pragma omp critical(cs_mpi)
    {
      MPI_Send(&quit, 1, MPI_INT, 0, TAG_REQUEST, MPI_COMM_WORLD);
      MPI_Recv(&k, 1, MPI_INT, 0, TAG_WORK, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    }
    if (k < 0) break;
    int r = run_case(st, scratch, k, opt->cancel);
    char name[64];
    csBuf b = {0};
    int bad = buf_put(&b, &k, sizeof k) | buf_put(&b, &r, sizeof r);
    snprintf(name, sizeof name, "%06d.csv", k);
    if (pack_file(&b, scratch, name) != 0) bad = 1;
    snprintf(name, sizeof name, "%06d_timeseries.csv", k);
    if (pack_file(&b, scratch, name) != 0) bad = 1;
    if (bad || r < 0) { /* nothing to store: rank 0 counts it as lost */
      int lost = -1;
      b.n = 0;
      buf_put(&b, &k, sizeof k);
      buf_put(&b, &lost, sizeof lost);
    }
#pragma omp critical(cs_mpi)
    MPI_Send(b.p, (int)b.n, MPI_BYTE, 0, TAG_RESULT, MPI_COMM_WORLD);
    free(b.p);
  }
  rmdir(cases);
  rmdir(scratch);
  if (!ok) return cs_error_set(err, CS_ERR_IO, "TMPDIR", "rank %d: no scratch folder in %s",
                               cs_mpi_rank(), scratch);
  return CS_OK;
}
#endif

/* rank 0 (or the only process): check or create the folder, find the cases
 * still to run (*pending, *np) and write the first manifest */
static csStatus prepare(const csStudy *st, const csBatchOptions *opt, csBatchReport *rep,
                        const char *started, int **pending_out, int *np_out, csError *err) {
  const char *dir = rep->dir;
  char path[600];

  /* the folder: new, or resumed with an unchanged study */
  if (opt->resume) {
    unsigned long long fp = read_fingerprint(dir);
    if (!fp)
      return cs_error_set(err, CS_ERR_IO, "--resume", "%s has no manifest.ini to resume", dir);
    if (fp != cs_study_fingerprint(st))
      return cs_error_set(err, CS_ERR_INVALID, "--resume",
                          "the study or its model changed since %s was written "
                          "(fingerprint %016llx, now %016llx): run it into a new folder",
                          dir, fp, cs_study_fingerprint(st));
  } else if (file_exists(dir) && !dir_is_empty(dir)) {
    return cs_error_set(err, CS_ERR_EXISTS, "--out",
                        "%s exists: --resume continues it, --out DIR writes elsewhere", dir);
  }
  snprintf(path, sizeof path, "%s/cases", dir);
  csStatus s = cs_mkdir_p(path, err);
  if (s != CS_OK) return s;
  if (!opt->resume) {
    snprintf(path, sizeof path, "%s/study.ini", dir);
    if ((s = copy_text(path, st->text, st->text_len, err)) != CS_OK) return s;
    if (st->model_file[0]) {
      long n = 0;
      FILE *mf = fopen(st->model_file, "rb");
      char *buf = NULL;
      if (mf) {
        fseek(mf, 0, SEEK_END);
        n = ftell(mf);
        fseek(mf, 0, SEEK_SET);
        buf = malloc((size_t)n + 1);
        if (buf && fread(buf, 1, (size_t)n, mf) != (size_t)n) n = 0;
        fclose(mf);
      }
      snprintf(path, sizeof path, "%s/model.ini", dir);
      s = copy_text(path, buf, n, err);
      free(buf);
      if (s != CS_OK) return s;
    }
  }

  /* the cases still to run */
  int *pending = malloc(sizeof(int) * (size_t)(rep->total > 0 ? rep->total : 1));
  if (!pending) return cs_error_set(err, CS_ERR_NOMEM, "", "out of memory");
  int np = 0;
  for (int k = 0; k < rep->total; k++) {
    case_path(dir, k, ".csv", path, sizeof path);
    if (file_exists(path)) rep->resumed++;
    else pending[np++] = k;
  }
  rep->threads = thread_count(opt);
  rep->ranks = cs_mpi_size();
  if ((s = write_manifest(st, dir, rep, "running", started, err)) != CS_OK) {
    free(pending);
    return s;
  }
  *pending_out = pending;
  *np_out = np;
  return CS_OK;
}


csStatus cs_batch_run(const csStudy *st, const csBatchOptions *opt,
                      csBatchReport *rep, csError *err) {
  memset(rep, 0, sizeof *rep);
  if (opt->out) snprintf(rep->dir, sizeof rep->dir, "%s", opt->out);
  else snprintf(rep->dir, sizeof rep->dir, "results/%s", st->name);
  const char *dir = rep->dir;
  char started[64];
  time_t t0 = time(NULL);
  strftime(started, sizeof started, "%Y-%m-%dT%H:%M:%SZ", gmtime(&t0));
  rep->total = cs_study_cases(st);
  rep->ranks = cs_mpi_size();
#ifdef CS_MPI
  if (cs_mpi_rank() > 0) return mpi_worker(st, opt, rep, err);
#endif
  int *pending = NULL, np = 0;
  csStatus s = prepare(st, opt, rep, started, &pending, &np, err);
#ifdef CS_MPI
  mpi_announce(s == CS_OK); /* the other ranks start, or return */
#endif
  if (s != CS_OK) return s;

  csTally tally = {rep->resumed, 0, 0, cs_wall_clock()};
  if (opt->progress) opt->progress(opt->progress_user, tally.done, rep->total, 0, 0.0);
#ifdef CS_MPI
  if (rep->ranks > 1) mpi_coordinate(st, opt, rep, pending, np, &tally);
  else
#endif
    local_cases(st, opt, rep, pending, np, &tally);
  int lost = tally.lost;
  double start = tally.start;
  free(pending);
  rep->wall = cs_wall_clock() - start;
  rep->cancelled = opt->cancel && *opt->cancel;

  /* tables from the stored cases: identical however they were computed */
  s = write_summary(st, dir, &rep->done, &rep->failed, err);
  if (s == CS_OK && st->compare_friction) s = write_compare(st, dir, err);
  if (s == CS_OK && (st->mode == CS_SWEEP_LHS || st->mode == CS_SWEEP_RANDOM) && st->npoints >= 3)
    s = write_sensitivity(st, dir, err);
  csError merr;
  write_manifest(st, dir, rep, rep->done == rep->total ? "complete" : "incomplete", started,
                 s == CS_OK ? err : &merr);
  if (s != CS_OK) return s;
  if (rep->cancelled) return cs_error_set(err, CS_ERR_CANCELLED, "", "interrupted: %d of %d cases done",
                                          rep->done, rep->total);
  if (lost) return cs_error_set(err, CS_ERR_IO, "", "%d cases could not be stored", lost);
  return CS_OK;
}
