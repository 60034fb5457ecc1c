/* report.c - report.md from the files of a results folder. */
#include "cs_report.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <math.h>

#include "cs_csv.h"
#include "cs_files.h"
#include "cs_math.h"
#include "cs_metrics.h"
#include "cs_params.h"

enum { LINE_MAX = 16384 };

static FILE *open_in(const char *dir, const char *name) {
  char p[700];
  snprintf(p, sizeof p, "%s/%s", dir, name);
  return fopen(p, "r");
}

/* a CSV field list -> markdown table row; quotes dropped, '|' escaped */
static void md_row(FILE *out, char *line, const int *keep, int nkeep) {
  char *field[256];
  int n = cs_csv_split(line, field, 256);
  fputc('|', out);
  for (int k = 0; k < nkeep; k++) {
    const char *v = keep[k] < n ? field[keep[k]] : "";
    fputc(' ', out);
    for (; *v; v++) {
      if (*v == '|') fputc('\\', out);
      fputc(*v, out);
    }
    fprintf(out, " |");
  }
  fputc('\n', out);
}

/* include a markdown file, its headings one level down */
static void include_md(FILE *out, const char *dir, const char *name) {
  FILE *f = open_in(dir, name);
  if (!f) return;
  char line[LINE_MAX];
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#') fputc('#', out);
    fputs(line, out);
  }
  fclose(f);
  fputc('\n', out);
}

static const char *caption(const char *png) {
  static const struct { const char *part, *text; } C[] = {
      {"sobol_", "Sobol indices: first order beside total, with 95 % bootstrap intervals"},
      {"morris_", "Morris screening: mu* against sigma"},
      {"fig3_trajectory", "Load trajectory in the x-y plane (the paper's Fig. 3)"},
      {"fig4_drives", "Drive torques of joints 2-4 and drive force of joint 5 (the paper's Fig. 4)"},
      {"sway", "Rope angle from the vertical"},
      {"friction", "Friction torques and force"},
      {"supports", "Vertical support forces: below zero a support would lift off"},
      {"sweep_", "Metric against the swept parameters"},
      {"convergence", "Objective of every evaluation and the best so far"},
      {"before_after", "Driving functions, sway and slew torque at the start and at the optimum"},
      {"fit_estimates", "Fitted parameters with one standard error"},
      {"fit_", "Measured and fitted channel with its residual"},
      {"rig_presliding", "LuGre presliding hysteresis"},
      {"rig_lag", "LuGre frictional lag at three frequencies"},
      {"rig_stickslip", "LuGre stick-slip"},
      {"rig_breakaway", "LuGre break-away force against the force rate"},
      {"rig_steady", "LuGre steady state against the Stribeck curve"},
  };
  for (size_t i = 0; i < sizeof C / sizeof *C; i++)
    if (strstr(png, C[i].part)) return C[i].text;
  return "Figure";
}

static int cmp_str(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* what was run: the manifest as a table */
static void section_manifest(FILE *out, const char *dir, char *line, int size) {
  FILE *f = open_in(dir, "manifest.ini");
  if (!f) return;
  fprintf(out, "## What was run\n\n| | |\n|---|---|\n");
  while (fgets(line, size, f)) {
    char *eq = strstr(line, " = ");
    if (!eq) continue;
    *eq = '\0';
    line[strcspn(line, "\n")] = '\0';
    eq[3 + strcspn(eq + 3, "\n")] = '\0';
    fprintf(out, "| %s | %s |\n", line, eq + 3);
  }
  fclose(f);
  fputc('\n', out);
}

static void put_cell(FILE *out, const char *v) {
  for (; *v; v++) {
    if (*v == '|') fputc('\\', out);
    fputc(*v, out);
  }
}

/* sim.output_dt of the run from manifest.ini (0: not given) */
static double manifest_output_dt(const char *dir) {
  FILE *f = open_in(dir, "manifest.ini");
  char line[512];
  double dt = 0;
  while (f && fgets(line, sizeof line, f))
    if (strncmp(line, "output_dt = ", 12) == 0) dt = strtod(line + 12, NULL);
  if (f) fclose(f);
  return dt;
}

/* a number for a person: four digits, angles (unit rad) in degrees */
static void put_number(FILE *out, const char *text, const char *unit) {
  char *e;
  double v = strtod(text, &e);
  if (e == text || *e) {
    fputs(text[0] ? text : "–", out);
    return;
  }
  if (unit && strcmp(unit, "rad") == 0) v *= 180.0 / CS_PI;
  fprintf(out, "%.4g", v);
}

static const char *person_unit(const char *unit) { return strcmp(unit, "rad") == 0 ? "deg" : unit; }

/* the unit of a summary column: a metric's or a parameter's, NULL for others */
static const char *column_unit(const char *name) {
  int i = cs_metric_find(name);
  if (i >= 0) return cs_metric_info(i)->unit;
  const csParamInfo *p = cs_param_find(name);
  return p && p->type == CS_PARAM_REAL ? p->unit : NULL;
}

/* simulate: the metrics, angles in degrees; the peaks shorter than the
 * time series' sampling */
static void section_metrics(FILE *out, const char *dir, char *line, int size) {
  FILE *f = open_in(dir, "metrics.csv");
  if (!f) return;
  double dt = manifest_output_dt(dir);
  fprintf(out, "## Metrics\n\n| metric | value | unit | description |\n|---|---:|---|---|\n");
  char shorter[4096] = "";
  if (fgets(line, size, f))
    while (fgets(line, size, f)) {
      char *fld[16];
      line[strcspn(line, "\n")] = '\0';
      int n = cs_csv_split(line, fld, 16);
      if (n < 4) continue;
      fprintf(out, "| %s | ", fld[0]);
      put_number(out, fld[1], fld[2]);
      fprintf(out, " | %s | ", person_unit(fld[2]));
      for (int k = 3; k < n; k++) { /* a description's commas split it */
        if (k > 3) fputc(',', out);
        put_cell(out, fld[k]);
      }
      fprintf(out, " |\n");
      if (dt > 0 && strncmp(fld[0], "len_", 4) == 0 && fld[1][0] && strtod(fld[1], NULL) < dt) {
        size_t k = strlen(shorter);
        snprintf(shorter + k, sizeof shorter - k, "%s`%s` (%.3g s)", k ? ", " : "", fld[0] + 4, strtod(fld[1], NULL));
      }
    }
  fclose(f);
  fputc('\n', out);
  if (shorter[0])
    fprintf(out, "Peaks shorter than sim.output_dt = %g s (their length: the time at or above half of "
                 "them): %s. The time series, sampled every %g s, does not show them; their time is in "
                 "t_<metric>.\n\n", dt, shorter, dt);
}

/* ---- a study's summary ------------------------------------------------------------ */

enum { SUM_COLS = 256 };
typedef struct {
  char *text;           /* the file */
  int ncol, nrow;
  char *head[SUM_COLS];
  char ***row;          /* nrow x ncol fields */
  int status, reason, friction, first_param, ncase;
} summaryT;

static void summary_free(summaryT *t) {
  for (int r = 0; r < t->nrow; r++) free(t->row[r]);
  free(t->row);
  free(t->text);
  memset(t, 0, sizeof *t);
}

static int summary_col(const summaryT *t, const char *name) {
  for (int i = 0; i < t->ncol; i++)
    if (strcmp(t->head[i], name) == 0) return i;
  return -1;
}

/* summary.csv read whole (0: none) */
static int summary_read(const char *dir, summaryT *t) {
  memset(t, 0, sizeof *t);
  char path[800];
  snprintf(path, sizeof path, "%s/summary.csv", dir);
  size_t len;
  csError err;
  if (cs_file_read(path, CS_LIMIT_TABLE, "summary.csv", &t->text, &len, &err) != CS_OK) return 0;
  char *save, *line = strtok_r(t->text, "\n", &save);
  if (!line) return 0;
  t->ncol = cs_csv_split(line, t->head, SUM_COLS);
  int cap = 0;
  while ((line = strtok_r(NULL, "\n", &save))) {
    if (t->nrow == cap) {
      cap = cap ? 2 * cap : 256;
      char ***r = realloc(t->row, sizeof *r * (size_t)cap);
      if (!r) break;
      t->row = r;
    }
    char **fld = calloc((size_t)t->ncol + 1, sizeof *fld);
    if (!fld) break;
    int n = cs_csv_split(line, fld, t->ncol);
    for (int i = n; i < t->ncol; i++) fld[i] = "";
    t->row[t->nrow++] = fld;
  }
  t->status = summary_col(t, "status");
  t->reason = summary_col(t, "reason");
  t->friction = summary_col(t, "friction");
  t->first_param = t->friction >= 0 ? t->friction + 1 : 2;
  return t->status > 0;
}

static int row_ok(const summaryT *t, int r) { return strcmp(t->row[r][t->status], "ok") == 0; }
static int row_is(const summaryT *t, int r, const char *col, const char *v) {
  int c = summary_col(t, col);
  return c >= 0 && strcmp(t->row[r][c], v) == 0;
}

/* the validity marks of row r in words */
static void put_marks(FILE *out, const summaryT *t, int r) {
  int n = 0;
  if (!row_ok(t, r)) { fprintf(out, "failed"); return; }
  if (row_is(t, r, "lifted_off", "1")) fprintf(out, "%slifts off", n++ ? ", " : "");
  if (row_is(t, r, "beyond_model", "1")) fprintf(out, "%sbeyond the model", n++ ? ", " : "");
  if (row_is(t, r, "settled", "0")) fprintf(out, "%sunsettled", n++ ? ", " : "");
  if (!n) fprintf(out, "–");
}

/* the swept parameters of row r: "load.mass = 1500 kg, ..." */
static void put_params(FILE *out, const summaryT *t, int r) {
  for (int c = t->first_param; c < t->status; c++) {
    const char *u = column_unit(t->head[c]);
    fprintf(out, "%s%s = ", c > t->first_param ? ", " : "", t->head[c]);
    put_number(out, t->row[r][c], u);
    if (u && strcmp(u, "-") != 0) fprintf(out, " %s", person_unit(u));
  }
}

static const char *const GLANCE[] = {"max_sway", "residual_sway", "tdr2_peak", "tdr3_peak", "tdr4_peak",
                                     "tdr5_peak", "fsz_min", "rope_tension_peak", "tip_margin"};

/* a study: counts, validity, failures with their parameters, the summary */
static void section_cases(FILE *out, const char *dir) {
  summaryT t;
  if (!summary_read(dir, &t)) {
    summary_free(&t);
    return;
  }
  int failed = 0, ok = 0, marks[3] = {0, 0, 0};
  for (int r = 0; r < t.nrow; r++) {
    if (!row_ok(&t, r)) { failed++; continue; }
    ok++;
    marks[0] += row_is(&t, r, "lifted_off", "1");
    marks[1] += row_is(&t, r, "beyond_model", "1");
    marks[2] += row_is(&t, r, "settled", "0");
  }
  fprintf(out, "## Cases\n\n%d cases in summary.csv, %d ok, %d failed.\n\n", t.nrow, ok, failed);
  if (summary_col(&t, "lifted_off") >= 0)
    fprintf(out, "Validity of the %d cases that ran: %d lift off (a support force below 0), %d beyond the "
                 "model (would tip, or sway beyond metrics.sway_limit), %d unsettled at the end.\n\n",
            ok, marks[0], marks[1], marks[2]);
  /* peaks between the samples */
  double dt = manifest_output_dt(dir);
  int any = 0;
  for (int c = 0; dt > 0 && c < t.ncol; c++) {
    if (strncmp(t.head[c], "len_", 4) != 0) continue;
    int n = 0;
    for (int r = 0; r < t.nrow; r++)
      if (row_ok(&t, r) && t.row[r][c][0] && strtod(t.row[r][c], NULL) < dt) n++;
    if (!n) continue;
    if (!any) fprintf(out, "Peaks shorter than sim.output_dt = %g s (the time at or above half the peak), "
                           "which a time series sampled at that step does not show:", dt);
    fprintf(out, "%s `%s` in %d case%s", any++ ? "," : "", t.head[c] + 4, n, n > 1 ? "s" : "");
  }
  if (any) fprintf(out, ".\n\n");
  if (failed) {
    fprintf(out, "Failed cases:\n\n| case |%s parameters | reason |\n|---:|%s---|---|\n",
            t.friction >= 0 ? " friction |" : "", t.friction >= 0 ? "---|" : "");
    for (int r = 0; r < t.nrow; r++) {
      if (row_ok(&t, r)) continue;
      fprintf(out, "| %s | ", t.row[r][0]);
      if (t.friction >= 0) fprintf(out, "%s | ", t.row[r][t.friction]);
      put_params(out, &t, r);
      fprintf(out, " | ");
      put_cell(out, t.reason >= 0 ? t.row[r][t.reason] : "");
      fprintf(out, " |\n");
    }
    fputc('\n', out);
  }
  /* the summary: every case, the columns worth a glance */
  int keep[64], nk = 0;
  for (int c = t.first_param; c < t.status && nk < 32; c++) keep[nk++] = c;
  for (size_t g = 0; g < sizeof GLANCE / sizeof *GLANCE; g++) {
    int c = summary_col(&t, GLANCE[g]);
    if (c >= 0) keep[nk++] = c;
  }
  fprintf(out, "Summary (every case; all columns in summary.csv, in SI units; angles here in degrees):\n\n| case |");
  if (t.friction >= 0) fprintf(out, " friction |");
  for (int k = 0; k < nk; k++) {
    const char *u = column_unit(t.head[keep[k]]);
    fprintf(out, " %s%s%s%s |", t.head[keep[k]], u && strcmp(u, "-") ? " [" : "", u && strcmp(u, "-") ? person_unit(u) : "",
            u && strcmp(u, "-") ? "]" : "");
  }
  fprintf(out, " marks |\n|---:|%s", t.friction >= 0 ? "---|" : "");
  for (int k = 0; k < nk; k++) fprintf(out, "---:|");
  fprintf(out, "---|\n");
  for (int r = 0; r < t.nrow; r++) {
    fprintf(out, "| %s |", t.row[r][0]);
    if (t.friction >= 0) fprintf(out, " %s |", t.row[r][t.friction]);
    for (int k = 0; k < nk; k++) {
      fputc(' ', out);
      if (keep[k] < t.status || row_ok(&t, r)) put_number(out, t.row[r][keep[k]], column_unit(t.head[keep[k]]));
      else fputs("–", out);
      fprintf(out, " |");
    }
    fputc(' ', out);
    put_marks(out, &t, r);
    fprintf(out, " |\n");
  }
  fputc('\n', out);
  summary_free(&t);
}

/* friction rig: the break-away table */
static void section_rig(FILE *out, const char *dir, char *line, int size) {
  FILE *f = open_in(dir, "breakaway.csv");
  if (!f) return;
  fprintf(out, "## LuGre rig\n\nFiles: steady.csv, presliding.csv, lag.csv, stickslip.csv, breakaway.csv.\n\n"
               "| force rate [N/s] | break-away force [N] |\n|---:|---:|\n");
  int keep[2] = {0, 1};
  if (fgets(line, size, f))
    while (fgets(line, size, f)) md_row(out, line, keep, 2);
  fclose(f);
  fputc('\n', out);
}

/* the figures found in plots/ */
static void section_figures(FILE *out, const char *dir) {
  char plots[700];
  snprintf(plots, sizeof plots, "%s/plots", dir);
  DIR *d = opendir(plots);
  char *png[256];
  int np = 0;
  if (d) {
    struct dirent *e;
    while ((e = readdir(d)) && np < 256) {
      size_t n = strlen(e->d_name);
      if (n > 4 && strcmp(e->d_name + n - 4, ".png") == 0 && (png[np] = strdup(e->d_name))) np++;
    }
    closedir(d);
  }
  qsort(png, (size_t)np, sizeof *png, cmp_str);
  fprintf(out, "## Figures\n\n");
  if (np == 0) fprintf(out, "None yet: `make plots RESULTS=%s` makes them and rewrites this report.\n", dir);
  for (int i = 0; i < np; i++) {
    fprintf(out, "### %s\n\n![%s](plots/%s)\n\n", caption(png[i]), png[i], png[i]);
    free(png[i]);
  }
}

csStatus cs_report_write(const char *dir, csError *err) {
  char path[1100];
  static _Thread_local char line[LINE_MAX];
  snprintf(path, sizeof path, "%s/report.md", dir);
  csOut o;
  csStatus s = cs_out_open(&o, path, err);
  if (s != CS_OK) return s;
  FILE *out = o.f;
  const char *base = strrchr(dir, '/');
  base = base && base[1] ? base + 1 : dir;
  fprintf(out, "# cranesim report: %s\n\n", base);
  section_manifest(out, dir, line, LINE_MAX);
  section_metrics(out, dir, line, LINE_MAX);
  include_md(out, dir, "fit.md");
  include_md(out, dir, "compare.md");
  include_md(out, dir, "sensitivity.md");
  include_md(out, dir, "stats.md");
  include_md(out, dir, "sobol.md");
  include_md(out, dir, "morris.md");
  section_rig(out, dir, line, LINE_MAX);
  section_figures(out, dir);
  section_cases(out, dir);
  s = cs_out_commit(&o, err);
  return s == CS_OK ? cs_report_html_write(dir, err) : s;
}
