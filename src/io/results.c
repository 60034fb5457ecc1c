/* results.c - metrics.csv, manifest.ini and comparison cells. */
#define _DEFAULT_SOURCE /* fnmatch, DT_DIR */
#include "cs_results.h"

#include <dirent.h>
#include <fnmatch.h>
#include <math.h>
#include <stdarg.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cs_files.h"
#include "cs_timeseries.h"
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

/* ---- the results folder ------------------------------------------------------------ */

/* (the manifest's size limit: CS_MANIFEST_MAX keys, kind, name, state,
 * reason and started among them) */

static const char *const STATE_NAMES[CS_STATE_COUNT] = {"running", "complete", "incomplete", "failed",
                                                        "interrupted"};

const char *cs_state_name(csRunState s) { return s >= 0 && s < CS_STATE_COUNT ? STATE_NAMES[s] : "?"; }

/* the files each kind writes (fnmatch patterns; a folder ends in /) */
static const struct {
  const char *kind;
  const char *files[20];
} KIND_FILES[] = {
    {"simulate", {"timeseries.csv", "metrics.csv", NULL}},
    {"friction", {"steady.csv", "presliding.csv", "lag.csv", "stickslip.csv", "breakaway.csv", "chirp.csv", NULL}},
    {"sweep", {"study.ini", "model.ini", "cases/", "summary.csv", "compare.csv", "compare.md", "sensitivity.csv",
               "sensitivity.md", "stats.csv", "stats.md", "sobol.csv", "sobol.md", "morris.csv", "morris.md", NULL}},
    {"tune", {"history.csv", "history_start[0-9][0-9][0-9].csv", "best.csv", "optimum.ini", "compare.csv",
              "compare.md", "start_timeseries.csv", "best_timeseries.csv", "scenarios.csv", NULL}},
    {"fit", {"history.csv", "history_start[0-9][0-9][0-9].csv", "best.csv", "optimum.ini", "fit.csv", "fit.md",
             "residuals.csv", NULL}},
};
/* every kind: its manifest, report, figures and the lock's files */
static const char *const COMMON_FILES[] = {"manifest.ini", "report.md", "report.html", "plots/", ".lock", ".reserve", "*.tmp", NULL};

static int listed(const char *const *pats, const char *name, int is_dir) {
  for (; *pats; pats++) {
    size_t n = strlen(*pats);
    int dirpat = n > 0 && (*pats)[n - 1] == '/';
    if (dirpat != is_dir) continue;
    char pat[64];
    snprintf(pat, sizeof pat, "%.*s", (int)(dirpat ? n - 1 : n), *pats);
    if (fnmatch(pat, name, 0) == 0) return 1;
  }
  return 0;
}

/* the first entry of dir that `kind` does not write (into what), or 0 when
 * there is none; *any: the folder holds files at all */
static int foreign_entry(const char *dir, const char *kind, char *what, size_t n, int *any, char *first,
                         size_t nf) {
  DIR *d = opendir(dir);
  *any = 0;
  if (!d) return 0;
  const char *const *own = NULL;
  for (size_t k = 0; k < sizeof KIND_FILES / sizeof *KIND_FILES; k++)
    if (kind && strcmp(KIND_FILES[k].kind, kind) == 0) own = KIND_FILES[k].files;
  struct dirent *e;
  int found = 0;
  while (!found && (e = readdir(d))) {
    if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
    if (!strcmp(e->d_name, ".lock") || !strcmp(e->d_name, ".reserve")) continue;
    if (!*any) snprintf(first, nf, "%s", e->d_name);
    *any = 1;
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
    struct stat sb;
    int is_dir = lstat(path, &sb) == 0 && S_ISDIR(sb.st_mode);
    if (listed(COMMON_FILES, e->d_name, is_dir) || (own && listed(own, e->d_name, is_dir))) continue;
    snprintf(what, n, "%s%s", e->d_name, is_dir ? "/" : "");
    found = 1;
  }
  closedir(d);
  return found;
}

/* kind and name of the manifest in dir ("" when it has none); 0 when there
 * is no manifest cranesim wrote.  Manifests of earlier builds had no kind:
 * a sweep's has a fingerprint, a simulation's what was simulated */
static int read_owner(const char *dir, char *kind, size_t nk, char *name, size_t nn) {
  char path[1100], line[400];
  snprintf(path, sizeof path, "%s/manifest.ini", dir);
  kind[0] = name[0] = '\0';
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  int ours = 0, fingerprint = 0, simulated = 0;
  while (fgets(line, sizeof line, f)) {
    line[strcspn(line, "\r\n")] = '\0';
    if (strncmp(line, "program = cranesim", 18) == 0) ours = 1;
    else if (strncmp(line, "kind = ", 7) == 0) snprintf(kind, nk, "%.60s", line + 7);
    else if (strncmp(line, "name = ", 7) == 0) snprintf(name, nn, "%.250s", line + 7);
    else if (strncmp(line, "fingerprint = ", 14) == 0) fingerprint = 1;
    else if (strncmp(line, "simulated = ", 12) == 0) simulated = 1;
  }
  fclose(f);
  if (!kind[0] && fingerprint) snprintf(kind, nk, "sweep");
  if (!kind[0] && simulated) snprintf(kind, nk, "simulate");
  return ours;
}

/* remove the files of sub (a folder of dir, or dir itself when "") that
 * match pattern */
static void remove_matching(const char *dir, const char *sub, const char *pattern) {
  char where[1100];
  snprintf(where, sizeof where, "%s%s%s", dir, sub[0] ? "/" : "", sub);
  DIR *d = opendir(where);
  if (!d) return;
  struct dirent *e;
  while ((e = readdir(d)))
    if (fnmatch(pattern, e->d_name, 0) == 0) {
      char p[2400];
      snprintf(p, sizeof p, "%.1100s/%.255s", where, e->d_name);
      remove(p);
    }
  closedir(d);
}

/* a folder rewritten from the start: what an earlier run left that this
 * one would not replace (a sweep's stored cases, an optimisation's history
 * parts) goes */
static void remove_stale(const char *dir, const char *kind) {
  if (strcmp(kind, "sweep") == 0) remove_matching(dir, "cases", "[0-9][0-9][0-9][0-9][0-9][0-9]*.csv");
  if (strcmp(kind, "tune") == 0 || strcmp(kind, "fit") == 0)
    remove_matching(dir, "", "history_start[0-9][0-9][0-9].csv");
}

/* may spec's run write into dir (which exists)? */
static csStatus check_owner(const char *dir, const csResultsSpec *spec, int *existed, csError *err) {
  char what[300], kind[64], name[256], first[300] = "";
  int any;
  int foreign = foreign_entry(dir, spec->kind, what, sizeof what, &any, first, sizeof first);
  *existed = any;
  if (!any) return CS_OK; /* empty: new */
  int ours = read_owner(dir, kind, sizeof kind, name, sizeof name);
  if (spec->overwrite) return CS_OK;
  const char *how = "--out DIR writes elsewhere, --overwrite writes into it";
  if (!ours)
    return cs_error_set(err, CS_ERR_EXISTS, "--out", "%s holds files cranesim did not write (%s, and no manifest.ini "
                        "of cranesim's): %s", dir, foreign ? what : first, how);
  if (strcmp(kind, spec->kind) != 0)
    return cs_error_set(err, CS_ERR_EXISTS, "--out", "%s holds the results of a %s%s%s%s, not of this %s (%s): %s",
                        dir, kind[0] ? kind : "run of another kind", name[0] ? " (" : "", name, name[0] ? ")" : "",
                        spec->kind, spec->name, how);
  if (name[0] && strcmp(name, spec->name) != 0 && !spec->resume) /* resumed: its fingerprint decides */
    return cs_error_set(err, CS_ERR_EXISTS, "--out", "%s holds the results of a %s (%s), not of this %s (%s): %s",
                        dir, kind, name, spec->kind, spec->name, how);
  if (foreign)
    return cs_error_set(err, CS_ERR_EXISTS, "--out", "%s holds %s, which cranesim's %s does not write: %s", dir, what,
                        spec->kind, how);
  if (strcmp(spec->kind, "sweep") == 0 && !spec->resume)
    return cs_error_set(err, CS_ERR_EXISTS, "--out", "%s exists: --resume continues it, --overwrite starts afresh, "
                        "--out DIR writes elsewhere", dir);
  return CS_OK;
}

csStatus cs_results_open(csResults *r, const char *dir, const csResultsSpec *spec, csError *err) {
  memset(r, 0, sizeof *r);
  r->lock.fd = -1;
  snprintf(r->dir, sizeof r->dir, "%s", dir);
  snprintf(r->kind, sizeof r->kind, "%s", spec->kind);
  snprintf(r->name, sizeof r->name, "%s", spec->name);
  for (char *p = r->name; *p; p++)
    if (*p == '\n' || *p == '\r') *p = ' ';
  cs_utc_now(r->started, sizeof r->started);
  struct stat sb;
  int exists = stat(dir, &sb) == 0;
  if (exists && !S_ISDIR(sb.st_mode))
    return cs_error_set(err, CS_ERR_IO, "--out", "%s is a file, not a folder: --out DIR writes elsewhere", dir);
  csStatus s = CS_OK;
  if (exists) {
    /* locked before it is read: a run still writing it may not have its
     * manifest yet; a lock file made here in a folder that is refused goes */
    char lp[1100];
    snprintf(lp, sizeof lp, "%s/.lock", dir);
    int had_lock = stat(lp, &sb) == 0;
    s = cs_lock_take(&r->lock, dir, err);
    if (s == CS_OK) s = check_owner(dir, spec, &r->existed, err);
    if (s != CS_OK) {
      cs_lock_release(&r->lock);
      if (!had_lock) unlink(lp);
      return s;
    }
  } else {
    if (spec->resume)
      return cs_error_set(err, CS_ERR_INVALID, "--resume", "%s does not exist: there is nothing to resume", dir);
    s = cs_mkdir_p(dir, err);
    if (s == CS_OK) s = cs_lock_take(&r->lock, dir, err);
    if (s != CS_OK) return s;
  }
  if (r->existed && !spec->resume) remove_stale(dir, spec->kind);
  cs_lock_reserve(&r->lock, spec->reserve);
  return CS_OK;
}

csStatus cs_results_manifest(csResults *r, csRunState state, const char *reason, const csManifest *mf,
                             csError *err) {
  csManifest all = {0};
  cs_manifest_set(&all, "kind", "%s", r->kind);
  cs_manifest_set(&all, "name", "%s", r->name);
  cs_manifest_set(&all, "state", "%s", cs_state_name(state));
  if (reason && reason[0]) cs_manifest_set(&all, "reason", "%s", reason);
  cs_manifest_set(&all, "started", "%s", r->started);
  for (int i = 0; mf && i < mf->n; i++)
    if (strcmp(mf->key[i], "kind") && strcmp(mf->key[i], "name") && strcmp(mf->key[i], "state") &&
        strcmp(mf->key[i], "reason") && strcmp(mf->key[i], "started"))
      cs_manifest_set(&all, mf->key[i], "%s", mf->value[i]);
  return cs_manifest_write(&all, r->dir, err);
}

void cs_results_free_reserve(csResults *r) { cs_lock_free_reserve(&r->lock); }

csStatus cs_results_close(csResults *r, csRunState state, const char *reason, const csManifest *mf,
                          csError *err) {
  cs_lock_free_reserve(&r->lock); /* room for the manifest on a full disk */
  csStatus s = cs_results_manifest(r, state, reason, mf, err);
  cs_lock_release(&r->lock);
  return s;
}

void cs_results_release(csResults *r) { cs_lock_release(&r->lock); }

/* ---- the size of a run's output ---------------------------------------------------- */

/* rows of timeseries.csv: every output_dt (RK4: every whole number of steps) and the end */
double cs_estimate_ts_rows(const csModel *m) {
  double dt = m->output_dt;
  if (m->integrator == CS_INTEG_RK4 && m->dt > 0) dt = fmax(dt, m->dt);
  return dt > 0 ? floor(m->duration / dt) + 2 : 2;
}

double cs_estimate_simulate(const csModel *m, char *what, size_t n) {
  double rows = cs_estimate_ts_rows(m);
  if (what) snprintf(what, n, "timeseries.csv: %.4g rows of %d values (sim.duration %g s / sim.output_dt %g s)", rows,
                     CS_TS_COUNT, m->duration, m->output_dt);
  return rows * CS_TS_COUNT * CS_VALUE_BYTES + 16384.0; /* the metrics, manifest and report */
}
